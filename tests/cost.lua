-- Cost of transport by more than one model: the actuators' positive work
-- (cot_work) against integrals and distances worked out by hand, and the
-- measured cost of Taylor, Heglund & Maloiy (1982) from its definition.
local T = require "gait.test"

-- The rule a run applies between step ends, on power samples whose
-- positive work is known in closed form.
T.test("positive work of sampled power: ramps exactly, a sine to the trapezoid's error", function()
  local pw = gait.core._positive_work
  -- One step from -1 W to 3 W over 1 s: the positive triangle, 3^2 / (2 * 4).
  T.rel(pw({ 0, 1 }, { -1, 3 }), 9 / 8, 1e-15)
  T.rel(pw({ 0, 2 }, { 3, -1 }), 2 * 9 / 8, 1e-15)
  T.equal(pw({ 0, 1, 2 }, { -1, -2, 0 }), 0, "no positive power, no work")
  T.rel(pw({ 0, 0.5, 1.5 }, { 2, 2, 4 }), 2 * 0.5 + 3 * 1, 1e-15, "trapezoids of positive power")
  -- P = 5 sin(t) over [0, 4 pi]: two positive lobes of 10 J each; the
  -- negative ones do not count.  The trapezoid's error: h^2/12 of the
  -- integral of |P''| over the lobes, 20 h^2 / 12 ~ 4e-6 here.
  local n, t, p = 6000, {}, {}
  for i = 0, n do
    t[i + 1] = 4 * math.pi * i / n
    p[i + 1] = 5 * math.sin(t[i + 1])
  end
  T.near(pw(t, p), 20, 1e-5)
  -- Power against the same rate with the sign of the torque flipped: the
  -- other lobes, the same work.
  for i = 1, #p do p[i] = -p[i] end
  T.near(pw(t, p), 20, 1e-5)
end)

-- Strides of a constructed motion: n strides of period Tst at speed u,
-- each with actuators' positive work W.
local function strides(n, Tst, u, W)
  local out = {}
  for i = 1, n do
    local t0 = (i - 1) * Tst
    local legs = {}
    for l = 1, 4 do
      local td = t0 + ({ 0, 0.5, 0.5, 0 })[l] * Tst
      legs[l] = { touchdown = td, liftoff = td + 0.2, peak_force = 1000, dy = 0.05,
                  angle_touchdown = 0.3, excursion = 0.6, length_touchdown = 1 }
    end
    out[i] = { t0 = t0, t1 = t0 + Tst, x0 = u * t0, x1 = u * (t0 + Tst), speed = u,
               peak_force = 2000, positive_work = type(W) == "table" and W[i] or W, legs = legs }
  end
  return out
end

T.test("cot_work by hand: work / (efficiency M distance), scaled exactly by the efficiency", function()
  local M, u, Tst = 40, 2.5, 0.4
  local W = { 30, 50, 40, 40 }                                 -- J per stride
  local opts = { gait = "trot", leg_length = 1, mass = M }
  local m = gait.measure(strides(4, Tst, u, W), opts)
  local d = 4 * u * Tst                                        -- 4 m
  T.rel(m.cot_work, 160 / (0.25 * M * d), 1e-14)               -- 4 J/(kg m)
  T.rel(m.positive_work, 40, 1e-14, "mean per stride")
  T.rel(m.cot, 1.8 / (u * 0.2), 1e-14, "Kram-Taylor's cot beside it, unchanged")
  opts.efficiency = 0.5
  local half = gait.measure(strides(4, Tst, u, W), opts)
  T.equal(m.cot_work / half.cot_work, 2, "doubling the efficiency halves the cost, exactly")
  T.equal(half.cot, m.cot)
  opts.efficiency = 1
  T.rel(gait.measure(strides(4, Tst, u, W), opts).cot_work, 1, 1e-14, "at efficiency 1: the mechanical cost")
  T.equal(gait.measure(strides(4, Tst, u, 0), opts).cot_work, 0, "a motion without positive work costs nothing")
  for _, bad in ipairs{ 0, -0.25, 1.5 } do
    opts.efficiency = bad
    T.errors(function() gait.measure(strides(4, Tst, u, W), opts) end, "efficiency: expected a fraction in %(0, 1%]")
  end
  opts.efficiency = 0 / 0
  T.errors(function() gait.measure(strides(4, Tst, u, W), opts) end, "efficiency: expected a finite number")
end)

