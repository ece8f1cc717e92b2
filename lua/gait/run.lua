-- gait.run: a controlled run of an animal, and the run result object.
--
--   r = gait.run(a, "trot" | "gallop", opts)     -- also a:trot(opts), a:gallop(opts)
--
-- opts: strides (measured, default 20), settle (strides run first, default 10),
-- dt (default the animal's), integrator ("rk4" | "adaptive"), tolerance,
-- speed (overrides the start speed), trace (true: every step; or an interval
-- in s), disturb = { at_stride = 10 | at_time = s, ground_stiffness = 0.8 },
-- max_time (s; at most 1e9 steps), pitch_limit (rad), trace_bytes (the
-- trace's cap, default 256 MB), energy_tolerance (the energy balance's
-- bound relative to the run's peak energy; 0: unchecked; gait.h
-- GAIT_ENERGY_TOLERANCE), efficiency (cot_work's muscle efficiency, in
-- (0, 1], default 0.25: GAIT_DEFAULT_EFFICIENCY).
--
-- The result: status ("ok" | "fell" | "diverged" | "interrupted"), reason,
-- strides (per-stride records), the measures in SI (speed, k_leg, k_vert,
-- touchdown_angle, peak_force, contact_time, cot, cot_work (doc/measures.md), stride_frequency,
-- hind_excursion, fore_duty_factor, force_per_weight, duty_factor[leg], ...;
-- forces from the legs' body support, *_ground from the ground force:
-- doc/measures.md), valid and valid_strict,
-- periodic and p_values, validity; r:trace(), r:csv(path), r:plot(what).
local core = require "gait.core"
local files = require "gait.files"
local quadruped = require "gait.quadruped"
local draw = require "gait.draw"

local M = {}

local Run = { __name = "gait.run" }
Run.__index = Run

local known_opts = {
  strides = true, settle = true, dt = true, integrator = true, tolerance = true, speed = true,
  trace = true, trace_bytes = true, disturb = true, max_time = true, pitch_limit = true,
  energy_tolerance = true,
  efficiency = true,  -- cot_work's muscle efficiency (gait.defaults.efficiency)
  state = true,  -- a full starting state: a limit cycle's run_state (gait.cycle)
}

function M.run(a, g, opts)
  if getmetatable(a) == nil or type(a) ~= "table" or a.leg_length == nil then
    error("gait.run: expected an animal (gait.animal), got " .. type(a), 2)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("gait.run: gait: expected \"trot\" or \"gallop\", got %s", tostring(g)), 2)
  end
  opts = opts or {}
  if type(opts) ~= "table" then error("gait.run: opts: expected a table, got " .. type(opts), 2) end
  for k in pairs(opts) do
    if not known_opts[k] then error("gait.run: opts: unknown option '" .. tostring(k) .. "'", 2) end
  end
  local params = a[g]
  if type(params) ~= "table" then
    error(string.format("gait.run: %s: the animal %s has no %s parameters", g, tostring(a.name), g), 2)
  end
  local m, layout = quadruped.build(a, { gait = g })
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  o.dt = o.dt or a.dt
  o.start_speed, o.speed = opts.speed, nil
  -- A starting state the animal holds for this gait (c:apply(a) of
  -- gait.cycle puts its fixed point there): part of the animal's data.
  if o.state == nil then o.state = params.state end
  local r = core._run(m, g, params, o)
  r.animal = a.name
  r.mass = a.mass
  r.leg_length = a.leg_length
  r.target_speed = opts.speed or params.speed
  r.model = m
  r.layout = layout   -- the bodies' and coordinates' roles (legs, trunk, ...)
  -- The animal as it ran (a copy): what r:draw draws.
  r.subject = type(a.copy) == "function" and a:copy() or a
  return setmetatable(r, Run)
end

-- The sampled time series of the run (ask for it with trace = true).
function Run:trace()
  if not self._trace then
    error("r:trace(): this run kept no trace; run it with trace = true (or an interval in s)", 2)
  end
  return self._trace
