-- gait.allometry: animals of other sizes.
--
--   b = gait.scale(a, { mass = M', leg_length = L0' [, name = ...] })
--
-- moves animal a to body mass M' and leg length L0' by dynamic similarity
-- (Froude scaling, g fixed): with m = M'/M and l = L0'/L0 a quantity of
-- unit kg^i m^j s^k is multiplied by m^i l^(j + k/2), since the time unit
-- sqrt(L0/g) goes as l^(1/2).  So lengths go by l, times and speeds by
-- sqrt(l), rates by 1/sqrt(l), linear stiffnesses by m/l, torsional ones
-- by m l, the stance gain (hip torque per foot speed, N s = kg m/s) by
-- m sqrt(l), dampings (N s/m) by m/sqrt(l), densities by m/l^3.  Every
-- dimensionless group (u / sqrt(g L0), k L0 / (M g), ...) is unchanged,
-- and with it the whole run in units of L0, M and sqrt(L0/g): the step dt
-- is scaled too, so even the integration error is similar and a scaled
-- run agrees with the original to round-off.
--
-- The controller's parameters scale by their dimension in the core's list
-- (gait.parameters, from GAIT_CTRL_PARAMS): a parameter added there is
-- scaled with no edit here.  The animal's own fields (body, springs,
-- ground, step, each gait's speed, stiffnesses and start) scale by the
-- units below; a numeric field of the schema that neither covers is an
-- error, not a silent copy.
local core = require "gait.core"
local schema = require "gait.schema"
local animal = require "gait.animal"
local fit = require "gait.fit"
local run = require "gait.run"

local M = {}

local fmt = string.format
local DENSITY_RANGE
local show = schema.show

-- Each dimension's SI unit as { kg, m, s } exponents.
local SI = {
  none = { 0, 0, 0 }, angle = { 0, 0, 0 }, fraction = { 0, 0, 0 },
  length = { 0, 1, 0 }, mass = { 1, 0, 0 },
  speed = { 0, 1, -1 }, time = { 0, 0, 1 }, rate = { 0, 0, -1 },
  gain = { 1, 1, -1 },         -- N s: hip torque per foot speed, M sqrt(g L0)
  damping = { 1, 0, -1 },      -- N s/m
  stiffness = { 1, 0, -2 },    -- N/m
  torsional = { 1, 2, -2 },    -- N m/rad
  density = { 1, -3, 0 },      -- kg/m^3
  slowness = { 0, -1, 1 },     -- s/m (the Hunt-Crossley c)
}
M.units = SI
-- The same as exponents { of m, of l }.
local EXP = {}
for d, u in pairs(SI) do EXP[d] = { u[1], u[2] + u[3] / 2 } end
M.exponents = EXP

-- The units of the animal's own numeric fields, by path.  shape and com are
-- in units of L0 and mass_fraction in units of M: pure numbers.
local OWN = {
  mass = "mass", leg_length = "length",
  shape = "none", mass_fraction = "none", com = "none",
  density = "density",
  ["fore.stiffness"] = "stiffness", ["hind.stiffness"] = "stiffness",
  ["ground.stiffness"] = "stiffness", ["ground.damping"] = "damping",
  ["ground.friction"] = "none", ["ground.stiffness_x"] = "stiffness",
  ["ground.damping_x"] = "damping", ["ground.release"] = "length",
  ["ground.dissipation"] = "slowness",
  dt = "time",
}
-- Within a gait table: the animal's own values.
local GAIT_OWN = {
  speed = "speed", neck_stiffness = "torsional", back_stiffness = "torsional",
  ["start.speed"] = "speed", ["start.vy"] = "speed", ["start.height"] = "length",
}

-- The controller's parameters: name ("pd.hip") -> dimension.
local CTRL = {}
for _, p in ipairs(core.parameters) do CTRL[p.name] = p.dimension end

