-- gait.scale: an animal moved to another size by dynamic similarity.  The
-- dimensionless groups are written out here from their physics, not read
-- from the module's table of units, so a wrong exponent there fails here.
local T = require "gait.test"

local G = gait.defaults.gravity
local sqrt = math.sqrt

-- Every numeric leaf of t as path -> value.
local function leaves(t, path, out)
  out = out or {}
  for k, v in pairs(t) do
    local p = path and (path .. "." .. k) or k
    if type(v) == "table" then leaves(v, p, out) else out[p] = v end
  end
  return out
end

-- The dimensionless groups of an animal: each field over its unit made of
-- M, L0 and g (U = sqrt(g L0) a speed, Tu = sqrt(L0/g) a time).
local function groups(a)
  local M, L = a.mass, a.leg_length
  local U, Tu = sqrt(G * L), sqrt(L / G)
  local W = M * G                         -- a weight
  local out = {
    ["fore.k L0/(M g)"] = a.fore.stiffness * L / W,
    ["hind.k L0/(M g)"] = a.hind.stiffness * L / W,
    ["ground.k L0/(M g)"] = a.ground.stiffness * L / W,
    ["ground.c Tu/M"] = a.ground.damping * Tu / M,
    ["dt/Tu"] = a.dt / Tu,
    ["density L0^3/M"] = a.density.trunk * L ^ 3 / M,
  }
  local per = { speed = 1 / U, time = 1 / Tu, rate = Tu, gain = 1 / (M * U) }
  for _, g in ipairs{ "trot", "gallop" } do
    local t = a[g]
    if t then
      out[g .. ".speed/U"] = t.speed / U
      out[g .. ".neck/(M g L0)"] = t.neck_stiffness / (W * L)
      out[g .. ".back/(M g L0)"] = t.back_stiffness / (W * L)
      out[g .. ".start.speed/U"] = t.start.speed / U
      out[g .. ".start.vy/U"] = t.start.vy / U
      out[g .. ".start.height/L0"] = t.start.height / L
      for _, p in ipairs(gait.parameters) do
        local group, key = p.name:match("^(%a+)%.(.+)$")
        local v = group and t[group] and t[group][key] or (not group and t[p.name])
        if type(v) == "number" then out[g .. "." .. p.name .. " (" .. p.dimension .. ")"] = v * (per[p.dimension] or 1) end
      end
    end
  end
  return out
end

local function close(x, y, tol)
  return math.abs(x - y) <= tol * math.max(math.abs(x), math.abs(y), 1e-300)
end

T.test("scale: there and back is the identity to 1e-12 for every field of every stored animal", function()
  for _, name in ipairs(gait.paper_animals) do
    local a = gait.animal(name)
    local b = gait.scale(a, { mass = a.mass * 3.7, leg_length = a.leg_length * 0.45 })
    local c = gait.scale(b, { mass = a.mass, leg_length = a.leg_length })
    local la, lc = leaves(a), leaves(c)
    la.description, lc.description = nil, nil
    for k, v in pairs(la) do
      if type(v) == "number" then
        if not close(lc[k], v, 1e-12) then T.fail(("%s: %s: %s back as %s"):format(name, k, v, tostring(lc[k]))) end
      else
        T.equal(lc[k], v, name .. ": " .. k)
      end
    end
    for k in pairs(lc) do T.truthy(la[k] ~= nil, name .. ": " .. k .. " appeared") end
  end
end)

T.test("scale: every dimensionless group is unchanged to 1e-12, every dimensional field changed", function()
  for _, name in ipairs(gait.paper_animals) do
    local a = gait.animal(name)
    local b = gait.scale(a, { mass = a.mass * 0.2, leg_length = a.leg_length * 1.9 })
    local ga, gb = groups(a), groups(b)
    local n = 0
    for k, v in pairs(ga) do
      n = n + 1
      if not close(gb[k], v, 1e-12) then T.fail(("%s: %s was %.17g, scaled %.17g"):format(name, k, v, gb[k])) end
    end
    T.less(20, n, name .. ": groups compared")
    T.rel(b.mass, a.mass * 0.2, 1e-15)
    T.rel(b.leg_length, a.leg_length * 1.9, 1e-15)
    T.truthy(b.trot.gain ~= a.trot.gain and b.dt ~= a.dt, name .. ": gain and dt changed")
  end
end)

