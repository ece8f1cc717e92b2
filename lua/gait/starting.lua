-- gait.starting: an animal's controller as it stands before any search.
--
--   b, set = gait.starting(a, "trot" | "gallop" [, which])
--
-- A copy of the animal a whose gait parameters and limb springs are what
-- was known before searching: Table 1 of Herr, Huang & McMahon (2002) for
-- the limb, back and neck stiffnesses and the stance target speeds, and
-- for everything the paper did not publish, the dimensionless parameter
-- set of doc/design/control-notes.md found at the nearest Froude speed
-- u / sqrt(g L0), scaled by the animal's own units (time sqrt(L0/g),
-- speed sqrt(g L0), gain M sqrt(g L0), frequency sqrt(g/L0)).  The body
-- (mass, lengths, mass distribution, ground, step) is the animal's own.
-- Any animal: one with a Table 1 animal's mass and leg length takes its
-- row; any other the row Table 1 gives at its size, interpolated in log
-- mass in each value's own units (row_at below; doc/animals.md).
-- This is where a search "from scratch" begins (scripts/search_all.lua).
-- which (optional): a set by name ("D5", "C1"; "G1", "G3"), or k for the
-- k-th nearest, in place of the nearest.
local core = require "gait.core"
local fit = require "gait.fit"

local M = {}

local sqrt = math.sqrt
local G = core.defaults.gravity

-- Table 1 in SI units (doc/design/table1.csv): limb springs (N/m); per
-- gait the speed the run is judged at, the fore and hind stance targets
-- (m/s), and the neck and back stiffnesses (N m/rad).
local table1 = {
  chipmunk = { fore = 97, hind = 77,
    trot = { 1.2, 0.9, 1.1, 1, 2 }, gallop = { 1.8, 1.5, 1.9, 1, 2 } },
  dog_small = { fore = 1900, hind = 1200,
    trot = { 1.9, 1.5, 1.8, 30, 13 }, gallop = { 2.8, 2.5, 3.1, 5, 25 } },
  dog_large = { fore = 2900, hind = 1900,
    trot = { 2.9, 2.4, 3.2, 150, 10 }, gallop = { 4.0, 3.5, 4.5, 200, 100 } },
  goat = { fore = 4900, hind = 2700,
    trot = { 2.8, 2.3, 3.1, 190, 15 }, gallop = { 3.2, 2.8, 3.6, 200, 100 } },
  horse_small = { fore = 18000, hind = 9100,
    trot = { 2.7, 2.3, 3.0, 1000, 1700 }, gallop = { 5.2, 4.3, 6.1, 1000, 1700 } },
  horse_large = { fore = 37000, hind = 22000,
    trot = { 3.9, 3.2, 4.6, 11000, 8000 }, gallop = { 5.8, 4.8, 6.7, 9000, 17000 } },
}

