-- The simplex (gait.refine): it minimises known functions, keeps inside its
-- box, never ends above its start, and brings a detuned gait back to its
-- target speed.
local T = require "gait.test"

local function shifted(n)
  local sh, lo, hi, start = {}, {}, {}, {}
  for i = 1, n do sh[i] = 0.37 * i - 1; lo[i] = -5; hi[i] = 5; start[i] = 1 end
  return sh, lo, hi, start
end

-- The error of fn(...), which must fail, contains text (plainly).
local function fails_with(text, fn, ...)
  local ok, e = pcall(fn, ...)
  T.truthy(not ok, "expected an error containing " .. text)
  T.truthy(tostring(e):find(text, 1, true), "expected an error containing " .. text .. ", got " .. tostring(e))
end

local function max_dist(x, y)
  local d = 0
  for i = 1, #x do d = math.max(d, math.abs(x[i] - y[i])) end
  return d
end

for _, case in ipairs{ { "sphere", 4 }, { "sphere", 6 }, { "rosenbrock", 4 }, { "rosenbrock", 6 } } do
  local fn, n = case[1], case[2]
  T.test(string.format("simplex minimises a shifted %s in %d dimensions to 1e-6", fn, n), function()
    local sh, lo, hi, start = shifted(n)
    local r = gait._refine_test{ fn = fn, shift = sh, lo = lo, hi = hi, start = start, step = 0.1,
                                 evaluations = 100000, tolerance = 1e-10 }
    T.equal(r.status, "converged")
    T.less(r.cost, 1e-12)
    T.less(max_dist(r.best, sh), 1e-6)
  end)
end

T.test("simplex: a local method: from x = 4, Rosenbrock's second local minimum in 6 dimensions", function()
  -- In 4 to 7 dimensions the Rosenbrock function has a local minimum near
  -- a1 = -1 (a = x - shift + 1) with f = 3.97-3.99 besides the global one.
  local sh, lo, hi, start = shifted(6)
  for i = 1, 6 do start[i] = 4 end
  local r = gait._refine_test{ fn = "rosenbrock", shift = sh, lo = lo, hi = hi, start = start, step = 0.1,
                               evaluations = 5000, tolerance = 1e-10 }
  T.near(r.cost, 3.9739, 1e-3)
  T.near(r.best[1] - sh[1] + 1, -1, 0.05, "near a1 = -1 (the function's variable a = x - shift + 1)")
end)

T.test("simplex: a minimum outside the box ends on the box's face, never outside", function()
  -- The sphere's minimum at x1 = 7 lies beyond hi = 5: the constrained
  -- minimum is x1 = 5 with the other coordinates at their shift.
  local sh, lo, hi, start = shifted(4)
  sh[1] = 7
  local r = gait._refine_test{ fn = "sphere", shift = sh, lo = lo, hi = hi, start = start, step = 0.1,
                               evaluations = 20000, tolerance = 1e-10 }
  for i = 1, 4 do T.truthy(r.best[i] >= lo[i] and r.best[i] <= hi[i], "coordinate " .. i .. " inside") end
  T.near(r.best[1], 5, 1e-6)
  T.less(max_dist({ table.unpack(r.best, 2) }, { table.unpack(sh, 2) }), 1e-4)
  T.near(r.cost, 4, 1e-9)
end)

T.test("simplex: the evaluation limit, the target and the start's cost bound the walk", function()
  local sh, lo, hi, start = shifted(5)
  local base = { fn = "rosenbrock", shift = sh, lo = lo, hi = hi, start = start, step = 0.1, tolerance = 1e-12 }
  local function with(t) local o = {} for k, v in pairs(base) do o[k] = v end for k, v in pairs(t) do o[k] = v end return o end
  local short = gait._refine_test(with{ evaluations = 40 })
  T.equal(short.status, "done")
  -- One iteration may take up to n + 2 evaluations (a shrink) past the limit.
  T.truthy(short.evaluations >= 40 and short.evaluations < 40 + 5 + 2, "evaluations " .. short.evaluations)
  -- The start's cost: Rosenbrock's in a = x - shift + 1.
  local f = 0
  for i = 1, 4 do
    local ai, aj = start[i] - sh[i] + 1, start[i + 1] - sh[i + 1] + 1
    f = f + 100 * (aj - ai * ai) ^ 2 + (1 - ai) ^ 2
  end
  T.near(short.start_cost, f, 1e-9 * f)
  T.truthy(short.cost < short.start_cost, "below the start's cost")
  local few = gait._refine_test(with{ evaluations = 6 })
  T.truthy(few.cost <= few.start_cost, "never above the start's cost")
  local reached = gait._refine_test(with{ evaluations = 20000, target = 1e-3 })
  T.equal(reached.status, "target")
  T.truthy(reached.cost <= 1e-3)
  local again = gait._refine_test(with{ evaluations = 300 })
  T.same(again.best, gait._refine_test(with{ evaluations = 300 }).best, "deterministic")
end)

