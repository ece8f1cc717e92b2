-- gait.plot: pictures through gnuplot, written atomically; a clear message
-- where gnuplot is missing.
local T = require "gait.test"
local gait = require "gait"
local plot = require "gait.plot"

local have_gnuplot = os.execute("gnuplot --version >/dev/null 2>&1") == true

local function need_gnuplot()
  if not have_gnuplot then T.skip("gnuplot is not installed (apt-get install gnuplot-nox)") end
end

-- A fresh empty directory, so a test can see every file a plot left behind.
local tmpdir, cleanup = T.tmpdir, T.remove_tree

local function listing(dir)
  local p = io.popen("ls -A '" .. dir .. "'")
  local names = {}
  for line in p:lines() do names[#names + 1] = line end
  p:close()
  table.sort(names)
  return names
end

local function slurp(path) return assert(T.read(path)) end

local MASSES = { 0.115, 5.2, 10, 25, 134, 676 }
local KVERT = {}
for i, m in ipairs(MASSES) do KVERT[i] = 3.2 * m ^ 0.61 end

local function figure(output, extra)
  local spec = {
    series = { { x = MASSES, y = KVERT, title = "model", with = "points" },
               { fn = function(m) return 2.64 * m ^ 0.61 end, range = { 0.1, 700 },
                 title = "Farley et al. 1993" } },
    logx = true, logy = true, xlabel = "body mass M (kg)", ylabel = "k_vert (kN/m)",
    title = "k_vert versus mass", output = output,
  }
  for k, v in pairs(extra or {}) do spec[k] = v end
  return spec
end

T.test("a PNG file is a PNG and nothing else is left behind", function()
  need_gnuplot()
  local dir = tmpdir()
  local path = dir .. "/fig2a.png"
  local ret = gait.plot(figure(path))
  T.equal(ret, path)
  T.equal(slurp(path):sub(1, 8), "\137PNG\r\n\26\n", "PNG signature")
  T.same(listing(dir), { "fig2a.png" })
  cleanup(dir)
end)

T.test("an SVG file contains <svg", function()
  need_gnuplot()
  local dir = tmpdir()
  local path = dir .. "/fig.svg"
  gait.plot(figure(path))
  local text = slurp(path)
  T.truthy(text:find("<svg", 1, true) ~= nil, "no <svg in the file")
  -- Titles are plain text: an underscore must not become a subscript.
  T.truthy(text:find("k_vert", 1, true) ~= nil, "ylabel k_vert as written")
  cleanup(dir)
end)

T.test("with no output the plot is text from the dumb terminal", function()
  need_gnuplot()
  local text = gait.plot(figure(nil, { echo = false, title = "a dumb title" }))
  T.equal(type(text), "string")
  T.truthy(text:find("a dumb title", 1, true) ~= nil, text)
  T.truthy(text:find("body mass M (kg)", 1, true) ~= nil, text)
end)

T.test("panels make one multiplot file", function()
  need_gnuplot()
  local dir = tmpdir()
  local path = dir .. "/fig2.png"
  local panel = figure(nil)
  panel.output = nil
  local panels = {}
  for i, letter in ipairs { "A", "B", "C", "D" } do
    panels[i] = { series = panel.series, logx = true, logy = i ~= 2, title = letter }
  end
  T.equal(gait.plot { panels = panels, layout = { 2, 2 }, title = "Fig. 2", output = path }, path)
  T.equal(slurp(path):sub(1, 8), "\137PNG\r\n\26\n")
  T.errors(function() gait.plot { panels = panels, layout = { 1, 3 }, output = path } end,
           "layout: 1 x 3 has room for 3 panels, not 4")
  cleanup(dir)
end)

T.test("a fit plots itself", function()
  need_gnuplot()
  local f = gait.fit(MASSES, KVERT, { name = "k_vert", units = "kN/m" })
  local text = f:plot { echo = false }
  -- The line's key is the fit as it prints (dumb draws no rotated ylabel).
  T.truthy(text:find("k_vert = 3.2 M^(0.61", 1, true) ~= nil, text)
  T.errors(function() f:plot { colour = "red" } end, "tests/plot%.lua:%d+: gait%.plot: colour: unknown")
end)

T.test("missing gnuplot gives the install hint, not a crash", function()
  local dir = tmpdir()
  local path = dir .. "/never.png"
  local ret, msg = gait.plot(figure(path, { gnuplot = "/nonexistent/gnuplot-not-here" }))
  T.equal(ret, nil)
  T.equal(msg, "gnuplot not found: apt-get install gnuplot-nox")
  -- The module-wide command as well.
  local saved = plot.gnuplot
  plot.gnuplot = "/nonexistent/gnuplot-not-here"
  local ok, r2, m2 = pcall(gait.plot, figure(nil))
  plot.gnuplot = saved
  T.truthy(ok, tostring(r2))
  T.equal(r2, nil)
  T.equal(m2, "gnuplot not found: apt-get install gnuplot-nox")
  T.same(listing(dir), {}, "no file written")
  cleanup(dir)
end)

T.test("a failed gnuplot run is an error with gnuplot's message; the old file stays", function()
  need_gnuplot()
  local dir = tmpdir()
  local path = dir .. "/keep.png"
  local f = assert(io.open(path, "w"))
  f:write("previous picture")
  f:close()
  local spec = figure(path)
  spec.series[1].with = "no-such-style"
  T.errors(function() gait.plot(spec) end, "gait%.plot: gnuplot failed.*no%-such%-style")
  T.equal(slurp(path), "previous picture")
  T.same(listing(dir), { "keep.png" })
  cleanup(dir)
end)

T.test("bad descriptions are caught before gnuplot runs", function()
  T.errors(function() gait.plot("x") end, "gait%.plot: expected a table")
  T.errors(function() gait.plot { series = {} } end, "series: expected a non%-empty list")
  T.errors(function() gait.plot { series = { { x = { 1, 2 }, y = { 1 } } } } end,
           "series%[1%]: #x = 2, #y = 1")
  T.errors(function() gait.plot { series = { { x = { 1, 2 }, y = { 1, -1 } } }, logy = true } end,
           "series%[1%]%.y%[2%]: %-1 cannot go on a log axis")
  T.errors(function() gait.plot { series = { { x = { 1, "a" }, y = { 1, 1 } } } } end,
           "series%[1%]%.x%[2%]: expected a number")
  T.errors(function() gait.plot(figure("f.jpg")) end, "cannot tell the terminal")
  local msg = T.errors(function() gait.plot(figure(nil, { ouptut = "f.png" })) end,
                       "ouptut: unknown field")
  T.truthy(msg:find("tests/plot%.lua:%d+:") ~= nil, "points at the caller: " .. msg)
end)
