-- The paper's measures on constructed strides whose answers are worked out
-- by hand here, and the stride recorder against a run's own trace.
local T = require "gait.test"
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"

local L0, M, g = 1.0, 100, 9.81

-- Strides of period Tst with each leg landing at its phase and standing tc.
local function strides(n, Tst, u, phases, tc, extra)
  extra = extra or {}
  local out = {}
  for i = 1, n do
    local t0 = (i - 1) * Tst
    local legs = {}
    for l = 1, 4 do
      local td = t0 + phases[l] * Tst
      legs[l] = {
        touchdown = td, liftoff = td + (type(tc) == "table" and tc[l] or tc),
        peak_force = extra.leg_force or 1000, dy = extra.dy or 0.05,
        angle_touchdown = extra.angle or 0.3, excursion = extra.excursion or 0.6,
        length_touchdown = extra.length or L0, retracting = extra.retracting ~= false,
      }
    end
    out[i] = { t0 = t0, t1 = t0 + Tst, speed = u, height = 1.1, pitch = 0.01,
               peak_force = extra.force or 2000, aerial_time = extra.aerial or 0.05, legs = legs }
  end
  return out
end

T.test("trot measures: k_leg, k_vert, theta, COT, duty factor and frequency by hand", function()
  local u, tc, Tst = 2.0, 0.2, 0.5
  local s = strides(6, Tst, u, { 0, 0.5, 0.5, 0 }, tc)
  local m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M, gravity = g })
  local theta = math.asin(u * tc / (2 * L0))            -- 0.2013579 rad
  local dl = 0.05 + L0 * (1 - math.cos(theta))          -- 0.0702 m
  T.rel(m.speed, u, 1e-12)
  T.rel(m.contact_time, tc, 1e-12)
  T.rel(m.touchdown_angle, theta, 1e-12)
  T.rel(m.dl, dl, 1e-12)
  T.rel(m.k_leg, 2000 / dl, 1e-12)
  T.rel(m.k_vert, 2000 / 0.05, 1e-12)
  T.rel(m.cot, 1.8 / (u * tc), 1e-12)
  T.rel(m.stride_frequency, 1 / Tst, 1e-12)
  for l = 1, 4 do T.rel(m.duty_factor[l], tc / Tst, 1e-12) end
  T.rel(m.validity.pair_phase, 0.5, 1e-9)
  T.truthy(m.valid)
  T.truthy(m.periodic, "constant series are periodic")
  T.equal(m.hind_excursion, nil, "gallop measures are nil in the trot")
end)

T.test("trot validity: pairs out of phase, short legs or touchdowns outside retraction are invalid", function()
  local s = strides(4, 0.5, 2, { 0, 0.3, 0.3, 0 }, 0.2)
  local m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M })
  T.rel(m.validity.pair_phase, 0.3, 1e-9)
  T.equal(m.valid, false)
  m = gait.measure(strides(4, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2, { length = 0.97 }),
    { gait = "trot", leg_length = L0, mass = M })
  T.equal(m.validity.full_length, false)
  T.near(m.validity.length_error, 0.03, 1e-12, "3 % short: the shortfall a search grades")
  T.equal(m.valid, false)
  m = gait.measure(strides(4, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2, { length = 0.985 }),
    { gait = "trot", leg_length = L0, mass = M })
  T.equal(m.validity.full_length, true, "1.5 % short is within the 2 % tolerance")
  T.near(m.validity.length_error, 0.015, 1e-12)
  m = gait.measure(strides(4, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2, { retracting = false }),
    { gait = "trot", leg_length = L0, mass = M })
  T.equal(m.validity.touchdowns_retracting, false)
  T.equal(m.valid, false)
end)