T.test("scale: the result is an animal that saves and loads back the same", function()
  local b = gait.scale("goat", { mass = 60, leg_length = 0.6, name = "goat60" })
  T.equal(getmetatable(b), getmetatable(gait.animal "goat"), "an animal object")
  T.equal(b.name, "goat60")
  local dir = T.tmpdir()
  local path = dir .. "/goat60.lua"
  b:save(path)
  local c = gait.animal(path)
  T.remove_tree(dir)
  local lb, lc = leaves(b), leaves(c)
  for k, v in pairs(lb) do T.equal(lc[k], v, k) end
end)

T.test("scale: mass alone gives the leg length of geometric similarity", function()
  local a = gait.animal "goat"
  local b = gait.scale(a, { mass = 8 * a.mass })
  T.rel(b.leg_length, 2 * a.leg_length, 1e-15)
  T.rel(b.density.trunk, a.density.trunk, 1e-15)
end)

-- Dynamic similarity: with every field scaled, dt too, the discrete run in
-- units of L0, M and sqrt(L0/g) is the same map; the only difference is
-- the rounding of the scaled inputs (1e-16 relative), grown by the run's
-- sensitivity over 30 strides.  1e-9 leaves that room and is a thousand
-- times below what a 0.1 % change of dt alone does (about 6e-6).
T.test("scale: a goat at 1.5 x mass, leg by 1.5^(1/3), trots with the original's dimensionless measures", function()
  local a = gait.animal "goat"
  local b = gait.scale(a, { mass = 1.5 * a.mass, leg_length = a.leg_length * 1.5 ^ (1 / 3) })
  local function measures(x, r)
    local L = x.leg_length
    local m = { frequency = r.stride_frequency * sqrt(L / G), froude = r.speed / sqrt(G * L) }
    for i = 1, 4 do m["duty factor " .. i] = r.duty_factor[i] end
    return m
  end
  local ra, rb = a:trot{ strides = 20 }, b:trot{ strides = 20 }
  T.truthy(ra.ok ~= false and rb.periodic and rb.valid, "the scaled trot runs periodic and valid")
  T.equal(#rb.strides, #ra.strides, "strides")
  local ma, mb = measures(a, ra), measures(b, rb)
  for k, v in pairs(ma) do T.rel(mb[k], v, 1e-9, k) end
  -- The same comparison fails when the step is not scaled: the test can fail.
  local c = b:copy()
  c.dt = a.dt * 1.001 * sqrt(b.leg_length / a.leg_length)
  local mc = measures(c, c:trot{ strides = 20 })
  T.truthy(not close(mc.frequency, ma.frequency, 1e-7), "a step 0.1 % off is seen")
end)

T.test("scale: bad arguments are refused naming the argument", function()
  local a = gait.animal "goat"
  T.errors(function() gait.scale(a, { mass = 0 }) end, "gait.scale: mass: expected a body mass in %(0, 1e6%] kg, got 0")
  T.errors(function() gait.scale(a, { mass = -3 }) end, "mass: expected .*got %-3")
  T.errors(function() gait.scale(a, { mass = 0 / 0 }) end, "mass: expected .*got nan")
  T.errors(function() gait.scale(a, { mass = math.huge }) end, "mass: expected .*got inf")
  T.errors(function() gait.scale(a, { mass = "heavy" }) end, "mass: expected .*got \"heavy\"")
  T.errors(function() gait.scale(a, { leg_length = 0 }) end, "leg_length: expected a leg length in %(0, 100%] m, got 0")
  T.errors(function() gait.scale(a, { leg_length = 500 }) end, "leg_length: expected .*got 500")
  T.errors(function() gait.scale(a, { mass = 30, leg_length = 0 / 0 }) end, "leg_length: expected .*got nan")
  T.errors(function() gait.scale(a, { mas = 30 }) end, "gait.scale: mas: unknown option")
  T.errors(function() gait.scale(a, {}) end, "expected mass or leg_length")
  T.errors(function() gait.scale(a) end, "argument 2")
  T.errors(function() gait.scale(42, { mass = 1 }) end, "gait.scale: animal: expected an animal")
  T.errors(function() gait.scale(a, { mass = 30, name = "no spaces" }) end, "name: expected a name")
  -- A leg absurd for the mass: the body's density moved by over 100 x.
  T.errors(function() gait.scale(a, { mass = 1e-3, leg_length = 1e-6 }) end,
    "gait.scale: leg_length: expected a leg length for 0.001 kg within a factor 4.64 of goat's")
  T.errors(function() gait.scale(a, { mass = a.mass, leg_length = 5 * a.leg_length }) end, "leg_length: .*got 2.4")
  -- A geometrically similar size whose step leaves the schema's domain:
  -- named by the animal check.
  T.errors(function() gait.scale(a, { leg_length = 3e-6 }) end, "dt: expected a time step")
end)

------------------------------------------------------------------------------
-- gait.allometric

local function between(x, a, b, tol)
  local lo, hi = math.min(a, b), math.max(a, b)
  local slack = tol * math.max(math.abs(lo), math.abs(hi), 1e-300)
  return x >= lo - slack and x <= hi + slack
end

-- groups() without the fields allometric takes from the nearer animal or
-- from Farley's law rather than interpolating.
local function interpolated_groups(a)
  local g = groups(a)
  for _, k in ipairs{ "fore.k L0/(M g)", "hind.k L0/(M g)", "ground.k L0/(M g)", "ground.c Tu/M", "dt/Tu" } do
    g[k] = nil
  end
  return g
end

-- A group of a gait (the controller, its stiffnesses and start) rather than
-- of the body; the judged speed is neither: it is interpolated either way.
local function of_gait(k)
  return (k:find("^trot%.") or k:find("^gallop%.")) and not k:find("^%a+%.speed/U$")
end

T.test("allometric: at each stored animal's mass it is that animal (dimensionless values to 1e-12)", function()
  for _, name in ipairs(gait.paper_animals) do
    local a = gait.animal(name)
    for _, how in ipairs{ "nearer", "blend" } do
      local b = gait.allometric{ mass = a.mass, controller = how }
      T.rel(b.leg_length, a.leg_length, 0.1, name .. ": leg length within 10 %")
      T.rel(b.leg_length, a.leg_length, 1e-12, name .. ": leg length at a node")
      for k, v in pairs(a.mass_fraction) do T.rel(b.mass_fraction[k], v, 1e-12, name .. ": mass_fraction." .. k) end
      for k, v in pairs(groups(a)) do
        if not close(groups(b)[k], v, 1e-12) then
          T.fail(("%s (%s): %s %.17g, allometric %.17g"):format(name, how, k, v, groups(b)[k]))
        end
      end
    end
  end
end)

-- Half-way in log mass between the goat and the small horse: the body is
-- interpolated, and each gait with its springs is one neighbour's (the
-- default) or interpolated too ("blend").
T.test("allometric: between two animals the body lies between theirs, the gaits and springs are the nearer's", function()
  local g, h = gait.animal "goat", gait.animal "horse_small"
  local mass = sqrt(g.mass * h.mass) * 1.01   -- a little nearer the horse
  local b = gait.allometric{ mass = mass }
  local c = gait.allometric{ mass = mass, controller = "blend" }
  local w = math.log(mass / g.mass) / math.log(h.mass / g.mass)
  T.rel(b.leg_length, math.exp(math.log(g.leg_length) + w * math.log(h.leg_length / g.leg_length)), 1e-12, "leg length")
  T.equal(c.leg_length, b.leg_length, "the body does not depend on the rule")
  T.truthy(b.description:find("springs of horse_small", 1, true), b.description)
  local gg, gh, gb, gc = interpolated_groups(g), interpolated_groups(h), interpolated_groups(b), interpolated_groups(c)
  local n, m = 0, 0
  for k, v in pairs(gb) do
    if gg[k] and gh[k] then
      if of_gait(k) then
        m = m + 1
        T.rel(v, gh[k], 1e-12, k .. ": the nearer's")
        T.rel(gc[k], gg[k] + w * (gh[k] - gg[k]), 1e-9, k .. ": blended")
      else
        n = n + 1
        if not between(v, gg[k], gh[k], 1e-12) then T.fail(("%s: %.6g not between %.6g and %.6g"):format(k, v, gg[k], gh[k])) end
        T.rel(v, gg[k] + w * (gh[k] - gg[k]), 1e-9, k .. ": interpolated")
        T.rel(gc[k], v, 1e-12, k .. ": the same with the blend")
      end
    end
  end
  T.less(2, n, "body groups compared")
  local ns = 0
  for k, v in pairs(g.shape) do
    if type(v) == "number" then
      ns = ns + 1
      T.rel(b.shape[k], v + w * (h.shape[k] - v), 1e-12, "shape." .. k .. ": interpolated")
    end
  end
  T.less(8, ns, "shape fields compared")
  T.less(20, m, "gait groups compared")
  for k, v in pairs(b.mass_fraction) do T.truthy(between(v, g.mass_fraction[k], h.mass_fraction[k], 1e-12), k) end
  local W, Wh = b.mass * G, h.mass * G
  for _, limb in ipairs{ "fore", "hind" } do
    -- the nearer's springs by similarity: k L0 / (M g) kept
    T.rel(b[limb].stiffness * b.leg_length / W, h[limb].stiffness * h.leg_length / Wh, 1e-12, limb .. ".stiffness")
    -- blended: Farley's k_leg times the interpolated ratio to it
    local ratio = g[limb].stiffness / (715 * g.mass ^ 0.67) + w * (h[limb].stiffness / (715 * h.mass ^ 0.67) -
      g[limb].stiffness / (715 * g.mass ^ 0.67))
    T.rel(c[limb].stiffness, 715 * mass ^ 0.67 * ratio, 1e-12, limb .. ".stiffness, blended")
  end
end)

