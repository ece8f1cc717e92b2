-- The genetic algorithm: it minimises known functions, is deterministic
-- whatever the thread count, resumes exactly, and scores falls finitely.
local T = require "gait.test"
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local fixtures = here .. "/data/stored_1220"

local function shifted(n)
  local sh, lo, hi = {}, {}, {}
  for i = 1, n do sh[i] = 0.37 * i - 1; lo[i] = -5; hi[i] = 5 end
  return sh, lo, hi
end

local function max_dist(x, y)
  local d = 0
  for i = 1, #x do d = math.max(d, math.abs(x[i] - y[i])) end
  return d
end

for _, n in ipairs{ 4, 6 } do
  T.test("GA minimises a shifted sphere in " .. n .. " dimensions to 1e-5", function()
    local sh, lo, hi = shifted(n)
    local r = gait._ga_test{ fn = "sphere", shift = sh, lo = lo, hi = hi, population = 60,
                             generations = 200, seed = 3, threads = 1 }
    T.less(r.cost, 1e-5)
    T.less(max_dist(r.best, sh), 1e-2)
    -- Elitism: the best never gets worse from one generation to the next.
    for g = 2, #r.history.best do T.truthy(r.history.best[g] <= r.history.best[g - 1]) end
  end)
end

T.test("GA minimises a shifted Rosenbrock function in 4 dimensions to 0.05", function()
  local sh, lo, hi = shifted(4)
  local r = gait._ga_test{ fn = "rosenbrock", shift = sh, lo = lo, hi = hi, population = 60,
                           generations = 200, seed = 3, threads = 1 }
  T.less(r.cost, 0.05)
  T.less(max_dist(r.best, sh), 0.3)
end)

T.test("GA: the elites keep their costs, not run again; evaluations count them as scored", function()
  local sh, lo, hi = shifted(3)
  for _, threads in ipairs{ 1, 2 } do
    local r = gait._ga_test{ fn = "sphere", shift = sh, lo = lo, hi = hi, population = 10, generations = 6,
                             seed = 2, threads = threads, elite = 3 }
    T.equal(r.calls, 10 + 5 * (10 - 3), "the first generation whole, then all but the three elites")
    T.equal(r.evaluations, 60)
    -- Their carried costs rank them as running them would: the best never worsens.
    for g = 2, #r.history.best do T.truthy(r.history.best[g] <= r.history.best[g - 1]) end
  end
  local none = gait._ga_test{ fn = "sphere", shift = sh, lo = lo, hi = hi, population = 10, generations = 6,
                              seed = 2, elite = 0 }
  T.equal(none.calls, 60, "no elites: every candidate runs")
end)

T.test("GA: same seed on 1 and 2 threads gives identical results, bit for bit", function()
  local sh, lo, hi = shifted(5)
  local a = gait._ga_test{ fn = "rosenbrock", shift = sh, lo = lo, hi = hi, population = 30, generations = 30, seed = 9, threads = 1 }
  local b = gait._ga_test{ fn = "rosenbrock", shift = sh, lo = lo, hi = hi, population = 30, generations = 30, seed = 9, threads = 2 }
  T.equal(a.cost, b.cost)
  T.same(a.best, b.best)
  T.same(a.history, b.history)
  local c = gait._ga_test{ fn = "rosenbrock", shift = sh, lo = lo, hi = hi, population = 30, generations = 30, seed = 10, threads = 2 }
  T.truthy(c.cost ~= a.cost, "another seed searches differently")
end)

local function tmpname()
  local p = os.tmpname()
  os.remove(p)
  return p
end