T.test("gallop measures: excursion, fore duty factor, force per weight, footfalls by hand", function()
  local Tst = 0.4
  local tc = { 0.12, 0.12, 0.15, 0.15 }
  local s = strides(5, Tst, 5.0, { 0.02, 0.28, 0.37, 0.66 }, tc, { excursion = 0.9, leg_force = 1.5 * M * g })
  local m = gait.measure(s, { gait = "gallop", leg_length = L0, mass = M, gravity = g })
  T.rel(m.stride_frequency, 2.5, 1e-12)
  T.rel(m.hind_excursion, 0.9, 1e-12)
  T.rel(m.fore_duty_factor, 0.15 / Tst, 1e-12)
  T.rel(m.force_per_weight, 1.5, 1e-12)
  T.rel(m.contact_time, (0.12 + 0.12 + 0.15 + 0.15) / 4, 1e-12)
  T.rel(m.cot, 1.8 / (5.0 * m.contact_time), 1e-12)
  T.same(m.footfall_order, { 1, 2, 3, 4 })
  T.truthy(m.validity.distinct_footfalls)
  T.truthy(m.valid)
  T.equal(m.k_leg, nil, "trot measures are nil in the gallop")
  T.truthy(m.validity.gallop_order)
  -- Hind, fore, hind, fore (a lateral sequence) is no gallop.
  m = gait.measure(strides(5, Tst, 5.0, { 0.0, 0.30, 0.23, 0.52 }, tc), { gait = "gallop", leg_length = L0, mass = M })
  T.truthy(m.validity.distinct_footfalls)
  T.equal(m.validity.gallop_order, false)
  T.equal(m.valid, false)
  -- Two footfalls 1 % of a stride apart are not distinct.
  m = gait.measure(strides(5, Tst, 5.0, { 0.02, 0.03, 0.37, 0.66 }, tc), { gait = "gallop", leg_length = L0, mass = M })
  T.equal(m.validity.distinct_footfalls, false)
  -- Distinct on average but not in every stride: in stride 3 the first fore
  -- lands with the second hind (mean phases 0.02, 0.28, 0.35, 0.66).
  s = strides(5, Tst, 5.0, { 0.02, 0.28, 0.37, 0.66 }, tc)
  s[3].legs[3].touchdown = s[3].t0 + 0.28 * Tst
  m = gait.measure(s, { gait = "gallop", leg_length = L0, mass = M })
  T.truthy(m.validity.gallop_order, "the mean order is still H1 H2 F1 F2")
  T.equal(m.validity.distinct_footfalls, false)
  T.equal(m.valid, false)
end)

T.test("clearance: a swing foot through the ground, or a leg landing inside it, is no valid gait", function()
  local Tst, tc = 0.4, { 0.12, 0.12, 0.15, 0.15 }
  local ok = strides(5, Tst, 5.0, { 0.02, 0.28, 0.37, 0.66 }, tc)
  local m = gait.measure(ok, { gait = "gallop", leg_length = L0, mass = M })
  T.truthy(m.validity.clearance)
  T.equal(m.validity.swing_depth, 0)
  -- 0.3 % of L0 deeper than at lift-off, once: over the 0.2 % bound.
  local s = strides(5, Tst, 5.0, { 0.02, 0.28, 0.37, 0.66 }, tc)
  s[4].legs[3].swing_depth = 0.003 * L0
  m = gait.measure(s, { gait = "gallop", leg_length = L0, mass = M })
  T.equal(m.validity.clearance, false)
  T.rel(m.validity.swing_depth, 0.003 * L0, 1e-12)
  T.equal(m.valid, false)
  -- 0.1 % is within it.
  s[4].legs[3].swing_depth = 0.001 * L0
  T.truthy(gait.measure(s, { gait = "gallop", leg_length = L0, mass = M }).validity.clearance)
  -- A trot leg that lands 1 % of L0 deep.
  s = strides(6, 0.5, 2.0, { 0, 0.5, 0.5, 0 }, 0.2)
  s[2].legs[1].touchdown_depth = 0.01 * L0
  m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M })
  T.equal(m.validity.clearance, false)
  T.rel(m.validity.touchdown_depth, 0.01 * L0, 1e-12)
  T.equal(m.valid, false)
end)

T.test("clearance: the recorded swing depth is the trace's", function()
  -- The large horse of 2026-12-20 (tests/data/stored_1220) with its legs
  -- lengthened half way through the swing and its retraction held back by
  -- 0.1 sqrt(L0/g): the forelegs wait ahead of the shoulders as the body
  -- falls and sink through the ground before they may land.
  local a = gait.animal(here .. "/data/stored_1220/horse_large.lua")
  a.trot.lengthen, a.trot.lengthen_at = "swing", 0.5
  a.trot.delay = a.trot.delay + 0.1 * math.sqrt(a.leg_length / 9.81)
  local r = gait.run(a, "trot", { strides = 4, settle = 0, trace = true })
  T.equal(r.status, "ok", r.reason)
  local tr = r:trace()
  local m = a:model()
  local st = m:state()
  -- Per leg: foot height at each lift-off, and the deepest below it before
  -- the next touchdown, from the trace's states (a swing still going at
  -- the end has no record yet).
  local deepest = { 0, 0, 0, 0 }
  local lifted, lo, this = {}, {}, { 0, 0, 0, 0 }
  for i = 1, #tr.t do
    local q = {}
    for j = 1, #tr.q do q[j] = tr.q[j][i] end
    st.q = q
    local feet = m:feet(st)
    for l = 1, 4 do
      local y, ph = feet[l].y, tr.phase[l][i]
      if ph ~= 0 and tr.force_y[l][i] == 0 then
        if not lifted[l] then lifted[l], lo[l], this[l] = true, math.max(0, -y), 0 end
        this[l] = math.max(this[l], -y - lo[l])
      elseif lifted[l] then
        lifted[l] = false
        deepest[l] = math.max(deepest[l], this[l])
      end
    end
  end
  local rec = { 0, 0, 0, 0 }
  for _, s in ipairs(r.strides) do
    for l = 1, 4 do rec[l] = math.max(rec[l], s.legs[l].swing_depth) end
  end
  T.truthy(rec[3] > 0.01 * a.leg_length, "the foreleg goes through the ground: " .. rec[3] / a.leg_length .. " L0")
  for l = 1, 4 do T.near(rec[l], deepest[l], 1e-3 * a.leg_length, "leg " .. l) end
  T.equal(r.validity.clearance, false)
