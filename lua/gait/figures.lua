-- gait.figures: the paper's figure layouts (Herr, Huang & McMahon 2002),
-- drawn through gait.plot (gnuplot).
--
--   F = require "gait.figures"
--   files, msg = F.paper(dir, fits [, {formats = {"png", "svg"}}])
--   spec = F.panel("2A", fits)              -- one panel as a gait.plot description
--
-- fits: a list of quantity fits as scripts/paper.lua makes them, each
--   { quantity = "k_vert", gait = "trot", units = "kN/m", label = "...",
--     masses = {...}, values = {...},       -- our usable points, paper units
--     fit = gait.fit(...) or nil,           -- our power law (nil: fewer than 3 points)
--     ref = gait.reference(quantity, gait) }
--
-- Fig. 2 (trot, 2 x 2): A k_vert, B touchdown angle, C peak vertical force,
-- D cost of transport.  Fig. 3 (gallop, 2 x 2): A stride frequency,
-- B hindlimb excursion angle, C forelimb duty factor, D peak force per body
-- weight (the paper's 3C carries the last two on two y axes; here they are
-- two panels, each read against its own axis).  Every panel is log-log
-- against body mass, with our points and our fit line over our mass range,
-- the experimental regression over the animals' range (dashed) and the
-- paper's own model line (the table's "model a, b", dash-dotted), in
-- typeset units (gnuplot's enhanced text).  Narrow y axes (under about two
-- decades) span the values drawn and are labelled between the decades; the
-- legend sits below the axes, clear of the data.  F.paper writes
-- fig2.png/.svg, fig3.png/.svg and each panel alone (fig2A.png ...
-- fig3D.svg); it returns the paths, or nil and the message of gait.plot
-- when gnuplot is missing.
local plot = require "gait.plot"

local format = string.format
local F = {}

-- Which quantity each panel shows; labels in gnuplot's enhanced text.
F.layout = {
  { id = "2A", gait = "trot", quantity = "k_vert", title = "vertical stiffness", ylabel = "vertical stiffness k_{vert} (kN m^{-1})" },
  { id = "2B", gait = "trot", quantity = "touchdown_angle", title = "limb angle from the vertical at touchdown", ylabel = "limb angle at touchdown (deg)" },
  { id = "2C", gait = "trot", quantity = "peak_force", title = "peak vertical ground-reaction force", ylabel = "peak vertical force F (N)" },
  { id = "2D", gait = "trot", quantity = "cot", title = "metabolic cost of transport", ylabel = "cost of transport (J kg^{-1} m^{-1})" },
  { id = "3A", gait = "gallop", quantity = "stride_frequency", title = "stride frequency", ylabel = "stride frequency (min^{-1})" },
  { id = "3B", gait = "gallop", quantity = "hind_excursion_angle", title = "hindlimb excursion angle", ylabel = "hindlimb excursion angle (deg)" },
  { id = "3C", gait = "gallop", quantity = "fore_duty_factor", title = "forelimb duty factor", ylabel = "forelimb duty factor (%)" },
  { id = "3D", gait = "gallop", quantity = "force_per_weight", title = "peak force per body weight", ylabel = "peak force per body weight F/(Mg)" },
}
F.figures = {
  { name = "fig2", panels = { "2A", "2B", "2C", "2D" }, layout = { 2, 2 }, size = { 1100, 1000 },
    title = "Fig. 2: trotting at the preferred trotting speed" },
  { name = "fig3", panels = { "3A", "3B", "3C", "3D" }, layout = { 2, 2 }, size = { 1100, 1000 },
    title = "Fig. 3: galloping at the trot-gallop transition speed" },
}

-- The animals' mass range, a little widened: the x axis of every panel,
-- and the span over which the experimental lines are drawn.
F.xrange = { 0.05, 2000 }
F.data_range = { 0.1, 700 }

local function find_fit(fits, quantity, g)
  for _, f in ipairs(fits) do
    if f.quantity == quantity and f.gait == g then return f end
  end
  return nil
end

-- Free text in enhanced mode: the characters gnuplot would read as markup.
local function plain(s) return (tostring(s):gsub("[_^@&~{}]", "\\%0")) end
F.plain = plain