-- The dimensionless sets of control-notes.md.  froude: the speed
-- u / sqrt(g L0) the set was found at; gain / (M sqrt(g L0)); angles in
-- rad relative to the trunk; delay, period, fore_delay / sqrt(L0/g); PD
-- frequencies / sqrt(g/L0); target_factor scales Table 1's stance targets
-- (the gallop sets were found with L0 x omega for the foot speed).
local sets = {
  trot = {
    { name = "D5", source = "control-notes.md, second experiment", froude = 0.99,
      gain = 0.4705, hip_target = 0.717, shoulder_target = 0.589, delay = 0.0203,
      swing_length = 0.75, lengthen_at = 0.695, retract_speed = 0.6, foot_speed = "current",
      pd = { hip = 17.63, shoulder = 21.79, back = 13.45, neck = 13.45, leg = 40.15 },
      start = { speed = 1.144, vy = -0.060, height = 0.041 }, target_factor = 1 },
    { name = "C1", source = "control-notes.md, third experiment", froude = 1.75,
      gain = 0.5, hip_target = 0.8895, shoulder_target = 0.9770, delay = 0.1945,
      swing_length = 0.534, lengthen_at = 0.979, retract_speed = 0.929, foot_speed = "current",
      pd = { hip = 7.160, shoulder = 8.865, back = 8.789, neck = 8.789, leg = 51.36 },
      start = { speed = 1.720, vy = -0.0896, height = 0.0023 }, target_factor = 1 },
  },
  gallop = {
    { name = "G1", source = "control-notes.md, fourth experiment", froude = 1.92,
      gain = 0.636, hip_target = 0.558, shoulder_target = 0.492, period = 0.969, fore_delay = 0.280,
      swing_length = 0.689, lengthen_at = 0.775, lengthen_at_fore = 1.0, retract_speed = 0.68,
      foot_speed = "rest", pd = { hip = 12.2, shoulder = 20.5, back = 17.3, neck = 17.3, leg = 58.4 },
      target_factor = 1.086 },
    { name = "G3", source = "control-notes.md, fourth experiment", froude = 1.50,
      gain = 0.570, hip_target = 0.504, shoulder_target = 0.505, period = 1.023, fore_delay = 0.257,
      swing_length = 0.736, lengthen_at = 0.731, lengthen_at_fore = 0.996, retract_speed = 0.66,
      foot_speed = "rest", pd = { hip = 11.7, shoulder = 22.9, back = 16.2, neck = 16.2, leg = 54.7 },
      target_factor = 1.059 },
  },
}

-- The gait's sets by distance in Froude speed, nearest first.
local function by_distance(list, froude)
  local order = {}
  for i, s in ipairs(list) do order[i] = s end
  table.sort(order, function(x, y) return math.abs(x.froude - froude) < math.abs(y.froude - froude) end)
  return order
end

-- Table 1's masses and leg lengths (the same table1.csv).
local table1_size = {
  chipmunk = { 0.115, 0.048 }, dog_small = { 5.09, 0.20 }, dog_large = { 23.9, 0.50 },
  goat = { 25.2, 0.48 }, horse_small = { 134, 0.75 }, horse_large = { 676, 1.53 },
}
local table1_order = {}
for name, s in pairs(table1_size) do table1_order[#table1_order + 1] = { name = name, mass = s[1], leg_length = s[2] } end
table.sort(table1_order, function(x, y) return x.mass < y.mass end)

-- Farley et al.'s k_leg (N/m), the limb springs' measure across size.
local function farley(mass) return 715 * mass ^ 0.67 end

-- Table 1's row for an animal of mass M and leg length L0 that is not one
-- of its six, the way gait.allometric's "blend" makes an animal (the rows
-- are one table's numbers, not gaits searched apart): each value in the
-- units of its own size (limb springs over Farley's k_leg, speeds over
-- sqrt(g L0), trunk stiffnesses over M g L0) interpolated in log mass
-- between the two rows about M, and outside them the end row's; the
-- judged speed outside follows the power law of Table 1's speeds of the
-- gait, anchored at the end row, and the other speeds keep their ratio to
-- it.  At a row's own mass and leg length it is that row, to round-off.
local function row_at(M, L0)
  local A = table1_order
  local i, j, w = fit.log_bracket(A, M)
  local ri, rj = table1[A[i].name], table1[A[j].name]
  local function mix(f) return f(ri, A[i]) + w * (f(rj, A[j]) - f(ri, A[i])) end
  local U = sqrt(G * L0)
  local row = {
    fore = farley(M) * mix(function(r, s) return r.fore / farley(s.mass) end),
    hind = farley(M) * mix(function(r, s) return r.hind / farley(s.mass) end),
  }
  for _, g in ipairs{ "trot", "gallop" } do
    local out = {}
    for k = 1, 3 do out[k] = U * mix(function(r, s) return r[g][k] / sqrt(G * s.leg_length) end) end
    for k = 4, 5 do out[k] = M * G * L0 * mix(function(r, s) return r[g][k] / (s.mass * G * s.leg_length) end) end
    if M < A[1].mass or M > A[#A].mass then
      local ms, us = {}, {}
      for k, s in ipairs(A) do ms[k], us[k] = s.mass, table1[s.name][g][1] end
      local u = ri[g][1] * (M / A[i].mass) ^ fit.fit(ms, us).b
      local r = u / out[1]
      for k = 1, 3 do out[k] = out[k] * r end
    end
    row[g] = out
  end
  return row
end
M.table1_row = row_at

local function is_animal(a)
  return type(a) == "table" and type(a.leg_length) == "number" and type(a.mass) == "number"
    and a.mass > 0 and a.leg_length > 0 and a.mass < math.huge and a.leg_length < math.huge
end

-- Table 1's row of the animal a (its own row when a has one of the six's
-- mass and leg length, whatever its name; else row_at), after checking a
-- and the gait g; errors name the function `who` and the argument `what`,
-- and are raised at its caller.
local function checked_row(who, a, g, what)
  if not is_animal(a) then
    error(string.format("%s: %s: expected an animal (gait.animal, gait.allometric, gait.scale), got %s", who,
      what or "animal", type(a) == "table" and "a table without a positive mass and leg_length" or type(a)), 3)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("%s: gait: expected \"trot\" or \"gallop\", got %s", who, tostring(g)), 3)
  end
  for name, s in pairs(table1_size) do
    if math.abs(a.mass / s[1] - 1) < 1e-9 and math.abs(a.leg_length / s[2] - 1) < 1e-9 then return table1[name] end
  end
  return row_at(a.mass, a.leg_length)