end)

T.test("periodicity: a drifting speed over the strides is not periodic", function()
  local s = strides(20, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2)
  for i, st in ipairs(s) do st.speed = 2 + 0.01 * i + 0.001 * math.sin(i) end
  local m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M })
  T.equal(m.periodic, false)
  T.less(m.p_values.speed, 0.05)
end)

-- The recorder against the trace of the same run: stance drop, contact
-- time and peak force of the hind left leg, recomputed from the samples.
T.test("stride records agree with the run's own trace", function()
  local a = gait.animal "horse_small"
  local r = a:trot{ strides = 3, settle = 2, trace = true }
  T.equal(r.status, "ok")
  local tr = r:trace()
  local st = r.strides[4]
  local leg = st.legs[1]
  T.truthy(leg.landed and leg.liftoff, "hind left stood in stride 4")
  local slide
  for i, n in ipairs(tr.names) do if n == "hind_left_lower.slide" then slide = tr.q[i] end end
  local y_td, y_min, f_max, axial_max, first, last = nil, math.huge, 0, 0, nil, nil
  for i = 1, tr.n do
    local t = tr.t[i]
    if t >= leg.touchdown and t <= leg.liftoff then
      y_td = y_td or tr.com_y[i]
      y_min = math.min(y_min, tr.com_y[i])
      f_max = math.max(f_max, tr.force_y[1][i])
      axial_max = math.max(axial_max, -a.hind.stiffness * slide[i])
      first = first or t
      last = t
    end
  end
  local dt = r.dt
  T.near(leg.contact_time, last - first, 2 * dt)
  -- One step of motion at most separates an event from the sample after
  -- it: the centre of mass moves at most its largest change per sample.
  local step = 0
  for i = 2, tr.n do step = math.max(step, math.abs(tr.com_y[i] - tr.com_y[i - 1])) end
  T.near(leg.dy, y_td - y_min, 2 * step)
  T.rel(leg.peak_force_ground, f_max, 1e-9)
  -- The body-support force is the leg spring's (no slide damper) along the
  -- hip-to-foot line, whose angle from the vertical stays within the
  -- touchdown angle plus the stance's excursion.
  local tilt = math.abs(leg.angle_touchdown) + leg.excursion
  T.less(leg.peak_force, axial_max * (1 + 1e-9))
  T.less(axial_max * math.cos(tilt), leg.peak_force)
  T.less(0, leg.dy)
end)

