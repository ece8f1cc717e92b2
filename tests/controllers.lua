-- Controllers written in Lua (gait.controller, src/lua/lgait_control.c,
-- src/quadruped/actions.c): the paper's trot in Lua against the built-in
-- one, the run's status when a callback fails, and the limit cycle of a
-- gait the Lua trot runs.
local T = require "gait.test"

local TROT = "scripts/controllers/trot.lua"
local KEYS = { "t0", "t1", "x0", "x1", "speed", "height", "pitch", "peak_force", "peak_force_ground",
               "aerial_time", "positive_work" }
local LEG_KEYS = { "touchdown", "contact_time", "peak_force", "dy", "angle_touchdown", "excursion",
                   "length_touchdown", "length_rate_touchdown" }

local function worst_difference(r1, r2)
  local worst = 0
  local function cmp(x, y)
    if x == nil and y == nil then return end   -- a measure of the other gait
    local d = math.abs(x - y) / math.max(1, math.abs(x))
    if d > worst then worst = d end
  end
  for i = 1, #r1.strides do
    local s1, s2 = r1.strides[i], r2.strides[i]
    for _, k in ipairs(KEYS) do cmp(s1[k], s2[k]) end
    for l = 1, 4 do
      for _, k in ipairs(LEG_KEYS) do cmp(s1.legs[l][k], s2.legs[l][k]) end
    end
  end
  for _, k in ipairs{ "speed", "stride_frequency", "k_leg", "k_vert", "cot_work", "contact_time" } do
    cmp(r1[k], r2[k])
  end
  return worst
end