T.test("simplex: bad options are errors naming the option", function()
  local sh, lo, hi, start = shifted(3)
  local function check(t, text)
    local o = { fn = "sphere", shift = sh, lo = lo, hi = hi, start = start }
    for k, v in pairs(t) do o[k] = v end
    fails_with(text, gait._refine_test, o)
  end
  check({ step = 0 }, "step: expected a fraction of the range in (0, 0.5], got 0")
  check({ evaluations = 3 }, "evaluations: expected at least 4")
  check({ start = { 0, 0, 9 } }, "start[3]: expected a value in [-5, 5], got 9")
  check({ lo = { 0, 0, 6 } }, "params[3]: expected lo < hi, got [6, 5]")
  check({ tolerance = -1 }, "tolerance: expected a positive size")
end)

-- The small horse's stored trot with both stance target speeds 8 % high
-- runs fast; the simplex over the two targets, in the speed's cost alone,
-- brings the run back within 2 % of the stored gait's own speed.
local function detuned()
  local a = gait.animal "horse_small"
  a.trot.fore_target, a.trot.hind_target = 1.08 * a.trot.fore_target, 1.08 * a.trot.hind_target
  return a
end

T.test("gait.refine brings a trot detuned 8 % fast back to its speed", function()
  local own = gait.run(gait.animal "horse_small", "trot", { strides = 20 }).speed
  local a = detuned()
  local before = gait.run(a, "trot", { strides = 20 }).speed
  T.less(0.04, before / own - 1, "the detuned trot runs fast")
  local p = a.trot
  local params = { fore_target = { 0.8 * p.fore_target, 1.1 * p.fore_target },
                   hind_target = { 0.8 * p.hind_target, 1.1 * p.hind_target } }
  local s = gait.refine(a, "trot", { params = params, speed = own, k_leg = false, w_speed = 100,
                                     step = 0.2, evaluations = 40 })
  T.less(s.cost, 100 * (before / own - 1) ^ 2, "below the start's cost")
  T.truthy(s.run and s.run.status == "ok" and s.run.periodic, "the best run is periodic")
  T.less(math.abs(s.run.speed / own - 1), 0.02)
  T.same(gait.refine(a, "trot", { params = params, speed = own, k_leg = false, w_speed = 100, step = 0.2,
                                  evaluations = 40 }).params, s.params, "deterministic")
  -- apply writes the found targets, and the animal then runs at them.
  s:apply(a)
  T.equal(a.trot.fore_target, s.params.fore_target)
  T.near(gait.run(a, "trot", { strides = 20 }).speed, s.run.speed, 1e-12)
end)

T.test("gait.refine with stability: the certificate on 1 and 2 threads gives identical results", function()
  local a = detuned()
  local params = { hind_target = { 0.9 * a.trot.hind_target, 1.05 * a.trot.hind_target } }
  local function go(threads)
    return gait.refine(a, "trot", { params = params, stability = true, step = 0.2, evaluations = 8, threads = threads })
  end
  local one, two = go(1), go(2)
  T.equal(one.cost, two.cost)
  T.same(one.params, two.params)
  -- A stable cycle costs its errors plus 0.1 max|multiplier|: below 1.
  T.less(one.cost, 1)
end)

T.test("gait.refine: bad arguments are errors naming them", function()
  local a = gait.animal "horse_small"
  fails_with("gait.refine: gait: expected \"trot\" or \"gallop\", got canter", gait.refine, a, "canter")
  fails_with("gait.refine: opts: unknown option 'population'", gait.refine, a, "trot", { population = 3 })
  fails_with("step[\"period\"]: not a parameter of params", gait.refine, a, "trot",
    { params = { gain = { 1, 2 } }, step = { gain = 0.1, period = 0.1 } })
  fails_with("step: expected a number or a table by name", gait.refine, a, "trot",
    { params = { gain = { 1, 2 } }, step = "big" })
  fails_with("params[\"gain\"]: expected lo < hi", gait.refine, a, "trot", { params = { gain = { 2, 1 } } })
end)

T.test("gait.refine rescues the goat's trot that a search left 6.6 % fast (tests/data/goat_seed4.lua)", function()
  -- The ranges of scripts/search_all.lua's rescue (gait.refine_defaults):
  -- the stance targets, the touchdown angles, the retraction speed and the
  -- springs; a GA over most of them (its trim, 16 x 8) had kept its start.
  local a = gait.animal "tests/data/goat_seed4.lua"
  local passes, du = gait.accepts(a, "trot", gait.run(a, "trot", { strides = 20 }))
  T.truthy(not passes and du > 0.05, "it fails, running fast: " .. tostring(du))
  local s = gait.refine(a, "trot", { step = 0.15, evaluations = 80, target = 0.1, w_speed = 100, w_k_leg = 10 })
  local names = {}
  for name in pairs(gait.refine_defaults(a, "trot")) do names[#names + 1] = name end
  table.sort(names)
  T.same(s.names, names, "by default over gait.refine_defaults' parameters")
  s:apply(a)
  local ok, du2, dk2 = gait.accepts(a, "trot", gait.run(a, "trot", { strides = 20 }))
  T.truthy(ok, string.format("it passes after %d evaluations: speed %+.3f, k_leg %+.3f", s.evaluations, du2, dk2))
  local c = gait.cycle(a, "trot", { settle = 30 })
  T.truthy(c.found and c.stable, "with a stable cycle: max|mu| " .. tostring(c.max_multiplier))
end)