-- How fast the legs telescope: the recorder's per-stride maximum against
-- the trace's slide rates (a sample at every step's end, where the
-- recorder looks too), and the measure in units of sqrt(g L0).
T.test("slide rate: the strides' fastest telescoping is the trace's, the measure in sqrt(g L0)", function()
  local a = gait.animal "goat"
  local r = a:gallop{ strides = 3, settle = 1, trace = true }
  T.equal(r.status, "ok", r.reason)
  local tr = r:trace()
  local slides = {}
  for i, n in ipairs(tr.names) do if n:match("_lower%.slide$") then slides[#slides + 1] = tr.qd[i] end end
  T.equal(#slides, 4, "four telescoping joints")
  local fastest = 0
  for k = 2, #r.strides - 1 do
    local s, peak = r.strides[k], 0
    for i = 1, tr.n do
      if tr.t[i] > s.t0 and tr.t[i] <= s.t1 then
        for _, qd in ipairs(slides) do peak = math.max(peak, math.abs(qd[i])) end
      end
    end
    T.less(0, peak, "the legs move in stride " .. k)
    T.rel(s.slide_rate, peak, 1e-12, "stride " .. k)
  end
  for _, s in ipairs(r.strides) do fastest = math.max(fastest, s.slide_rate) end
  local measured = 0
  for k = #r.strides - r.measured + 1, #r.strides do measured = math.max(measured, r.strides[k].slide_rate) end
  T.rel(r.slide_rate_max, measured / math.sqrt(9.81 * a.leg_length), 1e-12)
  T.less(r.slide_rate_max * math.sqrt(9.81 * a.leg_length), fastest * (1 + 1e-12))
end)

T.test("body support: a touchdown spike in the ground force moves the raw peak, not F, k_leg or k_vert", function()
  -- The legs carry 2000 N at mid-stance; at touchdown the ground damper
  -- stops the foot with a 3000 N spike the legs never feel.
  local u, tc, Tst = 2.0, 0.2, 0.5
  local s = strides(6, Tst, u, { 0, 0.5, 0.5, 0 }, tc)
  for _, st in ipairs(s) do
    st.peak_force_ground = 3000
    for l = 1, 4 do st.legs[l].peak_force_ground = 3000 end
  end
  local m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M, gravity = g })
  local dl = 0.05 + L0 * (1 - math.cos(math.asin(u * tc / (2 * L0))))
  T.rel(m.peak_force, 2000, 1e-12)
  T.rel(m.peak_force_ground, 3000, 1e-12)
  T.rel(m.k_leg, 2000 / dl, 1e-12)
  T.rel(m.k_leg_ground, 3000 / dl, 1e-12)
  T.rel(m.k_vert, 2000 / 0.05, 1e-12)
  T.rel(m.k_vert_ground, 3000 / 0.05, 1e-12)
  local gm = gait.measure(s, { gait = "gallop", leg_length = L0, mass = M, gravity = g })
  T.rel(gm.force_per_weight, 1000 / (M * g), 1e-12)
  T.rel(gm.force_per_weight_ground, 3000 / (M * g), 1e-12)
end)

T.test("landing: a leg at 0.99 L0 while lengthening fails the landing check, not today's validity", function()
  local rate_unit = math.sqrt(g * L0)
  local s = strides(4, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2)
  s[3].legs[3].length_touchdown = 0.99 * L0
  s[3].legs[3].length_rate_touchdown = 0.05 * rate_unit
  local m = gait.measure(s, { gait = "trot", leg_length = L0, mass = M, gravity = g })
  T.equal(m.valid, true, "1 % short is within the 2 % of full_length")
  T.equal(m.validity.landing, false)
  T.near(m.validity.length_error, 0.01, 1e-12)
  T.rel(m.validity.length_rate_max, 0.05, 1e-12, "rate in units of sqrt(g L0)")
  T.equal(m.valid_strict, false)
  -- Each condition alone: 0.996 L0 and still is a landing; 0.99 L0 still is
  -- not; full length while lengthening at 0.02 sqrt(g L0) is not.
  local function landing(len, rate)
    local t = strides(4, 0.5, 2, { 0, 0.5, 0.5, 0 }, 0.2)
    t[2].legs[1].length_touchdown = len * L0
    t[2].legs[1].length_rate_touchdown = rate * rate_unit
    return gait.measure(t, { gait = "trot", leg_length = L0, mass = M, gravity = g }).validity.landing
  end
  T.equal(landing(0.996, 0.005), true)
  T.equal(landing(0.99, 0), false)
  T.equal(landing(1, 0.02), false)
  T.equal(landing(1, -0.5), true, "a shortening leg lands")
end)

-- Gallop strides of period 0.4 s: first hind at 0, the others at their
-- phases, each standing tc, with flight `air` of each stride.
local function gallop(phases, tc, air)
  return strides(5, 0.4, 5.0, phases, tc, { aerial = air * 0.4 })
end
local function classify(s) return gait.measure(s, { gait = "gallop", leg_length = L0, mass = M, gravity = g }).validity.gallop end

T.test("gallop classifier: a transverse gallop (Hildebrand 1977) with flight passes, each quantity as worked out", function()
  local c = classify(gallop({ 0, 0.1, 0.35, 0.45 }, 0.12, 0.2))
  T.equal(c.gallop, true)
  T.rel(c.duty_max, 0.3, 1e-12)
  T.rel(c.flight_min, 0.2, 1e-12)
  T.rel(c.gap_min, 0.25, 1e-12, "second hind to first fore 0.25, second fore to next first hind 0.55")
  T.rel(c.lag_min, 0.1, 1e-12)
end)

