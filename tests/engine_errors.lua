-- Bad model descriptions: each gets one error naming the body and field,
-- never a crash or a half-built model.
local T = require "gait.test"

local function base()
  return {
    gravity = 9.81,
    bodies = {
      { name = "trunk", joint = "free", at = {0, 1}, mass = 10, inertia = 1 },
      { name = "thigh", parent = "trunk", joint = "pin", at = {0, 0}, mass = 1, inertia = 0.01,
        com = {0, -0.2} },
      { name = "shank", parent = "thigh", joint = "slide", at = {0, -0.4}, axis = {0, -1}, mass = 0.5,
        inertia = 0.005, spring = { stiffness = 1000, rest = 0, damping = 1 } },
    },
    feet = { { body = "shank", at = {0, -0.4} } },
  }
end

local function with(edit)
  local d = base()
  edit(d)
  return function() return gait.model(d) end
end

T.test("the base description builds", function()
  local m = gait.model(base())
  T.equal(#m:coordinates(), 5)
  T.same(m:coordinates(), { "trunk.x", "trunk.y", "trunk.angle", "thigh.angle", "shank.slide" })
end)

local cases = {
  { "negative mass", function(d) d.bodies[2].mass = -1 end,
    "bodies%[2%] %(thigh%): mass: expected a positive finite number, got %-1" },
  { "zero mass", function(d) d.bodies[2].mass = 0 end,
    "bodies%[2%] %(thigh%): mass: expected a positive finite number, got 0" },
  { "zero inertia", function(d) d.bodies[3].inertia = 0 end,
    "bodies%[3%] %(shank%): inertia: expected a positive finite number, got 0" },
  { "NaN mass", function(d) d.bodies[1].mass = 0 / 0 end,
    "bodies%[1%] %(trunk%): mass: expected a finite number, got [-]?nan" },
  { "infinite inertia", function(d) d.bodies[1].inertia = math.huge end,
    "bodies%[1%] %(trunk%): inertia: expected a finite number, got inf" },
  { "string mass", function(d) d.bodies[2].mass = "heavy" end,
    "bodies%[2%] %(thigh%): mass: expected a number, got string 'heavy'" },
  { "missing mass", function(d) d.bodies[2].mass = nil end,
    "bodies%[2%] %(thigh%): mass: expected a number, got nothing" },
  { "missing name", function(d) d.bodies[2].name = nil end,
    "bodies%[2%]: name: expected a string, got nothing" },
  { "parent that does not exist", function(d) d.bodies[2].parent = "torso" end,
    "bodies%[2%] %(thigh%): parent: expected the name of a body, got 'torso' %(no such body%)" },
  { "parent listed later", function(d) d.bodies[2].parent = "shank" end,
    "bodies%[2%] %(thigh%): parent: expected a body listed earlier, got 'shank' %(listed later, as bodies%[3%]%)" },
  { "free joint below the root", function(d) d.bodies[2].joint = "free" end,
    "bodies%[2%] %(thigh%): joint: expected pin, slide or fixed below another body, got free" },
  { "unknown joint type", function(d) d.bodies[2].joint = "hinge" end,
    "bodies%[2%] %(thigh%): joint: expected free, pin, slide or fixed, got string 'hinge'" },
  { "slide with a zero axis", function(d) d.bodies[3].axis = {0, 0} end,
    "bodies%[3%] %(shank%): axis: expected a nonzero vector, got {0, 0}" },
  { "slide without an axis", function(d) d.bodies[3].axis = nil end,
    "bodies%[3%] %(shank%): axis: expected a vector {x, y}, got nothing" },
  { "malformed vector", function(d) d.bodies[2].com = {0} end,
    "bodies%[2%] %(thigh%): com: expected a vector {x, y}, got table" },
  { "negative spring stiffness", function(d) d.bodies[3].spring.stiffness = -5 end,
    "bodies%[3%] %(shank%): spring.stiffness: expected a finite number >= 0, got %-5" },
  { "unknown body field", function(d) d.bodies[2].masss = 1 end,
    "bodies%[2%] %(thigh%): unknown field 'masss'" },
  { "duplicate name", function(d) d.bodies[3].name = "thigh" end,
    "bodies%[3%] %(thigh%): name: expected a unique name, got a second 'thigh'" },
  { "foot on a missing body", function(d) d.feet[1].body = "paw" end,
    "feet%[1%]: body: expected the name of a body, got 'paw'" },
  { "negative ground stiffness", function(d) d.ground = { stiffness = -1 } end,
    "ground.stiffness: expected a finite number >= 0, got %-1" },
  { "negative gravity", function(d) d.gravity = -9.81 end,
    "gravity: expected a finite number >= 0, got %-9.81" },
  { "no bodies", function(d) d.bodies = {} end,
    "bodies: expected at least one body, got none" },
  { "a body that is not a table", function(d) d.bodies[2] = 42 end,
    "bodies%[2%]: expected a table, got number" },
}

for _, c in ipairs(cases) do
  T.test("bad description: " .. c[1], function()
    T.errors(with(c[2]), c[3])
  end)
end

T.test("simulate: bad options are errors, not runs", function()
  local m = gait.model(base())
  T.errors(function() m:simulate{ duration = -1 } end, "duration: expected a positive number")
  T.errors(function() m:simulate{ duration = 1, dt = 0 } end, "dt: expected a step in %(0, duration")
  T.errors(function() m:simulate{ duration = 1, dt = 2 } end, "dt: expected a step in %(0, duration")
  T.errors(function() m:simulate{ duration = 1, integrator = "euler" } end,
    "integrator: expected \"rk4\" or \"adaptive\", got 'euler'")
  T.errors(function() m:simulate{ duration = 1e9 } end, "duration: expected a positive number")
  local s = m:state()
  s.q[1] = 0 / 0
  T.errors(function() m:simulate{ duration = 1, state = s } end, "state: q%[1%]: expected a finite number")
  s.q = { 1, 2 }
  T.errors(function() m:simulate{ duration = 1, state = s } end, "state: q: expected 5 numbers, got 2")
end)

T.test("a state driven to infinity ends as diverged, with the time", function()
  local m = gait.model{ gravity = 0, bodies = {
    { name = "b", joint = "slide", axis = {1, 0}, mass = 1, inertia = 1,
      -- A negative effective spring cannot be described, so use a huge speed.
    } } }
  local s = m:state()
  s.qd[1] = 1e308
  local r = m:simulate{ state = s, duration = 1, dt = 0.1 }
  T.equal(r.status, "diverged")
  T.truthy(r.reason:find("not finite at t = "), r.reason)
end)
