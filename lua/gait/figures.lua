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
-- D cost of transport.  Fig. 3 (gallop, 1 x 3): A stride frequency,
-- B hindlimb excursion angle, C forelimb duty factor (left axis) and peak
-- force per body weight (right axis).  Every panel is log-log against body
-- mass, with our points, our fit line over our mass range and the
-- experimental regression over the animals' range (dashed), as the paper
-- draws them.  F.paper writes fig2.png/.svg, fig3.png/.svg and each panel
-- alone (fig2A.png ... fig3C.svg); it returns the paths, or nil and the
-- message of gait.plot when gnuplot is missing.
local plot = require "gait.plot"

local format = string.format
local F = {}

-- Which quantity each panel shows.  3C carries two, on two y axes.
F.layout = {
  { id = "2A", gait = "trot", quantity = "k_vert", title = "vertical stiffness", ylabel = "vertical stiffness k_vert (kN/m)" },
  { id = "2B", gait = "trot", quantity = "touchdown_angle", title = "limb angle from the vertical at touchdown", ylabel = "limb angle at touchdown (deg)" },
  { id = "2C", gait = "trot", quantity = "peak_force", title = "peak vertical ground-reaction force", ylabel = "peak vertical force F (N)" },
  { id = "2D", gait = "trot", quantity = "cot", title = "metabolic cost of transport", ylabel = "cost of transport (J kg^-1 m^-1)" },
  { id = "3A", gait = "gallop", quantity = "stride_frequency", title = "stride frequency", ylabel = "stride frequency (min^-1)" },
  { id = "3B", gait = "gallop", quantity = "hind_excursion_angle", title = "hindlimb excursion angle", ylabel = "hindlimb excursion angle (deg)" },
  { id = "3C", gait = "gallop", quantity = "fore_duty_factor", title = "forelimb duty factor and peak force per weight", ylabel = "forelimb duty factor (%)",
    second = "force_per_weight", y2label = "peak force per body weight F/(Mg)" },
}
F.figures = {
  { name = "fig2", panels = { "2A", "2B", "2C", "2D" }, layout = { 2, 2 }, size = { 1100, 900 },
    title = "Fig. 2: trotting at the preferred trotting speed" },
  { name = "fig3", panels = { "3A", "3B", "3C" }, layout = { 1, 3 }, size = { 1500, 520 },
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

local function short_law(a, b)
  return format("%.3g M^{%.3g}", a, b):gsub("[{}]", "")
end

-- The series of one quantity: our points, our fit, the data's regression.
-- axes: nil or "x1y2"; tag distinguishes two quantities in one panel.
local function quantity_series(f, axes, tag)
  local s = {}
  tag = tag and (tag .. ": ") or ""
  local pt = axes and "points pt 6 ps 1.6 lc rgb '#b03020'" or "points pt 7 ps 1.6 lc rgb '#1f4e9c'"
  s[#s + 1] = { x = f.masses, y = f.values, with = pt, axes = axes,
                title = format("%sours (n = %d)", tag, #f.masses) }
  if f.fit then
    local lo, hi = math.huge, -math.huge
    for _, m in ipairs(f.masses) do lo, hi = math.min(lo, m), math.max(hi, m) end
    local a, b = f.fit.a, f.fit.b
    s[#s + 1] = { fn = function(m) return a * m ^ b end, range = { lo, hi }, axes = axes,
                  with = axes and "lines lw 2 lc rgb '#b03020'" or "lines lw 2 lc rgb '#1f4e9c'",
                  title = format("%sours %s, r2 = %.2f", tag, short_law(a, b), f.fit.r2) }
  end
  local d = f.ref and f.ref.data
  if d then
    s[#s + 1] = { fn = function(m) return d.a * m ^ d.b end, range = F.data_range, axes = axes,
                  with = "lines dt 2 lw 2 lc rgb " .. (axes and "'#e08060'" or "'#555555'"),
                  title = format("%sdata %s (%s)", tag, short_law(d.a, d.b), d.reference or "experiment") }
  end
  return s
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
    xrange = F.xrange, key = "top left font ',9' spacing 1.1",
  }
  local series = quantity_series(f, nil, L.second and "DF" or nil)
  if L.second then
    local f2 = find_fit(fits, L.second, L.gait)
    if not f2 then
      error(format("gait.figures: panel %s needs the fit of %s (%s), which is not in fits", id, L.second, L.gait), 2)
    end
    panel.logy2, panel.y2label = true, L.y2label
    panel.key = "bottom left font ',9' spacing 1.1"
    -- The duty factor sits near 30-50 %, F/Mg near 2-3: ranges that keep
    -- the two sets apart on the page, widened to whatever the runs gave.
    local function span(ff, lo, hi)
      for _, v in ipairs(ff.values) do lo, hi = math.min(lo, v / 1.5), math.max(hi, v * 1.5) end
      return { lo, hi }
    end
    panel.yrange = span(f, 10, 100)
    panel.y2range = span(f2, 0.5, 10)
    for _, s in ipairs(quantity_series(f2, "x1y2", "F/Mg")) do series[#series + 1] = s end
  end
  panel.series = series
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
          spec.size = { 700, 520 }
          local path, msg = plot.plot(spec)
          if not path then return nil, msg end
          written[#written + 1] = path
        end
        local path, msg = plot.plot { panels = panels, layout = fig.layout, title = fig.title,
                                      size = fig.size, output = format("%s/%s.%s", dir, fig.name, ext) }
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
    "draws the paper's Fig. 2 (A-D, trot) and Fig. 3 (A-C, gallop) as PNG and SVG, each panel also alone",
    "fits: the quantity fits of scripts/paper.lua (quantity, gait, masses, values, fit, ref).")
  pcall(help.register, "gait.figures.panel", "panel = gait.figures.panel(id, fits)",
    "one panel of the paper's figures (\"2A\" ... \"3C\") as a plot description for gait.plot")
end

return F