T.test("GA: a search stopped after k generations and resumed ends identical to an uninterrupted one", function()
  local sh, lo, hi = shifted(4)
  local ck = tmpname()
  local base = { fn = "rosenbrock", shift = sh, lo = lo, hi = hi, population = 20, seed = 5, threads = 2 }
  local function with(t) local o = {} for k, v in pairs(base) do o[k] = v end for k, v in pairs(t) do o[k] = v end return o end
  local whole = gait._ga_test(with{ generations = 12 })
  -- Stopped after 5 of the 12 generations, then resumed.
  local part = gait._ga_test(with{ generations = 12, checkpoint = ck, stop_after = 5 })
  T.equal(part.status, "paused")
  T.equal(part.generations, 5)
  T.truthy(part.cost >= whole.cost)
  local resumed = gait._ga_test(with{ generations = 12, checkpoint = ck, resume = true })
  T.equal(resumed.resumed_from, 5)
  T.equal(resumed.cost, whole.cost)
  T.same(resumed.best, whole.best)
  T.same(resumed.history, whole.history)
  os.remove(ck)
end)

T.test("GA: a corrupt, truncated or foreign checkpoint is a clear error", function()
  local sh, lo, hi = shifted(3)
  local ck = tmpname()
  local o = { fn = "sphere", shift = sh, lo = lo, hi = hi, population = 8, generations = 3, seed = 1, checkpoint = ck }
  gait._ga_test(o)
  local fh = io.open(ck)
  local text = fh:read("a")
  fh:close()
  local function write(s) local f = io.open(ck, "w"); f:write(s); f:close() end
  o.resume = true
  o.generations = 6
  local cut = text:sub(1, #text // 2):match("^(.*\n)")
  write(cut)
  T.errors(function() gait._ga_test(o) end, "checkpoint: .*: .*expected .*, got a truncated file")
  write(text:sub(1, #cut + 6))
  T.errors(function() gait._ga_test(o) end, "checkpoint: .*: individual %d+.*got a corrupt value")
  write("hello\n")
  T.errors(function() gait._ga_test(o) end, "expected a gait checkpoint")
  write(text)
  o.tag = "another problem"
  T.errors(function() gait._ga_test(o) end, "tag: expected 'another problem', got 'sphere'")
  o.tag = nil
  o.population = 9
  T.errors(function() gait._ga_test(o) end, "expected n 3, population 9, seed 1, got n 3, population 8")
  os.remove(ck)
  o.population = 8
  T.errors(function() gait._ga_test(o) end, "cannot read")
end)

T.test("GA: bad ranges and options are errors", function()
  T.errors(function() gait._ga_test{ fn = "sphere", shift = {0}, lo = {1}, hi = {1} } end,
    "params%[1%]: expected a range {lo, hi} with lo < hi, got {1, 1}")
  T.errors(function() gait._ga_test{ fn = "sphere", shift = {0}, lo = {0}, hi = {1}, population = 1 } end,
    "population: expected a whole number from 2")
  T.errors(function() gait._ga_test{ fn = "sphere", shift = {0}, lo = {0}, hi = {1}, mutation = 2 } end,
    "mutation: expected a probability in %[0, 1%], got 2")
end)

-- The text of an error message, matched as plain text.
local function plain(s) return (s:gsub("[%^%$%(%)%%%.%[%]%*%+%-%?]", "%%%0")) end

T.test("GA options: the core's gait_ga_validate names each bad option, what it expects and what it got", function()
  local function ga(extra)
    local o = { fn = "sphere", shift = {0}, lo = {0}, hi = {1}, population = 8, generations = 2, threads = 1 }
    for k, v in pairs(extra) do o[k] = v end
    return function() gait._ga_test(o) end
  end
  local cases = {
    { { population = 1 }, "population: expected a whole number from 2 to 100000, got 1" },
    { { population = 4.5 }, "population: expected a whole number, got 4.5" },
    { { generations = 0 }, "generations: expected a whole number from 1 to 1000000, got 0" },
    { { elite = 9 }, "elite: expected a whole number from 0 to 8 (the population), got 9" },
    { { tournament = 0 }, "tournament: expected a whole number from 1 to 8 (the population), got 0" },
    { { crossover = 1.5 }, "crossover: expected a probability in [0, 1], got 1.5" },
    { { mutation = -0.1 }, "mutation: expected a probability in [0, 1], got -0.1" },
    { { sigma = 0 }, "sigma: expected a fraction of the range in (0, 1], got 0" },
    { { threads = 65 }, "threads: expected a whole number from 1 to 64, got 65" },
    { { stall = -1 }, "stall: expected a whole number from 0 to 1000000 (0: never), got -1" },
    { { stop_after = -2 }, "stop_after: expected a whole number from 0 to 1000000 (0: no limit), got -2" },
    { { resume = true }, "resume: expected a checkpoint file to resume from, got none" },
  }
  for _, c in ipairs(cases) do T.errors(ga(c[1]), "^ga_test: " .. plain(c[2])) end
  -- At the edges of the ranges the options are accepted.
  local r = gait._ga_test{ fn = "sphere", shift = {0}, lo = {0}, hi = {1}, population = 2, generations = 1,
                           elite = 2, tournament = 2, crossover = 1, mutation = 0, sigma = 1, threads = 1 }
  T.equal(r.generations, 1)
end)

T.test("gait.search and gait.refine: a misspelt option says did you mean, a bad value names the function", function()
  local a = gait.animal "horse_small"
  local o = { population = 4, generations = 1, strides = 3, settle = 1, quiet = true }
  T.errors(function() gait.search(a, "trot", { populaton = 4 }) end,
    plain("gait.search: opts: unknown option 'populaton' (did you mean 'population'?)"))
  T.errors(function() gait.search(a, "trot", { mutaton = 0.1 }) end, plain("(did you mean 'mutation'?)"))
  T.errors(function() gait.refine(a, "trot", { evaluatons = 10 }) end,
    plain("gait.refine: opts: unknown option 'evaluatons' (did you mean 'evaluations'?)"))
  -- Nothing near: no guess.
  local err = T.errors(function() gait.search(a, "trot", { zzzzzz = 1 }) end, plain("unknown option 'zzzzzz'"))
  T.truthy(not err:find("did you mean", 1, true), err)
  o.crossover = 2
  T.errors(function() gait.search(a, "trot", o) end, "^" .. plain("gait.search: crossover: expected a probability in [0, 1], got 2"))
  o.crossover, o.sigma = nil, "wide"
  -- Checked in Lua, so the message names the caller's line.
  T.errors(function() gait.search(a, "trot", o) end, "search%.lua:%d+: " .. plain("gait.search: sigma: expected a finite number, got wide"))
end)

-- The quadruped objective, on few short strides to keep the suite fast.
local function small_search(a, threads, extra)
  local o = {
    params = { gain = { 0.8 * a.trot.gain, 1.2 * a.trot.gain },
               hip_target = { a.trot.hip_target - 0.05, a.trot.hip_target + 0.05 } },
    population = 4, generations = 2, seed = 2, threads = threads, strides = 3, settle = 1, quiet = true,
  }
  for k, v in pairs(extra or {}) do o[k] = v end
  return gait.search(a, "trot", o)
end

T.test("search on the quadruped: 1 and 2 threads give identical best parameters and cost", function()
  local a = gait.animal "horse_small"
  local s1, s2 = small_search(a, 1), small_search(a, 2)
  T.equal(s1.cost, s2.cost)
  T.same(s1.params, s2.params)
  T.same(s1.history, s2.history)
  -- The scoring's CPU time: the threads' own, none counted twice, so at
  -- most the search's wall time per thread; the best's run after it is not in it.
  for t, s in ipairs{ s1, s2 } do
    T.equal(s.evaluations, 8)
    T.less(0, s.cpu_time, "some CPU time")
    T.less(s.cpu_time, t * s.wall_time + 1e-3, "at most wall time per thread")
  end
end)

T.test("search: candidates that fall cost a finite penalty and never stop the search", function()
  local a = gait.animal "horse_small"
  -- Half its leg springs, and no stance torque at all or far too little:
  -- the animal cannot run (it falls within the first stride).
  a.fore.stiffness, a.hind.stiffness = a.fore.stiffness / 2, a.hind.stiffness / 2
  local s = gait.search(a, "trot", { params = { gain = { 0, 1 } }, population = 4, generations = 2,
                                     seed = 1, strides = 6, settle = 1, quiet = true })
  T.equal(s.status, "done")
  T.equal(s.generations, 2)
  T.less(20 - 1e-9, s.cost, "a fall costs at least 20")
  T.less(s.cost, 30 + 1e-9, "and at most 30")
  T.equal(s.run.status, "fell")
end)

T.test("search: apply writes the best values into the animal's fields", function()
  local a = gait.animal "horse_small"
  local s = small_search(a, 2)
  local b = s:apply(a:copy())
  T.equal(b.trot.gain, s.params.gain)
  T.equal(b.trot.hip_target, s.params.hip_target)
  T.errors(function() gait.search(a, "trot", { params = { nonsense = { 0, 1 } }, quiet = true }) end,
    "unknown parameter 'nonsense'")
  T.errors(function() gait.search(a, "trot", { params = { gain = { 2, 1 } } }) end,
    'params%["gain"%]: expected lo < hi, got {2, 1}')
  T.errors(function() gait.search(a, "trot", { params = {} }) end, "expected at least one parameter")
end)

T.test("search: a switch parameter ('lengthen', a gene in {0, 1}) reaches the run as the setting it stands for", function()
  -- The goat of 2026-12-20 (tests/data/stored_1220) trots validly only
  -- with lengthen = "aerial" (its lengthened swing legs pass through the
  -- ground otherwise): a search held to each half of the gene's range must
  -- cost and run accordingly, and the full range must end on "aerial".
  local a = gait.animal(fixtures .. "/goat.lua")
  local function held(lo, hi)
    return gait.search(a, "trot", { params = { lengthen = { lo, hi } }, population = 3, generations = 1,
                                    seed = 3, strides = 6, settle = 10, threads = 1, quiet = true })
  end
  local swing, aerial = held(0, 0.49), held(0.51, 1)
  T.equal(swing:apply(a:copy()).trot.lengthen, "swing")
  T.equal(aerial:apply(a:copy()).trot.lengthen, "aerial")
  T.equal(swing.run.valid, false, "swing: its feet pass through the ground")
  T.equal(aerial.run.valid, true, "aerial: a valid trot")
  T.less(4, swing.cost, "the objective saw an invalid gait (cost of the invalid band)")
  T.less(aerial.cost, 4, "and a valid one for the aerial half")
  local both = gait.search(a, "trot", { params = { lengthen = { 0, 1 } }, population = 6, generations = 2,
                                        seed = 3, strides = 6, settle = 10, quiet = true })
  T.equal(both:apply(a:copy()).trot.lengthen, "aerial")
  T.equal(both.cost, aerial.cost, "the same run, whichever gene value above 0.5 stands for it")
end)

T.test("stability = true: a stable stored trot costs its errors plus 0.1 x gait.cycle's max |multiplier|", function()
  -- The check starts Newton where the candidate's run ended and takes the
  -- multipliers by one-sided differences; the cycle it certifies must be
  -- gait.cycle's (from the animal's start, central differences) within
  -- the one-sided error (see tests/cycle.lua).
  local a = gait.animal("chipmunk")
  local g0 = a.trot.gain
  local s = gait.search(a, "trot", { params = { gain = { g0 * (1 - 1e-9), g0 * (1 + 1e-9) } }, population = 4,
                                     generations = 1, stability = true, threads = 1, quiet = true })
  local r = s.run
  T.equal(r.status, "ok", r.reason)
  local eu = (r.speed - a.trot.speed) / a.trot.speed
  local ek = (r.k_leg - gait.farley_k_leg(a.mass)) / gait.farley_k_leg(a.mass)
  local mu = (s.cost - 10 * eu ^ 2 - ek ^ 2) / 0.1
  local c = gait.cycle(a, "trot")
  T.truthy(c.found and c.stable, c.reason)
  T.near(mu, c.max_multiplier, 5e-3, "the search's max |multiplier|")
end)

-- The strict objective (src/analysis/objective.c), one candidate at a
-- time through gait._evaluate: its margins worked out here from the run's
-- own measures, by the rule the objective states (0 inside an aim, 0.1 x
-- the square of the excess over (bound - aim) up to the bound, a wall of 1
-- beyond the speed's and k_leg's bounds).
local function margin(x, aim, bound)
  local t = (x - aim) / (bound - aim)
  if not (t > 0) then return 0 end
  return 0.1 * math.min(t, 1) ^ 2
end

local function evaluate(a, g, strict)
  local m = gait.quadruped(a, { gait = g })
  return gait._evaluate(m, g, a[g], { "gain" }, { a[g].gain }, {
    fore_stiffness = a.fore.stiffness, hind_stiffness = a.hind.stiffness, dt = a.dt, strides = 20, settle = 10,
    target_speed = a[g].speed, target_k_leg = g == "trot" and gait.farley_k_leg(a.mass) or 0,
    w_speed = 10, w_k_leg = 1, strict = strict })
end

T.test("objective: the trot's k_leg term is the body-support k_leg; strict adds its margins as worked out", function()
  local a = gait.animal("horse_small")
  local loose, strict = evaluate(a, "trot", false), evaluate(a, "trot", true)
  T.equal(loose.status, "ok", loose.reason)
  T.truthy(loose.valid and loose.periodic and loose.valid_strict, "a valid periodic trot, valid by the strict rules too")
  local eu = (loose.speed - a.trot.speed) / a.trot.speed
  local ek = (loose.k_leg - gait.farley_k_leg(a.mass)) / gait.farley_k_leg(a.mass)
  T.near(loose.cost, 10 * eu ^ 2 + ek ^ 2, 1e-12, "the errors alone, k_leg from the body support")
  T.truthy(loose.k_leg ~= loose.k_leg_ground, "the ground-force k_leg is another number")
  local v = loose.validity
  local others = (math.abs(ek) > 0.10 and 1 or margin(math.abs(ek), 0.07, 0.10)) +
                 margin(v.length_error, 0.004, 0.005) + margin(v.length_rate_max, 0.008, 0.01)
  local want = (math.abs(eu) > 0.03 and 1 or margin(math.abs(eu), 0.02, 0.03)) + others
  T.near(strict.margin_cost, want, 1e-12)
  T.near(strict.cost - loose.cost, want, 1e-12, "the same run, the margins on top")
  T.equal(loose.margin_cost, 0, "no margins unless strict")
  -- Beyond the speed's bound the wall: the same trot judged at a speed 4 %
  -- above its own (the same run, so the other margins stay).
  local b = a:copy()
  b.trot.speed = loose.speed / 1.04
  local far = evaluate(b, "trot", true)
  T.near(far.margin_cost, 1 + others, 1e-12, "4 % off the target speed is beyond the 3 % wall")
end)

T.test("objective: strict, a gallop without flight is not valid and costs the invalid band", function()
  local a = gait.animal(fixtures .. "/horse_small.lua")  -- its gallop of 2026-12-20, no flight
  local loose, strict = evaluate(a, "gallop", false), evaluate(a, "gallop", true)
  T.equal(loose.status, "ok", loose.reason)
  local c = loose.validity.gallop
  T.truthy(loose.valid and c.flight_min < 0.05, "valid by the loose rules, flight " .. tostring(c.flight_min))
  T.less(loose.cost, 4, "loose: below the invalid band")
  T.equal(strict.judged_valid, false, "strict: not a gallop")
  T.less(4, strict.cost, "strict: in the invalid band")
  T.equal(strict.speed, loose.speed, "the same run")
end)
