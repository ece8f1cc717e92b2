-- tests/determinism.lua: the same run twice is bit-identical, and runs that
-- blow up stop as "diverged" with the time and the reason.
local T = require "gait.test"

local function strides_equal(r1, r2, what)
  T.equal(#r1.strides, #r2.strides, what .. ": stride count")
  for i, s in ipairs(r1.strides) do
    local t = r2.strides[i]
    for k, v in pairs(s) do
      if type(v) == "number" then
        -- ==, not near: bit-identical (a NaN would fail, and should)
        T.truthy(t[k] == v, string.format("%s: strides[%d].%s: %.17g vs %.17g", what, i, k, v, t[k]))
      end
    end
    for l, leg in ipairs(s.legs) do
      for k, v in pairs(leg) do
        T.truthy(r2.strides[i].legs[l][k] == v, string.format("%s: strides[%d].legs[%d].%s", what, i, l, k))
      end
    end
  end
  for i, q in ipairs(r1.state.q) do
    T.truthy(r2.state.q[i] == q and r2.state.qd[i] == r1.state.qd[i], what .. ": final state, coordinate " .. i)
  end
  T.truthy(r1.time == r2.time, what .. ": time")
  T.equal(r1.status, r2.status, what .. ": status")
  T.equal(gait._bench.hash(r1.state), gait._bench.hash(r2.state), what .. ": state hash")
end

T.test("the same trot twice is bit-identical (strides, measures, final state)", function()
  local a = gait.animal "horse_small"
  local r1 = a:trot{ strides = 5, settle = 2 }
  local r2 = gait.animal("horse_small"):trot{ strides = 5, settle = 2 }
  T.less(0, #r1.strides)
  strides_equal(r1, r2, "trot")
  for _, k in ipairs{ "speed", "k_leg", "k_vert", "cot", "peak_force", "contact_time" } do
    T.truthy(r1[k] == r2[k], k)
  end
end)

T.test("the same gallop twice, and an adaptive trot twice, are bit-identical", function()
  local a = gait.animal "dog_small"
  strides_equal(a:gallop{ strides = 3, settle = 1 }, a:gallop{ strides = 3, settle = 1 }, "gallop")
  strides_equal(a:trot{ strides = 3, settle = 0, integrator = "adaptive", tolerance = 1e-6 },
                a:trot{ strides = 3, settle = 0, integrator = "adaptive", tolerance = 1e-6 }, "adaptive")
end)

T.test("a run in between does not change the next (no hidden state)", function()
  local a = gait.animal "goat"
  local r1 = a:trot{ strides = 3, settle = 0 }
  gait.animal("chipmunk"):gallop{ strides = 3, settle = 0 }
  gait.model{ bodies = { { name = "b", joint = "pin", mass = 1, inertia = 1, com = {0, -1} } } }:simulate{ duration = 0.5 }
  strides_equal(r1, a:trot{ strides = 3, settle = 0 }, "after other runs")
end)

T.test("m:simulate twice: identical traces and final state hash", function()
  local m = gait.animal("horse_small"):model("trot")
  local s = m:state()
  local o = { duration = 0.5, dt = 4e-4, sample = 0.01, state = s }
  local r1, r2 = m:simulate(o), m:simulate(o)
  local t1, t2 = r1:trace(), r2:trace()
  T.equal(t1.n, t2.n)
  for i = 1, t1.n do
    T.truthy(t1.energy[i] == t2.energy[i] and t1.com_y[i] == t2.com_y[i], "sample " .. i)
  end
  T.equal(gait._bench.hash(r1.state), gait._bench.hash(r2.state))
  T.truthy(r1.steps == r2.steps and r1.events == r2.events)
end)

T.test("the determinism hash is a 64-bit hex string and changes with the state", function()
  local m = gait.model{ bodies = { { name = "b", joint = "pin", mass = 1, inertia = 1, com = {0, -1} } } }
  local s = m:state()
  local h1 = gait._bench.hash(s)
  T.truthy(h1:match("^%x+$") and #h1 == 16, h1)
  s.q[1] = 1e-300
  T.truthy(gait._bench.hash(s) ~= h1, "a change in the last bit shows")
end)

-- Divergence ------------------------------------------------------------------

T.test("m:simulate: an RK4-unstable spring diverges, with the time and reason", function()
  -- omega dt = sqrt(1e12) 0.01 = 1e4, far beyond RK4's stability limit (2.8)
  local m = gait.model{ gravity = 0, bodies = {
    { name = "b", joint = "slide", axis = {1, 0}, mass = 1, inertia = 1, spring = { stiffness = 1e12 } } } }
  local s = m:state()
  s.q[1] = 0.01
  local r = m:simulate{ state = s, duration = 10, dt = 0.01 }
  T.equal(r.status, "diverged")
  T.truthy(r.reason:find("not finite at t = ", 1, true), r.reason)
  T.less(r.time, 10)
  T.less(0, r.time)
end)

T.test("a:trot: an absurd leg stiffness diverges (or falls), with the time and reason", function()
  local a = gait.animal "dog_small"
  a.fore.stiffness, a.hind.stiffness = 1e12, 1e12
  local r = a:trot{ strides = 5, settle = 0, dt = 0.01 }
  T.equal(r.status, "diverged", tostring(r.reason))
  T.truthy(r.reason:find("at t = ", 1, true), r.reason)
  T.truthy(r.reason:find("not finite", 1, true) or r.reason:find("beyond any running", 1, true)
           or r.reason:find("energy not conserved", 1, true), r.reason)
  T.less(r.time, 5)
  T.equal(r.periodic, false)
  local text = tostring(r)
  T.truthy(text:find("diverged", 1, true), text)
end)

T.test("a:gallop: an absurd ground stiffness with a large step diverges", function()
  local a = gait.animal "horse_small"
  a.ground.stiffness = 1e15
  local r = a:gallop{ strides = 5, settle = 0, dt = 0.005 }
  T.equal(r.status, "diverged", tostring(r.reason))
  T.truthy(r.reason:find("at t = ", 1, true), r.reason)
end)

T.test("the same bits on every CPU the process may use (the bench pins runs to each)", function()
  local B = gait._bench
  local cpus = B.cpus()
  T.truthy(type(cpus) == "table")
  if #cpus < 2 then return end  -- nothing to compare on one CPU
  local m = gait.quadruped(gait.animal "horse_large")
  local hashes = {}
  for i, k in ipairs(cpus) do
    T.truthy(B.pin(k), "pin to CPU " .. k)
    hashes[i] = B.run(m, { duration = 2 }).hash
  end
  T.truthy(B.pin(nil), "unpinned again")
  for i = 2, #hashes do T.equal(hashes[i], hashes[1], "CPU " .. cpus[i] .. " against CPU " .. cpus[1]) end
  T.equal(B.pin(-1), false, "no CPU -1")
end)
