-- The rule that chooses the stored gait (lua/gait/rule.lua): gait.pick
-- among candidates that pass, gait.polish along a family.
--
-- The polish is tested on the reference hopper, whose apex map is
-- h' = (e^2 - k) h + c: along the lift gain k its one multiplier is e^2 - k,
-- so the most stable member of the family (|multiplier| smallest) is at
-- k = e^2 in closed form.  With a judge that refuses k above a bound, the
-- polish must step back to the accepted point nearest the best.
local T = require "gait.test"

local E, C = 0.6, 0.05
local K_BEST = E * E

local function abs_mu(p) return p.max_multiplier end

T.test("pick: the trot nearest Farley's k_leg among those that pass", function()
  local c = {
    { passes = true, dk = 0.08, mu = 0.40 },
    { passes = false, dk = 0.001, mu = 0.30 },   -- nearest, but fails
    { passes = true, dk = -0.03, mu = 0.90 },    -- the one: |dk| 0.03
    { passes = true, k_leg_ratio = 1.05, mu = 0.20 },
  }
  local i, why = gait.pick(c, "trot")
  T.equal(i, 3)
  T.truthy(why:find("0%.03"), why)
end)

T.test("pick: the most stable gallop among those that pass; first on a tie", function()
  local c = {
    { passes = true, mu = 0.85 },
    { passes = true, mu = 0.61 },
    { passes = false, mu = 0.10 },
    { passes = true, max_multiplier = 0.61 },
  }
  T.equal((gait.pick(c, "gallop")), 2)
  local none, why = gait.pick({ { passes = false, mu = 0.1 } }, "gallop")
  T.equal(none, nil)
  T.truthy(why:find("no candidate passes"), why)
  T.equal((gait.pick({}, "trot")), nil)
end)

T.test("polish: the hopper's most stable member is found at k = e^2 to the walk's resolution", function()
  local spec = { restitution = E, lift = C, lift_gain = 0.05 }
  local b, rep = gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, width = 0.5,
                                               points = 9, levels = 3, threads = 1 })
  T.truthy(rep.moved, rep.why)
  -- Three levels of 9 points over +-0.5: the grid steps 0.125, 0.03125,
  -- 0.0078125; the best grid point is within half the last step.
  T.near(rep.resolution, 0.5 * (2 / 8) ^ 3, 1e-15)
  T.less(math.abs(b.lift_gain - K_BEST), 0.5 * rep.resolution + 1e-12)
  T.near(rep.score, math.abs(E * E - b.lift_gain), 1e-6)
  T.near(rep.start_score, math.abs(E * E - 0.05), 1e-6)
  T.equal(spec.lift_gain, 0.05, "the start is left as it was")
  -- The cycle at the chosen gain is the closed form's fixed point.
  local c = gait.cycle_hopper{ restitution = E, lift = C, lift_gain = b.lift_gain,
                               height = C / (1 - E * E + b.lift_gain) }
  T.near(c.max_multiplier, math.abs(E * E - b.lift_gain), 1e-6)
end)

T.test("polish: a judge refusing k > 0.2 makes it step back to the best accepted point", function()
  local judged = {}
  local function accept(s)
    judged[#judged + 1] = s.lift_gain
    return s.lift_gain <= 0.2 + 1e-12
  end
  local spec = { restitution = E, lift = C, lift_gain = 0 }
  -- Grid 0 +- 0.4 in steps of 0.1: the best is 0.4 (|0.36 - 0.4| = 0.04);
  -- 0.3 is refused, then 0.2 passes.
  local b, rep = gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, width = 0.4,
                                               points = 9, tries = 5, accept = accept, threads = 1 })
  T.truthy(rep.moved, rep.why)
  T.near(b.lift_gain, 0.2, 1e-12)
  T.equal(rep.tried, 3)
  T.near(judged[1], 0.4, 1e-12)
  T.near(judged[2], 0.3, 1e-12)
  -- With fewer tries than it takes, the start is kept.
  local b2, rep2 = gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, width = 0.4,
                                                 points = 9, tries = 2, accept = accept, threads = 1 })
  T.equal(rep2.moved, false)
  T.equal(b2.lift_gain, 0)
  T.truthy(rep2.why:find("start is kept"), rep2.why)
end)