end

-- Writes the trace as CSV, atomically (a temporary file, then a rename).
function Run:csv(path)
  local tr = self:trace()
  local cols, names = { tr.t, tr.com_x, tr.com_y }, { "t", "com_x", "com_y" }
  for i, n in ipairs(tr.names) do cols[#cols + 1] = tr.q[i]; names[#names + 1] = n end
  for i, n in ipairs(tr.names) do cols[#cols + 1] = tr.qd[i]; names[#names + 1] = n .. "_rate" end
  for f = 1, #tr.force_x do
    cols[#cols + 1] = tr.force_x[f]; names[#names + 1] = "foot" .. f .. "_fx"
    cols[#cols + 1] = tr.force_y[f]; names[#names + 1] = "foot" .. f .. "_fy"
  end
  local lines = { table.concat(names, ",") }
  local row = {}
  for i = 1, tr.n do
    for c = 1, #cols do row[c] = string.format("%.17g", cols[c][i]) end
    lines[#lines + 1] = table.concat(row, ",")
  end
  local ok, err = pcall(files.write_atomic, path, table.concat(lines, "\n") .. "\n", "r:csv")
  if not ok then error(err, 2) end
  return path
end

local function fmt(v, scale, digits)
  if v == nil or v ~= v then return "-" end
  return string.format("%." .. (digits or 3) .. "g", v * (scale or 1))
end

-- One screen, in the paper's units.
function Run:__tostring()
  local lines = {}
  local head = string.format("gait.run: %s %s, %s", tostring(self.animal), self.gait, self.status)
  if self.reason then head = head .. " (" .. self.reason .. ")" end
  lines[1] = head
  lines[#lines + 1] = string.format("  %d strides measured after %d settling, %.3g s simulated, dt %.3g ms",
    self.measured or 0, self.settle or 0, self.time or 0, (self.dt or 0) * 1e3)
  if self.speed then
    lines[#lines + 1] = string.format("  speed %s m/s (target %s), stride %s Hz, contact %s s, cot %s J/(kg m)",
      fmt(self.speed), fmt(self.target_speed), fmt(self.stride_frequency), fmt(self.contact_time), fmt(self.cot))
    if self.gait == "trot" then
      lines[#lines + 1] = string.format("  k_leg %s kN/m, k_vert %s kN/m, touchdown angle %s deg, peak force %s N (%s Mg)",
        fmt(self.k_leg, 1e-3), fmt(self.k_vert, 1e-3), fmt(self.touchdown_angle, 180 / math.pi),
        fmt(self.peak_force), fmt(self.peak_force and self.peak_force / (self.mass * core.defaults.gravity)))
      lines[#lines + 1] = string.format("  from the ground-force peak %s N: k_leg %s kN/m, k_vert %s kN/m",
        fmt(self.peak_force_ground), fmt(self.k_leg_ground, 1e-3), fmt(self.k_vert_ground, 1e-3))
    else
      lines[#lines + 1] = string.format("  hind excursion %s deg, fore duty factor %s %%, force/weight %s (ground %s)",
        fmt(self.hind_excursion, 180 / math.pi), fmt(self.fore_duty_factor, 100), fmt(self.force_per_weight),
        fmt(self.force_per_weight_ground))
    end
  end
  local pv = self.p_values or {}
  lines[#lines + 1] = string.format("  periodic %s (p: height %s, speed %s, pitch %s), valid gait %s",
    tostring(self.periodic), fmt(pv.height), fmt(pv.speed), fmt(pv.pitch), tostring(self.valid))
  return table.concat(lines, "\n")
end

-- Per-stride series as arrays: r:series("height") etc.
function Run:series(what)
  local out = {}
  for i, s in ipairs(self.strides) do
    local v = s[what]
    if v == nil then error("r:series: unknown per-stride field '" .. tostring(what) .. "'", 2) end
    out[i] = v
  end
  return out
end

-- Pictures of a run (lua/gait/draw.lua).
Run.draw, Run.animate, Run.plot = draw.run_draw, draw.run_animate, draw.run_plot

M.Run = Run

-- Farley et al.'s (1993) leg stiffness, 0.715 M^0.67 kN/m, in N/m.
function M.farley_k_leg(mass) return 715 * mass ^ 0.67 end

-- The loose acceptance of one run (tests/gaits.lua's first test): a
-- 20-stride run r of a[g] that is ok, periodic and valid, at the judged
-- speed within 5 %, and in the trot with k_leg within 15 % of Farley's.
-- Its k_leg is the body-support one (r.k_leg), the measure the search
-- aims at; gait.acceptance (lua/gait/acceptance.lua) is the strict
-- judgement, with margins and the four variants, that the recipe
-- (scripts/search_all.lua) requires before it calls a gait found.
-- Returns passes, the relative speed error, the relative k_leg error.
function M.accepts(a, g, r)
  local du = r.speed and (r.speed - a[g].speed) / a[g].speed
  local dk = g == "trot" and r.k_leg and
    (r.k_leg - M.farley_k_leg(a.mass)) / M.farley_k_leg(a.mass)
  local passes = r.status == "ok" and r.periodic and r.valid and du ~= nil and math.abs(du) <= 0.05 and
    (g == "gallop" or (dk ~= nil and math.abs(dk) <= 0.15))
  return passes and true or false, du, dk or nil
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.run", "r = gait.run(animal, \"trot\"|\"gallop\", opts)",
    "runs an animal under the paper's controller; returns a result with status, strides and the paper's measures",
    "opts: strides, settle, dt, integrator, tolerance, speed, trace, disturb = {at_stride=, ground_stiffness=}, max_time (at most 1e9 steps), pitch_limit, trace_bytes (default 256 MB), energy_tolerance, efficiency (cot_work's, default 0.25)")
  pcall(help.register, "gait.accepts", "passes, du, dk = gait.accepts(animal, gait, r)",
    "the loose acceptance of a 20-stride run r: ok, periodic, valid, speed within 5 %, trot body-support k_leg within 15 % of Farley's (gait.acceptance is the strict one)")
  pcall(help.register, "gait.farley_k_leg", "k = gait.farley_k_leg(mass)",
    "Farley et al.'s (1993) leg stiffness 0.715 M^0.67 kN/m, in N/m")
  pcall(help.register, "gait.measure", "m = gait.measure(strides, {gait=, leg_length=, mass=, gravity=, efficiency=})",
    "the paper's measures (k_leg, k_vert, cot, cot_work, duty factors, ...) of stride records")
  pcall(help.register, "gait.cot_taylor", "c = gait.cot_taylor(mass, speed)",
    "the measured metabolic cost of transport of Taylor, Heglund & Maloiy (1982), 10.7 M^-0.316 + 6.03 M^-0.303 / u J/(kg m)")
  pcall(help.register, "gait.classify_gallop", "c = gait.classify_gallop(strides, {duty_max=, flight_min=, gap_min=, lag_min=})",
    "whether stride records gallop (doc/measures.md): c.gallop, each condition and the worst stride's duty_max, flight_min, gap_min, lag_min",
    "rule defaults: duty_max 0.5, flight_min 0.05, gap_min 0.05, lag_min 0.01 (fractions of a stride)")
  pcall(help.methods, "r", Run)
  pcall(help.register, "r:trace", "tr = r:trace()",
    "the run's sampled time series (t, com_x, com_y, q, qd, feet forces); the run needs trace = true")
  pcall(help.register, "r:csv", "path = r:csv(path)",
    "writes the run's trace as CSV (one row per sample), atomically; the run needs trace = true")
  pcall(help.register, "r:series", "values = r:series(field)",
    "one per-stride field (\"height\", \"speed\", ...) of every stride, as an array")
end

return M