T.test("allometric: outside the stored masses the leg length follows the power law fitted to all six", function()
  local lm, ll = {}, {}
  for i, name in ipairs(gait.paper_animals) do
    local a = gait.animal(name)
    lm[i], ll[i] = math.log(a.mass), math.log(a.leg_length)
  end
  -- least squares in log-log, by its closed form
  local n, sx, sy, sxx, sxy = #lm, 0, 0, 0, 0
  for i = 1, n do sx, sy, sxx, sxy = sx + lm[i], sy + ll[i], sxx + lm[i] ^ 2, sxy + lm[i] * ll[i] end
  local slope = (n * sxy - sx * sy) / (n * sxx - sx * sx)
  local icept = (sy - slope * sx) / n
  for _, case in ipairs{ { 0.02, "chipmunk" }, { 2000, "horse_large" } } do
    local b = gait.allometric{ mass = case[1] }
    T.rel(b.leg_length, math.exp(icept + slope * math.log(case[1])), 1e-9, case[1] .. " kg leg length")
    local ge, gb = interpolated_groups(gait.animal(case[2])), interpolated_groups(b)
    -- (the judged speeds follow their own law, tested below)
    ge["trot.speed/U"], ge["gallop.speed/U"] = nil, nil
    for k, v in pairs(ge) do T.rel(gb[k], v, 1e-12, case[1] .. " kg: " .. k .. " from the end animal") end
    -- the springs too: the end animal's by similarity
    for _, k in ipairs{ "fore.k L0/(M g)", "hind.k L0/(M g)" } do
      T.rel(groups(b)[k], groups(gait.animal(case[2]))[k], 1e-12, case[1] .. " kg: " .. k)
    end
  end
  local b = gait.allometric{ mass = 60, leg_length = 0.6, name = "goat60" }
  T.equal(b.leg_length, 0.6, "a given leg length is kept")
  T.equal(b.name, "goat60")
end)