T.test("a run's cot_work: its strides' work over their distance, the efficiency option exact", function()
  local a = gait.animal "horse_small"
  local r = a:trot{ strides = 10, settle = 5 }
  local r2 = a:trot{ strides = 10, settle = 5, efficiency = 0.5 }
  T.equal(r.status, "ok")
  local W, d = 0, 0
  for i = 6, 15 do
    local s = r.strides[i]
    T.truthy(s.positive_work > 0, "an actuated stride does positive work")
    W, d = W + s.positive_work, d + (s.x1 - s.x0)
  end
  T.rel(r.cot_work, W / (0.25 * a.mass * d), 1e-12)
  T.equal(r.cot_work / r2.cot_work, 2, "efficiency 0.5 halves it, exactly")
  T.equal(r2.cot, r.cot, "the Kram-Taylor cost does not depend on it")
  T.equal(r2.speed, r.speed, "nor does the motion")
  T.errors(function() a:trot{ strides = 3, efficiency = 2 } end, "efficiency: expected a fraction in %(0, 1%], got 2")
  T.equal(gait.defaults.efficiency, 0.25)
end)

T.test("a run's cot_work converges with the step (horse trot at 0.4 and 0.2 ms within 1 %)", function()
  local a = gait.animal "horse_small"
  local coarse = a:trot{ strides = 10, settle = 10, dt = 4e-4 }
  local fine = a:trot{ strides = 10, settle = 10, dt = 2e-4 }
  T.rel(coarse.cot_work, fine.cot_work, 0.01)
end)

-- Table 1 of Herr, Huang & McMahon (2002) (doc/design/table1.csv): mass, trot
-- speed, gallop speed.
local TABLE1 = {
  { "chipmunk", 0.115, 1.2, 1.8 }, { "dog_small", 5.09, 1.9, 2.8 }, { "dog_large", 23.9, 2.9, 4.0 },
  { "goat", 25.2, 2.8, 3.2 }, { "horse_small", 134, 2.7, 5.2 }, { "horse_large", 676, 3.9, 5.8 },
}

T.test("Taylor, Heglund & Maloiy (1982) at the six Table 1 masses and speeds", function()
  for _, row in ipairs(TABLE1) do
    local name, M = row[1], row[2]
    local a = gait.animal(name)
    T.equal(a.mass, M, name .. ": the animal file holds Table 1's mass")
    for k, g in ipairs{ "trot", "gallop" } do
      local u = row[2 + k]
      T.equal(a[g].speed, u, name .. " " .. g .. ": Table 1's speed")
      -- Their metabolic rate, 10.7 M^-0.316 u + 6.03 M^-0.303 W/kg, per
      -- unit speed.
      local rate = 10.7 * M ^ -0.316 * u + 6.03 * M ^ -0.303
      T.rel(gait.cot_taylor(M, u), rate / u, 1e-14, name .. " " .. g)
    end
  end
  -- The speed-independent part shrinks with speed: at 1 kg and 1 m/s the
  -- two coefficients add.
  T.rel(gait.cot_taylor(1, 1), 10.7 + 6.03, 1e-15)
  T.rel(gait.cot_taylor(1, 1e9), 10.7, 1e-8)
end)

T.test("gait.cot_taylor refuses what is not a positive mass and speed, naming it", function()
  T.errors(function() gait.cot_taylor(0, 2) end, "gait.cot_taylor: mass: expected a positive mass in kg, got 0")
  T.errors(function() gait.cot_taylor(-1, 2) end, "mass: expected a positive mass in kg, got %-1")
  T.errors(function() gait.cot_taylor(1 / 0, 2) end, "mass: expected a positive mass in kg, got inf")
  T.errors(function() gait.cot_taylor(10, 0) end, "speed: expected a positive speed in m/s, got 0")
  T.errors(function() gait.cot_taylor(10, 0 / 0) end, "speed: expected a positive speed in m/s")
  T.errors(function() gait.cot_taylor("10", 2) end, "gait.cot_taylor: mass: expected a mass in kg, got string")
  T.errors(function() gait.cot_taylor(10) end, "speed: expected a speed in m/s, got")
end)
