-- gait.search: the paper's genetic-algorithm search for periodic running.
--
--   s = gait.search(animal, "trot" | "gallop", opts)
--
-- opts: params = { ["gain"] = {lo, hi}, ["fore.stiffness"] = {lo, hi}, ... }
--       (default: gait.search_defaults(animal, gait)), population (24),
--       generations (20), seed (1), threads (all cores), strides (20),
--       settle (10), speed (target mean speed; default the gait's Table 1
--       speed), k_leg (target N/m in the trot; default Farley et al. 1993,
--       0.715 M^0.67 kN/m; false: none), w_speed, w_k_leg, target (stop at
--       this cost), stall (stop after this many generations without
--       progress), checkpoint (file: locked while the search runs, so a
--       second search on it is refused; a file that is not a checkpoint is
--       not replaced unless force = true), resume (true: continue it; the
--       best individuals' costs are recomputed and must agree), quiet,
--       stability (true: certify periodic valid candidates by the Floquet
--       multipliers of their limit cycle, gait.cycle's; an unstable or missing
--       cycle costs +1..2, a stable one +0.1 max|multiplier|), strict
--       (true: aim at the strict acceptance, gait.acceptance, with margins:
--       valid_strict, walls at its bounds, a slope from its aims inward;
--       src/analysis/objective.c), batch (false: run the candidates one by
--       one rather than in the lanes of a batch, gait_run_batch; the same
--       costs to the last bit, only slower).
-- A Lua controller (a[g].controller, the path of its .lua file) is
-- searched too: every thread loads the file in a Lua state of its own, and
-- "controller_params.k" names a parameter it declares (its declared range
-- joins gait.search_defaults).
-- A switch parameter is searched as a number in {0, 1}: "lengthen" is
-- "aerial" from 0.5, else "swing" (s.params holds the number, s:apply the
-- setting).
-- The cost: fell or diverged >= 20 (graded by the strides survived), not a
-- valid gait +4..7 (by the checks that fail; graded by depth, shortfall, alternation), not
-- periodic +2..3 (by the size of the stride-to-stride variation), plus
-- 10 e_speed^2 + e_k_leg^2 (relative errors; k_leg the body-support one).
-- See src/analysis/objective.c.
--
-- The result: s.params (best values by name), s.cost, s.status ("done",
-- "target", "stalled", "interrupted"), s.history (best, mean, spread per
-- generation), s.evaluations, s.wall_time, s.cpu_time (the evaluations'
-- CPU seconds, every thread's; the best's run after them not counted),
-- s.run (the best parameters' run), s:apply(animal).
local core = require "gait.core"
local problem = require "gait.problem"

local M = {}

local Search = { __name = "gait.search" }
Search.__index = Search

local sqrt = math.sqrt

-- A declared parameter's domain as bounds (lua/gait/controller.lua's names).
local DOMAIN_BOUNDS = { positive = { lo = 0, hi = math.huge }, nonneg = { lo = 0, hi = math.huge },
                        fraction1 = { lo = 0, hi = 1 }, angle = { lo = -math.pi / 2, hi = math.pi / 2 } }

-- A parameter's default search range about its present value v, by the
-- rule the core's list gives it (gait.parameters[i].range): scale, shift
-- (cut to the parameter's domain) or up to max(a v, b T).
local function default_range(q, v, T)
  local r = q.range
  if r.kind == "scale" then return { r.a * v, r.b * v } end
  if r.kind == "shift" then return { math.max(q.domain.lo, v + r.a), math.min(q.domain.hi, v + r.b) } end
  if r.kind == "upto" then return { 0, math.max(r.a * v, r.b * T) } end
  return nil
end

-- Ranges around the animal's present values: the limb springs within a
-- biological band, and the controller parameters the core's list marks as
-- searched for the gait (target speeds, touchdown angles, retraction
-- timing, gains), each by its range rule.  Scaled by the present values
-- (or by sqrt(L0/g) where a present value may be zero), so one set of
-- relative ranges serves all six animals.
function M.search_defaults(a, g)
  local T = sqrt(a.leg_length / core.defaults.gravity)
  local d = {
    -- Farley et al. (1993) report k_leg within about +-30 % of their fit
    -- at a given mass; the limb springs may range as widely.
    ["fore.stiffness"] = { 0.65 * a.fore.stiffness, 1.3 * a.fore.stiffness },
    ["hind.stiffness"] = { 0.65 * a.hind.stiffness, 1.3 * a.hind.stiffness },
  }
  for _, q in ipairs(core.parameters) do
    if q.searched[g] then
      local t, k = problem.slot(a, g, q.name)
      d[q.name] = default_range(q, t[k], T)
    end
  end
  -- The parameters the gait's controller declares with a search range.
  local ctl = problem.controller_of(a, g)
  for _, q in ipairs(ctl and ctl.params or {}) do
    if q.searched then
      local cp = a[g].controller_params or {}
      local v = cp[q.name]
      if v == nil then v = q.default end
      local b = DOMAIN_BOUNDS[q.domain]
      if v ~= nil then d["controller_params." .. q.name] = default_range({ range = q.range, domain = b }, v, T) end
    end
  end
  return d
end


local known = {
  params = true, population = true, generations = true, seed = true, threads = true, strides = true,
  settle = true, speed = true, k_leg = true, w_speed = true, w_k_leg = true, target = true, stall = true,
  checkpoint = true, resume = true, quiet = true, elite = true, tournament = true, crossover = true,
  mutation = true, sigma = true, stop_after = true, stability = true, force = true, strict = true,
  batch = true,
}

-- Canonical text of a value: tables with sorted keys, numbers with all
-- their digits, so equal data always hash the same.
local function canonical(v, out)
  local t = type(v)
  if t == "table" then
    local keys = {}
    for k in pairs(v) do keys[#keys + 1] = k end
    table.sort(keys, function(x, y) return tostring(x) < tostring(y) end)
    out[#out + 1] = "{"
    for _, k in ipairs(keys) do
      out[#out + 1] = tostring(k) .. "="
      canonical(v[k], out)
      out[#out + 1] = ";"
    end
    out[#out + 1] = "}"
  elseif t == "number" then
    out[#out + 1] = math.type(v) == "integer" and tostring(v) or string.format("%.17g", v)
  else
    out[#out + 1] = tostring(v)
  end
  return out
end

-- FNV-1a, 64 bits, as hex.
local function hash(s)
  local h = 0xcbf29ce484222325
  for i = 1, #s do h = ((h ~ s:byte(i)) * 0x100000001b3) & 0xffffffffffffffff end
  return string.format("%016x", h)
end

-- Everything that decides a search, for its checkpoint's tag: the
-- animal's data (all of it: a changed mass is another problem), the gait,
-- the ranges, the options that shape the search and its evaluations, the
-- seed and gait's version.  generations, threads, target, stall and
-- stop_after only say how far it goes or how fast, so a resume may change
-- them.
local function tag_of(a, g, names, lo, hi, opts, o)
  local data = {}
  for k, v in pairs(a) do if k ~= "description" then data[k] = v end end
  local spec = { animal = data, gait = g, ranges = {}, version = core.version, seed = o.seed,
                 population = o.population }
  for i, name in ipairs(names) do spec.ranges[i] = { name, lo[i], hi[i] } end
  for _, k in ipairs{ "strides", "settle", "stability", "strict", "speed", "k_leg", "w_speed", "w_k_leg", "elite",
                      "tournament", "crossover", "mutation", "sigma" } do
    spec[k] = opts[k]
  end
  return table.concat({ a.name or "?", g, hash(table.concat(canonical(spec, {}))) }, " ")
end

function M.search(a, g, opts)
  local P = problem.problem("gait.search", a, g, opts, known, M.search_defaults)
  opts = P.opts
  local names, lo, hi = P.names, P.lo, P.hi
  local o = P.objective
  o.population, o.generations, o.seed = opts.population or 24, opts.generations or 20, opts.seed or 1
  o.threads, o.target, o.stall = opts.threads, opts.target, opts.stall
  o.checkpoint, o.resume, o.quiet, o.start = opts.checkpoint, opts.resume, opts.quiet, P.start
  o.elite, o.tournament, o.crossover = opts.elite, opts.tournament, opts.crossover
  o.mutation, o.sigma, o.stop_after = opts.mutation, opts.sigma, opts.stop_after
  o.force = opts.force
  o.batch = opts.batch
  -- The C layer checks these too, but its message would name this file.
  for _, k in ipairs{ "population", "generations", "seed", "threads", "stall", "stop_after", "elite", "tournament",
                      "crossover", "mutation", "sigma", "target" } do
    local v = o[k]
    if v ~= nil and (type(v) ~= "number" or v ~= v or v == math.huge or v == -math.huge) then
      error(string.format("gait.search: %s: expected a finite number, got %s", k, tostring(v)), 2)
    end
  end
  -- The checkpoint's tag: the animal, the gait and a hash of everything
  -- else that decides the search, so a foreign checkpoint is refused with
  -- a message short enough to read.
  o.tag = tag_of(a, g, names, lo, hi, opts, o)
  local r = core._search(P.model, g, a[g], names, lo, hi, o)
  local s = setmetatable({
    animal = a.name, gait = g, names = names, ranges = P.ranges, params = {}, seed = o.seed,
    cost = r.cost, status = r.status, history = r.history, generations = r.generations,
    evaluations = r.evaluations, wall_time = r.wall_time, cpu_time = r.cpu_time, resumed_from = r.resumed_from,
    population = o.population,
  }, Search)
  return problem.run_best(s, a, r.best, r.cost, opts)
end

Search.apply = problem.apply

function Search:__tostring()
  return problem.listing(self, string.format(
    "gait.search: %s %s, %s after %d generations (%d evaluations, %.1f s, seed %d), cost %.6g",
    tostring(self.animal), self.gait, self.status, self.generations, self.evaluations, self.wall_time,
    self.seed, self.cost))
end

M.Search = Search

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.search", "s = gait.search(animal, \"trot\"|\"gallop\", opts)",
    "genetic-algorithm search for periodic running (seeded, threaded, checkpointed)",
    "opts: params = {name = {lo, hi}} (names as gait.parameter_slot's; a Lua controller's declared ones as \"controller_params.k\", its file loaded in each thread's own Lua state), population, generations, seed, threads, strides, settle, speed, k_leg, w_speed, w_k_leg, stability, strict (aim at gait.acceptance with margins), checkpoint, resume, force, quiet, batch (false: candidates one by one, not in a batch's lanes; the same result)")
  pcall(help.register, "gait.wall_clock", "t = gait.wall_clock()",
    "seconds on the monotonic clock, for timing in wall time (os.clock is CPU time, summed over threads)")
  pcall(help.register, "gait.code_class", "class = gait.code_class()",
    "which compiled version of the hot functions runs here: \"x86-64-v3\" (AVX2, FMA), \"x86-64\" or \"single\"",
    "An FMA rounds once where a multiply and an add round twice, so runs, and searches, agree to the last bit\n" ..
    "only within one class. scripts/search_all.lua writes it into each file; make verify-gaits reads it.")
  pcall(help.register, "gait.search_defaults", "ranges = gait.search_defaults(animal, gait)",
    "the default parameter ranges of a search around the animal's present values")
  pcall(help.options, "gait.search", known)
  pcall(help.methods, "s", Search)
  pcall(help.register, "s:apply", "a = s:apply(animal)",
    "writes the search's (or refinement's) best parameters into the animal, in place")
end

return M