end

function M.starting(a, g, which)
  local t1 = checked_row("gait.starting", a, g)
  if type(a.copy) ~= "function" then
    error("gait.starting: animal: expected an animal object (gait.animal, gait.allometric, gait.scale), got a plain table", 2)
  end
  local L0, M = a.leg_length, a.mass
  local T, U, W = sqrt(L0 / G), sqrt(G * L0), sqrt(G / L0)
  local row = t1[g]
  local order = by_distance(sets[g], row[1] / U)
  local set = order[1]
  if which ~= nil then
    -- A set by name, or the k-th nearest (a search's later attempts).
    set = nil
    for k, s in ipairs(order) do
      if s.name == which or k == which then set = s end
    end
    if not set then
      local names = {}
      for _, s in ipairs(sets[g]) do names[#names + 1] = s.name end
      error(string.format("gait.starting: set: expected one of %s or 1 to %d, got %s", table.concat(names, ", "),
        #order, tostring(which)), 2)
    end
  end
  local b = a:copy()
  b.fore.stiffness, b.hind.stiffness = t1.fore, t1.hind
  local p = b[g]
  p.speed = row[1]
  p.fore_target, p.hind_target = row[2] * set.target_factor, row[3] * set.target_factor
  p.neck_stiffness, p.back_stiffness = row[4], row[5]
  p.back_target, p.neck_target = 0, 0
  -- The set's controller parameters are dimensionless: each is scaled to
  -- this animal by its dimension in the core's list (gait.parameters).
  local function scaled(dimension, v)
    if type(v) ~= "number" then return v end
    if dimension == "gain" then return v * M * U end
    if dimension == "rate" then return v * W end
    if dimension == "time" then return v * T end
    return v
  end
  local fresh = {}
  for _, q in ipairs(core.parameters) do
    local group, key = q.name:match("^(%a+)%.(.+)$")
    local from = group and set[group] or set
    local v = from and from[key or q.name]
    if q.gaits[g] and v ~= nil then
      if group and not fresh[group] then p[group], fresh[group] = {}, true end
      local to = group and p[group] or p
      to[key or q.name] = scaled(q.dimension, v)
    end
  end
  if g == "trot" then
    p.lengthen = nil
    p.start = { speed = set.start.speed * U, vy = set.start.vy * U, height = set.start.height * L0 }
  else
    p.delay = 0
    -- The notes start gallops from their fixed points; without one, the
    -- judged speed and the trot set's vertical state.
    p.start = { speed = row[1], vy = -0.060 * U, height = 0.041 * L0 }
  end
  return b, set.name
end

-- gait.transfer(from, to, g): a copy of the animal `to` running the gait g
-- of the animal `from`, moved to to's units as the size-invariant scheme
-- has it: times by sqrt(L0/g), gains by M sqrt(g L0), PD frequencies by
-- sqrt(g/L0), the start's vertical speed and height by sqrt(g L0) and L0;
-- angles and fractions as they are.  What Table 1 gives per animal is
-- taken relative to it: the judged speed and the trunk stiffnesses are
-- to's own, the stance targets and the start speed scale by the ratio of
-- Table 1's.  Either animal may be of any size: Table 1's row is then the
-- one at its mass and leg length (row_at), so a gait moved between two
-- sizes keeps its values in the units of each size.  The limb springs stay to's unless springs says how to move
-- them: "table1" (or true) by the ratio of Table 1's, "size" by M g / L0,
-- so that k L0 / (M g) is kept.  The two differ most between the goat
-- and the large dog, of nearly one size: Table 1 gives the dog 0.59 of
-- the goat's springs, the size 0.91, and only the second keeps a k_leg
-- that meets Farley's law there when it met it here (Farley's k_leg goes
-- as M^0.67, close to M / L0 across Table 1).
local spring_modes = { [true] = "table1", table1 = "table1", size = "size" }

function M.transfer(from, to, g, springs)
  local f, t = checked_row("gait.transfer", from, g, "from"), checked_row("gait.transfer", to, g, "to")
  if type(from[g]) ~= "table" then
    error(string.format("gait.transfer: from: the animal %s has no %s parameters", tostring(from.name), g), 2)
  end
  if type(to.copy) ~= "function" then
    error("gait.transfer: to: expected an animal object (gait.animal, gait.allometric, gait.scale), got a plain table", 2)
  end
  local mode = springs and spring_modes[springs]
  if springs and not mode then
    error(string.format("gait.transfer: springs: expected \"table1\", \"size\", true or nil, got %s", tostring(springs)), 2)
  end
  local time = sqrt(to.leg_length / from.leg_length)
  local speed = time
  local gain = (to.mass / from.mass) * speed
  local b = to:copy()
  local p = from:copy()[g]
  local fr, tr = f[g], t[g]
  p.speed = tr[1]
  p.fore_target, p.hind_target = p.fore_target * tr[2] / fr[2], p.hind_target * tr[3] / fr[3]
  p.neck_stiffness, p.back_stiffness = tr[4], tr[5]
  p.gain = p.gain * gain
  for _, k in ipairs{ "delay", "period", "fore_delay" } do
    if p[k] then p[k] = p[k] * time end
  end
  for k, v in pairs(p.pd) do p.pd[k] = v / time end
  p.start.speed = p.start.speed * tr[1] / fr[1]
  p.start.vy = p.start.vy * speed
  p.start.height = p.start.height * to.leg_length / from.leg_length
  b[g] = p
  if mode == "table1" then
    b.fore.stiffness = from.fore.stiffness * t.fore / f.fore
    b.hind.stiffness = from.hind.stiffness * t.hind / f.hind
  elseif mode == "size" then
    local k = (to.mass / from.mass) * (from.leg_length / to.leg_length)
    b.fore.stiffness, b.hind.stiffness = from.fore.stiffness * k, from.hind.stiffness * k
  end
  return b
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.starting", "b, set = gait.starting(animal, \"trot\"|\"gallop\" [, set or k])",
    "a copy of the animal with the gait's controller as before any search",
    "Table 1's springs and targets (for an animal of another size, Table 1's row at its mass, interpolated in log mass\n" ..
    "in each value's own units), and control-notes' dimensionless set nearest in Froude speed (or the one named, or the k-th nearest)")
  pcall(help.register, "gait.transfer", "b = gait.transfer(from, to, \"trot\"|\"gallop\" [, \"table1\"|\"size\"])",
    "a copy of animal `to` running from's gait, moved to to's units (times, gains, PD, start) and Table 1 (targets; springs by Table 1 or by M g / L0)",
    "Either animal may be of any size (gait.allometric, gait.scale): Table 1's row is then the one at its mass and leg length.")
end

return M
