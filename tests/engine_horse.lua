-- The engine on the 676 kg horse tree (13 coordinates): conservation laws,
-- forward against inverse dynamics, the mass matrix, convergence order.
local T = require "gait.test"

-- The horse's tree with leg, back and neck springs, no damping, no ground.
local function horse(gravity)
  local def = gait.quadruped_def(gait.animal "horse_large")
  def.ground = false
  def.gravity = gravity
  for _, b in ipairs(def.bodies) do
    if b.spring then b.spring.damping = 0 end
  end
  return gait.model(def)
end

-- A deterministic generator, so the suites need no global random state.
local function lcg(seed)
  local x = seed
  return function()
    x = (x * 6364136223846793005 + 1442695040888963407) & 0x7fffffffffffffff
    return (x >> 11) / 2.0 ^ 52
  end
end

-- Random joint velocities of a plausible size: rad/s for angles, m/s for slides.
local function random_state(m, rand, opts)
  opts = opts or {}
  local s = m:state()
  local names = m:coordinates()
  for i, n in ipairs(names) do
    local u = 2 * rand() - 1
    if n:find("%.slide$") then
      s.q[i] = (opts.positions and 0.05 * u or 0)
      s.qd[i] = 0.3 * (2 * rand() - 1)
    elseif n:find("%.angle$") then
      if i > 3 and opts.positions then s.q[i] = 0.6 * u end
      s.qd[i] = 2 * (2 * rand() - 1)
    end
  end
  if opts.trunk then
    s.qd[1], s.qd[2], s.qd[3] = 2 * rand() - 1, 2 * rand() - 1, 2 * rand() - 1
  end
  return s
end

-- Largest |E(t) - E(0)| over the run, relative to the energy in internal
-- motion at the start (kinetic + elastic).  Gravity's share of E depends on
-- where height zero is, so dividing by E itself would flatter the drift.
local function energy_drift(r)
  local tr = r:trace()
  local e0 = tr.energy[1]
  local scale = tr.kinetic[1] + tr.elastic[1]
  local worst = 0
  for i = 1, tr.n do worst = math.max(worst, math.abs(tr.energy[i] - e0)) end
  return worst / scale
end

T.test("horse, passive and conservative: RK4 energy drift over 10 s below 1e-7 at 0.1 ms, 1e-5 at 0.4 ms", function()
  local m = horse(9.81)
  local s = random_state(m, lcg(1), { trunk = true })
  local fine = m:simulate{ state = s, duration = 10, dt = 1e-4, sample = 0.01 }
  local coarse = m:simulate{ state = s, duration = 10, dt = 4e-4, sample = 0.01 }
  T.equal(fine.status, "ok")
  T.equal(coarse.status, "ok")
  T.less(energy_drift(fine), 1e-7)
  T.less(energy_drift(coarse), 1e-5)
end)

T.test("horse, passive and conservative: adaptive rk8pd at tolerance 1e-10 drifts below 1e-8", function()
  local m = horse(9.81)
  local s = random_state(m, lcg(2), { trunk = true })
  local r = m:simulate{ state = s, duration = 10, integrator = "adaptive", tolerance = 1e-10, sample = 0.01 }
  T.equal(r.status, "ok")
  T.less(energy_drift(r), 1e-8)
end)

T.test("horse tumbling without gravity: linear and angular momentum conserved to 1e-8", function()
  local m = horse(0)
  local s = random_state(m, lcg(3), { trunk = true, positions = true })
  local r = m:simulate{ state = s, duration = 5, dt = 1e-4, sample = 0.01 }
  T.equal(r.status, "ok")
  local tr = r:trace()
  local p0 = math.sqrt(tr.momentum_x[1] ^ 2 + tr.momentum_y[1] ^ 2)
  local l0 = math.abs(tr.angular_momentum[1])
  T.less(1, p0, "the test needs real momentum")
  T.less(1, l0, "the test needs real angular momentum")
  local dp, dl = 0, 0
  for i = 1, tr.n do
    dp = math.max(dp, math.abs(tr.momentum_x[i] - tr.momentum_x[1]), math.abs(tr.momentum_y[i] - tr.momentum_y[1]))
    dl = math.max(dl, math.abs(tr.angular_momentum[i] - tr.angular_momentum[1]))
  end
  T.less(dp / p0, 1e-8)
  T.less(dl / l0, 1e-8)
end)

