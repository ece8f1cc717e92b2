-- gait.stability: the stability map of scripts/stability_map.lua (make map).
--
--   local S = require "gait.stability"
--   S.jobs(animals, points, threads, tolerance [, kinds]) -- the map's family jobs, for gait.jobs
--   S.job(job)                -- one family as plain data (a gait.jobs function)
--   S.summary(results)        -- per animal: lowest stable k_leg, stride frequency
--   S.fits(summary)           -- power laws against body mass
--   S.figures(results, dir)   -- out/map_*.png and .svg through gait.plot
--   S.report(results, summary, fits, seconds) -- the table and the verdict (Markdown)
--
-- Three families per animal, each holding the stored gait's own speed:
--   trot along "k_leg", a factor on both limb springs chosen so the measured
--     k_leg spans about 0.5x to 2x Farley et al.'s 0.715 M^0.67 kN/m;
--   trot along "trot.delay", 0 to 0.2 sqrt(L0/g), which moves the stride
--     frequency;
--   gallop along "stride_frequency", a factor on the clock spanning 0.6x to
--     1.6x the data line 269 M^-0.14 /min, or to 1.1x the stored clock where
--     that is faster (a pure clock's stride frequency moves with the
--     clock's, so the range in stride frequency is exact).
-- Stride frequencies, trot and gallop, are divided by the line of Heglund,
-- Taylor & McMahon (1974), 269 M^-0.14 /min (see lua/gait/family.lua).
local family = require "gait.family"
local animal = require "gait.animal"
local cycle = require "gait.cycle"
local run = require "gait.run"
local fit = require "gait.fit"
local plot = require "gait.plot"
local core = require "gait.core"

local M = {}
local format = string.format

M.kinds = { "k_leg", "delay", "gallop" }
M.labels = { k_leg = "trot along k_leg", delay = "trot along trot.delay", gallop = "gallop along stride frequency" }

function M.jobs(animals, points, threads, tolerance, kinds)
  local list = {}
  for _, name in ipairs(animals) do
    for _, kind in ipairs(kinds or M.kinds) do
      list[#list + 1] = { animal = name, kind = kind, points = points, threads = threads, tolerance = tolerance }
    end
  end
  return list
end

-- The measured k_leg moves with the springs by about their 0.8th power
-- (the goat's trot: 0.66 / 1.13 of Farley's at half the springs), so a
-- factor range of (ratio / r0)^1.25 spans the wanted ratios roughly; the
-- figures use the measured ratio, not this guess.
local K_EXP = 1.25

local function plain_point(p)
  local q = {}
  for k, v in pairs(p) do
    if type(v) ~= "table" then q[k] = v end
  end
  q.failing = table.concat(p.failing or {}, " ")
  if p.duty_factor then q.duty_factor = { p.duty_factor[1], p.duty_factor[2], p.duty_factor[3], p.duty_factor[4] } end
  return q
end

function M.job(job)
  local a = animal.new(job.animal)
  local g = job.kind == "gallop" and "gallop" or "trot"
  local opts = { points = job.points or 25, threads = job.threads or 1, tolerance = job.tolerance or 0.005 }
  local line = family.stride_frequency_line(a.mass)
  if job.kind == "k_leg" then
    local c = cycle.cycle(a, "trot", { threads = opts.threads })
    local r0 = c.found and c.k_leg and c.k_leg / run.farley_k_leg(a.mass) or 1
    opts.param, opts.from, opts.to = "k_leg", (0.5 / r0) ^ K_EXP, (2 / r0) ^ K_EXP
  elseif job.kind == "delay" then
    opts.param, opts.from, opts.to = "trot.delay", 0, 0.2 * math.sqrt(a.leg_length / 9.81)
  else
    -- Up to 1.6x the line, or on past the stored gallop where it runs
    -- faster than that (the chipmunk's, 1.8x), so the family starts from
    -- the stored cycle and walks down from it.  The stride frequency is
    -- the cycle's (the clock's frequency or, for horse_small, half of it).
    local c = cycle.cycle(a, "gallop", { threads = opts.threads })
    local f0 = c.found and c.stride_frequency or 1 / a.gallop.period
    opts.param, opts.from, opts.to = "stride_frequency", 0.6 * line / f0, math.max(1.6 * line / f0, 1.1)
  end
  local f = family.family(a, g, opts)
  local out = { animal = job.animal, kind = job.kind, gait = g, param = opts.param, from = opts.from, to = opts.to,
                mass = a.mass, leg_length = a.leg_length, farley_k_leg = run.farley_k_leg(a.mass),
                stride_frequency_line = line, target_speed = f.target_speed, base = f.base,
                interrupted = f.interrupted or false, reason = f.reason, points = {} }
  for i, p in ipairs(f.points) do
    local q = plain_point(p)
    if q.speed then q.cot_taylor = core.cot_taylor(a.mass, q.speed) end
    out.points[i] = q
  end
  -- A boundary with the measures at it: from the bisection's final
  -- bracket (linear between its two cycles where both were found, else
  -- the good side's, within the tolerance), and whether it is the family's
  -- lower or upper end in each measure (against the stored gait's point).
  local base
  for _, p in ipairs(f.points) do
    if math.abs(p.value - f.base) <= 1e-9 * math.max(1, math.abs(p.value)) then base = p end
  end
  local function boundary(b)
    if not b then return nil end
    local r = { value = b.value, kind = b.kind, side = b.side, good = b.good, bad = b.bad, note = b.note,
                failing = table.concat(b.failing or {}, " "), ends = {} }
    local pa, pb = b.good_point, b.bad_point
    -- The bracket's two cycles, for the summary's softest |mu| < 1: they
    -- lie beyond the grid's, and the located end is read from them.
    r.cycles = {}
    for _, p in ipairs{ pa, pb } do
      if p and p.found then r.cycles[#r.cycles + 1] = plain_point(p) end
    end
    if b.value and pa then
      for _, key in ipairs{ "k_leg_ratio", "stride_frequency_ratio", "stride_frequency", "k_leg" } do
        local ya, yb = pa[key], pb and pb.found and pb[key]
        if ya and yb and b.bad ~= b.good then
          r[key] = ya + (yb - ya) * (b.value - b.good) / (b.bad - b.good)
        else
          r[key] = ya
        end
        if r[key] and base and base[key] and r[key] ~= base[key] then
          r.ends[key] = r[key] < base[key] and "lower" or "upper"
        end
      end
    end
    return r
  end
  out.boundary = boundary(f.boundary)
  out.boundary_from, out.boundary_to = boundary(f.boundaries.from), boundary(f.boundaries.to)
  out.stable_from, out.stable_to = f.stable_from, f.stable_to
  out.cycles = f.cycles
  return out
end

---------------------------------------------------------------------------
-- The summary: where stable running begins, per animal
---------------------------------------------------------------------------

-- The end of the stable, valid run holding the base in key, on the
-- `which` side ("lower" or "upper"): the boundary located there, else the
-- run's extreme point ("at most" / "at least": the family was stable to
-- the end of its range there).
local function stable_end(res, key, which)
  if not res then return nil end
  local b_end
  for _, side in ipairs{ "boundary_from", "boundary_to" } do
    local b = res[side]
    -- The end in key, whichever side of the range it is on.
    if b and b[key] and b.ends and b.ends[key] == which then b_end = b end
  end
  local lower = which == "lower"
  local extreme
  for _, p in ipairs(res.points) do
    local inside = res.stable_from and res.stable_to and
      (p.value - res.stable_from) * (p.value - res.stable_to) <= 1e-12
    if inside and p.stable and p.valid and p[key] and
       (not extreme or (lower and p[key] < extreme) or (not lower and p[key] > extreme)) then
      extreme = p[key]
    end
  end
  if b_end then return b_end[key], "boundary", b_end.kind end
  if extreme then return extreme, lower and "at most" or "at least", "none" end
  return nil, "none stable"
end

local function lowest(res, key) return stable_end(res, key, "lower") end
local function highest(res, key) return stable_end(res, key, "upper") end

local function base_point(res)
  if not res then return nil end
  for _, p in ipairs(res.points) do
    if math.abs(p.value - res.base) <= 1e-9 * math.max(1, math.abs(p.value)) then return p end
  end
end

function M.summary(results)
  local by = {}
  local order = {}
  for _, r in ipairs(results) do
    if not r.failed then
      if not by[r.animal] then by[r.animal] = { animal = r.animal, mass = r.mass }; order[#order + 1] = r.animal end
      by[r.animal][r.kind] = r
    end
  end
  local rows = {}
  for _, name in ipairs(order) do
    local s = by[name]
    local row = { animal = name, mass = s.mass }
    local k = s.k_leg
    if k then
      row.farley = k.farley_k_leg
      local bp = base_point(k)
      row.k_base_ratio = bp and bp.k_leg_ratio
      row.k_base_mu = bp and bp.max_multiplier
      row.k_low, row.k_low_how, row.k_low_kind = lowest(k, "k_leg_ratio")
      row.k_high, row.k_high_how, row.k_high_kind = highest(k, "k_leg_ratio")
      -- Dynamics alone: the softest cycle with max |multiplier| < 1,
      -- valid gait or not, among the grid's and the bisections' cycles
      -- (the lowest stable end comes from the latter, so the grid alone
      -- can put the softest |mu| < 1 above it).
      local function consider(p)
        if p.found and p.stable and p.k_leg_ratio and (not row.k_dyn or p.k_leg_ratio < row.k_dyn) then
          row.k_dyn, row.k_dyn_failing = p.k_leg_ratio, p.failing
        end
      end
      for _, p in ipairs(k.points) do consider(p) end
      for _, side in ipairs{ "boundary_from", "boundary_to" } do
        for _, p in ipairs(k[side] and k[side].cycles or {}) do consider(p) end
      end
    end
    local d = s.delay
    if d then
      local bp = base_point(d)
      row.td_base_ratio = bp and bp.stride_frequency_ratio
      row.td_low, row.td_low_how, row.td_low_kind = lowest(d, "stride_frequency_ratio")
      row.td_high, row.td_high_how = highest(d, "stride_frequency_ratio")
    end
    local gl = s.gallop
    if gl then
      local bp = base_point(gl)
      row.gf_base_ratio = bp and bp.stride_frequency_ratio
      row.gf_base_valid = bp and bp.valid
      row.gf_low, row.gf_low_how, row.gf_low_kind = lowest(gl, "stride_frequency_ratio")
      row.gf_high, row.gf_high_how = highest(gl, "stride_frequency_ratio")
    end
    row.line = family.stride_frequency_line(s.mass)
    rows[#rows + 1] = row
  end
  return rows
end

-- Power laws of the lowest stable k_leg (kN/m) and stride frequency (1/min)
-- against body mass, from the animals whose lower end was located.
function M.fits(rows)
  local out = {}
  local function one(name, key, scale, howkey)
    local ms, vs, left = {}, {}, {}
    for _, r in ipairs(rows) do
      if r[key] and r[howkey] == "boundary" then
        ms[#ms + 1], vs[#vs + 1] = r.mass, r[key] * scale(r)
      else
        left[#left + 1] = r.animal
      end
    end
    local f
    if #ms >= 3 then
      local ok, ff = pcall(fit.fit, ms, vs)
      if ok then f = ff end
    end
    out[name] = { fit = f, n = #ms, left_out = left, masses = ms, values = vs }
  end
  one("k_leg", "k_low", function(r) return r.farley / 1e3 end, "k_low_how")
  one("trot_frequency", "td_low", function(r) return r.line * 60 end, "td_low_how")
  one("gallop_frequency", "gf_low", function(r) return r.line * 60 end, "gf_low_how")
  return out
end

---------------------------------------------------------------------------
-- Figures
---------------------------------------------------------------------------

local COLORS = { "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#a6761d" }

local function curves(results, kind, xkey, ykey, yscale)
  local series, k = {}, 0
  local inv_x, inv_y = {}, {}
  for _, r in ipairs(results) do
    if not r.failed and r.kind == kind then
      k = k + 1
      local xs, ys = {}, {}
      for _, p in ipairs(r.points) do
        local x, y = p[xkey], p[ykey]
        if p.found and x and y and x == x and y == y then
          if yscale then y = yscale(p, r) end
          if y and y == y then
            xs[#xs + 1], ys[#ys + 1] = x, y
            if not p.valid then inv_x[#inv_x + 1], inv_y[#inv_y + 1] = x, y end
          end
        end
      end
      if #xs > 0 then
        series[#series + 1] = { x = xs, y = ys, title = format("%s (%.3g kg)", r.animal, r.mass),
                                with = format("linespoints lw 2 pt 7 ps 0.7 lc rgb '%s'", COLORS[(k - 1) % #COLORS + 1]) }
      end
    end
  end
  if #inv_x > 0 then
    series[#series + 1] = { x = inv_x, y = inv_y, title = "not a valid gait", with = "points pt 6 ps 1.6 lc rgb 'black'" }
  end
  -- Each stored gait's own cycle (the family's base).
  local bx, by = {}, {}
  for _, r in ipairs(results) do
    if not r.failed and r.kind == kind then
      for _, p in ipairs(r.points) do
        if p.found and math.abs(p.value - r.base) <= 1e-9 * math.max(1, math.abs(p.value)) and p[xkey] and p[ykey] then
          local y = yscale and yscale(p, r) or p[ykey]
          if y and y == y then bx[#bx + 1], by[#by + 1] = p[xkey], y end
        end
      end
    end
  end
  if #bx > 0 then
    series[#series + 1] = { x = bx, y = by, title = "stored gait", with = "points pt 3 ps 2.2 lw 2 lc rgb 'black'" }
  end
  return series
end

local function guides(series, xr, yr)
  series[#series + 1] = { x = { xr[1], xr[2] }, y = { 1, 1 }, title = "stability line |mu| = 1", with = "lines dt 2 lw 1 lc rgb 'gray40'" }
  series[#series + 1] = { x = { 1, 1 }, y = { yr[1], yr[2] }, title = "biology (data line)", with = "lines dt 3 lw 2 lc rgb 'black'" }
  return series
end

-- The figures' gnuplot specs (M.figures draws them; tests read them).
function M.figure_specs(results)
  local mu_yr = { 0, 2.5 }
  local k_xr = { 0.4, 2.2 }
  local f_xr = { 0.5, 3.5 }   -- log x: the stored gallops run at 0.86x to 1.8x the line
  local figs = {
    { name = "map_k_leg", spec = { title = "Trot: stability along leg stiffness, speed held",
        xlabel = "k_leg / Farley's 0.715 M^0.67 kN/m", ylabel = "max |Floquet multiplier|",
        xrange = k_xr, yrange = mu_yr, key = "outside right top",
        series = guides(curves(results, "k_leg", "k_leg_ratio", "max_multiplier"), k_xr, mu_yr) } },
    { name = "map_stride_frequency", panels = {
        { title = "Trot along trot.delay", xlabel = "stride frequency / 269 M^-0.14 per min",
          ylabel = "max |Floquet multiplier|", xrange = { 0.4, 1.3 }, yrange = mu_yr, key = "outside right top",
          series = guides(curves(results, "delay", "stride_frequency_ratio", "max_multiplier"), { 0.4, 1.3 }, mu_yr) },
        { title = "Gallop along the clock's frequency", xlabel = "stride frequency / 269 M^-0.14 per min",
          ylabel = "max |Floquet multiplier|", xrange = f_xr, yrange = mu_yr, logx = true, key = "outside right top",
          series = guides(curves(results, "gallop", "stride_frequency_ratio", "max_multiplier"), f_xr, mu_yr) } },
      layout = { 1, 2 }, size = { 1600, 560 } },
    -- cot_work spans 0.6 to 400 times the Taylor line over the animals
    -- (the large horse's gallop): its log axes scale to the data, so no
    -- family falls off the figure.
    { name = "map_cot", panels = {
        { title = "Trot along k_leg: cot (Kram-Taylor)", xlabel = "k_leg / Farley's", ylabel = "cot / Taylor et al. 1982",
          xrange = k_xr, key = "outside right top",
          series = curves(results, "k_leg", "k_leg_ratio", "cot", function(p) return p.cot_taylor and p.cot / p.cot_taylor end) },
        { title = "Trot along k_leg: cot_work (actuators, eff. 0.25)", xlabel = "k_leg / Farley's",
          ylabel = "cot_work / Taylor et al. 1982", xrange = k_xr, logy = true, key = "outside right top",
          series = curves(results, "k_leg", "k_leg_ratio", "cot_work", function(p) return p.cot_taylor and p.cot_work / p.cot_taylor end) },
        { title = "Gallop along stride frequency: cot", xlabel = "stride frequency / 269 M^-0.14 per min",
          ylabel = "cot / Taylor et al. 1982", xrange = f_xr, logx = true, key = "outside right top",
          series = curves(results, "gallop", "stride_frequency_ratio", "cot", function(p) return p.cot_taylor and p.cot / p.cot_taylor end) },
        { title = "Gallop along stride frequency: cot_work", xlabel = "stride frequency / 269 M^-0.14 per min",
          ylabel = "cot_work / Taylor et al. 1982", xrange = f_xr, logy = true, logx = true, key = "outside right top",
          series = curves(results, "gallop", "stride_frequency_ratio", "cot_work", function(p) return p.cot_taylor and p.cot_work / p.cot_taylor end) } },
      layout = { 2, 2 }, size = { 1600, 1000 } },
  }
  return figs
end

function M.figures(results, dir, formats)
  formats = formats or { "png", "svg" }
  local written = {}
  for _, fig in ipairs(M.figure_specs(results)) do
    for _, ext in ipairs(formats) do
      local spec
      if fig.panels then
        local panels = {}
        for i, pnl in ipairs(fig.panels) do
          if #pnl.series == 0 then pnl.series = { { x = { 1 }, y = { 1 }, title = "no points", with = "points pt 0" } } end
          panels[i] = pnl
        end
        spec = { panels = panels, layout = fig.layout, size = fig.size }
      else
        spec = {}
        for k, v in pairs(fig.spec) do spec[k] = v end
        spec.size = { 1000, 620 }
      end
      spec.output = format("%s/%s.%s", dir, fig.name, ext)
      local path, msg = plot.plot(spec)
      if not path then return nil, msg end
      written[#written + 1] = path
    end
  end
  return written
end

---------------------------------------------------------------------------
-- The report
---------------------------------------------------------------------------

local function g3(v) if v == nil or v ~= v then return "-" end return format("%.3g", v) end

local function bound(v, how)
  if v == nil then return "none stable" end
  if how == "at most" then return "<= " .. g3(v) end
  if how == "at least" then return ">= " .. g3(v) end
  return g3(v)
end

function M.report(results, rows, fits, seconds, cores, cpu)
  local L = {}
  local function add(s) L[#L + 1] = s end
  local npts, nfam, cycles = 0, 0, 0
  for _, r in ipairs(results) do
    if not r.failed then
      nfam = nfam + 1
      npts = npts + #r.points
      cycles = cycles + (r.cycles or 0)
    end
  end
  add(format("Stability map: %d families, %d points (%d certified cycles), %.0f s wall with %d workers, %.0f CPU s.",
    nfam, npts, cycles, seconds, cores, cpu or 0))
  add("")
  add("Each family holds the stored gait's own speed; stable = max |multiplier| < 1 and a valid gait.")
  add("k_leg in units of Farley et al. (1993) 0.715 M^0.67 kN/m; stride frequency f_s in units of")
  add("269 M^-0.14 /min (Heglund, Taylor & McMahon 1974).  \"<=\": stable to the end of the range walked;")
  add("a bare number is a located boundary (its kind after the slash: unstable, invalid).")
  add("")
  add("| animal | M (kg) | k_leg base | k_leg lowest stable | k_leg highest stable | k_leg lowest mu < 1 (failing) | trot f_s base | trot f_s lowest stable | trot f_s highest | gallop f_s base | gallop f_s lowest stable | gallop f_s highest |")
  add("|---|---|---|---|---|---|---|---|---|---|---|---|")
  for _, r in ipairs(rows) do
    add(format("| %s | %s | %s (mu %s) | %s%s | %s | %s%s | %s | %s%s | %s | %s%s | %s%s | %s |", r.animal, g3(r.mass),
      g3(r.k_base_ratio), g3(r.k_base_mu),
      bound(r.k_low, r.k_low_how), r.k_low_how == "boundary" and (" / " .. tostring(r.k_low_kind)) or "",
      bound(r.k_high, r.k_high_how), g3(r.k_dyn),
      (r.k_dyn_failing and r.k_dyn_failing ~= "") and (" (" .. r.k_dyn_failing .. ")") or "",
      g3(r.td_base_ratio), bound(r.td_low, r.td_low_how), r.td_low_how == "boundary" and (" / " .. tostring(r.td_low_kind)) or "",
      bound(r.td_high, r.td_high_how),
      g3(r.gf_base_ratio), r.gf_base_valid == false and " (invalid)" or "",
      bound(r.gf_low, r.gf_low_how), r.gf_low_how == "boundary" and (" / " .. tostring(r.gf_low_kind)) or "",
      bound(r.gf_high, r.gf_high_how)))
  end
  add("")
  local function law(name, ref, unit)
    local F = fits[name]
    if F and F.fit then
      add(format("- %s: %.3g M^%.3f %s (r2 %.2f, N = %d; exponent 95 %% CI %.3f to %.3f); reference %s%s.",
        name, F.fit.a, F.fit.b, unit, F.fit.r2, F.n, F.fit.ci_b[1], F.fit.ci_b[2], ref,
        #F.left_out > 0 and ("; left out (no located lower end): " .. table.concat(F.left_out, ", ")) or ""))
    else
      add(format("- %s: no fit (%d animals with a located lower end; needs 3); reference %s.", name, F and F.n or 0, ref))
    end
  end
  add("Power laws of the lowest stable value against body mass:")
  law("k_leg", "Farley et al. 0.715 M^0.67 kN/m", "kN/m")
  law("trot_frequency", "Heglund et al. 269 M^-0.14 /min", "/min")
  law("gallop_frequency", "Heglund et al. 269 M^-0.14 /min", "/min")
  return table.concat(L, "\n") .. "\n"
end

return M