-- Leave-one-out: the atlas without one of the four inner animals, an animal
-- generated at its mass by the default rule, its trot run without tuning
-- (10 settling + 20 measured strides; "ok" is a run that neither fell nor
-- tipped past the pitch limit).  The rule is one for all four: no mass
-- chooses how it is made.  With the stored gaits of 2026-12-24 the blend
-- ("blend") falls at the small horse's 134 kg (doc/animals.md), so this
-- test can fail on the choice of rule, not only on the stored gaits.
T.test("allometric: leave-one-out, the inner animals' masses trot 20 strides upright untuned", function()
  for _, leave in ipairs{ "dog_small", "dog_large", "goat", "horse_small" } do
    local list = {}
    for _, n in ipairs(gait.paper_animals) do if n ~= leave then list[#list + 1] = n end end
    local a = gait.allometric{ mass = gait.animal(leave).mass, animals = list }
    T.truthy(not a.description:find(leave, 1, true), leave .. " is not in the atlas")
    local r = a:trot{ strides = 20 }
    T.equal(r.status, "ok", leave .. ": " .. tostring(r.reason))
    T.less(19, r.measured or #r.strides, leave .. ": strides measured")
  end
end)

T.test("allometric: each gait and the springs are the nearer neighbour's by similarity; \"blend\" interpolates them", function()
  local a = gait.allometric{ mass = 60 }
  local b = gait.allometric{ mass = 60, controller = "blend" }
  T.truthy(a.description:find("between goat and horse_small", 1, true), a.description)
  -- The nearer of the two in log mass.
  local g, h = gait.animal("goat"), gait.animal("horse_small")
  local nearer, other = h, g
  if math.abs(math.log(60 / g.mass)) < math.abs(math.log(h.mass / 60)) then nearer, other = g, h end
  T.truthy(a.description:find("gaits and springs of " .. nearer.name, 1, true), a.description)
  T.truthy(b.description:find("gaits blended", 1, true), b.description)
  local s = gait.scale(nearer, { mass = 60, leg_length = a.leg_length })
  local o = gait.scale(other, { mass = 60, leg_length = a.leg_length })
  for _, k in ipairs{ "gain", "fore_target", "delay", "swing_length", "neck_stiffness", "back_stiffness" } do
    T.rel(a.trot[k], s.trot[k], 1e-12, "trot." .. k)
    T.rel(a.gallop[k] or 0, s.gallop[k] or 0, 1e-12, "gallop." .. k)
    T.truthy(between(b.trot[k], s.trot[k], o.trot[k], 1e-12), "blended trot." .. k)
  end
  T.rel(a.trot.pd.leg, s.trot.pd.leg, 1e-12)
  T.rel(a.gallop.period, s.gallop.period, 1e-12)
  T.rel(a.fore.stiffness, s.fore.stiffness, 1e-12, "fore springs by similarity")
  T.rel(a.hind.stiffness, s.hind.stiffness, 1e-12, "hind springs by similarity")
  T.truthy(a.fore.stiffness ~= b.fore.stiffness, "the blend's springs differ")
  T.equal(a.trot.speed, b.trot.speed, "the judged speed is interpolated by either rule")
  T.equal(a.gallop.speed, b.gallop.speed, "the judged speed is interpolated by either rule")
  T.errors(function() gait.allometric{ mass = 60, controller = "mix" } end, 'controller: expected "nearer" or "blend"')
end)

T.test("allometric: bad arguments are refused naming the argument", function()
  T.errors(function() gait.allometric(25) end, "gait.allometric: expected a table")
  T.errors(function() gait.allometric{} end, "mass: expected a body mass in %[0.02, 2000%] kg, got nil")
  T.errors(function() gait.allometric{ mass = 0.01 } end, "mass: expected .*got 0.01")
  T.errors(function() gait.allometric{ mass = 5000 } end, "mass: expected .*got 5000")
  T.errors(function() gait.allometric{ mass = 0 / 0 } end, "mass: expected .*got nan")
  T.errors(function() gait.allometric{ mass = 10, leg_length = -1 } end, "leg_length: expected .*got %-1")
  T.errors(function() gait.allometric{ mass = 10, leg = 1 } end, "leg: unknown option")
  T.errors(function() gait.allometric{ mass = 10, animals = { "goat" } } end, "animals: expected at least two")
  T.errors(function() gait.allometric{ mass = 10, animals = { "goat", "no_such_animal" } } end, "animals%[2%]")
  T.errors(function() gait.allometric{ mass = 10, animals = "goat" } end, "animals: expected a list")
  T.errors(function() gait.allometric{ mass = 10, name = "a b" } end, "name: expected a name")
  -- A leg absurd for the mass: more than 100^(1/3) times the atlas's law.
  T.errors(function() gait.allometric{ mass = 0.05, leg_length = 50 } end,
    "gait.allometric: leg_length: expected a leg length for 0.05 kg within a factor 4.64 of the atlas's 0.0353 m")
  T.errors(function() gait.allometric{ mass = 1000, leg_length = 0.3 } end, "leg_length: .*got 0.3")
  T.truthy(gait.allometric{ mass = 1000, leg_length = 0.5 }, "a short leg within the range is allowed")
end)

-- Table 1's speeds, read from doc/design/table1.csv, not from the animals.
local function table1_speeds()
  local rows = {}
  for line in io.lines("doc/design/table1.csv") do
    if not line:match("^#") and not line:match("^animal,") then
      local f = {}
      for x in line:gmatch("[^,]+") do f[#f + 1] = x end
      rows[#rows + 1] = { name = f[1], mass = tonumber(f[2]), trot = tonumber(f[6]), gallop = tonumber(f[11]) }
    end
  end
  return rows
end

-- Least squares of ln y on ln x by its closed form: the slope.
local function slope(xs, ys)
  local n, sx, sy, sxx, sxy = #xs, 0, 0, 0, 0
  for i = 1, n do
    local x, y = math.log(xs[i]), math.log(ys[i])
    sx, sy, sxx, sxy = sx + x, sy + y, sxx + x * x, sxy + x * y
  end
  return (n * sxy - sx * sy) / (n * sxx - sx * sx)
end

T.test("allometric: speeds are Table 1's at its masses, and outside follow the power law fitted to Table 1's", function()
  local rows = table1_speeds()
  T.equal(#rows, 6, "Table 1's rows")
  local ms, by = {}, { trot = {}, gallop = {} }
  for i, r in ipairs(rows) do
    local a = gait.animal(r.name)
    ms[i], by.trot[i], by.gallop[i] = r.mass, r.trot, r.gallop
    for _, g in ipairs{ "trot", "gallop" } do
      T.equal(a[g].speed, r[g], r.name .. " " .. g .. ": the stored speed is Table 1's")
      T.rel(gait.allometric{ mass = r.mass }[g].speed, r[g], 1e-12, r.name .. " " .. g .. " at its mass")
    end
  end
  local chip, horse = rows[1], rows[6]
  for _, g in ipairs{ "trot", "gallop" } do
    local b = slope(ms, by[g])
    T.less(0.1, b, g .. " speed exponent")
    T.less(b, 0.2, g .. " speed exponent: below Froude similarity's 0.2 (Table 1's Froude numbers fall with mass)")
    for _, M in ipairs{ 0.02, 0.05, 0.1 } do
      T.rel(gait.allometric{ mass = M }[g].speed, chip[g] * (M / chip.mass) ^ b, 1e-9, M .. " kg " .. g)
    end
    for _, M in ipairs{ 700, 1000, 2000 } do
      T.rel(gait.allometric{ mass = M }[g].speed, horse[g] * (M / horse.mass) ^ b, 1e-9, M .. " kg " .. g)
    end
    -- The law, not Froude similarity from the end animal: they differ by
    -- (M / M_end)^(b - 0.2) times the leg's ratio, several per cent at 0.05 kg.
    local a = gait.allometric{ mass = 0.05 }
    local similar = chip[g] * math.sqrt(a.leg_length / 0.048)
    T.truthy(math.abs(a[g].speed / similar - 1) > 0.02, g .. ": not the chipmunk's Froude number")
  end
end)

T.test("scripts/allometry.lua: one generated trot, its table row, pass counts and CSV; bad masses refused", function()
  local exe = rawget(_G, "GAIT_EXECUTABLE")
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  local p = io.popen(string.format("%s scripts/allometry.lua --out %s --masses 0.5 --gaits trot --no-stored " ..
    "--no-figures --no-tune 2>&1", T.shq(exe), T.shq(dir)))
  local out = p:read("a")
  T.truthy(p:close(), out)
  local text = T.read(dir .. "/allometry/table.txt") or ""
  T.truthy(text:find("\nm0_5 +0%.5 +0%.0%d%d +trot +no +%a+"), text)
  T.truthy(text:find("trot   of 1 generated:", 1, true), text)
  local csv = T.read(dir .. "/allometry/runs.csv") or ""
  local n = 0
  for line in csv:gmatch("[^\n]+") do if line:find("^m0_5,true,0.5,") then n = n + 1 end end
  T.equal(n, 1, csv)
  T.remove_tree(dir)
  local p2 = io.popen(string.format("%s scripts/allometry.lua --masses 1,-2 2>&1", T.shq(exe)))
  local msg = p2:read("a")
  T.equal(p2:close(), nil, msg)
  T.truthy(msg:find('--masses: expected body masses in kg, got "-2"', 1, true), msg)
end)
