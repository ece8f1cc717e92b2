-- gait.refine: local refinement of a gait by the Nelder-Mead simplex.
--
--   s = gait.refine(animal, "trot" | "gallop", opts)
--
-- From the animal's present values, downhill in the same cost as
-- gait.search's (src/analysis/objective.c), one evaluation at a time: for the last
-- few per cent, where a gait nearly passes and the region that passes is
-- too narrow for a population drawn over ranges to land in (src/analysis/refine.c).
--
-- opts: params = { name = {lo, hi}, ... } (default gait.refine_defaults;
--       the present values, clamped into them, are the start), step (the
--       first simplex's edge, a fraction of each range: 0.05, or a table by
--       parameter name), evaluations (at most, 100), tolerance (stop when
--       the simplex is this small, a fraction of the ranges: 1e-3), target
--       (stop at this cost), threads (of the stability certificate's maps:
--       all cores), and as gait.search: strides, settle, speed, k_leg,
--       w_speed, w_k_leg, stability, strict (gait.search's).
--
-- The result: s.params (best values by name), s.cost (never above the
-- start's), s.start_cost, s.status ("done": evaluations used up,
-- "target", "converged", "interrupted"), s.evaluations, s.iterations,
-- s.wall_time, s.run (the best parameters' run), s:apply(animal).
local core = require "gait.core"
local problem = require "gait.problem"

local M = {}

local Refine = { __name = "gait.refine", apply = problem.apply }
Refine.__index = Refine

local known = {
  params = true, step = true, evaluations = true, tolerance = true, target = true, threads = true,
  strides = true, settle = true, speed = true, k_leg = true, w_speed = true, w_k_leg = true, stability = true, strict = true,
}

-- The ranges of a refinement around the animal's present values: the two
-- stance target speeds +-15 %, the touchdown (aerial hip and shoulder)
-- angles +-0.1 rad, the retraction speed +-15 % (at most 1.2), in the
-- gallop the clock period +-15 %, in the trot the two limb springs +-20 %
-- (k_leg follows them); with swing true also the swing's shape: the swing
-- length +-0.05 L0, the lengthening points +-0.1, the leg's PD frequency
-- +-30 %.  What moves the speed and k_leg of a gait that nearly passes,
-- and, with the swing, a swing foot out of the ground.
function M.refine_defaults(a, g, swing)
  local p = a[g]
  local r = {
    fore_target = { 0.85 * p.fore_target, 1.15 * p.fore_target },
    hind_target = { 0.85 * p.hind_target, 1.15 * p.hind_target },
    hip_target = { p.hip_target - 0.1, p.hip_target + 0.1 },
    shoulder_target = { p.shoulder_target - 0.1, p.shoulder_target + 0.1 },
    retract_speed = { 0.85 * p.retract_speed, math.min(1.15 * p.retract_speed, 1.2) },
  }
  if g == "gallop" then r.period = { 0.85 * p.period, 1.15 * p.period } end
  if g == "trot" then
    r["fore.stiffness"] = { 0.8 * a.fore.stiffness, 1.2 * a.fore.stiffness }
    r["hind.stiffness"] = { 0.8 * a.hind.stiffness, 1.2 * a.hind.stiffness }
  end
  if swing then
    r.swing_length = { math.max(0.4, p.swing_length - 0.05), math.min(0.95, p.swing_length + 0.05) }
    r.lengthen_at = { math.max(0, p.lengthen_at - 0.1), math.min(1, p.lengthen_at + 0.1) }
    if g == "gallop" then
      r.lengthen_at_fore = { math.max(0, p.lengthen_at_fore - 0.1), math.min(1, p.lengthen_at_fore + 0.1) }
    end
    r["pd.leg"] = { 0.7 * p.pd.leg, 1.3 * p.pd.leg }
  end
  return r
end

function M.refine(a, g, opts)
  local P = problem.problem("gait.refine", a, g, opts, known, M.refine_defaults)
  opts = P.opts
  if not P.start then
    for _, name in ipairs(P.names) do
      local t, k = problem.slot(a, g, name)
      if type(t) ~= "table" or t[k] == nil then
        error(string.format("gait.refine: params[%q]: the animal has no present value to start from", name), 2)
      end
    end
  end
  local o = P.objective
  o.start, o.threads, o.evaluations, o.tolerance, o.target = P.start, opts.threads, opts.evaluations,
    opts.tolerance, opts.target
  local step = opts.step
  if type(step) == "table" then
    o.steps = {}
    for i, name in ipairs(P.names) do
      local h = step[name]
      if type(h) ~= "number" then
        error(string.format("gait.refine: step[%q]: expected a fraction of the range, got %s", name, type(h)), 2)
      end
      o.steps[i] = h
    end
    for name in pairs(step) do
      if not P.ranges[name] then error(string.format("gait.refine: step[%q]: not a parameter of params", name), 2) end
    end
  elseif step ~= nil then
    if type(step) ~= "number" then error("gait.refine: step: expected a number or a table by name, got " .. type(step), 2) end
    o.step = step
  end
  local r = core._refine(P.model, g, a[g], P.names, P.lo, P.hi, o)
  local s = setmetatable({
    animal = a.name, gait = g, names = P.names, ranges = P.ranges, params = {}, cost = r.cost,
    start_cost = r.start_cost,
    status = r.status, evaluations = r.evaluations, iterations = r.iterations, wall_time = r.wall_time,
  }, Refine)
  return problem.run_best(s, a, r.best, r.cost, opts)
end

function Refine:__tostring()
  return problem.listing(self, string.format(
    "gait.refine: %s %s, %s after %d evaluations (%d iterations, %.1f s), cost %.6g",
    tostring(self.animal), self.gait, self.status, self.evaluations, self.iterations, self.wall_time, self.cost))
end

M.Refine = Refine

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.refine_defaults", "ranges = gait.refine_defaults(animal, gait, swing)",
    "the default ranges of gait.refine: stance targets, touchdown angles, retraction (and period or springs); swing: its shape too")
  pcall(help.register, "gait.refine", "s = gait.refine(animal, \"trot\"|\"gallop\", opts)",
    "local refinement by the Nelder-Mead simplex from the animal's present values, in gait.search's cost",
    "opts: params = {name = {lo, hi}} (as gait.search's, \"controller_params.k\" included), step, evaluations, tolerance, target, threads, strides, settle, speed, k_leg, w_speed, w_k_leg, stability, strict")
  -- Its one method is the search's apply (gait.problem), documented as s:apply.
  pcall(help.options, "gait.refine", known)
  pcall(help.methods, "s", Refine)
end

return M
