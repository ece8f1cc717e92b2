-- gait.quadruped: the 11-body tree built from each animal, checked against
-- statics and geometry computed here by hand and against the engine's own
-- kinematics, centre of mass, mass matrix and energy.
local T = require "gait.test"
local gait = require "gait"

local NAMES = gait.paper_animals
local BODIES = { "rear_trunk", "front_trunk", "head", "hind_left", "hind_left_lower", "hind_right",
                 "hind_right_lower", "fore_left", "fore_left_lower", "fore_right", "fore_right_lower" }
local COORDS = { "rear_trunk.x", "rear_trunk.y", "rear_trunk.angle", "front_trunk.angle", "head.angle",
                 "hind_left.angle", "hind_left_lower.slide", "hind_right.angle", "hind_right_lower.slide",
                 "fore_left.angle", "fore_left_lower.slide", "fore_right.angle", "fore_right_lower.slide" }
local FEET = { "hind_left", "hind_right", "fore_left", "fore_right" }

local function engine()
  if type(gait.model) ~= "function" then T.skip("no engine (gait.model) in this build") end
end

local function dist(a, b) return math.sqrt((a.x - b.x) ^ 2 + (a.y - b.y) ^ 2) end

local function plain(v)
  if type(v) ~= "table" then return v end
  local t = {}
  for k, x in next, v do t[k] = plain(x) end
  return t
end

