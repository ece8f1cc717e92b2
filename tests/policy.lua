-- tests/policy.lua: the run -> measure -> judge policy has one home
-- (src/quadruped/policy.c).  The search objective (gait._evaluate, one candidate as the
-- search scores it), gait.run and the limit-cycle code must agree on the
-- status, the fall reason and the measures of the same candidate: the same
-- run, the same verdict, the same numbers to the last bit.
local T = require "gait.test"

-- The measures both sides push (validity included), compared exactly.
local measure_keys = {
  "speed", "stride_time", "stride_frequency", "contact_time", "peak_force", "cot", "aerial_fraction",
  "k_leg", "k_vert", "touchdown_angle", "dy", "dl", "hind_excursion", "fore_duty_factor", "force_per_weight",
}

local function same_measures(r, e, what)
  for _, k in ipairs(measure_keys) do
    local a, b = r[k], e[k]
    T.truthy(a == b or (a ~= a and b ~= b), string.format("%s: %s: run %s, objective %s", what, k, tostring(a), tostring(b)))
  end
  T.equal(r.valid, e.valid, what .. ": valid")
  T.equal(r.periodic, e.periodic, what .. ": periodic")
  if r.validity or e.validity then
    T.truthy(r.validity and e.validity, what .. ": validity on both sides")
    for k, v in pairs(r.validity) do
      if type(v) ~= "table" then T.equal(e.validity[k], v, what .. ": validity." .. k) end
    end
  end
end

-- The objective's evaluation of the animal's own parameters for gait g on
-- model m, with the run options o (strides, settle, dt, pitch_limit).
local function evaluate(a, g, m, o)
  local opts = { fore_stiffness = a.fore.stiffness, hind_stiffness = a.hind.stiffness, dt = a.dt }
  for k, v in pairs(o or {}) do opts[k] = v end
  return gait._evaluate(m, g, a[g], { "gain" }, { a[g].gain }, opts)
end

-- The cycle of gait g on model m with options o (one thread, no check
-- strides unless asked for).
local function cycle(a, g, m, o)
  local opts = { dt = a.dt, check_strides = 0, threads = 1 }
  for k, v in pairs(o or {}) do opts[k] = v end
  return gait._cycle(m, g, a[g], opts)
end

