-- tests/energy.lua: a run whose energy leaves its balance has diverged.
--
-- E = kinetic + gravitational energy; W = the work of every other force
-- (actuators, joint springs and dampers, ground), integrated by RK4 with
-- the state (d->work_done).  E - E(0) - (W - W(0)) is the integration
-- error alone; gait_run ends a run "diverged" once it passes
-- gait.energy_tolerance of the peak energy plus the gross work moved
-- (src/gait.h, GAIT_ENERGY_TOLERANCE).
local T = require "gait.test"
local gait = require "gait"

T.test("a stiff ground at the default step blows up and ends diverged by the energy balance", function()
  for _, name in ipairs{ "goat", "chipmunk", "horse_large" } do
    local a = gait.animal(name)
    a.ground.stiffness = 1e12
    local r = a:trot{ strides = 20 }
    T.equal(r.status, "diverged", name .. ": " .. tostring(r.reason))
    T.truthy(r.reason:find("^energy not conserved: .* beyond the work done %(.* bound 0%.25%) at t = "),
      name .. ": " .. r.reason)
    T.less(r.time, 1, name .. ": it stops within the first stride")
    T.equal(r.periodic, false)
  end
end)

T.test("none of the twelve stored gaits comes near the bound", function()
  for _, name in ipairs(gait.paper_animals) do
    for _, g in ipairs{ "trot", "gallop" } do
      local a = gait.animal(name)
      local r = a[g](a, {})
      T.truthy(r.status ~= "diverged", name .. " " .. g .. ": " .. tostring(r.reason))
      -- Measured: at most 0.047 (the chipmunk's gallop); a fifth of the bound.
      T.less(r.energy_error, gait.energy_tolerance / 5, name .. " " .. g .. ": energy error")
    end
  end
end)

T.test("the balance is an integration error: it falls as dt^4", function()
  -- A bookkeeping error (a force left out of W) would not fall with dt.
  local errs = {}
  for i, dt in ipairs{ 2e-4, 1e-4 } do
    local a = gait.animal("dog_large")
    local r = a:trot{ dt = dt, strides = 5, settle = 0 }
    T.equal(r.status, "ok", tostring(r.reason))
    errs[i] = r.energy_error
  end
  -- Fourth order: 16 times smaller at half the step; at least 8.
  T.less(8 * errs[2], errs[1], string.format("%.3g at 0.2 ms, %.3g at 0.1 ms", errs[1], errs[2]))
end)

T.test("the check can fire: a bound below the integration error stops a stored gait", function()
  local r = gait.animal("horse_small"):trot{ energy_tolerance = 1e-12 }
  T.equal(r.status, "diverged")
  T.truthy(r.reason:find("energy not conserved", 1, true), r.reason)
  local off = gait.animal("horse_small"):trot{ strides = 3, settle = 0, energy_tolerance = 0 }
  T.equal(off.status, "ok", "energy_tolerance = 0 measures without stopping")
  T.less(0, off.energy_error)
end)

T.test("at a small step the balance closes far below the bound", function()
  -- At 25 us (omega dt about 0.03 on the goat's ground) RK4's error in E
  -- and in W is tiny; a force missing from W would leave its whole work.
  local r = gait.animal("goat"):trot{ strides = 3, settle = 0, dt = 2.5e-5 }
  T.equal(r.status, "ok", tostring(r.reason))
  T.less(r.energy_error, 1e-6)
end)