T.test("11 bodies in order, 4 feet, 13 named coordinates", function()
  for _, n in ipairs(NAMES) do
    local def, L = gait.quadruped_def(gait.animal(n))
    T.equal(#def.bodies, 11, n)
    for i, b in ipairs(def.bodies) do T.equal(b.name, BODIES[i], n) end
    T.equal(#def.feet, 4)
    for f, name in ipairs(FEET) do
      T.equal(def.feet[f].body, name .. "_lower")
      T.equal(L.foot[name], f)
      T.equal(L.legs[f].name, name)
    end
    T.same(L.coordinates, COORDS, n)
    T.equal(L.nq, 13)
    T.equal(L.q.pitch, 3); T.equal(L.q.back, 4); T.equal(L.q.neck, 5)
    T.equal(L.q.fore_right_slide, 13)
  end
end)

T.test("the engine names the same 13 coordinates", function()
  engine()
  for _, n in ipairs(NAMES) do
    local m = gait.quadruped(gait.animal(n))
    T.same(m:coordinates(), COORDS, n)
  end
end)

T.test("total mass equals the animal's mass", function()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local def, L = gait.quadruped_def(a)
    local sum = 0
    for _, b in ipairs(def.bodies) do
      T.less(0, b.mass, n .. " " .. b.name)
      sum = sum + b.mass
    end
    T.rel(sum, a.mass, 1e-12, n)
    T.rel(L.mass.total, a.mass, 1e-12, n)
    -- limbs under 7 % of body mass (Fedak et al. 1982, the paper's premise)
    T.less(2 * (L.mass.fore_leg + L.mass.hind_leg) / a.mass, 0.07, n)
  end
end)

T.test("leg length at the default pose is L0, feet at trunk height - L0", function()
  engine()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local L0 = a.leg_length
    for _, h in ipairs{ L0, 1.3 * L0 } do
      local m, L = gait.quadruped(a, { height = h })
      local s = m:state()
      T.equal(s.q[L.q.y], h)
      local poses, feet = m:poses(s), m:feet(s)
      local hip = poses[L.body.rear_trunk]
      local shoulder = poses[L.body.fore_left]
      T.near(hip.y, h, 1e-12)
      T.near(shoulder.x - hip.x, a.shape.shoulder_hip * L0, 1e-12, n .. " shoulder-hip")
      for f, leg in ipairs(L.legs) do
        local top = leg.pair == "hind" and hip or shoulder
        T.near(dist(feet[f], top), L0, 1e-12, n .. " " .. leg.name .. " length")
        T.near(feet[f].y, h - L0, 1e-12, n .. " " .. leg.name .. " foot height")
        T.near(feet[f].x, top.x, 1e-12, n .. " vertical leg")
      end
    end
  end
end)

T.test("joint conventions: hip angle > 0 puts the foot forward, slide q lengthens the leg", function()
  engine()
  local a = gait.animal "horse_small"
  local m, L = gait.quadruped(a)
  local s = m:state()
  s.q[L.q.hind_left] = 0.3
  s.q[L.q.fore_right_slide] = -0.05
  local feet, poses = m:feet(s), m:poses(s)
  local hip = poses[L.body.rear_trunk]
  T.near(feet[L.foot.hind_left].x - hip.x, a.leg_length * math.sin(0.3), 1e-12)
  T.near(dist(feet[L.foot.fore_right], poses[L.body.fore_right]), a.leg_length - 0.05, 1e-12)
  T.near(feet[L.foot.hind_right].x, hip.x, 1e-12, "the other hind leg did not move")
end)

-- Static weight on the forelimbs, standing on vertical legs under hip and
-- shoulder: share = (x_com - x_hip) / (x_shoulder - x_hip), from the
-- engine's centre of mass; 57-60 % (morphology.md, Lee et al. 2004).
T.test("forelimbs carry 57-60 % of static weight, all six animals", function()
  for _, n in ipairs(NAMES) do
    local _, L = gait.quadruped_def(gait.animal(n))
    T.less(0.57, L.static_fore_share, n)
    T.less(L.static_fore_share, 0.60, n)
  end
  engine()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local m, L = gait.quadruped(a)
    local s = m:state()
    local poses = m:poses(s)
    local cx = m:com(s)
    local share = (cx - poses[L.body.rear_trunk].x) / (poses[L.body.fore_left].x - poses[L.body.rear_trunk].x)
    T.near(share, L.static_fore_share, 1e-12, n)
  end
end)

T.test("the chipmunk's proportions follow control-notes' third experiment", function()
  local a = gait.animal "chipmunk"
  T.equal(a.shape.shoulder_hip, 1.4); T.equal(a.shape.neck, 0.2); T.equal(a.shape.head, 0.7)
  T.equal(a.mass_fraction.head_neck, 0.12); T.equal(a.mass_fraction.front_trunk, 0.48)
  T.equal(a.mass_fraction.rear_trunk, 0.34); T.equal(a.com.front_trunk, 0.78)
  local def, L = gait.quadruped_def(a)
  T.near(def.bodies[L.body.front_trunk].com[1], 0.78 * a.leg_length, 1e-15)
  T.near(L.static_fore_share, 0.571, 0.005, "the notes' 57.1 %")
end)

T.test("moving mass forward raises the forelimb share", function()
  local a = gait.animal "goat"
  local _, L1 = gait.quadruped_def(a)
  a.com = { front_trunk = 0.6 }
  local _, L2 = gait.quadruped_def(a)
  T.less(L1.static_fore_share, L2.static_fore_share)
  -- by exactly the moment moved: d share = m_front d x / (M S)
  local default_x = (a.shape.shoulder_hip - a.shape.back_pin + a.shape.chest) / 2
  T.rel(L2.static_fore_share - L1.static_fore_share,
    a.mass_fraction.front_trunk * (0.6 - default_x) / a.shape.shoulder_hip, 1e-9)
end)

T.test("segment inertia equals the shape formula computed by hand", function()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local def, L = gait.quadruped_def(a)
    for _, b in ipairs(def.bodies) do T.less(0, b.inertia, n .. " " .. b.name) end
    local M, L0 = a.mass, a.leg_length
    -- Fore upper segment: a round cylinder of 65 % of the forelimb mass,
    -- 0.35 L0 long, radius from m = rho pi r^2 l; I = m (r^2/4 + l^2/12).
    local m = a.mass_fraction.upper_leg * a.mass_fraction.fore_leg * M
    local l = a.shape.upper_leg * L0
    local r2 = m / (a.density.limb * math.pi * l)
    local fu = def.bodies[L.body.fore_left]
    T.rel(fu.mass, m, 1e-12, n)
    T.rel(fu.inertia, m * (r2 / 4 + l * l / 12), 1e-12, n .. " fore upper")
    T.rel(L.thickness.fore_upper, 2 * math.sqrt(r2), 1e-12, n)
    -- Rear trunk: elliptic cylinder, length rump + back_pin, depth trunk_depth.
    local mr = a.mass_fraction.rear_trunk * M
    local lr = (a.shape.rump + a.shape.back_pin) * L0
    local d = a.shape.trunk_depth * L0
    T.rel(def.bodies[L.body.rear_trunk].inertia, mr * (lr * lr / 12 + d * d / 16), 1e-12, n .. " rear trunk")
    T.rel(L.thickness.rear_trunk, mr / (a.density.trunk * math.pi / 4 * lr * d), 1e-12, n)
    -- lateral widths of the trunk of the order of its depth (a plausible body)
    T.less(0.5 * d, L.thickness.front_trunk, n)
    T.less(L.thickness.front_trunk, 2 * d, n)
  end
end)

T.test("the leg's inertia about the hip matches the engine's mass matrix", function()
  engine()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local m, L = gait.quadruped(a)
    local s = m:state()
    local Mq = m:mass_matrix(s)
    for _, leg in ipairs(L.legs) do
      local q = leg.angle
      T.rel(Mq[q][q], leg.hip_inertia, 1e-9, n .. " " .. leg.name)
      -- the slide's diagonal entry is the lower segment's mass
      T.rel(Mq[leg.slide][leg.slide], leg.lower_mass, 1e-9, n .. " " .. leg.name .. " slide")
    end
    T.rel(L.inertia.fore, L.legs[3].hip_inertia, 0)
    T.rel(Mq[L.q.x][L.q.x], a.mass, 1e-12, n .. " total mass in the mass matrix")
  end
end)

T.test("springs: Table 1 limb stiffness on the slides, gait's back and neck on the pins", function()
  local a = gait.animal "horse_large"
  for _, g in ipairs{ "trot", "gallop" } do
    local def, L = gait.quadruped_def(a, { gait = g })
    T.equal(L.gait, g)
    T.equal(def.bodies[L.body.front_trunk].spring.stiffness, a[g].back_stiffness)
    T.equal(def.bodies[L.body.head].spring.stiffness, a[g].neck_stiffness)
    for _, leg in ipairs(L.legs) do
      local sp = def.bodies[leg.lower].spring
      T.equal(sp.stiffness, a[leg.pair].stiffness)
      T.equal(sp.rest, 0)
    end
  end
  local _, Lt = gait.quadruped_def(a)
  T.equal(Lt.gait, "trot", "trot by default")
  T.equal(select(1, gait.quadruped_def(a, { gait = "gallop" })).bodies[2].spring.stiffness, 17000)
  T.same(select(1, gait.quadruped_def(a)).ground, { stiffness = 5.26e5, damping = 940, friction = false })
end)

T.test("at rest: energy is gravity only, M g y_com", function()
  engine()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local m = gait.quadruped(a, { height = 2 * a.leg_length })  -- feet in the air
    local s = m:state()
    local e = m:energy(s)
    local _, cy = m:com(s)
    T.rel(e.potential, a.mass * 9.81 * cy, 1e-12, n)
    T.near(e.kinetic, 0, 1e-15)
    T.near(e.elastic, 0, 1e-15)
  end
end)

T.test("bad descriptions name the field", function()
  local a = plain(gait.animal "horse_small")
  a.shape.neck = -1
  T.errors(function() gait.quadruped_def(a) end, "shape%.neck: expected a positive number, got %-1")
  a.shape.neck = 0.45
  a.mass_fraction = nil
  T.errors(function() gait.quadruped_def(a) end, "mass_fraction: expected a table, got nil")
  T.errors(function() gait.quadruped_def(gait.animal "goat", { gait = "canter" }) end,
    "gait: expected \"trot\" or \"gallop\", got \"canter\"")
  T.errors(function() gait.quadruped_def(42) end, "expected an animal %(table%), got number")
  local b = plain(gait.animal "goat")
  b.gallop = nil
  T.errors(function() gait.quadruped_def(b, { gait = "gallop" }) end, "gallop: expected a table")
  b.trot.back_stiffness = -3
  T.errors(function() gait.quadruped_def(b) end, "trot%.back_stiffness: expected a number >= 0, got %-3")
end)