-- The cycle failed for the reason the run fell (its reason ends the cycle's).
local function fails_as(c, r)
  T.equal(c.found, false, "the cycle was found where the run fell: " .. tostring(r.reason))
  T.truthy(c.reason:sub(-#r.reason) == r.reason, "cycle: " .. tostring(c.reason) .. " / run: " .. r.reason)
end

-- The stored horse_small trot's cycle, found once for the tests that use it.
local horse_cycle
local function horse()
  local a = gait.animal "horse_small"
  local m = gait.quadruped(a, { gait = "trot" })
  horse_cycle = horse_cycle or cycle(a, "trot", m, { check_strides = 4 })
  T.truthy(horse_cycle.found, horse_cycle.reason)
  return a, m, horse_cycle
end

local function run(a, g, m, o)
  local opts = { dt = a.dt }
  for k, v in pairs(o or {}) do opts[k] = v end
  return gait._run(m, g, a[g], opts)
end

T.test("a stored trot: gait.run and the search objective give the same verdict and measures", function()
  local a = gait.animal "horse_small"
  local m = gait.quadruped(a, { gait = "trot" })
  local o = { strides = 8, settle = 4 }
  local r, e = run(a, "trot", m, o), evaluate(a, "trot", m, o)
  T.equal(r.status, "ok", r.reason)
  T.equal(e.status, r.status)
  T.equal(e.reason, r.reason)
  T.equal(e.strides, #r.strides)
  same_measures(r, e, "stored trot")
  T.less(0, r.speed)
end)

T.test("a user pitch limit: the run, the objective and the cycle stop at the same fall", function()
  local a = gait.animal "dog_small"
  local m = gait.quadruped(a, { gait = "gallop" })
  -- Far below the gait's pitch swing: it falls within the first strides.
  local o = { strides = 5, settle = 2, pitch_limit = 0.02 }
  local r, e = run(a, "gallop", m, o), evaluate(a, "gallop", m, o)
  T.equal(r.status, "fell", r.reason)
  T.truthy(r.reason:find("(limit 0.02)", 1, true), r.reason)
  T.equal(e.status, "fell")
  T.equal(e.reason, r.reason)
  same_measures(r, e, "pitch limit")
  fails_as(cycle(a, "gallop", m, { pitch_limit = 0.02 }), r)
end)

T.test("a user pitch limit holds in the return map itself, as in a run from the same state", function()
  local a, m, c = horse()
  -- From the fixed point with no settling, the first map is the first run
  -- to see the limit: Newton must fail there, as gait.run falls there.
  local limit = 0.25 * math.abs(c.state.q[3]) + 1e-4
  local r = run(a, "trot", m, { state = c.run_state, strides = 3, settle = 0, pitch_limit = limit })
  T.equal(r.status, "fell", r.reason)
  fails_as(cycle(a, "trot", m, { state = c.run_state, settle = 0, pitch_limit = limit }), r)
end)

T.test("the cycle's check strides are gait.run's strides from its fixed point, measured alike", function()
  local a, m, c = horse()
  T.equal(c.measured, 4)
  local r = run(a, "trot", m, { state = c.run_state, strides = 4, settle = 0 })
  T.equal(r.status, "ok", r.reason)
  for _, k in ipairs{ "speed", "stride_frequency", "contact_time", "peak_force" } do
    T.truthy(c[k] == r[k], string.format("%s: cycle %.17g, run %.17g", k, c[k], r[k]))
  end
  for k, v in pairs(c.validity) do
    if type(v) ~= "table" then T.equal(r.validity[k], v, "validity." .. k) end
  end
end)

T.test("zero gravity: gait.run and the objective agree on the status, reason and measures", function()
  local a = gait.animal "goat"
  local m = gait.quadruped(a, { gait = "trot", gravity = 0 })
  local o = { strides = 3, settle = 0 }
  local r, e = run(a, "trot", m, o), evaluate(a, "trot", m, o)
  T.equal(e.status, r.status)
  T.equal(e.reason, r.reason)
  T.equal(e.strides, #r.strides)
  same_measures(r, e, "zero gravity")
  -- Not a runaway: with no gravity the speed scales are taken at the
  -- default gravity, not at zero (every motion would then be "beyond any
  -- running").
  T.truthy(r.status ~= "diverged", tostring(r.reason))
  if r.status == "fell" then fails_as(cycle(a, "trot", m, { settle = 2 }), r) end
end)

T.test("the objective's measures of a run cut short are the run's (no band of its own)", function()
  local a = gait.animal "goat"
  local m = gait.quadruped(a, { gait = "trot" })
  -- A time limit inside the measured strides: measures over what there is.
  local o = { strides = 6, settle = 0 }
  local full = run(a, "trot", m, o)
  T.equal(full.status, "ok", full.reason)
  local cut = { strides = 6, settle = 0, pitch_limit = math.abs(full.strides[3].pitch) * 0.999 + 1e-9 }
  local r, e = run(a, "trot", m, cut), evaluate(a, "trot", m, cut)
  T.equal(e.status, r.status)
  T.equal(e.reason, r.reason)
  same_measures(r, e, "cut short")
end)

-- The runaway check (policy.c): a coordinate's speed beyond 100 sqrt(g L0)
-- (linear) or 1000 sqrt(g / L0) (angular) ends the run as diverged, at
-- the step that sees it, in gait.run and in a batch's lanes alike; half
-- the linear bound does not.
T.test("a speed beyond any running ends the run as diverged at once; half of it does not", function()
  local a = gait.animal "dog_small"
  local v = 100 * math.sqrt(9.81 * a.leg_length)
  local fast = gait.run(a, "trot", { speed = 1.5 * v, strides = 3, settle = 0, quiet = true })
  T.equal(fast.status, "diverged")
  T.truthy(fast.reason:find("speeds beyond any running", 1, true), fast.reason)
  T.near(fast.time, a.dt, 1e-12, "the first step")
  local lanes = gait.runs({ a, a }, "trot", { speed = 1.5 * v, strides = 3, settle = 0, quiet = true })
  for i = 1, 2 do
    T.equal(lanes[i].status, fast.status, "lane " .. i)
    T.equal(lanes[i].reason, fast.reason, "lane " .. i)
  end
  local half = gait.run(a, "trot", { speed = 0.5 * v, strides = 3, settle = 0, quiet = true })
  T.truthy(not (half.reason and half.reason:find("speeds beyond any running", 1, true)), half.reason)
end)
