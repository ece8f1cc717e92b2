-- Plotting through gnuplot.
--
--   gait.plot{ series = { {x = xs, y = ys, title = "model", with = "points"},
--                         {fn = function(m) return 3.2 * m^0.61 end, range = {0.1, 700}} },
--              logx = true, logy = true, xlabel = "M (kg)", ylabel = "k_vert (kN/m)",
--              title = "...", output = "fig.png" }
--   gait.plot{ panels = { {series = ..., title = "A"}, ... }, layout = {2, 2}, output = ... }
--
-- Data and commands go to temporary files and gnuplot runs on them.  With no
-- output file the picture is drawn as text (gnuplot's dumb terminal) on
-- standard output.  Files are written under a temporary name and renamed, so
-- a reader never sees half a picture.  gait.plot returns the output's path,
-- nothing when it drew on the terminal, or the text with echo = false.
-- gnuplot is optional: where it is missing, gait.plot returns nil and a
-- message saying how to install it.

local format = string.format
local M = {}

-- The command that runs gnuplot; a test (or a user with gnuplot elsewhere)
-- may point it at another binary.  A spec's `gnuplot` field overrides it.
M.gnuplot = "gnuplot"
M.missing = "gnuplot not found: apt-get install gnuplot-nox"

-- Errors about the description are tagged, caught at the entry point and
-- raised again at the caller's line; anything else is a bug and propagates.
local Failure = {}
local function fail(msg)
  error(setmetatable({ msg = msg }, Failure), 0)
end

local function describe(v)
  if type(v) == "string" then return format("%q", v) end
  if type(v) == "number" then return tostring(v) end
  return type(v)
end

-- Quoting: sh single quotes, gnuplot single quotes (no escapes but '').
local core = require "gait.core"
local files = require "gait.files"
local shq = files.shq
local function gpq(s) return "'" .. tostring(s):gsub("'", "''") .. "'" end

local function is_finite(v) return v == v and v ~= math.huge and v ~= -math.huge end

---------------------------------------------------------------------------
-- Checking the description
---------------------------------------------------------------------------

local panel_keys = {
  series = true, logx = true, logy = true, logy2 = true, xlabel = true, ylabel = true,
  y2label = true, title = true, xrange = true, yrange = true, y2range = true, key = true,
  commands = true, samples = true,
}
local top_keys = {
  panels = true, layout = true, output = true, terminal = true, size = true,
  gnuplot = true, echo = true, enhanced = true,
}
for k in pairs(panel_keys) do top_keys[k] = true end
M.top_keys = top_keys

local function check_keys(t, known, where)
  for k in pairs(t) do
    if not known[k] then
      local names = {}
      for n in pairs(known) do names[#names + 1] = n end
      table.sort(names)
      fail(format("%s%s: unknown field (known: %s)", where, tostring(k),
                  table.concat(names, ", ")))
    end
  end
end

local function check_range(r, where)
  if r == nil then return end
  if type(r) ~= "table" or type(r[1]) ~= "number" or type(r[2]) ~= "number" then
    fail(where .. ": expected {lo, hi}, got " .. describe(r))
  end
end

-- Turns one series into a list of {x, y} points, checked.
local function points_of(s, where, panel)
  if type(s) ~= "table" then fail(where .. ": expected a table, got " .. describe(s)) end
  local xs, ys = {}, {}
  if s.fn ~= nil then
    if type(s.fn) ~= "function" then fail(where .. ".fn: expected a function") end
    check_range(s.range, where .. ".range")
    if not s.range then fail(where .. ".range: a function series needs {lo, hi}") end
    local lo, hi = s.range[1], s.range[2]
    local n = s.samples or panel.samples or 200
    -- Sample geometrically on a log axis, so a power law is drawn evenly.
    local geometric = panel.logx and lo > 0 and hi > 0
    for i = 0, n - 1 do
      local u = i / (n - 1)
      local x = geometric and lo * (hi / lo) ^ u or lo + (hi - lo) * u
      xs[#xs + 1], ys[#ys + 1] = x, s.fn(x)
    end
  else
    if type(s.x) ~= "table" or type(s.y) ~= "table" then
      fail(where .. ": expected arrays x and y (or fn and range)")
    end
    if #s.x ~= #s.y then
      fail(format("%s: #x = %d, #y = %d: expected arrays of the same length", where, #s.x, #s.y))
    end
    xs, ys = s.x, s.y
  end
  local logy = (s.axes == "x1y2") and panel.logy2 or panel.logy
  for i = 1, #xs do
    local x, y = xs[i], ys[i]
    if type(x) ~= "number" then fail(format("%s.x[%d]: expected a number, got %s", where, i, describe(x))) end
    if type(y) ~= "number" then fail(format("%s.y[%d]: expected a number, got %s", where, i, describe(y))) end
    if panel.logx and is_finite(x) and x <= 0 then
      fail(format("%s.x[%d]: %s cannot go on a log axis", where, i, x))
    end
    if logy and is_finite(y) and y <= 0 then
      fail(format("%s.y[%d]: %s cannot go on a log axis", where, i, y))
    end
  end
  return xs, ys
end

---------------------------------------------------------------------------
-- Writing the gnuplot input
---------------------------------------------------------------------------

local function number(v)
  -- gnuplot skips NaN points; an infinity would spoil the autoscale.
  if not is_finite(v) then return "NaN" end
  return format("%.17g", v)
end

-- Appends the commands of one panel to cmd and its data blocks to data.
local function emit_panel(panel, where, cmd, data, datafile)
  check_keys(panel, panel_keys, where)
  local series = panel.series
  if type(series) ~= "table" or #series == 0 then
    fail(where .. "series: expected a non-empty list of series, got " .. describe(series))
  end
  for _, k in ipairs { "xrange", "yrange", "y2range" } do check_range(panel[k], where .. k) end

  -- Each panel starts from gnuplot's defaults, so panels do not inherit.
  cmd[#cmd + 1] = "unset logscale; unset title; unset xlabel; unset ylabel; unset y2label"
  cmd[#cmd + 1] = "set autoscale; unset y2tics; set ytics mirror; set key default"
  cmd[#cmd + 1] = "set xtics autofreq; set ytics autofreq; set mxtics default; set mytics default"
  cmd[#cmd + 1] = "unset arrow; unset label"
  if panel.logx then cmd[#cmd + 1] = "set logscale x" end
  if panel.logy then cmd[#cmd + 1] = "set logscale y" end
  if panel.logy2 then cmd[#cmd + 1] = "set logscale y2" end
  for _, k in ipairs { "title", "xlabel", "ylabel", "y2label" } do
    if panel[k] ~= nil then cmd[#cmd + 1] = format("set %s %s", k, gpq(panel[k])) end
  end
  for _, k in ipairs { "xrange", "yrange", "y2range" } do
    local r = panel[k]
    if r then cmd[#cmd + 1] = format("set %s [%s:%s]", k, number(r[1]), number(r[2])) end
  end
  if panel.key == false then
    cmd[#cmd + 1] = "unset key"
  elseif type(panel.key) == "string" then
    cmd[#cmd + 1] = "set key " .. panel.key
  end
  local uses_y2 = false
  for _, s in ipairs(series) do if type(s) == "table" and s.axes == "x1y2" then uses_y2 = true end end
  if uses_y2 then cmd[#cmd + 1] = "set ytics nomirror; set y2tics" end
  for _, c in ipairs(panel.commands or {}) do cmd[#cmd + 1] = c end

  local clauses = {}
  for i, s in ipairs(series) do
    local swhere = format("%sseries[%d]", where, i)
    local xs, ys = points_of(s, swhere, panel)
    local index = data.blocks
    data.blocks = data.blocks + 1
    -- Blocks are separated by two blank lines, which gnuplot's `index` counts.
    if index > 0 then data[#data + 1] = "\n\n" end
    for j = 1, #xs do data[#data + 1] = number(xs[j]) .. " " .. number(ys[j]) .. "\n" end
    if #xs == 0 then data[#data + 1] = "NaN NaN\n" end
    local with = s.with or (s.fn and "lines" or "points")
    if type(with) ~= "string" then fail(swhere .. ".with: expected a string, got " .. describe(with)) end
    local clause = format("%s index %d using 1:2 with %s", gpq(datafile), index, with)
    if s.axes then clause = clause .. " axes " .. s.axes end
    clause = clause .. (s.title and (" title " .. gpq(s.title)) or " notitle")
    clauses[#clauses + 1] = clause
  end
  cmd[#cmd + 1] = "plot " .. table.concat(clauses, ", \\\n     ")
end

---------------------------------------------------------------------------
-- Terminals
---------------------------------------------------------------------------

local by_extension = {
  png = "pngcairo", svg = "svg", pdf = "pdfcairo", eps = "epscairo", txt = "dumb",
}
local default_size = {
  pngcairo = "900,650", png = "900,650", svg = "900,650", dumb = "79,25",
}

local function terminal_for(spec)
  local term = spec.terminal
  if term ~= nil and type(term) ~= "string" then
    fail("terminal: expected a string such as \"png\", got " .. describe(term))
  end
  if not term then
    if spec.output then
      local ext = spec.output:match("%.([%w]+)$")
      term = ext and by_extension[ext:lower()]
      if not term then
        fail(format("output %q: cannot tell the terminal from the extension (known: png, "
                    .. "svg, pdf, eps, txt); give terminal = ...", spec.output))
      end
    else
      term = "dumb"
    end
  end
  return term
end

---------------------------------------------------------------------------
-- Running gnuplot
---------------------------------------------------------------------------

local function slurp(path) return files.read(path) or "" end

local function write_file(path, text)
  local ok, msg = core._write_atomic(path, text)
  if not ok then fail("cannot write a temporary file: " .. msg) end
end

-- Runs gnuplot on script; returns ok, stdout, stderr, exit code.
local function run(gnuplot, script)
  local errfile = os.tmpname()
  local p = io.popen(gnuplot .. " " .. shq(script) .. " 2>" .. shq(errfile), "r")
  local out = p:read("a")
  local _, _, code = p:close()
  local err = slurp(errfile)
  os.remove(errfile)
  return code == 0, out, err, code
end

-- Draws the picture spec describes (see the top of this file); state
-- collects the temporary files for the caller to remove.
local function draw(spec, state)
  if type(spec) ~= "table" then
    fail("expected a table {series = ..., output = ...}, got " .. describe(spec))
  end
  check_keys(spec, top_keys, "")
  if spec.output ~= nil and type(spec.output) ~= "string" then
    fail("output: expected a file name, got " .. describe(spec.output))
  end
  local term = terminal_for(spec)
  local gnuplot = spec.gnuplot or M.gnuplot
  if type(gnuplot) ~= "string" then fail("gnuplot: expected a command, got " .. describe(gnuplot)) end

  local datafile = os.tmpname()
  state[#state + 1] = datafile
  local script = os.tmpname()
  state[#state + 1] = script
  do
    local cmd, data = {}, { blocks = 0 }
    local size = spec.size
    if type(size) == "table" then size = format("%s,%s", size[1], size[2]) end
    size = size or default_size[term]
    cmd[1] = "set terminal " .. term .. (size and (" size " .. size) or "")
    -- Plain text: names like k_vert must not turn into subscripts.
    cmd[#cmd + 1] = spec.enhanced and "set termoption enhanced" or "set termoption noenhanced"
    if spec.output then
      -- Same directory as the target, so the final rename is atomic.
      local tmpout, rerr = core._reserve_temp(spec.output)
      if not tmpout then fail(rerr) end
      state[#state + 1] = tmpout
      state.tmpout = tmpout
      cmd[#cmd + 1] = "set output " .. gpq(tmpout)
    end

    if spec.panels then
      if type(spec.panels) ~= "table" or #spec.panels == 0 then
        fail("panels: expected a non-empty list of panels, got " .. describe(spec.panels))
      end
      local n = #spec.panels
      local rows, cols
      if spec.layout then
        if type(spec.layout) ~= "table" or math.type(spec.layout[1]) ~= "integer"
            or math.type(spec.layout[2]) ~= "integer" then
          fail("layout: expected {rows, columns}, got " .. describe(spec.layout))
        end
        rows, cols = spec.layout[1], spec.layout[2]
        if rows * cols < n then
          fail(format("layout: %d x %d has room for %d panels, not %d", rows, cols, rows * cols, n))
        end
      else
        cols = math.ceil(math.sqrt(n))
        rows = math.ceil(n / cols)
      end
      cmd[#cmd + 1] = format("set multiplot layout %d,%d%s", rows, cols,
                             spec.title and (" title " .. gpq(spec.title)) or "")
      for i, panel in ipairs(spec.panels) do
        if type(panel) ~= "table" then
          fail(format("panels[%d]: expected a table, got %s", i, describe(panel)))
        end
        emit_panel(panel, format("panels[%d].", i), cmd, data, datafile)
      end
      cmd[#cmd + 1] = "unset multiplot"
    else
      local panel = {}
      for k, v in pairs(spec) do if panel_keys[k] then panel[k] = v end end
      emit_panel(panel, "", cmd, data, datafile)
    end
    if spec.output then cmd[#cmd + 1] = "unset output" end

    write_file(datafile, table.concat(data))
    write_file(script, table.concat(cmd, "\n") .. "\n")
    local good, out, err, code = run(gnuplot, script)
    if not good then
      -- The shell's codes for a command it could not find or run.
      if code == 127 or code == 126 then return nil, M.missing end
      err = err:gsub("^%s+", ""):gsub("%s+$", "")
      fail(format("gnuplot failed (exit %s): %s", tostring(code), err ~= "" and err or "no message"))
    end
    if spec.output then
      -- gnuplot exits 0 on a full disk: the picture itself is checked.
      local formats = { pngcairo = "png", png = "png", svg = "svg", pdfcairo = "pdf", pdf = "pdf",
                        epscairo = "eps", postscript = "eps", gif = "gif" }
      local installed, rmsg = core._install_temp(state.tmpout, spec.output,
                                                 { format = formats[term:match("^%S+")] })
      if not installed then fail(rmsg) end
      return spec.output
    end
    if spec.echo == false then return out end
    io.stdout:write(out)
    io.stdout:flush()
    -- Drawn: nothing to return (nothing prints at the prompt).
    return
  end
end

-- Runs draw, removes its temporary files whatever happened, and raises a
-- description error `level` frames up (at the user's call).
local function protected(spec, level)
  local state = {}
  local ok, result, msg = pcall(draw, spec, state)
  for _, path in ipairs(state) do os.remove(path) end
  if not ok then
    if getmetatable(result) == Failure then error("gait.plot: " .. result.msg, level) end
    error(result, 0)
  end
  return result, msg
end

-- Not tail calls: the error levels count these frames.
function M.plot(spec)
  local result, msg = protected(spec, 3)
  return result, msg
end

---------------------------------------------------------------------------
-- Fits
---------------------------------------------------------------------------

-- The two series that draw a fit: its data as points and its law as a line
-- over the data's mass range.
function M.fit_series(f, opts)
  opts = opts or {}
  local lo, hi = math.huge, -math.huge
  for _, m in ipairs(f.masses) do lo, hi = math.min(lo, m), math.max(hi, m) end
  return {
    { x = f.masses, y = f.values, title = opts.data_title or "data", with = opts.with or "points" },
    { fn = function(m) return f.a * m ^ f.b end, range = { lo, hi }, title = tostring(f),
      with = "lines" },
  }
end

-- A fit on log-log axes.  opts: any gait.plot field (output, title, ...).
function M.fit(f, opts)
  local spec = { logx = true, logy = true, xlabel = "body mass M (kg)",
                 ylabel = (f.name or "y") .. (f.units and (" (" .. f.units .. ")") or "") }
  for k, v in pairs(opts or {}) do spec[k] = v end
  spec.series = spec.series or M.fit_series(f)
  -- Errors at the line that called f:plot: protected, M.fit, the method, caller.
  local result, msg = protected(spec, 4)
  return result, msg
end


local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  help.options("gait.plot", top_keys)
  help.register("gait.plot",
    "gait.plot{series = {{x =, y =, title =, with = \"points\"}, {fn =, range = {lo, hi}}}, "
    .. "logx =, logy =, xlabel =, ylabel =, title =, output = \"f.png\" | \"f.svg\" | nil}",
    "Draws through gnuplot: to a file (written atomically; terminal from the extension or "
    .. "terminal =), or as text on the terminal when there is no output. panels = {...} and "
    .. "layout = {rows, cols} make a multi-panel figure. Returns nil and a message if gnuplot "
    .. "is missing.")
end

return M
