-- The ground's contact laws against closed forms, and a contact faster than
-- the step carried by shorter steps rather than left to blow up.
local T = require "gait.test"

-- A point mass on a vertical slide with its foot at its origin, dropped at
-- speed v onto the ground from just above it, without gravity.
local function drop(ground, mass)
  return gait.model{
    gravity = 0, ground = ground,
    bodies = { { name = "mass", joint = "slide", axis = {0, 1}, at = {0, 0.001}, mass = mass, inertia = 1 } },
    feet = { { body = "mass", at = {0, 0} } },
  }
end

local function bounce(m, v, dt, duration, sample)
  local s = m:state()
  s.qd[1] = -v
  local r = m:simulate{ state = s, duration = duration, dt = dt, sample = sample }
  T.equal(r.status, "ok", r.reason)
  T.equal(r.contacts[1].touchdowns, 1, "one contact")
  T.truthy(r.contacts[1].liftoff, "the mass left the ground")
  return r
end

-- Bisection of f on [lo, hi], f(lo) and f(hi) of opposite signs.
local function bisect(f, lo, hi)
  local flo = f(lo)
  for _ = 1, 200 do
    local mid = 0.5 * (lo + hi)
    local fm = f(mid)
    if (fm < 0) == (flo < 0) then lo, flo = mid, fm else hi = mid end
  end
  return 0.5 * (lo + hi)
end

T.test("hunt-crossley: restitution and deepest penetration of a point mass in closed form", function()
  -- m p'' = -k p (1 + a p'), a = 3/2 c, p the penetration.  With w = a p',
  -- m / a^2 (w - ln(1 + w)) + k p^2 / 2 is conserved: the mass leaves
  -- (p = 0) at the w_out < 0 with w_out - ln(1 + w_out) = w_in - ln(1 + w_in),
  -- and turns (w = 0) at p_max^2 = 2 m (w_in - ln(1 + w_in)) / (k a^2).
  local k, c, mass, v = 1e4, 0.5, 1.0, 1.0
  local a = 1.5 * c
  local win = a * v
  local E = win - math.log(1 + win)
  local wout = bisect(function(w) return w - math.log(1 + w) - E end, -1 + 1e-15, -1e-12)
  local e = -wout / win
  local pmax = math.sqrt(2 * mass * E / (k * a * a))
  T.less(0.5, e); T.less(e, 0.8)   -- a bounce that loses about half its energy
  local m = drop({ stiffness = k, damping = 0, stiffness_x = k, model = "hunt-crossley", dissipation = c }, mass)
  local r = bounce(m, v, 1e-5, 0.05, 1e-5)
  T.rel(r.state.qd[1] / v, e, 1e-6, "coefficient of restitution")
  local lowest = math.huge
  for _, y in ipairs(r:trace().q[1]) do lowest = math.min(lowest, y) end
  T.rel(-(lowest + 0.001), pmax, 1e-4, "deepest penetration (sampled every 1e-5 s; the foot starts 1 mm up)")
end)

T.test("a ground damper faster than the step: the step is shortened, the bounce step-size independent", function()
  -- c / m = 500 /s at dt = 0.01 s is 5, beyond RK4's stability (2.8 on the
  -- real axis): taken whole, these steps would blow up.
  local m = drop({ stiffness = 1e4, damping = 500 }, 1.0)
  local coarse = bounce(m, 1.0, 0.01, 0.2)
  local fine = bounce(m, 1.0, 1e-5, 0.2)
  T.rel(coarse.state.qd[1], fine.state.qd[1], 1e-3, "rebound speed at dt 0.01 s against 1e-5 s")
  T.less(0.2 / 0.01, coarse.steps, "more steps than the step size gives alone")
end)

T.test("an absurd ground damper: steps no shorter than dt / 1000, and the run ends", function()
  -- c / m dt = 1e296: the bound would ask for steps too short to move time
  -- on; held at dt / 1000 the run goes on and blows up, and says so.
  local m = drop({ stiffness = 1e4, damping = 1e300 }, 1.0)
  local s = m:state()
  s.qd[1] = -1
  local r = m:simulate{ state = s, duration = 0.01, dt = 1e-4 }
  T.equal(r.status, "diverged")
  T.less(r.steps, 0.01 / 1e-4 * 1000 + 100, "no step shorter than dt / 1000")
end)

T.test("ground.model: an unknown law is refused by name", function()
  T.errors(function() drop({ stiffness = 1e4, damping = 0, model = "hertz" }, 1.0) end, "ground.*model.*hunt%-crossley")
  T.errors(function()
    drop({ stiffness = 1e4, damping = 0, model = "hunt-crossley", dissipation = -1 }, 1.0)
  end, "dissipation")
end)