-- "3.64 M^{0.569}" typeset, the exponent raised.
local function law(a, b)
  return format("%.3g M^{%.3g}", a, b)
end

local BLUE, GREY, GREEN = "'#1f4e9c'", "'#555555'", "'#2e8b3a'"

-- The series of one quantity: our points and fit, the data's regression,
-- the paper's model line.
local function quantity_series(f)
  local s = {}
  s[#s + 1] = { x = f.masses, y = f.values, with = "points pt 7 ps 1.6 lc rgb " .. BLUE,
                title = format("ours (n = %d)", #f.masses) }
  if f.fit then
    local lo, hi = math.huge, -math.huge
    for _, m in ipairs(f.masses) do lo, hi = math.min(lo, m), math.max(hi, m) end
    local a, b = f.fit.a, f.fit.b
    s[#s + 1] = { fn = function(m) return a * m ^ b end, range = { lo, hi },
                  with = "lines lw 2 lc rgb " .. BLUE,
                  title = format("ours %s, r^2 = %.2f", law(a, b), f.fit.r2) }
  end
  local d = f.ref and f.ref.data
  if d then
    s[#s + 1] = { fn = function(m) return d.a * m ^ d.b end, range = F.data_range,
                  with = "lines dt 2 lw 2 lc rgb " .. GREY,
                  title = format("data %s (%s)", law(d.a, d.b), plain(d.reference or "experiment")) }
  end
  local pm = f.ref and f.ref.model
  if pm then
    s[#s + 1] = { fn = function(m) return pm.a * m ^ pm.b end, range = F.data_range,
                  with = "lines dt 4 lw 2 lc rgb " .. GREEN,
                  title = format("paper's model %s (Herr et al. 2002)", law(pm.a, pm.b)) }
  end
  return s
end

-- Labelled ticks for a log axis from lo to hi: the decades when the axis
-- spans more than about two of them, else 1-2-5 (or finer) values between,
-- so a reader can tell 37 from 75.  Returns a gnuplot tic list or nil.
function F.log_ticks(lo, hi)
  if not (lo > 0 and hi > lo) then return nil end
  if hi / lo > 150 then return nil end
  local sets = { { 1, 2, 5 }, { 1, 2, 3, 5 }, { 1, 1.5, 2, 3, 4, 5, 6, 8 },
                 { 1, 1.2, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 6, 7, 8, 9 } }
  for k, mantissas in ipairs(sets) do
    local ticks = {}
    for e = math.floor(math.log(lo, 10)) - 1, math.ceil(math.log(hi, 10)) do
      for _, m in ipairs(mantissas) do
        local v = m * 10 ^ e
        -- Round the decimal noise off (3 * 10^-1 is 0.30000000000000004).
        v = tonumber(format("%.6g", v))
        if v >= lo * (1 - 1e-9) and v <= hi * (1 + 1e-9) then ticks[#ticks + 1] = v end
      end
    end
    if #ticks >= 4 or k == #sets then
      local parts = {}
      for i, v in ipairs(ticks) do parts[i] = format('"%g" %.6g', v, v) end
      return ticks, "(" .. table.concat(parts, ", ") .. ")"
    end
  end
  return nil
end

-- The y range of a log panel: every value its series draw over the x
-- range, widened a little; nil leaves gnuplot's decades.
local function y_span(series)
  local lo, hi = math.huge, -math.huge
  for _, s in ipairs(series) do
    if s.fn then
      for i = 0, 40 do
        local r = s.range
        local y = s.fn(r[1] * (r[2] / r[1]) ^ (i / 40))
        if y > 0 and y < math.huge then lo, hi = math.min(lo, y), math.max(hi, y) end
      end
    else
      for _, y in ipairs(s.y) do
        if y > 0 and y < math.huge then lo, hi = math.min(lo, y), math.max(hi, y) end
      end
    end
  end
  if not (lo > 0 and hi >= lo) then return nil end
  if hi / lo < 1.5 then
    local mid = math.sqrt(lo * hi)
    lo, hi = mid / 1.3, mid * 1.3
  end
  return lo / 1.12, hi * 1.12
end

-- One panel (gait.plot description, without output) by its id ("2A"...).
function F.panel(id, fits)
  local L
  for _, l in ipairs(F.layout) do if l.id == id then L = l end end
  if not L then
    local ids = {}
    for _, l in ipairs(F.layout) do ids[#ids + 1] = l.id end
    error(format("gait.figures: unknown panel %q (known: %s)", tostring(id), table.concat(ids, ", ")), 2)
  end
  if type(fits) ~= "table" then
    error("gait.figures: fits: expected a list of quantity fits, got " .. type(fits), 2)
  end
  local f = find_fit(fits, L.quantity, L.gait)
  if not f then
    error(format("gait.figures: panel %s needs the fit of %s (%s), which is not in fits", id, L.quantity, L.gait), 2)
  end
  local panel = {
    title = format("%s  %s (%s)", id:sub(2), L.title, L.gait),
    xlabel = "body mass M (kg)", ylabel = L.ylabel, logx = true, logy = true,
    xrange = F.xrange,
    -- Below the axes: never over the points or the lines.
    key = "outside below center vertical Left reverse font ',9' spacing 1.0 samplen 3 height 2",
  }
  panel.series = quantity_series(f)
  local lo, hi = y_span(panel.series)
  if lo then
    local ticks, tics = F.log_ticks(lo, hi)
    if tics then
      panel.yrange = { lo, hi }
      panel.commands = { "set ytics " .. tics }
    else
      -- A wide axis: whole decades, labelled.
      panel.yrange = { 10 ^ math.floor(math.log(lo, 10)), 10 ^ math.ceil(math.log(hi, 10)) }
    end
  end
  return panel
end

local function copy(t)
  local c = {}
  for k, v in pairs(t) do c[k] = v end
  return c
end

-- Writes every figure and panel into dir.  Returns the paths written, or
-- nil and a message (gnuplot missing).
function F.paper(dir, fits, opts)
  opts = opts or {}
  if type(dir) ~= "string" or dir == "" then
    error("gait.figures.paper: dir: expected a directory name, got " .. tostring(dir), 2)
  end
  local formats = opts.formats or { "png", "svg" }
  local written = {}
  for _, fig in ipairs(F.figures) do
    local panels = {}
    local present = true
    for i, id in ipairs(fig.panels) do
      local L
      for _, l in ipairs(F.layout) do if l.id == id then L = l end end
      if not find_fit(fits, L.quantity, L.gait) then present = false break end
      panels[i] = F.panel(id, fits)
    end
    if present then
      for _, ext in ipairs(formats) do
        for i, id in ipairs(fig.panels) do
          local spec = copy(panels[i])
          spec.output = format("%s/fig%s.%s", dir, id, ext)
          spec.size = { 700, 600 }
          spec.enhanced = true
          local path, msg = plot.plot(spec)
          if not path then return nil, msg end
          written[#written + 1] = path
        end
        local path, msg = plot.plot { panels = panels, layout = fig.layout, title = fig.title,
                                      size = fig.size, output = format("%s/%s.%s", dir, fig.name, ext),
                                      enhanced = true }
        if not path then return nil, msg end
        written[#written + 1] = path
      end
    end
  end
  return written
end

local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  pcall(help.register, "gait.figures.paper", "files = require('gait.figures').paper(dir, fits)",
    "draws the paper's Fig. 2 (A-D, trot) and Fig. 3 (A-D, gallop) as PNG and SVG, each panel also alone",
    "fits: the quantity fits of scripts/paper.lua (quantity, gait, masses, values, fit, ref).")
  pcall(help.register, "gait.figures.log_ticks", "ticks, tics = gait.figures.log_ticks(lo, hi)",
    "labelled ticks for a narrow log axis (under a ratio of 150): 1-2-5 or finer values between the decades, and the gnuplot tic list; nil for a wide axis")
  pcall(help.register, "gait.figures.plain", "s = gait.figures.plain(text)",
    "text escaped for gnuplot's enhanced mode (_ ^ @ & ~ { } printed as themselves)")
  pcall(help.register, "gait.figures.panel", "panel = gait.figures.panel(id, fits)",
    "one panel of the paper's figures (\"2A\" ... \"3D\") as a plot description for gait.plot (enhanced text)")
end

return F