-- The dimension of the field at path (a list) of an animal, or nil.
local function dimension(path)
  local full = table.concat(path, ".")
  if #path >= 2 and (path[1] == "trot" or path[1] == "gallop") then
    local rest = table.concat(path, ".", 2)
    return GAIT_OWN[rest] or CTRL[rest]
  end
  return OWN[full] or OWN[path[1]]
end
M.dimension = dimension

local function finite(x) return type(x) == "number" and x == x and x > -math.huge and x < math.huge end

-- Copy of table t with every number scaled by m^i l^j of its dimension.
local function scaled(t, path, m, l)
  local out = {}
  for k, v in pairs(t) do
    local p = { table.unpack(path) }
    p[#p + 1] = k
    if type(v) == "table" then
      out[k] = scaled(v, p, m, l)
    elseif type(v) == "number" then
      local d = dimension(p)
      local e = d and EXP[d]
      if not e then
        error(fmt("gait.scale: %s: no unit known to scale it by (dimension %s)", table.concat(p, "."),
          tostring(d)), 0)
      end
      out[k] = v * m ^ e[1] * l ^ e[2]
    else
      out[k] = v
    end
  end
  return out
end

-- How far a size may move the body's density (mass over L0^3) from the
-- animal's (gait.scale) or from the atlas's leg-length law
-- (gait.allometric): a leg within 100^(1/3) = 4.6 times the usual one.
-- Animal bodies differ in density by far less; the 0.2 x mass, 1.9 x leg
-- goat of tests/allometry.lua is 0.029.
DENSITY_RANGE = 100

local function positive(opts, key, lo, hi, what)
  local v = opts[key]
  if v == nil then return nil end
  if not finite(v) or v <= lo or v > hi then
    error(fmt("gait.scale: %s: expected %s, got %s", key, what, show(v)), 3)
  end
  return v
end

-- gait.scale(a, { mass =, leg_length = [, name =] }).  Either size may be
-- left out: it then follows the other by geometric similarity at the
-- animal's density (M' / M = (L0' / L0)^3).
function M.scale(a, opts)
  if type(a) ~= "table" and type(a) ~= "string" then
    error("gait.scale: animal: expected an animal (gait.animal, a table or a name), got " .. show(a), 2)
  end
  a = animal.new(a)   -- a checked copy
  if type(opts) ~= "table" then
    error("gait.scale: expected a table { mass = kg, leg_length = m } as argument 2, got " .. show(opts), 2)
  end
  for k in pairs(opts) do
    if k ~= "mass" and k ~= "leg_length" and k ~= "name" then
      error(fmt("gait.scale: %s: unknown option (expected mass, leg_length, name)", tostring(k)), 2)
    end
  end
  local mass = positive(opts, "mass", 0, 1e6, "a body mass in (0, 1e6] kg")
  -- 100 m: no leg is longer; the step and stiffnesses would leave their
  -- domains long before a shorter bound mattered.
  local L0 = positive(opts, "leg_length", 0, 100, "a leg length in (0, 100] m")
  if mass == nil and L0 == nil then
    error("gait.scale: expected mass or leg_length (or both) in argument 2, got neither", 2)
  end
  mass = mass or a.mass * (L0 / a.leg_length) ^ 3
  L0 = L0 or a.leg_length * (mass / a.mass) ^ (1 / 3)
  local m, l = mass / a.mass, L0 / a.leg_length
  local density = m / l ^ 3
  if density > DENSITY_RANGE or density < 1 / DENSITY_RANGE then
    error(fmt("gait.scale: leg_length: expected a leg length for %s kg within a factor %.3g of %s's by geometric " ..
      "similarity (%.3g m: a density within %gx), got %s", schema.number_text(mass), DENSITY_RANGE ^ (1 / 3),
      a.name, a.leg_length * m ^ (1 / 3), DENSITY_RANGE, show(L0)), 2)
  end

  local t = {}
  for k, v in pairs(a) do
    if k == "name" or k == "description" then
      t[k] = v
    elseif type(v) == "table" then
      t[k] = scaled(v, { k }, m, l)
    elseif type(v) == "number" then
      t[k] = scaled({ [k] = v }, {}, m, l)[k]
    else
      t[k] = v
    end
  end
  -- A limit cycle's starting state is the engine's raw state, not in the
  -- schema's units: it is dropped, so the run starts from `start`.
  for _, g in ipairs(schema.gaits) do
    if t[g] then t[g].state = nil end
  end
  t.mass, t.leg_length = mass, L0
  if opts.name ~= nil then t.name = opts.name end
  t.description = fmt("%s scaled by dynamic similarity to %s kg, L0 %s m", a.name,
    schema.number_text(mass), schema.number_text(L0))
  local ok, b = pcall(animal.new, t)
  if not ok then error("gait.scale: the scaled animal is not valid: " .. tostring(b), 2) end
  return b
end

------------------------------------------------------------------------------
-- gait.allometric{ mass = M [, leg_length = L0] [, name =] [, animals =] }
--
-- An animal of body mass M made from the stored ones (the atlas: the
-- paper's six unless `animals` lists others, names or animal objects),
-- read when called, so a retuned file changes what it gives:
--   - L0 (unless given): log L0 interpolated in log M between the two
--     atlas animals about M (a power law between neighbours); outside the
--     atlas, the power law fitted to all of them (gait.fit);
--   - the body (shape, mass fractions, densities in units of M / L0^3):
--     interpolated in log M between the two neighbours, each first moved
--     to (M, L0) by gait.scale; outside, the end animal's;
--   - each gait (controller parameters in units of M, L0, g, neck and back
--     stiffness in units of M g L0, the start) and the limb springs: the
--     nearer neighbour's in log mass, moved by gait.scale (controller =
--     "nearer", the default).  A stored gait is one point of one basin,
--     found with its springs (the trot's search sets them by k_leg), and a
--     blend of two such points need not run (doc/animals.md, "Why the
--     nearer's gait").  controller = "blend" interpolates the gaits'
--     dimensionless values instead, and the springs as Farley's k_leg =
--     0.715 M^0.67 kN/m times each limb's ratio to it, interpolated;
--   - ground and dt: the nearer neighbour's, by similarity;
--   - each gait's judged speed: interpolated like the rest inside the atlas
--     (Table 1's at its masses); outside, the power law fitted to the
--     atlas's speeds of that gait (M.speed_laws), anchored at the end one;
--   - words (foot_speed, lengthen, shapes) and optional fields: the nearer's.
-- At an atlas animal's own mass it is that animal (to round-off).

M.mass_range = { 0.02, 2000 }   -- kg: the issue's range, 1/6 to 3 x the atlas's ends

local function lerp_into(near, far, w)
  local out = {}
  for k, v in pairs(near) do
    local x = far and far[k]
    if type(v) == "number" and type(x) == "number" then
      out[k] = v + w * (x - v)
    elseif type(v) == "table" then
      out[k] = lerp_into(v, type(x) == "table" and x or nil, w)
    else
      out[k] = v
    end
  end
  return out
end

local function atlas_of(list, level)
  local out = {}
  for i, x in ipairs(list) do
    local ok, a = pcall(animal.new, x)
    if not ok then error(fmt("gait.allometric: animals[%d]: %s", i, tostring(a)), level or 3) end
    out[#out + 1] = a
  end
  if #out < 2 then
    error(fmt("gait.allometric: animals: expected at least two animals, got %d", #out), level or 3)
  end
  table.sort(out, function(x, y) return x.mass < y.mass end)
  return out
end

-- gait -> the power law (gait.fit) of the atlas animals' judged speeds in
-- their mass; gaits fewer than three atlas animals have are left out.
function M.speed_laws(list)
  local A = list and atlas_of(list, 3) or atlas_of(animal.paper_animals, 3)
  local out = {}
  for _, g in ipairs(schema.gaits) do
    local ms, us = {}, {}
    for _, a in ipairs(A) do
      if type(a[g]) == "table" and finite(a[g].speed) and a[g].speed > 0 then
        ms[#ms + 1], us[#us + 1] = a.mass, a[g].speed
      end
    end
    if #ms >= 3 then out[g] = fit.fit(ms, us, { name = g .. " speed", units = "m/s" }) end
  end
  return out
end

function M.allometric(opts)
  if type(opts) ~= "table" then
    error("gait.allometric: expected a table { mass = kg [, leg_length = m] [, name =] }, got " .. show(opts), 2)
  end
  for k in pairs(opts) do
    if k ~= "mass" and k ~= "leg_length" and k ~= "name" and k ~= "animals" and k ~= "controller" then
      error(fmt("gait.allometric: %s: unknown option (expected mass, leg_length, name, animals, controller)", tostring(k)), 2)
    end
  end
  local how = opts.controller or "nearer"
  if how ~= "blend" and how ~= "nearer" then
    error(fmt('gait.allometric: controller: expected "nearer" or "blend", got %s', show(opts.controller)), 2)
  end
  local lo, hi = M.mass_range[1], M.mass_range[2]
  local mass = opts.mass
  if not finite(mass) or mass < lo or mass > hi then
    error(fmt("gait.allometric: mass: expected a body mass in [%s, %s] kg, got %s", schema.number_text(lo),
      schema.number_text(hi), show(mass)), 2)
  end
  local L0 = opts.leg_length
  if L0 ~= nil and (not finite(L0) or L0 <= 0 or L0 > 100) then
    error("gait.allometric: leg_length: expected a leg length in (0, 100] m, got " .. show(L0), 2)
  end
  if opts.animals ~= nil and type(opts.animals) ~= "table" then
    error("gait.allometric: animals: expected a list of animals or names, got " .. show(opts.animals), 2)
  end
  local A = atlas_of(opts.animals or animal.paper_animals)
  if L0 ~= nil then
    -- A leg that makes the body's density more than DENSITY_RANGE times
    -- the atlas's (its leg-length law) is not an animal of this mass.
    local ms, ls = {}, {}
    for k, a in ipairs(A) do ms[k], ls[k] = a.mass, a.leg_length end
    local f = fit.fit(ms, ls)
    local typical, c = f.a * mass ^ f.b, DENSITY_RANGE ^ (1 / 3)
    if L0 < typical / c or L0 > typical * c then
      error(fmt("gait.allometric: leg_length: expected a leg length for %s kg within a factor %.3g of the atlas's %.3g m " ..
        "(a density within %gx), got %s", schema.number_text(mass), c, typical, DENSITY_RANGE, show(L0)), 2)
    end
  end

  -- The neighbours i <= j and the weight of j, in log mass.
  local i, j, w = fit.log_bracket(A, mass)
  local inside = mass >= A[1].mass and mass <= A[#A].mass
  if L0 == nil then
    if inside then
      L0 = math.exp(math.log(A[i].leg_length) + w * (math.log(A[j].leg_length) - math.log(A[i].leg_length)))
    else
      local ms, ls = {}, {}
      for k, a in ipairs(A) do ms[k], ls[k] = a.mass, a.leg_length end
      local f = fit.fit(ms, ls)
      L0 = f.a * mass ^ f.b
    end
  end

  local si = M.scale(A[i], { mass = mass, leg_length = L0 })
  local sj = M.scale(A[j], { mass = mass, leg_length = L0 })
  local near, far, wn = si, sj, w
  if w > 0.5 then near, far, wn = sj, si, 1 - w end
  local t = lerp_into(near, far, wn)
  if how == "nearer" then
    -- Each gait and the limb springs from the nearer neighbour alone,
    -- moved by similarity: two searched gaits may lie in different
    -- basins, and a blend of two stable controllers need not run (the
    -- small horse's leave-one-out: the goat's and the large horse's trots
    -- blended pitch over at 2.4 s, either alone trots).  The springs go
    -- with the gait they were searched with: the large dog's trot on
    -- springs interpolated toward the chipmunk's collapses a leg at the
    -- small dog's mass and trots on its own (doc/animals.md).
    for _, g in ipairs{ "trot", "gallop" } do
      if type(near[g]) == "table" and type(t[g]) == "table" then
        local speed = t[g].speed
        t[g] = lerp_into(near[g], nil, 0)
        t[g].speed = speed
      end
    end
    for _, limb in ipairs{ "fore", "hind" } do t[limb].stiffness = near[limb].stiffness end
  else
    for _, limb in ipairs{ "fore", "hind" } do
      local ri = A[i][limb].stiffness / run.farley_k_leg(A[i].mass)
      local rj = A[j][limb].stiffness / run.farley_k_leg(A[j].mass)
      t[limb].stiffness = run.farley_k_leg(mass) * (ri + w * (rj - ri))
    end
  end
  t.ground, t.dt = near.ground, near.dt
  if not inside then
    -- Outside the atlas the speed a gait is judged at follows the power
    -- law fitted to the atlas's speeds of that gait (Table 1's, for the
    -- six), anchored at the end animal so it is continuous there.  The
    -- controller (stance targets, start) stays the end animal's similar
    -- gait: moved with the speed, it lost the 1000 kg trot's periodicity
    -- and the gallop's validity (doc/animals.md).
    for g, law in pairs(M.speed_laws(A)) do
      if t[g] and A[i][g] then t[g].speed = A[i][g].speed * (mass / A[i].mass) ^ law.b end
    end
  end
  t.mass, t.leg_length = mass, L0
  t.name = opts.name or "allometric"
  t.description = fmt("generated by gait.allometric at %s kg, L0 %s m, between %s and %s (weight %.3f)%s",
    schema.number_text(mass), schema.number_text(L0), A[i].name, A[j].name, w,
    how == "nearer" and fmt("; gaits and springs of %s", near.name or "the nearer") or "; gaits blended")
  local ok, b = pcall(animal.new, t)
  if not ok then error("gait.allometric: the generated animal is not valid: " .. tostring(b), 2) end
  return b
end

local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  pcall(help.options, "gait.scale", { "mass", "leg_length", "name" })
  pcall(help.options, "gait.allometric", { "mass", "leg_length", "name", "animals", "controller" })
  pcall(help.register, "gait.scale", "b = gait.scale(a, { mass = kg, leg_length = m [, name =] })",
    "the animal moved to another size by dynamic similarity (Froude scaling; doc/animals.md)",
    "Lengths by L0'/L0, times and speeds by sqrt(L0'/L0), stiffnesses by (M'/M)/(L0'/L0), torsional\n" ..
    "ones by (M'/M)(L0'/L0), gains by (M'/M)/sqrt(L0'/L0), dt too; a missing size follows the other\n" ..
    "at the animal's density.")
  pcall(help.register, "gait.allometric", "a = gait.allometric{ mass = kg [, leg_length = m] [, name =] [, animals =] [, controller = \"nearer\" | \"blend\"] }",
    "an animal of any mass in 0.02-2000 kg: the body interpolated in log mass between the stored ones, each gait the nearer's (doc/animals.md)",
    "Outside the stored masses: L0 by their power law, each gait's judged speed by the power law of their speeds\n" ..
    "(Table 1's), anchored at the end animal.  A leg_length more than 4.64 x from the law (density 100 x) is refused.\n" ..
    "controller = \"nearer\" (default): each gait and the limb springs from the nearer neighbour, by similarity, the body\n" ..
    "interpolated; \"blend\": the gaits' dimensionless values interpolated too, the springs by Farley's k_leg.")
end

return M
