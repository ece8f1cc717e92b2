-- Families of limit cycles along a parameter (gait.family, lua/gait/family.lua).
--
-- On the reference hopper the apex map is h' = (e^2 - k) h + c, so along the
-- lift gain k the multiplier is e^2 - k and the family loses stability
-- where it passes -1, at k = 1 + e^2: the family must reproduce both.  On a
-- real trot, each point's cycle must be the one a fresh gait.cycle finds at
-- that point's parameters, at the held speed.
local T = require "gait.test"

local E, C = 0.6, 0.05

-- The hopper ---------------------------------------------------------------

T.test("hopper along the lift gain: the multiplier is e^2 - k at every point", function()
  local f = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 0, to = 2, points = 11 })
  T.equal(#f.points, 11)
  for _, p in ipairs(f.points) do
    T.truthy(p.found, p.reason)
    T.near(p.max_multiplier, math.abs(E * E - p.value), 1e-6, "k = " .. p.value)
    T.near(p.multipliers[1].re, E * E - p.value, 1e-6, "the sign too, k = " .. p.value)
    T.rel(p.height, C / (1 - E * E + p.value), 1e-6, "fixed point, k = " .. p.value)
    T.equal(p.stable, math.abs(E * E - p.value) < 1)
  end
end)

T.test("hopper: the boundary is where the multiplier passes -1, k = 1 + e^2, to 1 %", function()
  local f = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 0, to = 2, points = 6 })
  T.equal(f.boundary.kind, "unstable")
  T.equal(f.boundary.side, "to")
  T.near(f.boundary.value, 1 + E * E, 0.01 * (1 + E * E))
  -- Walking the other way, the same boundary is on the `from` side.
  local g = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 2, to = 0, points = 6 })
  T.equal(g.boundary.side, "from")
  T.near(g.boundary.value, 1 + E * E, 0.01 * (1 + E * E))
  -- Bisection alone (no interpolation of the multiplier: a threshold the
  -- bracket's ends straddle) still brackets the boundary within tolerance.
  T.less(math.abs(f.boundary.good - f.boundary.bad), 0.01 * (1 + E * E))
  T.truthy(f.boundary.good < 1 + E * E and f.boundary.bad > 1 + E * E, "bracket")
end)

T.test("hopper: stable_below moves the boundary to where |e^2 - k| crosses it", function()
  local f = gait.family({ restitution = E, lift = C }, "hopper",
    { param = "lift_gain", from = 0, to = 2, points = 6, stable_below = 0.5 })
  T.near(f.boundary.value, 0.5 + E * E, 0.01 * (0.5 + E * E))
  -- The multiplier passes 0.5 on the way down too, at k = e^2 - 0.5 < 0:
  -- outside the range, so the `from` side holds no boundary.
  T.equal(f.boundary.side, "to")
end)

T.test("hopper: 1 and 2 threads give bit-identical points", function()
  local a = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 0, to = 2, points = 6, threads = 1 })
  local b = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 0, to = 2, points = 6, threads = 2 })
  for i, p in ipairs(a.points) do
    T.equal(p.max_multiplier, b.points[i].max_multiplier)
    T.equal(p.height, b.points[i].height)
  end
  T.equal(a.boundary.value, b.boundary.value)
end)

T.test("bad options are errors naming the option", function()
  local h = { restitution = E, lift = C }
  T.errors(function() gait.family(h, "hopper", { param = "nosuch", from = 0, to = 1 }) end, "param")
  T.errors(function() gait.family(h, "hopper", { param = "lift_gain", from = 1, to = 1 }) end, "from, to")
  T.errors(function() gait.family(h, "hopper", { param = "lift_gain", from = 0, to = 1, points = 1 }) end, "points")
  T.errors(function() gait.family(h, "hopper", { param = "lift_gain", from = 0, to = 1, thread = 2 }) end, "unknown option 'thread'")
  local a = gait.animal("goat")
  T.errors(function() gait.family(a, "trot", { param = "stride_frequency", from = 0.9, to = 1.1 }) end, "gallop")
  T.errors(function() gait.family(a, "trot", { param = "trot.nosuch", from = 0.9, to = 1.1 }) end, "trot.nosuch")
end)

-- A real trot ---------------------------------------------------------------