-- The goat lengthens its swing legs no earlier than the aerial phase
-- (lengthen = "aerial"): the trot's other branch.
for _, name in ipairs{ "horse_small", "chipmunk", "goat" } do
  T.test(name .. ": the Lua trot gives the built-in trot's run, every stride to 1e-12", function()
    local a = gait.animal(gait.find_animal(name))
    local r1 = gait.run(a, "trot", { strides = 20 })
    a.trot.controller = TROT
    local r2 = gait.run(a, "trot", { strides = 20 })
    T.equal(r1.status, "ok", r1.reason)
    T.equal(r2.status, "ok", tostring(r2.error or r2.reason))
    T.equal(r2.controller, "trot_lua")
    T.equal(#r2.strides, #r1.strides, "strides")
    T.less(worst_difference(r1, r2), 1e-12, "largest relative difference")
  end)
end

for _, name in ipairs{ "horse_small", "chipmunk" } do
  T.test(name .. ": the Lua gallop gives the built-in gallop's run, every stride to 1e-12", function()
    local a = gait.animal(gait.find_animal(name))
    local r1 = gait.run(a, "gallop", { strides = 20 })
    a.gallop.controller = "scripts/controllers/gallop.lua"
    local r2 = gait.run(a, "gallop", { strides = 20 })
    T.equal(r1.status, "ok", r1.reason)
    T.equal(r2.status, "ok", tostring(r2.error or r2.reason))
    T.equal(r2.controller, "gallop_lua")
    T.equal(#r2.strides, #r1.strides, "strides")
    T.less(worst_difference(r1, r2), 1e-12, "largest relative difference")
  end)
end

-- A controller whose event does `bad`; init sets the swing posture.
local function broken(name, bad, init_bad)
  return gait.controller{
    name = name,
    init = function(v)
      if init_bad then return init_bad(v) end
      -- Every foot meets the ground, so the first touchdown asks event.
      return { phase = { "retract", "retract", "retract", "retract" } }
    end,
    event = function(v, ev) return bad(v, ev) end,
  }
end

local function run_with(cname, opts)
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = cname
  return gait.run(a, "trot", opts or { strides = 3, settle = 0, max_time = 3 })
end

local CASES = {
  { "raises", function() error("my controller is broken") end, "my controller is broken" },
  { "returns NaN", function() return { hip = { { torque = 0 / 0 } } } end, "expected a finite number" },
  { "returns a wrong shape", function() return { hips = {} } end, "unknown field 'hips'" },
  { "returns a string", function() return "stance" end, "expected a table of decisions" },
  { "returns two laws", function() return { back = { torque = 1, pd = { angle = 0, omega_n = 1 } } } end,
    "exactly one law" },
  { "schedules the past", function(v) return { at = { [1] = v.t - 1 } } end, "expected a time after now" },
  { "loops", function() while true do end end, "budget" },
}

for _, case in ipairs(CASES) do
  T.test("a Lua controller that " .. case[1] .. " ends the run with status error and the reason", function()
    broken("bad_" .. case[1]:gsub("%W", "_"), case[2])
    -- The event callback runs at the first touchdown (a clock in slot 1
    -- would be another event: none is set).
    local r = run_with("bad_" .. case[1]:gsub("%W", "_"))
    T.equal(r.status, "error", r.reason)
    T.truthy(tostring(r.error):find(case[3], 1, true), "reason: " .. tostring(r.error))
    T.truthy(tostring(r.reason):find("controller", 1, true), "short reason: " .. tostring(r.reason))
  end)
end

T.test("an error in init ends the run before its first step", function()
  broken("bad_init", function() end, function() error("no start") end)
  local r = run_with("bad_init")
  T.equal(r.status, "error")
  T.equal(r.steps, 0)
  T.truthy(r.error:find("no start", 1, true), r.error)
  T.truthy(r.error:find("stack traceback", 1, true), "the traceback comes with it")
end)

T.test("a step callback that returns NaN ends the run with status error", function()
  gait.controller{ name = "bad_step", init = function() end, event = function() end,
                   step = function(v) return { back = v.t > 0.01 and 0 / 0 or 0 } end }
  local r = run_with("bad_step")
  T.equal(r.status, "error")
  T.truthy(r.error:find("step: back", 1, true), r.error)
end)

T.test("the interrupt flag inside a looping callback ends the run as interrupted", function()
  gait.controller{ name = "ctrl_c", init = function() return { phase = { "retract", "retract", "retract", "retract" } } end,
                   event = function() gait._raise_interrupt(); while true do end end }
  local r = run_with("ctrl_c")
  T.equal(r.status, "interrupted", r.reason)
end)

T.test("gait.controller refuses bad specs with the field named", function()
  T.errors(function() gait.controller{ name = "x" } end, "init: expected a function")
  T.errors(function() gait.controller{ name = "trot", init = print, event = print } end, "built%-in")
  T.errors(function() gait.controller{ name = "y", init = print, event = print, params = { gain = {} } } end,
    "taken")
  T.errors(function() gait.controller{ name = "z", init = print, event = print, colour = 1 } end, "unknown field")
  T.errors(function() run_with("no_such_controller") end, "no controller named")
end)

T.test("an added parameter's default is checked against its domain", function()
  T.errors(function()
    gait.controller{ name = "with_k", params = { k_extra = { domain = "nonneg", default = -1 } },
                     init = function() end, event = function() end }
  end, "k_extra: default: expected a number >= 0")
  local c = gait.controller{ name = "with_k", params = { k_extra = { domain = "nonneg", default = 0.5 } },
                             init = function() end, event = function() end }
  T.equal(c.params[1].name, "k_extra")
end)

T.test("added parameters come from controller_params, checked by their descriptors", function()
  local seen
  gait.controller{ name = "with_k2", params = { k_extra = { domain = "nonneg", default = 0.5 } },
                   init = function(v) seen = v.params.k_extra end, event = function() end }
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "with_k2"
  local o = { strides = 3, settle = 0, max_time = 0.05 }
  gait.run(a, "trot", o)
  T.equal(seen, 0.5, "the default")
  a.trot.controller_params = { k_extra = 2 }
  gait.run(a, "trot", o)
  T.equal(seen, 2, "the gait table's value")
  a.trot.controller_params = { k_extra = -1 }
  T.errors(function() gait.run(a, "trot", o) end, "k_extra: expected a number >= 0, got %-1")
  a.trot.controller_params = { k_exta = 1 }
  T.errors(function() gait.run(a, "trot", o) end, "k_exta: not a parameter of controller with_k2")
end)

local function same_multipliers(c1, c2)
  T.equal(#c2.multipliers, #c1.multipliers)
  for i = 1, #c1.multipliers do
    T.near(c2.multipliers[i].re, c1.multipliers[i].re, 1e-6, "multiplier " .. i)
    T.near(c2.multipliers[i].im, c1.multipliers[i].im, 1e-6, "multiplier " .. i)
  end
end

T.test("gait.cycle certifies the Lua trot with the built-in trot's multipliers to 1e-6", function()
  local a = gait.animal(gait.find_animal("horse_small"))
  local c1 = gait.cycle(a, "trot", { section = "touchdown", threads = 1 })
  a.trot.controller = TROT
  local c2 = gait.cycle(a, "trot", { section = "touchdown" })
  T.truthy(c1.found and c2.found, tostring(c2.reason))
  T.equal(c1.controller, "trot")
  T.equal(c2.controller, "trot_lua", "the cycle ran the Lua controller")
  T.truthy(c2.valid, "a valid gait")
  same_multipliers(c1, c2)
end)

-- The small dog's gallop: the Lua gallop keeps its clock in time slot 1,
-- the built-in one after the legs' retractions.  With the section state's
-- timers in another order, Newton's rounding differed at 1e-16 and the
-- finite-difference Jacobian (step 1e-6, events located to 1e-9 of a step)
-- took it to 1e-4 in the largest multiplier.
T.test("gait.cycle certifies the Lua gallop with the built-in gallop's multipliers to 1e-6", function()
  local a = gait.animal(gait.find_animal("dog_small"))
  local c1 = gait.cycle(a, "gallop", { section = "touchdown", threads = 1 })
  a.gallop.controller = "scripts/controllers/gallop.lua"
  local c2 = gait.cycle(a, "gallop", { section = "touchdown" })
  T.truthy(c1.found and c2.found, tostring(c2.reason))
  T.equal(c2.controller, "gallop_lua", "the cycle ran the Lua controller")
  T.truthy(c2.valid, "a valid gait")
  T.equal(c2.n, c1.n, "section state dimension")
  same_multipliers(c1, c2)
end)

T.test("a cycle's section state holds every pending time slot, the last ones too", function()
  -- The Lua gallop with its clock in slot 8 and the fore delay in slot 7.
  local src = T.read("scripts/controllers/gallop.lua")
  local moved, n = src:gsub("local CLOCK, FORE = 1, 2", "local CLOCK, FORE = 8, 7")
  T.equal(n, 1, "the slots' line in gallop.lua")
  moved = moved:gsub('name = "gallop_lua"', 'name = "gallop_late_slots"')
  local dir = T.tmpdir()
  T.write(dir .. "/late.lua", moved)
  local a = gait.animal(gait.find_animal("horse_small"))
  local c1 = gait.cycle(a, "gallop", { section = "touchdown", threads = 1 })
  a.gallop.controller = dir .. "/late.lua"
  local c2 = gait.cycle(a, "gallop", { section = "touchdown" })
  T.remove_tree(dir)
  T.truthy(c2.found, tostring(c2.reason))
  T.equal(c2.controller, "gallop_late_slots")
  T.equal(c2.n, c1.n, "section state dimension")
  local timers = {}
  for _, l in ipairs(c2.labels) do
    if l:find("^time to slot") then timers[#timers + 1] = l end
  end
  T.truthy(#timers >= 1, "a time slot in the section state")
  for _, l in ipairs(timers) do T.truthy(l == "time to slot 7" or l == "time to slot 8", l) end
  same_multipliers(c1, c2)
end)

T.test("gait.cycle of a failing Lua controller is not found, with the controller's reason", function()
  gait.controller{ name = "boom", init = function() error("boom in the cycle") end, event = function() end }
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "boom"
  local c = gait.cycle(a, "trot")
  T.equal(c.found, false)
  T.truthy(tostring(c.reason):find("boom in the cycle", 1, true), tostring(c.reason))
  T.errors(function() gait.cycle(a, "trot", { section = "aerial" }) end, "touchdown section only")
end)

T.test("a controller in a file loads in each gait.jobs worker's own state", function()
  local path = T.tmpdir() .. "/ctl.lua"
  T.write(path, "return dofile('" .. TROT .. "')")
  local a = gait.animal(gait.find_animal("horse_small"))
  local base = gait.run(a, "trot", { strides = 5, settle = 0 })
  local jobs = { { path = path }, { path = path } }
  local out = gait.jobs(jobs, function(job)
    local g = require "gait"
    local b = g.animal(g.find_animal("horse_small"))
    b.trot.controller = job.path
    local r = g.run(b, "trot", { strides = 5, settle = 0 })
    return { status = r.status, speed = r.speed, controller = r.controller }
  end, { threads = 2 })
  for i = 1, 2 do
    T.equal(out[i].status, "ok")
    T.equal(out[i].controller, "trot_lua")
    T.equal(out[i].speed, base.speed, "the built-in run's speed, bit for bit")
  end
end)

T.test("SIGINT while a callback loops ends the run as interrupted; the script goes on", function()
  local exe = rawget(_G, "GAIT_EXECUTABLE")
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  local script, out, err = dir .. "/s.lua", dir .. "/out", dir .. "/err"
  T.write(script, [[
gait.controller{ name = "spin", budget = 1e15,
  init = function() return { phase = { "retract", "retract", "retract", "retract" } } end,
  event = function() while true do end end }
local a = gait.animal(gait.find_animal("horse_small"))
a.trot.controller = "spin"
local r = gait.run(a, "trot", { strides = 3, settle = 0 })
print(r.status, r.error and r.error:match("^[^\n]*"))
print("after", gait.run(gait.animal(gait.find_animal("horse_small")), "trot", { strides = 3, settle = 0 }).status)
]])
  os.execute(string.format("sh -c %s", T.shq(string.format(
    "%s %s >%s 2>%s </dev/null & pid=$!; sleep 1.5; kill -INT $pid; wait $pid",
    T.shq(exe), T.shq(script), T.shq(out), T.shq(err)))))
  local o = T.read(out) or ""
  T.remove_tree(dir)
  T.truthy(o:find("^interrupted\t"), o)
  T.truthy(o:find("after\tok", 1, true), o)
end)

-- A search over the Lua trot: each thread loads the file in a Lua state of
-- its own (src/lua/lgait_workers.c); the candidates' parameters reach the
-- callbacks through the view.  The cycle certificate runs too (stability).
local function trot_search(ctl, threads, extra)
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = ctl
  local o = { params = { gain = { 0.8 * a.trot.gain, 1.2 * a.trot.gain },
                         ["pd.hip"] = { 0.8 * a.trot.pd.hip, 1.2 * a.trot.pd.hip } },
              population = 8, generations = 3, threads = threads, strides = 10, settle = 4, quiet = true,
              stability = true }
  for k, v in pairs(extra or {}) do o[k] = v end
  return gait.search(a, "trot", o), a
end

local function same_search(s1, s2, what)
  T.equal(s2.cost, s1.cost, what .. ": cost")
  for _, k in ipairs(s1.names) do T.equal(s2.params[k], s1.params[k], what .. ": best " .. k) end
  for _, k in ipairs{ "best", "mean", "spread" } do
    for g = 1, #s1.history[k] do T.equal(s2.history[k][g], s1.history[k][g], what .. ": history " .. k) end
  end
end

T.test("gait.search over the Lua trot: 1 and 2 threads bit-identical, and the built-in trot's search", function()
  local c = trot_search(nil, 1)
  local s1 = trot_search(TROT, 1)
  local s2 = trot_search(TROT, 2)
  same_search(s1, s2, "1 and 2 threads")
  same_search(c, s1, "built-in and Lua")
  -- The parameters reached the controller: the candidates' costs differ.
  T.truthy(s1.history.spread[1] > 0.1, "the first generation's spread " .. s1.history.spread[1])
  T.equal(s1.run.controller, "trot_lua", "the best run's controller")
end)

T.test("gait.search and gait.refine vary a parameter the controller declares (controller_params.k_pitch)", function()
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "scripts/controllers/pitch_trot.lua"
  local d = gait.search_defaults(a, "trot")
  T.same(d["controller_params.k_pitch"], { 0, 1.0 }, "the declared range: shift -0.5..0.5 about the default 0.5")
  T.equal(d["controller_params.pitch_dt"], nil, "a declared parameter without a range is not searched")
  local o = { params = { ["controller_params.k_pitch"] = { 0, 0.5 } }, population = 6, generations = 2,
              strides = 6, settle = 2, quiet = true }
  o.threads = 1
  local s1 = gait.search(a, "trot", o)
  o.threads = 2
  local s2 = gait.search(a, "trot", o)
  same_search(s1, s2, "1 and 2 threads")
  T.truthy(s1.history.spread[1] > 0, "k_pitch changes the cost")
  local b = s1:apply(a:copy())
  T.equal(b.trot.controller_params.k_pitch, s1.params["controller_params.k_pitch"], "s:apply")
  -- The search's cost of its best is gait.search's cost of that animal.
  local r = gait.refine(b, "trot", { params = { ["controller_params.k_pitch"] = { 0, 0.5 } }, evaluations = 4,
                                     strides = 6, settle = 2, threads = 2 })
  T.equal(r.start_cost, s1.cost, "the refinement's start is the search's best")
  T.truthy(r.cost <= r.start_cost, "the simplex keeps its best")
  T.equal(r.run.controller, "pitch_trot")
end)

T.test("a search's Lua controller must be a file; its declared names are checked", function()
  gait.controller{ name = "by_name", init = function() end, event = function() end }
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "by_name"
  T.errors(function() gait.search(a, "trot", { generations = 1, population = 2, params = { gain = { 1, 2 } } }) end,
           "must be the path of a %.lua file")
  a.trot.controller = "scripts/controllers/pitch_trot.lua"
  T.errors(function() gait.search(a, "trot", { generations = 1, population = 2, params = { ["controller_params.k_pich"] = { 0, 1 } } }) end,
           "unknown parameter 'controller_params.k_pich' %(not one the controller declares%)")
  a.trot.controller = nil
  T.errors(function() gait.search(a, "trot", { generations = 1, population = 2, params = { ["controller_params.k"] = { 0, 1 } } }) end,
           "the gait names no controller")
end)

T.test("gait.parameters_of lists the built-in rows, then the controller's declared ones", function()
  local c = gait.controller{ name = "declares", init = function() end, event = function() end,
    params = { k = { unit = "N/m", domain = "positive", dimension = "gain", default = 2, range = { "scale", 0.5, 3 } },
               j = { unit = "", domain = "fraction1" } } }
  local rows = gait.parameters_of("declares")
  T.equal(#rows, #gait.parameters + 2)
  for i, q in ipairs(gait.parameters) do T.equal(rows[i], q, "built-in row " .. i) end
  local j, k = rows[#gait.parameters + 1], rows[#gait.parameters + 2]   -- sorted by name
  T.equal(k.name, "controller_params.k")
  T.equal(k.field, "k")
  T.equal(k.unit, "N/m")
  T.equal(k.dimension, "gain")
  T.equal(k.domain.kind, "positive")
  T.equal(k.default, 2)
  T.same(k.range, { kind = "scale", a = 0.5, b = 3 })
  T.equal(k.searched.trot, true)
  T.equal(j.name, "controller_params.j")
  T.equal(j.required, true, "no default: the gait table must give it")
  T.equal(j.searched.trot, false)
  T.equal(#gait.parameters_of(c), #rows, "by the controller itself")
  T.equal(#gait.parameters_of(), #gait.parameters)
end)

T.test("a Lua controller's run state carries its held actions; one without them is refused", function()
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = TROT
  local c = gait.cycle(a, "trot", { section = "touchdown", check_strides = 0 })
  T.truthy(c.found, tostring(c.reason))
  local held = c.run_state.held
  T.equal(#held.actions, 10, "hips, lengths, back, neck")
  T.equal(#held.at, 8, "time slots")
  -- From its own state, the cycle is the fixed point again.
  local c2 = gait.cycle(a, "trot", { state = c.run_state, check_strides = 0 })
  T.truthy(c2.found, tostring(c2.reason))
  for i = 1, c.n do T.near(c2.x[i], c.x[i], 1e-8 * c.scale[i], "component " .. i) end
  c.run_state.held = nil
  T.errors(function() gait.cycle(a, "trot", { state = c.run_state }) end, "state: held: expected the controller's held actions")
  c.run_state.held = held
  held.actions[1] = { 9, 0, 0, 0 }
  T.errors(function() gait.cycle(a, "trot", { state = c.run_state }) end, "an action's kind: expected a whole number from 0 to 5")
end)

T.test("gait.family along k_leg under the Lua trot: the built-in trot's family", function()
  local function fam(ctl)
    local a = gait.animal(gait.find_animal("horse_small"))
    a.trot.controller = ctl
    return gait.family(a, "trot", { param = "k_leg", from = 0.98, to = 1.02, points = 3, threads = 1 })
  end
  local f1, f2 = fam(nil), fam(TROT)
  T.equal(#f2.points, #f1.points)
  for i, p in ipairs(f1.points) do
    local q = f2.points[i]
    T.truthy(p.found and q.found, "point " .. i .. " found")
    T.equal(q.valid, p.valid, "point " .. i .. " valid")
    T.equal(q.stable, p.stable, "point " .. i .. " stable")
    T.rel(q.speed, p.speed, 1e-9, "point " .. i .. " speed")
    -- Newton starts one return later under the Lua trot (its held actions
    -- are decided again under the point's parameters), and the
    -- finite-difference Jacobian moves by 1e-5 with its start.
    T.near(q.max_multiplier, p.max_multiplier, 1e-4, "point " .. i .. " max |multiplier|")
  end
end)

T.test("the view is read-only, its parameters a copy: a write ends the run with the reason", function()
  local a = gait.animal(gait.find_animal("horse_small"))
  local hip = a.trot.pd.hip
  for i, write in ipairs{ function(v) v.t = 0 end, function(v) v.legs[1].hip = 0 end,
                          function(v) v.legs[1].state.x = 1 end, function(v) v.params.pd.hip = 1 end } do
    gait.controller{ name = "writer" .. i, init = function(v) write(v) end, event = function() end }
    a.trot.controller = "writer" .. i
    local r = gait.run(a, "trot", { strides = 3, settle = 0, max_time = 0.05 })
    T.equal(r.status, "error")
    T.truthy(r.error:find("read-only", 1, true), r.error)
  end
  T.equal(a.trot.pd.hip, hip, "the animal's own value")
  local n, seen
  gait.controller{ name = "reader", event = function() end, init = function(v)
    n, seen = #v.legs, {}
    for k in pairs(v.params.pd) do seen[#seen + 1] = k end
  end }
  a.trot.controller = "reader"
  gait.run(a, "trot", { strides = 3, settle = 0, max_time = 0.05 })
  T.equal(n, 4, "#v.legs")
  T.truthy(#seen >= 5, "pairs over v.params.pd")
end)

T.test("an animal naming a controller file and its parameters saves, loads and runs it", function()
  local dir = T.tmpdir()
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "scripts/controllers/pitch_trot.lua"
  a.trot.controller_params = { k_pitch = 0.25 }
  a:save(dir .. "/h.lua")
  local b = gait.animal(dir .. "/h.lua")
  T.remove_tree(dir)
  T.equal(b.trot.controller, "scripts/controllers/pitch_trot.lua")
  T.equal(b.trot.controller_params.k_pitch, 0.25)
  local r1, r2 = gait.run(a, "trot", { strides = 5, settle = 0 }), gait.run(b, "trot", { strides = 5, settle = 0 })
  T.equal(r2.controller, "pitch_trot")
  T.equal(r2.speed, r1.speed, "the same run from the saved animal")
end)

T.test("a callback that runs another controlled run keeps its own budget after it", function()
  local inner_status
  gait.controller{ name = "inner", init = function() end, event = function() end }
  gait.controller{ name = "outer", budget = 1e5,
    init = function()
      local b = gait.animal(gait.find_animal("horse_small"))
      b.trot.controller = "inner"
      inner_status = gait.run(b, "trot", { strides = 3, settle = 0, max_time = 0.02 }).status
      while true do end
    end,
    event = function() end }
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = "outer"
  local r = gait.run(a, "trot", { strides = 3, settle = 0, max_time = 0.05 })
  T.equal(inner_status, "fell", "the inner run reached its time limit")
  T.equal(r.status, "error")
  T.truthy(r.error:find("budget", 1, true), r.error)
end)
