-- The articulated-body pass carries inertias up the tree scaled by a product
-- of pivots (src/engine/dynamics.c, aba): long chains of very light or very heavy
-- bodies drive that product past the double range unless it is set back,
-- and branched trees bring children to one scale.  Forward then inverse
-- dynamics must return the torques whatever the sizes.
local T = require "gait.test"

-- A chain of n rods of mass mr and length l on pins, hanging from a pivot,
-- with a side chain of `side` rods branching off every `every`-th rod.
local function tree(n, mr, l, side, every)
  local bodies = {}
  local function rod(name, parent)
    bodies[#bodies + 1] = { name = name, parent = parent, joint = "pin",
      at = parent and { 0, -l } or { 0, 0 }, mass = mr, inertia = mr * l * l / 12,
      com = { 0, -l / 2 } }
  end
  for i = 1, n do
    rod("r" .. i, i > 1 and ("r" .. (i - 1)) or nil)
    if side > 0 and i % every == 0 then
      for j = 1, side do rod("s" .. i .. "_" .. j, j > 1 and ("s" .. i .. "_" .. (j - 1)) or ("r" .. i)) end
    end
  end
  return gait.model { gravity = 9.81, bodies = bodies }
end

local function lcg(seed)
  local x = seed
  return function()
    x = (1103515245 * x + 12345) % 2147483648
    return x / 2147483648
  end
end

local function round_trip(m, rand, trials)
  local n = #m:coordinates()
  local worst = 0
  for _ = 1, trials do
    local s = m:state()
    local tau, scale = {}, 0
    for i = 1, n do
      s.q[i] = 2 * rand() - 1
      s.qd[i] = 4 * rand() - 2
      tau[i] = 2 * rand() - 1
    end
    local qdd = m:dynamics(s, tau)
    local back = m:inverse(s, qdd)
    for i = 1, n do
      T.truthy(qdd[i] == qdd[i] and math.abs(qdd[i]) < math.huge, "finite accelerations")
      scale = math.max(scale, math.abs(tau[i]))
    end
    for i = 1, n do worst = math.max(worst, math.abs(back[i] - tau[i]) / scale) end
  end
  return worst
end

-- Masses and inertias times lambda, torques times lambda: the same
-- accelerations (in exact arithmetic; here to round-off).
local function same_under_mass_scale(n, lambda, rand, trials)
  local m1, mk = tree(n, 1, 0.1, 0, 1), tree(n, lambda, 0.1, 0, 1)
  local worst = 0
  for _ = 1, trials do
    local s = m1:state()
    local tau, tauk = {}, {}
    for i = 1, n do
      s.q[i] = 2 * rand() - 1
      s.qd[i] = 4 * rand() - 2
      tau[i] = 2 * rand() - 1
      tauk[i] = lambda * tau[i]
    end
    local a, b = m1:dynamics(s, tau), mk:dynamics(s, tauk)
    local scale = 0
    for i = 1, n do scale = math.max(scale, math.abs(a[i])) end
    for i = 1, n do
      T.truthy(b[i] == b[i] and math.abs(b[i]) < math.huge, "finite accelerations")
      worst = math.max(worst, math.abs(a[i] - b[i]) / scale)
    end
  end
  return worst
end

T.test("120 rods of 1e-30 kg and of 1e30 kg accelerate as rods of 1 kg", function()
  -- each pivot is about 3e-33 (3e27) kg m^2: their product leaves the
  -- double range after about 10 rods
  T.less(same_under_mass_scale(120, 1e-30, lcg(7), 10), 1e-9)
  T.less(same_under_mass_scale(120, 1e30, lcg(8), 10), 1e-9)
end)

T.test("branched trees: a side chain on every 3rd rod, longer and shorter than the rest", function()
  -- side chains of 5 from a chain of 12: at the first branch points the
  -- side chain is the deeper subtree, further down the main one is
  T.less(round_trip(tree(12, 0.5, 0.2, 5, 3), lcg(9), 50), 1e-9)
  T.less(round_trip(tree(40, 1e-3, 1e-3, 2, 4), lcg(10), 20), 1e-9)
end)