T.test("polish: stepping back never keeps a point scored worse than the start", function()
  -- A score that is not monotone along the family: best at k = 0.4, the
  -- start (k = 0) scores 0.4, the points between them 0.9.
  local function score(p)
    local k = p.value
    if k < 0.05 or k >= 0.35 then return math.abs(k - 0.4) end
    return 0.9
  end
  local judged = {}
  local spec = { restitution = E, lift = C, lift_gain = 0 }
  local b, rep = gait.polish(spec, "hopper", { param = "lift_gain", score = score, width = 0.4, points = 9, tries = 5,
    threads = 1, accept = function(x) judged[#judged + 1] = x.lift_gain; return x.lift_gain <= 0.2 + 1e-12 end })
  T.equal(rep.moved, false, rep.why)
  T.equal(b.lift_gain, 0)
  T.equal(#judged, 1, "only the best was judged: the points between score worse than the start")
  T.near(judged[1], 0.4, 1e-12)
end)

T.test("polish: the trot walks the springs and keeps its speed; fam:apply moves the animal", function()
  local a = gait.animal("goat")
  local f = gait.family(a, "trot", { param = "k_leg", from = 1, to = 1.02, points = 2, stable_below = 2, threads = 1 })
  local p = f.points[#f.points]
  T.truthy(p.found, p.reason)
  local b = f:apply(a:copy(), p)
  T.rel(b.fore.stiffness, a.fore.stiffness * p.value, 1e-15)
  T.rel(b.hind.stiffness, a.hind.stiffness * p.value, 1e-15)
  T.rel(b.trot.fore_target, a.trot.fore_target * p.target_factor, 1e-15)
  -- The moved animal's own cycle is the family's point.
  local c = gait.cycle(b, "trot", { state = p.state, settle = 0, threads = 1 })
  T.truthy(c.found, c.reason)
  T.rel(c.speed, p.speed, 1e-6)
  T.near(c.max_multiplier, p.max_multiplier, 1e-6)
end)

T.test("bad arguments name what is wrong", function()
  T.errors(function() gait.pick({}, "walk") end, 'expected "trot" or "gallop"')
  T.errors(function() gait.pick(3, "trot") end, "candidates")
  local spec = { restitution = E, lift = C }
  T.errors(function() gait.polish(spec, "hopper", { param = "lift_gain" }) end, "opts.param and opts.score")
  T.errors(function() gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, width = 2 }) end, "width")
  T.errors(function() gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, points = 2 }) end, "points")
  T.errors(function() gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, accept = 1 }) end, "accept")
  T.errors(function() gait.polish(spec, "hopper", { param = "lift_gain", score = abs_mu, tires = 1 }) end, "unknown option 'tires'")
  local f = gait.family(spec, "hopper", { param = "lift_gain", from = 0, to = 0.1, points = 2 })
  T.errors(function() f:apply(spec, 3) end, "point")
end)

T.test("the recipe's choice on the small horse's trot: nearer Farley's k_leg, still passing", function()
  local recipe = require "gait.recipe"
  local a = gait.animal("horse_small")
  local o = { seed = 1, threads = 1, quiet = true }
  local row = {}
  recipe.judge(a, "trot", row, o)
  T.truthy(row.passes, "the stored trot passes: " .. tostring(row.why))
  local dk0 = row.dk
  local b = recipe.choose(a, "trot", row, o)
  local rep = row.polish
  T.truthy(rep and rep.tried <= 3, "at most three acceptances tried")
  T.truthy(row.passes, "the gait kept passes: " .. tostring(row.why))
  if rep.moved then
    T.less(math.abs(row.dk), math.abs(dk0), "nearer Farley's than the start, judged by the acceptance: " .. rep.why)
    T.rel(b.fore.stiffness / a.fore.stiffness, rep.value, 1e-12, "the springs moved by the point's factor")
    T.rel(b.hind.stiffness / a.hind.stiffness, rep.value, 1e-12)
    T.less(math.abs(rep.value - 1), 0.1 + 1e-12, "within the walk's width")
  end
  -- Judged afresh, the animal kept passes: the row is its verdict.
  local v = gait.acceptance(b, "trot", { threads = 1 })
  T.truthy(v.passes, "gait.acceptance on the gait kept")
  T.equal(a.fore.stiffness, gait.animal("horse_small").fore.stiffness, "the start is left as it was")
end)