T.test("gallop classifier: a stride without flight is no gallop", function()
  local s = gallop({ 0, 0.1, 0.35, 0.45 }, 0.12, 0.2)
  s[3].aerial_time = 0
  local c = classify(s)
  T.equal(c.flight, false)
  T.equal(c.flight_min, 0)
  T.equal(c.gallop, false)
  T.equal(c.running and c.order and c.gaps and c.lags, true, "the other conditions hold")
end)

T.test("gallop classifier: footfall gaps of 4 % fail, of 6 % pass", function()
  -- Second hind at 0.1 and first fore at 0.14: a gap of 4 %; at 0.16, 6 %.
  local c4 = classify(gallop({ 0, 0.1, 0.14, 0.45 }, 0.12, 0.2))
  T.near(c4.gap_min, 0.04, 1e-12)
  T.equal(c4.gaps, false)
  T.equal(c4.gallop, false)
  local c6 = classify(gallop({ 0, 0.1, 0.16, 0.45 }, 0.12, 0.2))
  T.near(c6.gap_min, 0.06, 1e-12)
  T.equal(c6.gallop, true)
  -- The gap from the second fore to the next first hind: 1 - 0.96 = 4 %.
  local c4b = classify(gallop({ 0, 0.1, 0.35, 0.96 }, 0.03, 0.2))
  T.near(c4b.gap_min, 0.04, 1e-12)
  T.equal(c4b.gaps, false)
end)

T.test("gallop classifier: a pair landing together, a half duty factor and a wrong order fail", function()
  local bound = classify(gallop({ 0, 0.005, 0.35, 0.45 }, 0.12, 0.2))
  T.equal(bound.lags, false, "hind feet 0.5 % apart: a bound")
  T.equal(bound.gallop, false)
  local slow = classify(gallop({ 0, 0.1, 0.35, 0.45 }, 0.2, 0.2))
  T.equal(slow.running, false, "duty factor 0.5 is not below one half")
  local rotary = classify(gallop({ 0, 0.1, 0.45, 0.35 }, 0.12, 0.2))
  T.equal(rotary.order, false, "fore feet in the other order: the rotary sequence, not the first hind, second hind, first fore, second fore asked for")
  T.equal(rotary.gallop, false)
end)

T.test("gallop classifier: a stance still going when the strides end leaves the footfalls judged", function()
  local s = gallop({ 0, 0.1, 0.35, 0.45 }, 0.12, 0.2)
  s[5].legs[4].liftoff = nil
  local c = classify(s)
  T.equal(c.gallop, true)
  T.rel(c.duty_max, 0.3, 1e-12)
end)

T.test("body support: a foot landing short and lengthening onto the ground damper", function()
  -- A trot whose foreleg lands 2 % short, still lengthening: the ground's
  -- damper stops the light foot with a spike.  Halving and doubling the
  -- damping moves that spike, and the raw k_leg with it, but not the
  -- force the legs carry.
  local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
  local k, kg = {}, {}
  for _, f in ipairs{ 0.5, 1, 2 } do
    -- The large dog of 2026-12-20, whose springs that trot ran on.
    local a = gait.animal(here .. "/data/stored_1220/dog_large.lua")
    a.trot = dofile(here .. "/data/short_landing_trot.lua")
    a.ground.damping = a.ground.damping * f
    local r = gait.run(a, "trot", { strides = 10 })
    T.equal(r.status, "ok", r.reason)
    T.equal(r.validity.landing, false, "it lands short and lengthening")
    T.less(r.peak_force, r.peak_force_ground * (1 + 1e-9), "the legs carry no more than the ground gives")
    k[f], kg[f] = r.k_leg, r.k_leg_ground
  end
  T.rel(k[0.5], k[1], 0.02, "body-support k_leg, damping x0.5")
  T.rel(k[2], k[1], 0.02, "body-support k_leg, damping x2")
  T.less(1.5, kg[2] / kg[1], "the ground-force k_leg follows the damper up")
  T.less(kg[0.5] / kg[1], 0.8, "and down")
end)

T.test("gait.classify_gallop: the flight threshold is the rule's to set", function()
  -- Flight of 3 % of every stride: a gallop at a 2 % threshold, not at 5 %
  -- (the default) or 10 %.
  local s = gallop({ 0, 0.1, 0.35, 0.45 }, 0.12, 0.03)
  T.equal(gait.classify_gallop(s, { flight_min = 0.02 }).gallop, true)
  T.equal(gait.classify_gallop(s).gallop, false)
  T.equal(gait.classify_gallop(s, { flight_min = 0.10 }).gallop, false)
  T.rel(gait.classify_gallop(s).flight_min, 0.03, 1e-12)
  T.errors(function() gait.classify_gallop(s, { flight_min = "x" }) end, "flight_min")
end)
