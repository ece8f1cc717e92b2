-- gait.quadruped: the 11-body planar quadruped of Herr, Huang & McMahon
-- (2002) built from an animal description (animals/*.lua, gait.animal).
--
--   m, layout = gait.quadruped(animal [, { gait = "trot"|"gallop", height = m, gravity = m/s^2 }])
--   def, layout = gait.quadruped_def(animal [, opts])   -- the gait.model description only
--
-- Bodies, parents first (the order is part of the contract; the C controller
-- and the tests index by it):
--   1 rear_trunk (free: frame origin at the hip, trunk along +x)
--   2 front_trunk (pin at the back pin, back_pin L0 ahead of the hip)
--   3 head (head + neck, pin at the base of the neck, at the shoulder)
--   4..11 hind_left, hind_left_lower, hind_right, hind_right_lower,
--         fore_left, fore_left_lower, fore_right, fore_right_lower
-- Each upper segment hangs along its local -y (hip angle 0: leg perpendicular
-- to the trunk; positive: foot forward); the lower segment telescopes on a
-- slide with axis {0,-1} at {0,-upper}, spring rest 0, so slide q = leg
-- length - L0.  Feet: hind_left, hind_right, fore_left, fore_right.
--
-- Shapes give moments of inertia as the paper did: the sagittal length and
-- depth come from the description, the lateral thickness from mass, density
-- and the shape's volume formula.  For these shapes the inertia about the
-- lateral axis does not depend on the thickness; the thicknesses are reported
-- in layout.thickness so implausible bodies can be seen.

local core = require "gait.core"
local schema = require "gait.schema"

local sqrt, cos, sin, pi = math.sqrt, math.cos, math.sin, math.pi

local Q = {}

-- Moment of inertia about the centre of mass (axis normal to the sagittal
-- plane) and lateral thickness of a uniform solid of mass m, density rho,
-- sagittal length l and depth d.  Segments whose centre of mass is not at the
-- shape's centre (tapered limbs, a front trunk loaded forward) use the same
-- formula about their centre of mass: an approximation of the paper's kind.
--   box:       V = l d w,          I = m (l^2 + d^2) / 12
--   ellipsoid: V = pi/6 l d w,     I = m (l^2 + d^2) / 20
--   cylinder:  axis along l, elliptic cross-section d x w,
--              V = pi/4 l d w,     I = m (l^2 / 12 + d^2 / 16)
-- With d = nil the cross-section is round (d = w), as for the limbs, and d
-- follows from the mass.
local volume_factor = { box = 1, ellipsoid = pi / 6, cylinder = pi / 4 }

function Q.solid(kind, m, rho, l, d)
  local f = volume_factor[kind]
  if not f then error("gait.quadruped: unknown shape '" .. tostring(kind) .. "'", 2) end
  local w
  if d == nil then
    d = sqrt(m / (rho * f * l))
    w = d
  else
    w = m / (rho * f * l * d)
  end
  local I
  if kind == "box" then
    I = m * (l * l + d * d) / 12
  elseif kind == "ellipsoid" then
    I = m * (l * l + d * d) / 20
  else
    I = m * (l * l / 12 + d * d / 16)
  end
  return I, w, d
end

-- Combines point-like parts {m, x, y, I} into one rigid body: total mass,
-- centre of mass and inertia about it (parallel-axis theorem).
local function combine(parts)
  local M, cx, cy = 0, 0, 0
  for _, p in ipairs(parts) do
    M = M + p.m; cx = cx + p.m * p.x; cy = cy + p.m * p.y
  end
  cx, cy = cx / M, cy / M
  local I = 0
  for _, p in ipairs(parts) do
    I = I + p.I + p.m * ((p.x - cx) ^ 2 + (p.y - cy) ^ 2)
  end
  return M, cx, cy, I
end

local function opt(t, k, default)
  if t == nil or t[k] == nil then return default end
  return t[k]
end

-- Defaults of the optional description fields (units of L0 or fractions).
-- Estimates [E] (doc/design/morphology.md): segment centres of mass at 43 % of the limb
-- segment from its proximal end (morphology.md: 40-45 %), head and neck
-- centres at their middles, trunk centres at the middle of each trunk half.
Q.defaults = {
  com = { upper_leg = 0.43, lower_leg = 0.43, head = 0.5, neck = 0.5 },
  kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },
}

local LEGS = {
  { name = "hind_left",  pair = "hind", side = "left"  },
  { name = "hind_right", pair = "hind", side = "right" },
  { name = "fore_left",  pair = "fore", side = "left"  },
  { name = "fore_right", pair = "fore", side = "right" },
}
Q.legs = LEGS

-- World pose (x, y, angle) of every body of def at coordinates q (model
-- order), following gait.model's conventions.  Used for the layout's statics;
-- the engine has its own kinematics, which the tests compare with this.
function Q.poses(def, q)
  local poses, byname, k = {}, {}, 1
  for i, b in ipairs(def.bodies) do
    local x, y, a
    if b.joint == "free" then
      x, y, a = q[k], q[k + 1], q[k + 2]; k = k + 3
    else
      local p = poses[byname[b.parent]]
      local ax, ay = b.at[1], b.at[2]
      local s = 0
      if b.joint == "slide" then s = q[k]; k = k + 1; ax = ax + s * b.axis[1]; ay = ay + s * b.axis[2] end
      local c, sn = cos(p.a), sin(p.a)
      x = p.x + c * ax - sn * ay
      y = p.y + sn * ax + c * ay
      a = p.a
      if b.joint == "pin" then a = a + q[k]; k = k + 1 end
    end
    poses[i] = { x = x, y = y, a = a }
    byname[b.name] = i
  end
  return poses, byname
end

-- World position of a point given in body i's frame.
local function world(pose, px, py)
  local c, s = cos(pose.a), sin(pose.a)
  return pose.x + c * px - s * py, pose.y + s * px + c * py
end
Q.world = world

-- Centre of mass of the whole tree at q.
function Q.com(def, q)
  local poses = Q.poses(def, q)
  local M, X, Y = 0, 0, 0
  for i, b in ipairs(def.bodies) do
    local x, y = world(poses[i], b.com[1], b.com[2])
    M = M + b.mass; X = X + b.mass * x; Y = Y + b.mass * y
  end
  return X / M, Y / M, M
end

-- Checks the description (the body part of the animal schema) unless it is
-- a gait.animal that its loader already checked; raises "where: field: ...".
local function checked(desc, opts)
  local A = schema
  local gname = opts.gait or "trot"
  if gname ~= "trot" and gname ~= "gallop" then
    error(string.format("gait.quadruped: gait: expected \"trot\" or \"gallop\", got %s",
      A.show(gname)), 3)
  end
  A.check_body(desc, gname)
  return gname
end

-- Builds the gait.model description and the layout.  Pure Lua: no engine.
function Q.def(desc, opts)
  opts = opts or {}
  if type(desc) ~= "table" then
    error("gait.quadruped: expected an animal (table), got " .. type(desc), 2)
  end
  local gname = checked(desc, opts)
  local g = desc[gname]
  local L0, M = desc.leg_length, desc.mass
  local sh, mf, den = desc.shape, desc.mass_fraction, desc.density
  local com = desc.com or {}
  local kind = {}
  for k, v in pairs(Q.defaults.kind) do kind[k] = (sh.kind and sh.kind[k]) or v end
  local dcom = Q.defaults.com

  -- Lengths (m).
  local S, BP = sh.shoulder_hip * L0, sh.back_pin * L0
  local upper = sh.upper_leg * L0
  local lower = L0 - upper
  local rump, chest = sh.rump * L0, sh.chest * L0
  local depth = sh.trunk_depth * L0

  -- Rear trunk: tail base (rump behind the hip) to the back pin.
  local m_rear = mf.rear_trunk * M
  local rear_len = rump + BP
  local rear_x = com.rear_trunk and com.rear_trunk * L0 or (BP - rump) / 2
  local I_rear, w_rear = Q.solid(kind.trunk, m_rear, den.trunk, rear_len, depth)

  -- Front trunk: back pin to the front of the chest (chest ahead of the shoulder).
  local m_front = mf.front_trunk * M
  local front_len = S - BP + chest
  local front_x = com.front_trunk and com.front_trunk * L0 or front_len / 2
  local I_front, w_front = Q.solid(kind.trunk, m_front, den.trunk, front_len, depth)

  -- Head + neck: neck from the pin at neck_angle above the trunk line, head
  -- from the end of the neck at head_angle (negative: nose down).
  local m_hn = mf.head_neck * M
  local m_head = mf.head * m_hn
  local m_neck = m_hn - m_head
  local nl, hl = sh.neck * L0, sh.head * L0
  local na, ha = sh.neck_angle, sh.head_angle
  local I_neck, w_neck = Q.solid(kind.neck, m_neck, den.head, nl, sh.neck_depth * L0)
  local I_head, w_head = Q.solid(kind.head, m_head, den.head, hl, sh.head_depth * L0)
  local fn, fh = opt(com, "neck", dcom.neck), opt(com, "head", dcom.head)
  local nx, ny = nl * cos(na), nl * sin(na)
  local _, hn_x, hn_y, I_hn = combine{
    { m = m_neck, x = fn * nx, y = fn * ny, I = I_neck },
    { m = m_head, x = nx + fh * hl * cos(ha), y = ny + fh * hl * sin(ha), I = I_head },
  }

  -- Legs: upper and lower segments, round cross-sections.
  local fu, fl = opt(com, "upper_leg", dcom.upper_leg), opt(com, "lower_leg", dcom.lower_leg)
  local seg = {}
  for _, pair in ipairs{ "fore", "hind" } do
    local m_leg = mf[pair .. "_leg"] * M
    local mu, ml = mf.upper_leg * m_leg, (1 - mf.upper_leg) * m_leg
    local Iu, du = Q.solid(kind.leg, mu, den.limb, upper)
    local Il, dl = Q.solid(kind.leg, ml, den.limb, lower)
    -- Inertia of the whole leg about the hip (shoulder) at full length L0.
    local I_hip = Iu + mu * (fu * upper) ^ 2 + Il + ml * (upper + fl * lower) ^ 2
    seg[pair] = { mass = m_leg, upper_mass = mu, lower_mass = ml, upper_inertia = Iu,
                  lower_inertia = Il, upper_width = du, lower_width = dl, hip_inertia = I_hip,
                  stiffness = desc[pair].stiffness }
  end

  local height = opts.height or L0
  local bodies = {
    { name = "rear_trunk", joint = "free", at = { 0, height }, mass = m_rear, inertia = I_rear,
      com = { rear_x, 0 } },
    { name = "front_trunk", parent = "rear_trunk", joint = "pin", at = { BP, 0 }, mass = m_front,
      inertia = I_front, com = { front_x, 0 },
      spring = { stiffness = g.back_stiffness, rest = 0, damping = 0 } },
    { name = "head", parent = "front_trunk", joint = "pin", at = { S - BP, 0 }, mass = m_hn,
      inertia = I_hn, com = { hn_x, hn_y },
      spring = { stiffness = g.neck_stiffness, rest = 0, damping = 0 } },
  }
  local feet = {}
  local attach = { hind = { "rear_trunk", 0 }, fore = { "front_trunk", S - BP } }
  -- Bodies in contract order (that of the feet): each leg's upper, then lower.
  for _, leg in ipairs(LEGS) do
    local s, a = seg[leg.pair], attach[leg.pair]
    bodies[#bodies + 1] = { name = leg.name, parent = a[1], joint = "pin", at = { a[2], 0 },
      mass = s.upper_mass, inertia = s.upper_inertia, com = { 0, -fu * upper } }
    bodies[#bodies + 1] = { name = leg.name .. "_lower", parent = leg.name, joint = "slide",
      at = { 0, -upper }, axis = { 0, -1 }, mass = s.lower_mass, inertia = s.lower_inertia,
      com = { 0, -fl * lower }, spring = { stiffness = s.stiffness, rest = 0, damping = 0 } }
    feet[#feet + 1] = { body = leg.name .. "_lower", at = { 0, -lower } }
  end

  local ground = false
  if desc.ground then
    ground = {}
    -- friction = false: no Coulomb limit; absent horizontal constants: the
    -- engine uses the vertical ones (control-notes: same stiffness).
    for _, k in ipairs{ "stiffness", "damping", "friction", "stiffness_x", "damping_x", "release",
                          "model", "dissipation" } do
      ground[k] = desc.ground[k]
    end
  end
  local def = { gravity = opts.gravity or core.defaults.gravity, ground = ground, bodies = bodies, feet = feet }

  -- Layout: indices by role, in the engine's order (coordinates follow the
  -- bodies: free 3, pin 1, slide 1).
  local L = { gait = gname, def = def, body = {}, foot = {}, q = {}, legs = {} }
  local names, k = {}, 1
  for i, b in ipairs(bodies) do
    L.body[b.name] = i
    if b.joint == "free" then
      names[k], names[k + 1], names[k + 2] = b.name .. ".x", b.name .. ".y", b.name .. ".angle"
      k = k + 3
    elseif b.joint == "pin" then
      names[k] = b.name .. ".angle"; k = k + 1
    elseif b.joint == "slide" then
      names[k] = b.name .. ".slide"; k = k + 1
    end
  end
  L.coordinates = names
  local qi = {}
  for i, n in ipairs(names) do qi[n] = i end
  L.q = { x = qi["rear_trunk.x"], y = qi["rear_trunk.y"], pitch = qi["rear_trunk.angle"],
          back = qi["front_trunk.angle"], neck = qi["head.angle"] }
  for f, leg in ipairs(LEGS) do
    L.foot[leg.name] = f
    L.q[leg.name] = qi[leg.name .. ".angle"]
    L.q[leg.name .. "_slide"] = qi[leg.name .. "_lower.slide"]
    local s = seg[leg.pair]
    L.legs[f] = { name = leg.name, pair = leg.pair, side = leg.side, foot = f,
                  upper = L.body[leg.name], lower = L.body[leg.name .. "_lower"],
                  angle = L.q[leg.name], slide = L.q[leg.name .. "_slide"],
                  stiffness = s.stiffness, hip_inertia = s.hip_inertia, lower_mass = s.lower_mass }
  end
  L.nq = #names

  -- Joint positions: in the frame of the body they are fixed to, and along
  -- the trunk from the hip (m).
  L.hip = { body = "rear_trunk", at = { 0, 0 }, x = 0 }
  L.shoulder = { body = "front_trunk", at = { S - BP, 0 }, x = S }
  L.back_pin = { body = "rear_trunk", at = { BP, 0 }, x = BP }
  L.neck_pin = { body = "front_trunk", at = { S - BP, 0 }, x = S }
  L.length = { leg = L0, upper = upper, lower = lower, shoulder_hip = S, back_pin = BP,
               neck = nl, head = hl, rump = rump, chest = chest, trunk_depth = depth,
               rear_trunk = rear_len, front_trunk = front_len }
  L.height = height
  L.inertia = { fore = seg.fore.hip_inertia, hind = seg.hind.hip_inertia,
                rear_trunk = I_rear, front_trunk = I_front, head = I_hn,
                fore_upper = seg.fore.upper_inertia, fore_lower = seg.fore.lower_inertia,
                hind_upper = seg.hind.upper_inertia, hind_lower = seg.hind.lower_inertia }
  L.mass = { rear_trunk = m_rear, front_trunk = m_front, head = m_head, neck = m_neck,
             head_neck = m_hn, fore_leg = seg.fore.mass, hind_leg = seg.hind.mass,
             fore_upper = seg.fore.upper_mass, fore_lower = seg.fore.lower_mass,
             hind_upper = seg.hind.upper_mass, hind_lower = seg.hind.lower_mass }
  local total = 0
  for _, b in ipairs(bodies) do total = total + b.mass end
  L.mass.total = total
  -- Lateral thicknesses (m) implied by mass, density and shape.
  L.thickness = { rear_trunk = w_rear, front_trunk = w_front, neck = w_neck, head = w_head,
                  fore_upper = seg.fore.upper_width, fore_lower = seg.fore.lower_width,
                  hind_upper = seg.hind.upper_width, hind_lower = seg.hind.lower_width }

  -- Statics of the animal standing on vertical legs under hip and shoulder,
  -- trunk level: the forelimbs carry (x_com - x_hip) / (x_shoulder - x_hip).
  local q0 = {}
  for i = 1, L.nq do q0[i] = 0 end
  q0[L.q.y] = height
  local cx = Q.com(def, q0)
  L.static_fore_share = cx / S
  L.com_x = cx
  return def, L
end

-- Builds the engine model.  Returns the model and the layout.
function Q.build(desc, opts)
  local def, L = Q.def(desc, opts)
  local m = core.model(def)
  -- Take coordinate indices from the engine itself when it names them, and
  -- insist that they are the ones the layout promises.
  if m.coordinates then
    local names = m:coordinates()
    for i, n in ipairs(L.coordinates) do
      if names[i] ~= n then
        error(string.format("gait.quadruped: engine coordinate %d is %s, expected %s",
          i, tostring(names[i]), n), 2)
      end
    end
  end
  return m, L
end


local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  pcall(help.register, "gait.quadruped",
    "m, layout = gait.quadruped(animal [, { gait = \"trot\", height = L0, gravity = 9.81 }])",
    "builds the 11-body, 13-coordinate quadruped model of an animal, and its layout",
    "layout: body, foot, q (coordinate indices by role), legs[1..4] (hind_left, hind_right,\n" ..
    "fore_left, fore_right: body, foot and coordinate indices, stiffness, hip_inertia),\n" ..
    "hip, shoulder, back_pin, neck_pin, length, mass, inertia, thickness (m),\n" ..
    "static_fore_share, height, def (the gait.model description).")
  pcall(help.register, "gait.quadruped_def", "def, layout = gait.quadruped_def(animal [, opts])",
    "the gait.model description and layout of an animal, without building the model")
end

return Q
