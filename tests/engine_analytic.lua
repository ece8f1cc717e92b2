-- The engine against cases with answers in closed form: a pendulum, a
-- spring-mass bounce, a box at rest on the ground, a box sliding to a stop.
local T = require "gait.test"

local g = 9.81

-- Time of the k-th upward zero crossing of series y(t), linearly interpolated.
local function upward_crossings(t, y)
  local out = {}
  for i = 2, #t do
    if y[i - 1] < 0 and y[i] >= 0 then
      local s = -y[i - 1] / (y[i] - y[i - 1])
      out[#out + 1] = t[i - 1] + s * (t[i] - t[i - 1])
    end
  end
  return out
end

T.test("pendulum: small-amplitude period is 2 pi sqrt(I_pivot / (m g d))", function()
  -- A rod of 0.5 m, 2 kg, pinned at one end: I_pivot = m l^2 / 3, d = l / 2.
  local mass, l = 2, 0.5
  local ic = mass * l * l / 12
  local m = gait.model{ gravity = g, bodies = {
    { name = "rod", joint = "pin", at = {0, 0}, mass = mass, inertia = ic, com = {0, -l / 2} } } }
  local s = m:state()
  s.q[1] = 1e-3
  local r = m:simulate{ state = s, duration = 10, dt = 1e-3, sample = 1e-3 }
  T.equal(r.status, "ok")
  local tr = r:trace()
  local x = upward_crossings(tr.t, tr.q[1])
  T.less(5, #x)
  local period = (x[#x] - x[1]) / (#x - 1)
  local ipivot = ic + mass * (l / 2) ^ 2
  local expected = 2 * math.pi * math.sqrt(ipivot / (mass * g * l / 2))
  T.rel(period, expected, 1e-3)
end)

-- A mass on a vertical slide with a leg spring and a light foot below it,
-- dropped from `h` onto undamped ground.
local function hopper(k_leg, k_ground, mass, foot_mass, h, gravity)
  return gait.model{
    gravity = gravity or g,
    ground = { stiffness = k_ground, damping = 0 },
    bodies = {
      { name = "body", joint = "slide", axis = {0, 1}, at = {0, h}, mass = mass, inertia = 1 },
      { name = "foot", parent = "body", joint = "slide", axis = {0, -1}, at = {0, 0},
        mass = foot_mass, inertia = 1e-6, spring = { stiffness = k_leg } },
    },
    feet = { { body = "foot", at = {0, 0} } },
  }
end

local function contact_time(m, dt, state)
  local r = m:simulate{ state = state, duration = 0.3, dt = dt, sample = 0.01 }
  T.equal(r.status, "ok")
  local c = r.contacts[1]
  T.equal(c.touchdowns, 1, "one bounce")
  T.truthy(c.liftoff, "the foot left the ground")
  return c.liftoff - c.touchdown
end

local mass, k_leg, k_ground = 1, 2000, 2000
local k_series = k_leg * k_ground / (k_leg + k_ground)
local omega = math.sqrt(k_series / mass)

T.test("bounce: contact time is pi sqrt(m / k_series) on undamped ground (no gravity)", function()
  local m = hopper(k_leg, k_ground, mass, 1e-4, 0.05, 0)
  local s = m:state()
  s.qd[1] = -1.0
  T.rel(contact_time(m, 1e-5, s), math.pi / omega, 1e-2)
end)

T.test("bounce: with gravity the contact lasts (pi + 2 atan(g / (omega v))) / omega", function()
  -- Stance is a half-oscillation about the loaded equilibrium m g / k below
  -- the touchdown point, entered at the landing speed v = sqrt(2 g h).
  local h = 0.05
  local v = math.sqrt(2 * g * h)
  local tc = contact_time(hopper(k_leg, k_ground, mass, 1e-4, h), 1e-5)
  T.rel(tc, (math.pi + 2 * math.atan(g / (omega * v))) / omega, 1e-2)
end)

T.test("bounce: located events make the contact time independent of the step", function()
  local m = hopper(k_leg, k_ground, mass, 1e-3, 0.05)
  local coarse, fine = contact_time(m, 1e-4), contact_time(m, 2.5e-5)
  -- Events are located to 1e-9 of a step, so what is left is RK4's O(h^4)
  -- error; events taken at whole steps would be off by up to h / t_c = 1e-3.
  T.rel(coarse, fine, 2e-5)
end)

-- A box on a free joint with two feet at its bottom corners.
local function box(opts)
  local w, h, mass = 0.4, 0.2, opts.mass or 10
  return gait.model{
    gravity = g,
    ground = { stiffness = opts.k, damping = opts.c, friction = opts.friction },
    bodies = { { name = "box", joint = "free", at = {0, opts.y or h / 2}, mass = mass,
                 inertia = mass * (w * w + h * h) / 12 } },
    feet = { { body = "box", at = {-w / 2, -h / 2} }, { body = "box", at = {w / 2, -h / 2} } },
  }, h, mass
end

T.test("box at rest settles to the static penetration m g / (2 k) per foot", function()
  local k = 2e5
  local m, h, mass = box{ k = k, c = 2 * math.sqrt(k * 10) }
  local r = m:simulate{ duration = 2, dt = 2e-4 }
  T.equal(r.status, "ok")
  local y = r.state.q[2] - h / 2   -- the bottom face; negative is into the ground
  T.rel(-y, mass * g / (2 * k), 1e-2)
  T.near(r.state.q[3], 0, 1e-9, "no tilt")
end)

T.test("box sliding with Coulomb friction stops after v0^2 / (2 mu g)", function()
  local k, mu, v0 = 2e5, 0.5, 2.0
  local mass = 10
  local m, h = box{ k = k, c = 2 * math.sqrt(k * mass), friction = mu, mass = mass }
  -- Start at the static penetration so the normal force is m g from the start.
  local s = m:state()
  s.q[2] = h / 2 - mass * g / (2 * k)
  s.qd[1] = v0
  local r = m:simulate{ state = s, duration = 1.5, dt = 1e-4 }
  T.equal(r.status, "ok")
  T.near(r.state.qd[1], 0, 1e-3, "stopped")
  T.rel(r.state.q[1], v0 * v0 / (2 * mu * g), 2e-2)
end)

T.test("free fall: RK4 follows a parabola exactly", function()
  local m = gait.model{ gravity = g, bodies = {
    { name = "b", joint = "free", at = {0, 10}, mass = 3, inertia = 0.2 } } }
  local s = m:state()
  s.qd = {1.5, 2.0, 0.7}
  local r = m:simulate{ state = s, duration = 1.0, dt = 1e-3 }
  T.near(r.state.q[1], 1.5, 1e-12)
  T.near(r.state.q[2], 10 + 2.0 - 0.5 * g, 1e-12)
  T.near(r.state.q[3], 0.7, 1e-12)
end)
