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
--       cycle costs +1..2, a stable one +0.1 max|multiplier|).
-- A switch parameter is searched as a number in {0, 1}: "lengthen" is
-- "aerial" from 0.5, else "swing" (s.params holds the number, s:apply the
-- setting).
-- The cost: fell or diverged >= 20 (graded by the strides survived), not a
-- valid gait +4..7 (by the checks that fail; graded by depth, shortfall, alternation), not
-- periodic +2..3 (by the size of the stride-to-stride variation), plus
-- 10 e_speed^2 + e_k_leg^2 (relative errors).  See src/objective.c.
--
-- The result: s.params (best values by name), s.cost, s.status ("done",
-- "target", "stalled", "interrupted"), s.history (best, mean, spread per
-- generation), s.run (the best parameters' run), s:apply(animal).
local gait = require "gait"

local Search = { __name = "gait.search" }
Search.__index = Search

local sqrt = math.sqrt

-- Ranges around the animal's present values, in the paper's list: limb
-- stiffness within a biological band, target speeds, touchdown (swing
-- target) angles, retraction timing, gains.  Scaled by the present values
-- (or by sqrt(L0/g) where a present value may be zero), so one set of
-- relative ranges serves all six animals.
function gait.search_defaults(a, g)
  local p = a[g]
  local T = sqrt(a.leg_length / 9.81)
  local d = {
    -- Farley et al. (1993) report k_leg within about +-30 % of their fit
    -- at a given mass; the limb springs may range as widely.
    ["fore.stiffness"] = { 0.65 * a.fore.stiffness, 1.3 * a.fore.stiffness },
    ["hind.stiffness"] = { 0.65 * a.hind.stiffness, 1.3 * a.hind.stiffness },
    fore_target = { 0.9 * p.fore_target, 1.1 * p.fore_target },
    hind_target = { 0.9 * p.hind_target, 1.1 * p.hind_target },
    hip_target = { p.hip_target - 0.15, p.hip_target + 0.15 },
    shoulder_target = { p.shoulder_target - 0.15, p.shoulder_target + 0.15 },
    gain = { 0.6 * p.gain, 1.6 * p.gain },
    retract_speed = { 0.7 * p.retract_speed, 1.3 * p.retract_speed },
    lengthen_at = { math.max(0, p.lengthen_at - 0.1), math.min(1, p.lengthen_at + 0.1) },
  }
  if g == "trot" then
    d.delay = { 0, math.max(2 * p.delay, 0.1 * T) }
  else
    d.period = { 0.8 * p.period, 1.25 * p.period }
    d.fore_delay = { 0.7 * p.fore_delay, 1.4 * p.fore_delay }
  end
  return d
end

-- The animal's field that a parameter name stands for: the table and key
-- ("fore.stiffness" is a.fore.stiffness, "pd.leg" a[g].pd.leg, "gain"
-- a[g].gain).  Searches and continuations share the names.
local function locate(a, g, name)
  local top, rest = name:match("^(%a+)%.(.+)$")
  if top == "fore" or top == "hind" then return a[top], rest end
  local t = a[g]
  if top == "pd" or top == "start" then return t[top], rest end
  return t, name
end
gait.parameter_slot = locate

-- Switches: controller choices a real-coded gene drives by threshold (on
-- from 0.5, as src/objective.c reads it); searched over the range {0, 1}.
local switches = { lengthen = { off = "swing", on = "aerial" } }

local function gene_of(name, v)
  local sw = switches[name]
  if not sw then return v end
  if v == nil or v == sw.off then return 0.25 end
  if v == sw.on then return 0.75 end
  return nil
end

local known = {
  params = true, population = true, generations = true, seed = true, threads = true, strides = true,
  settle = true, speed = true, k_leg = true, w_speed = true, w_k_leg = true, target = true, stall = true,
  checkpoint = true, resume = true, quiet = true, elite = true, tournament = true, crossover = true,
  mutation = true, sigma = true, stop_after = true, stability = true, force = true,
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
function Search._tag(a, g, names, lo, hi, opts, o)
  local data = {}
  for k, v in pairs(a) do if k ~= "description" then data[k] = v end end
  local spec = { animal = data, gait = g, ranges = {}, version = gait.version, seed = o.seed,
                 population = o.population }
  for i, name in ipairs(names) do spec.ranges[i] = { name, lo[i], hi[i] } end
  for _, k in ipairs{ "strides", "settle", "stability", "speed", "k_leg", "w_speed", "w_k_leg", "elite",
                      "tournament", "crossover", "mutation", "sigma" } do
    spec[k] = opts[k]
  end
  return table.concat({ a.name or "?", g, hash(table.concat(canonical(spec, {}))) }, " ")
end

-- The problem that gait.search and gait.refine share, from their
-- arguments: checks the animal, the gait and the options (`known`, by the
-- name of the calling function, fname), and returns the sorted parameter
-- names, their ranges (opts.params, else defaults(a, g)) and present values
-- (start: nil when one is absent), the model, and the objective's part of
-- the options of gait._search and gait._refine.
function Search._problem(fname, a, g, opts, known, defaults)
  if type(a) ~= "table" or a.leg_length == nil then
    error(fname .. ": expected an animal (gait.animal), got " .. type(a), 3)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("%s: gait: expected \"trot\" or \"gallop\", got %s", fname, tostring(g)), 3)
  end
  if type(a[g]) ~= "table" then error(fname .. ": the animal has no " .. g .. " parameters", 3) end
  if opts ~= nil and type(opts) ~= "table" then error(fname .. ": opts: expected a table, got " .. type(opts), 3) end
  opts = opts or {}
  for k in pairs(opts) do
    if not known[k] then error(fname .. ": opts: unknown option '" .. tostring(k) .. "'", 3) end
  end
  local ranges = opts.params or defaults(a, g)
  local names = {}
  for name in pairs(ranges) do names[#names + 1] = name end
  table.sort(names)
  if #names == 0 then error(fname .. ": params: expected at least one parameter, got none", 3) end
  local lo, hi, start = {}, {}, {}
  for i, name in ipairs(names) do
    local r = ranges[name]
    if type(r) ~= "table" or type(r[1]) ~= "number" or type(r[2]) ~= "number" then
      error(string.format("%s: params[%q]: expected a range {lo, hi}, got %s", fname, name, type(r)), 3)
    end
    if not (r[1] < r[2]) then
      error(string.format("%s: params[%q]: expected lo < hi, got {%g, %g}", fname, name, r[1], r[2]), 3)
    end
    lo[i], hi[i] = r[1], r[2]
    local t, k = locate(a, g, name)
    local v = gene_of(name, t and t[k])
    if type(v) == "number" then start[i] = math.min(math.max(v, r[1]), r[2]) end
  end
  if #start ~= #names then start = nil end
  local m = gait.quadruped(a, { gait = g })
  local k_leg = opts.k_leg
  if k_leg == nil and g == "trot" then k_leg = gait.farley_k_leg(a.mass) end
  local objective = {
    strides = opts.strides, settle = opts.settle, dt = a.dt,
    fore_stiffness = a.fore.stiffness, hind_stiffness = a.hind.stiffness,
    target_speed = opts.speed or a[g].speed, target_k_leg = k_leg or 0,
    w_speed = opts.w_speed, w_k_leg = opts.w_k_leg, stability = opts.stability,
  }
  return { names = names, ranges = ranges, lo = lo, hi = hi, start = start, model = m, objective = objective,
           opts = opts }
end

-- The best parameters' run, into the result s (of gait.search or
-- gait.refine) for animal a, when there are best parameters.
function Search._run_best(s, a, best, cost, opts)
  for i, name in ipairs(s.names) do s.params[name] = best[i] end
  if best[1] == best[1] and cost < math.huge then
    local b = s:apply(a:copy())
    s.run = gait.run(b, s.gait, { strides = opts.strides, settle = opts.settle })
  end
  return s
end

function gait.search(a, g, opts)
  local P = Search._problem("gait.search", a, g, opts, known, gait.search_defaults)
  opts = P.opts
  local names, lo, hi = P.names, P.lo, P.hi
  local o = P.objective
  o.population, o.generations, o.seed = opts.population or 24, opts.generations or 20, opts.seed or 1
  o.threads, o.target, o.stall = opts.threads, opts.target, opts.stall
  o.checkpoint, o.resume, o.quiet, o.start = opts.checkpoint, opts.resume, opts.quiet, P.start
  o.elite, o.tournament, o.crossover = opts.elite, opts.tournament, opts.crossover
  o.mutation, o.sigma, o.stop_after = opts.mutation, opts.sigma, opts.stop_after
  o.force = opts.force
  -- The C layer checks these too, but its message would name this file.
  for _, k in ipairs{ "population", "generations", "seed", "threads", "stall", "stop_after" } do
    local v = o[k]
    if v ~= nil and (type(v) ~= "number" or v ~= v or v == math.huge or v == -math.huge) then
      error(string.format("gait.search: %s: expected a finite number, got %s", k, tostring(v)), 2)
    end
  end
  -- The checkpoint's tag: the animal, the gait and a hash of everything
  -- else that decides the search, so a foreign checkpoint is refused with
  -- a message short enough to read.
  o.tag = Search._tag(a, g, names, lo, hi, opts, o)
  local r = gait._search(P.model, g, a[g], names, lo, hi, o)
  local s = setmetatable({
    animal = a.name, gait = g, names = names, ranges = P.ranges, params = {}, seed = o.seed,
    cost = r.cost, status = r.status, history = r.history, generations = r.generations,
    evaluations = r.evaluations, wall_time = r.wall_time, resumed_from = r.resumed_from,
    population = o.population,
  }, Search)
  return Search._run_best(s, a, r.best, r.cost, opts)
end

-- Writes the best parameters into the animal (in place); returns it.
function Search:apply(a)
  for name, v in pairs(self.params) do
    local t, k = locate(a, self.gait, name)
    local sw = switches[name]
    if sw then v = v >= 0.5 and sw.on or sw.off end
    t[k] = v
  end
  return a
end

-- The listing of a result (of gait.search or gait.refine) under its first
-- line: the best values in their ranges, then the best run.
function Search._listing(self, first)
  local lines = { first }
  for _, name in ipairs(self.names) do
    local r = self.ranges[name]
    lines[#lines + 1] = string.format("  %-16s %.6g   in [%.4g, %.4g]", name, self.params[name], r[1], r[2])
  end
  if self.run then lines[#lines + 1] = (tostring(self.run):gsub("\n", "\n  ")) end
  return table.concat(lines, "\n")
end

function Search:__tostring()
  return Search._listing(self, string.format(
    "gait.search: %s %s, %s after %d generations (%d evaluations, %.1f s, seed %d), cost %.6g",
    tostring(self.animal), self.gait, self.status, self.generations, self.evaluations, self.wall_time,
    self.seed, self.cost))
end

gait.Search = Search

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.search", "s = gait.search(animal, \"trot\"|\"gallop\", opts)",
    "genetic-algorithm search for periodic running (seeded, threaded, checkpointed)",
    "opts: params = {name = {lo, hi}}, population, generations, seed, threads, strides, settle, speed, k_leg, checkpoint, resume, force, quiet")
  pcall(help.register, "gait.wall_clock", "t = gait.wall_clock()",
    "seconds on the monotonic clock, for timing in wall time (os.clock is CPU time, summed over threads)")
  pcall(help.register, "gait.search_defaults", "ranges = gait.search_defaults(animal, gait)",
    "the default parameter ranges of a search around the animal's present values")
end

return gait