-- The goat's trot along k_leg, from its own springs to 4 % stiffer: two
-- points, each with its speed re-solved (stable_below = 2 keeps the walk
-- from bisecting for a boundary, which is the hopper's test).
local function goat_family(threads)
  return gait.family(gait.animal("goat"), "trot",
    { param = "k_leg", from = 1, to = 1.04, points = 2, stable_below = 2, threads = threads })
end

local fam1
local function family1()
  fam1 = fam1 or goat_family(1)
  return fam1
end

-- "Fresh": Newton from the neighbouring point's cycle (the base from the
-- animal's own start), at the point's parameters set by hand, without the
-- family's secant on the targets.  Not from the stored start at every
-- point: a start off the family can settle onto another orbit (the goat
-- of 2026-12-20 did at k_leg x 1.04: max |multiplier| 1.08 against the
-- family's 0.97; today's goat lands on the family's own there).
T.test("goat trot along k_leg: each point is the cycle a fresh gait.cycle finds there", function()
  local f = family1()
  T.equal(#f.points, 2)
  for i, p in ipairs(f.points) do
    T.truthy(p.found, p.reason)
    local a = gait.animal("goat")
    a.fore.stiffness = a.fore.stiffness * p.value
    a.hind.stiffness = a.hind.stiffness * p.value
    a.trot.fore_target, a.trot.hind_target = p.fore_target, p.hind_target
    local c = i == 1 and gait.cycle(a, "trot", { threads = 2 })
      or gait.cycle(a, "trot", { threads = 2, state = f.points[i - 1].state, settle = 0 })
    T.truthy(c.found, c.reason)
    T.truthy(i == 1 or c.iterations > 0, "Newton had work to do")
    T.less(c.residual, 1e-8)
    T.less(p.residual, 1e-8)
    T.near(c.max_multiplier, p.max_multiplier, 1e-5, "max |multiplier| at k_leg x " .. p.value)
    for j = 1, 4 do
      T.near(c.multipliers[j].modulus, p.multipliers[j].modulus, 1e-5, "multiplier " .. j)
    end
    T.rel(c.speed, p.speed, 1e-6)
    T.rel(c.period, p.period, 1e-6)
  end
end)

T.test("goat trot along k_leg: the speed is held within 0.5 % and k_leg follows the springs", function()
  local f = family1()
  local a = gait.animal("goat")
  T.rel(f.target_speed, gait.cycle(a, "trot").speed, 1e-9, "the target is the base cycle's speed")
  for _, p in ipairs(f.points) do
    T.less(math.abs(p.speed - f.target_speed) / f.target_speed, 0.005, "speed at " .. p.value)
    T.rel(p.k_leg_ratio, p.k_leg / gait.farley_k_leg(a.mass), 1e-12)
    T.equal(#p.duty_factor, 4)
    T.truthy(p.cot > 0 and p.cot_work > 0)
  end
  -- A stiffer spring at the same speed: a stiffer leg and a shorter contact.
  T.truthy(f.points[2].k_leg > f.points[1].k_leg, "k_leg grows with the springs")
  -- The targets are re-solved where the speed left its tolerance (1e-3);
  -- today's goat holds it to 4e-4 at x 1.04 without.
  local p2 = f.points[2]
  T.truthy(p2.target_factor ~= f.points[1].target_factor or
    math.abs(p2.speed - f.target_speed) <= 1e-3 * f.target_speed, "the targets were re-solved where they had to be")
end)

T.test("goat trot along k_leg: 1 and 2 threads give bit-identical points", function()
  local a, b = family1(), goat_family(2)
  T.equal(#a.points, #b.points)
  for i, p in ipairs(a.points) do
    local q = b.points[i]
    for _, k in ipairs{ "value", "max_multiplier", "speed", "k_leg", "k_vert", "stride_frequency", "cot", "cot_work",
                        "residual", "period", "target_factor" } do
      T.equal(p[k], q[k], k .. " at point " .. i)
    end
  end
end)

T.test("the family prints as a table and writes its CSV atomically", function()
  local f = family1()
  local text = tostring(f)
  T.truthy(text:find("goat trot along k_leg", 1, true), text)
  T.truthy(text:find("boundary:", 1, true), text)
  local dir = T.tmpdir()
  local path = f:csv(dir .. "/f.csv")
  local fh = assert(io.open(path))
  local head = fh:read("l")
  local rows = 0
  for _ in fh:lines() do rows = rows + 1 end
  fh:close()
  T.truthy(head:find("^animal,gait,param,value,found,max_multiplier"), head)
  T.equal(rows, #f.points)
  T.remove_tree(dir)
end)

T.test("Ctrl-C returns the points so far", function()
  local exe = rawget(_G, "GAIT_EXECUTABLE")
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  T.write(dir .. "/s.lua", [[
io.stderr:write("started\n")
local f = gait.family(gait.animal("goat"), "trot", { param = "k_leg", from = 0.5, to = 2, points = 25, threads = 1 })
local found = 0
for _, p in ipairs(f.points) do if p.found then found = found + 1 end end
print(tostring(f.interrupted), #f.points, found)
]])
  os.execute(string.format("sh -c %s", T.shq(string.format(
    "%s %s >%s 2>%s </dev/null & pid=$!; i=0; while [ $i -lt 200 ] && ! grep -q started %s; do sleep 0.1; i=$((i+1)); done; " ..
    "sleep 1; kill -INT $pid; wait $pid",
    T.shq(exe), T.shq(dir .. "/s.lua"), T.shq(dir .. "/out"), T.shq(dir .. "/err"), T.shq(dir .. "/err")))))
  local out = T.read(dir .. "/out") or ""
  T.remove_tree(dir)
  local flag, n, found = out:match("^(%a+)\t(%d+)\t(%d+)")
  T.equal(flag, "true", out)
  -- Fewer than the 26 points (25 and the base) of a finished walk; none
  -- when the signal came during the base's own cycle (a loaded machine).
  T.truthy(tonumber(n) < 26, out)
  T.truthy(tonumber(found) <= tonumber(n), out)
end)

T.test("fam:plot draws max |multiplier| along the family (gnuplot)", function()
  local f = gait.family({ restitution = E, lift = C }, "hopper", { param = "lift_gain", from = 0, to = 2, points = 5 })
  local dir = T.tmpdir()
  local path, msg = f:plot{ output = dir .. "/f.png" }
  if not path then T.remove_tree(dir); T.skip(tostring(msg)) end
  local png = T.read(path) or ""
  T.remove_tree(dir)
  T.equal(png:sub(1, 8), "\137PNG\r\n\26\n")
  T.errors(function() f:plot(3) end, "fam:plot")
end)