-- Cholesky factorisation in plain Lua: fails on a matrix that is not
-- positive definite.
local function cholesky_ok(M)
  local n = #M
  local L = {}
  for i = 1, n do L[i] = {} end
  for j = 1, n do
    local s = M[j][j]
    for k = 1, j - 1 do s = s - L[j][k] ^ 2 end
    if not (s > 0) then return false end
    L[j][j] = math.sqrt(s)
    for i = j + 1, n do
      local t = M[i][j]
      for k = 1, j - 1 do t = t - L[i][k] * L[j][k] end
      L[i][j] = t / L[j][j]
    end
  end
  return true
end

T.test("1000 random states and torques: inverse(forward(tau)) = tau to 1e-9; M symmetric positive definite", function()
  local m = horse(9.81)
  local rand = lcg(4)
  local n = #m:coordinates()
  local worst, worst_sym = 0, 0
  for trial = 1, 1000 do
    local s = random_state(m, rand, { trunk = true, positions = true })
    s.q[3] = 2 * math.pi * rand()
    local tau, scale = {}, 0
    for i = 1, n do
      tau[i] = 2000 * (2 * rand() - 1)
      scale = math.max(scale, math.abs(tau[i]))
    end
    local qdd = m:dynamics(s, tau)
    local back = m:inverse(s, qdd)
    for i = 1, n do worst = math.max(worst, math.abs(back[i] - tau[i]) / scale) end
    if trial % 10 == 0 then
      local M = m:mass_matrix(s)
      local big = 0
      for i = 1, n do for j = 1, n do big = math.max(big, math.abs(M[i][j])) end end
      for i = 1, n do for j = i + 1, n do
        worst_sym = math.max(worst_sym, math.abs(M[i][j] - M[j][i]) / big)
      end end
      T.truthy(cholesky_ok(M), "mass matrix positive definite")
    end
  end
  T.less(worst, 1e-9)
  T.less(worst_sym, 1e-12)
end)

T.test("mass matrix times qdd equals inverse(qdd) - inverse(0) (CRBA against RNEA)", function()
  local m = horse(9.81)
  local rand = lcg(5)
  local n = #m:coordinates()
  for _ = 1, 20 do
    local s = random_state(m, rand, { trunk = true, positions = true })
    local qdd, zero = {}, {}
    for i = 1, n do qdd[i] = 5 * (2 * rand() - 1); zero[i] = 0 end
    local M = m:mass_matrix(s)
    local a, b = m:inverse(s, qdd), m:inverse(s, zero)
    for i = 1, n do
      local mq = 0
      for j = 1, n do mq = mq + M[i][j] * qdd[j] end
      T.near(mq, a[i] - b[i], 1e-9 * (1 + math.abs(mq)))
    end
  end
end)

T.test("RK4 at 0.4 ms agrees with adaptive rk8pd within its O(h^4) error estimate over 2 s", function()
  local m = horse(9.81)
  local s = random_state(m, lcg(6), { trunk = true })
  local function final(opts)
    opts.state, opts.duration = s, 2
    local r = m:simulate(opts)
    T.equal(r.status, "ok")
    return r.state
  end
  local h1 = final{ dt = 4e-4 }
  local h2 = final{ dt = 2e-4 }
  local ref = final{ integrator = "adaptive", tolerance = 1e-12 }
  local function dist(x, y)
    local d = 0
    for i = 1, #x.q do d = math.max(d, math.abs(x.q[i] - y.q[i]), math.abs(x.qd[i] - y.qd[i]) * 1e-2) end
    return d
  end
  local e1, e2, e12 = dist(h1, ref), dist(h2, ref), dist(h1, h2)
  -- For an order-4 method e(h) ~ C h^4: halving h divides the error by 16,
  -- so e(h) = 16/15 |x_h - x_{h/2}| asymptotically.  Allow a factor 2 for
  -- the pre-asymptotic regime, and check the order itself from the ratio.
  T.less(e1, 2 * 16 / 15 * e12)
  T.less(8, e1 / e2, "error ratio on halving the step (16 for order 4)")
  T.less(e1 / e2, 32, "error ratio on halving the step (16 for order 4)")
end)
