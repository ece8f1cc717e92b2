-- Controlled runs: outcomes, step-size independence of the measures, and
-- what a run reports when it fails.
local T = require "gait.test"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"

T.test("the small horse's stance torque off: it falls, with a reason", function()
  local a = gait.animal "horse_small"
  a.trot.gain = 0
  local r = a:trot{ strides = 20 }
  T.equal(r.status, "fell")
  T.truthy(r.reason and #r.reason > 0, "a reason")
  T.equal(r.periodic, false)
end)

T.test("the small horse at half its leg stiffness falls, with a reason", function()
  local a = gait.animal "horse_small"
  a.fore.stiffness = a.fore.stiffness / 2
  a.hind.stiffness = a.hind.stiffness / 2
  local r = a:trot{ strides = 20 }
  T.equal(r.status, "fell")
  T.truthy(r.reason:find("at t = "), r.reason)
end)

T.test("horse trot at 0.4 ms and at 0.2 ms: every measure within 1 %", function()
  local a = gait.animal "horse_small"
  local coarse = a:trot{ strides = 20, settle = 20, dt = 4e-4 }
  local fine = a:trot{ strides = 20, settle = 20, dt = 2e-4 }
  T.equal(coarse.status, "ok")
  T.equal(fine.status, "ok")
  for _, k in ipairs{ "speed", "stride_frequency", "contact_time", "peak_force", "dy", "k_leg", "k_vert",
                      "touchdown_angle", "cot", "aerial_fraction" } do
    T.rel(coarse[k], fine[k], 1e-2, k)
  end
  for l = 1, 4 do T.rel(coarse.duty_factor[l], fine.duty_factor[l], 1e-2, "duty factor " .. l) end
end)

T.test('lengthen = "aerial": trotting swing legs stay short through the other pair\'s stance', function()
  -- Samples where both legs of one pair stand and a leg of the other pair
  -- swings: how far that swing leg is from its swing length, in L0.
  local function longest_swing_leg(mode)
    local a = gait.animal "dog_small"
    a.trot.lengthen = mode
    local r = a:trot{ strides = 6, settle = 4, trace = true }
    T.equal(r.status, "ok", r.reason)
    local tr = r:trace()
    local slide = {}   -- each leg's lower-leg slide coordinate, from the model's layout
    for l, leg in ipairs(r.layout.legs) do slide[l] = leg.slide end
    local pair = { 1, 2, 2, 1 }
    local short = (a.trot.swing_length - 1) * a.leg_length
    local worst = -math.huge
    for i = 1, #tr.t do
      for l = 1, 4 do
        local other_stands = true
        for k = 1, 4 do
          if pair[k] ~= pair[l] and not (tr.phase[k][i] == 0 and tr.force_y[k][i] > 0) then other_stands = false end
        end
        if tr.phase[l][i] == 1 and other_stands then worst = math.max(worst, (tr.q[slide[l]][i] - short) / a.leg_length) end
      end
    end
    return worst
  end
  T.less(longest_swing_leg("aerial"), 0.02, "within 2 % of L0 of the swing length")
  -- The control: lengthening by the hip's angle alone does lengthen some
  -- swing legs while the other pair stands.
  T.truthy(longest_swing_leg("swing") > 0.1, "the hip-angle rule lengthens during the other pair's stance")
end)

T.test("a run reports its strides, settling and measures in SI", function()
  local a = gait.animal "horse_small"
  local r = a:trot{ strides = 5, settle = 3 }
  T.equal(r.status, "ok")
  T.equal(#r.strides, 8)
  T.equal(r.settle, 3)
  T.equal(r.measured, 5)
  T.truthy(r.speed > 0 and r.k_leg > 0 and r.cot > 0)
  T.equal(r.hind_excursion, nil)
  for _, s in ipairs(r.strides) do T.less(s.t0, s.t1) end
  T.truthy(tostring(r):find("kN/m"), "the printer shows paper units")
end)

-- The summary of a fall against the run's own records: the strides it
-- completed, where the fall came, and what the measures were taken from.
local function summary_agrees(r)
  local text = tostring(r)
  local done = #r.strides
  T.truthy(text:find("^gait%.run: %S+ trot, fell %("), text)
  T.truthy(text:find(r.reason, 1, true), "the reason: " .. text)
  for _, s in ipairs(r.strides) do T.less(s.t1, r.time + 1e-12, "a recorded stride ends before the fall") end
  if done < r.settle then
    T.truthy(text:find(("fell in stride %d of the %d settling strides"):format(done + 1, r.settle), 1, true), text)
  else
    T.truthy(text:find(("fell in measured stride %d of %d, after %d settling"):format(done - r.settle + 1,
      r.strides_asked, r.settle), 1, true), text)
  end
  T.truthy(not text:find("strides measured after", 1, true), "no claim of a full protocol: " .. text)
  return text
end

T.test("a fall's summary says when, why, where in the protocol and what was measured", function()
  local a = gait.animal "horse_small"
  a.trot.gain = 0
  local r = a:trot{ strides = 20 }
  summary_agrees(r)
  -- The goat of 2026-12-20 without stance torque falls before its first
  -- stride ends (today's stored goat completes one).
  a = gait.animal(here .. "/data/stored_1220/goat.lua")
  a.trot.gain = 0
  r = a:trot{ strides = 20 }
  T.equal(#r.strides, 0)
  local text = summary_agrees(r)
  T.truthy(text:find("no stride complete, nothing measured", 1, true), text)
  -- Falling in the measured strides: a ground too soft from stride 4 on
  -- (the same goat: today's trots on through it).
  local b = gait.animal(here .. "/data/stored_1220/goat.lua")
  r = b:trot{ strides = 3, settle = 2, disturb = { at_stride = 3, ground_stiffness = 0.02 } }
  T.equal(r.status, "fell")
  T.less(r.settle, #r.strides, "it fell after the settling")
  text = summary_agrees(r)
  T.truthy(text:find(("measures below from %d strides after %d settling"):format(r.measured, r.settle), 1, true), text)
  T.equal(r.measured, #r.strides - r.settle)
  -- Stopped during the settling with strides complete: those are measured.
  r = b:trot{ strides = 3, settle = 4, max_time = 1.1 }
  T.equal(r.status, "fell")
  T.less(0, #r.strides); T.less(#r.strides, r.settle + 1)
  text = summary_agrees(r)
  T.truthy(text:find(("measures below from the %d strides it completed, all settling"):format(#r.strides), 1, true), text)
end)

-- A CSV of plain fields (gait writes no quoted ones) into its header and
-- columns keyed by the header's names, numbers read back as numbers.
local function read_csv(path)
  local text = assert(T.read(path), path)
  local header, cols, n = nil, {}, 0
  for line in text:gmatch("([^\n]*)\n") do
    local fields = {}
    for f in (line .. ","):gmatch("([^,]*),") do fields[#fields + 1] = f end
    if not header then
      header = fields
      for _, h in ipairs(header) do cols[h] = {} end
    else
      n = n + 1
      T.equal(#fields, #header, "row " .. n .. " has a field per column")
      for i, h in ipairs(header) do cols[h][n] = fields[i] ~= "" and tonumber(fields[i]) or nil end
    end
  end
  return header, cols, n
end

T.test("r:csv without a trace: read back by its header, units in it, the feet by name", function()
  local a = gait.animal "goat"
  local r = a:trot{ strides = 3, settle = 1 }
  local dir = T.tmpdir()
  T.equal(r:csv(dir .. "/run.csv"), dir .. "/run.csv")
  local header, col, n = read_csv(dir .. "/run.csv")
  for _, h in ipairs(header) do T.truthy(h:find(" %[[%w/]+%]$"), "a unit in " .. h) end
  for _, leg in ipairs{ "hind_left", "hind_right", "fore_left", "fore_right" } do
    T.truthy(col[leg .. ".force_y [N]"], leg .. "'s vertical force")
  end
  T.truthy(not table.concat(header, ","):find("foot"), "no foot1..4: " .. table.concat(header, ","))
  -- The trace it ran again for is the one a traced run keeps, bit for bit.
  local traced = a:trot{ strides = 3, settle = 1, trace = true }:trace()
  T.equal(n, traced.n)
  for i = 1, n, 97 do
    T.equal(col["t [s]"][i], traced.t[i]); T.equal(col["com_y [m]"][i], traced.com_y[i])
    T.equal(col["hind_left.angle [rad]"][i], traced.q[6][i])
  end
  T.equal(col["t [s]"][n], r.time, "the last row at the run's end")
  -- Physics through the file: over the run the feet's vertical impulse is
  -- the weight's impulse plus the change of vertical momentum.
  local impulse, t = 0, col["t [s]"]
  for i = 2, n do
    local f0, f1 = 0, 0
    for _, leg in ipairs{ "hind_left", "hind_right", "fore_left", "fore_right" } do
      f0 = f0 + col[leg .. ".force_y [N]"][i - 1]; f1 = f1 + col[leg .. ".force_y [N]"][i]
    end
    impulse = impulse + 0.5 * (f0 + f1) * (t[i] - t[i - 1])
  end
  local m = r.model
  local s0 = m:state(); for i = 1, #s0.q do s0.q[i] = col[header[3 + i]][1]; s0.qd[i] = col[header[3 + #s0.q + i]][1] end
  local s1 = m:state(); for i = 1, #s1.q do s1.q[i] = col[header[3 + i]][n]; s1.qd[i] = col[header[3 + #s1.q + i]][n] end
  local dp = select(2, m:momentum(s1)) - select(2, m:momentum(s0))
  local weight = r.mass * gait.defaults.gravity * (t[n] - t[1])
  T.rel(impulse, weight + dp, 0.01, "vertical impulse = M g T + change of momentum")
  -- The per-stride file: one row per stride, the measured ones marked.
  T.equal(r:strides_csv(dir .. "/strides.csv"), dir .. "/strides.csv")
  local sh, sc, sn = read_csv(dir .. "/strides.csv")
  for _, h in ipairs(sh) do T.truthy(h:find(" %[[%w/]+%]$"), "a unit in " .. h) end
  T.equal(sn, #r.strides)
  local measured = 0
  for i = 1, sn do
    measured = measured + sc["measured [1]"][i]
    T.equal(sc["speed [m/s]"][i], r.strides[i].speed)
    T.equal(sc["fore_right.contact_time [s]"][i], r.strides[i].legs[4].contact_time)
    if i > 1 then T.equal(sc["t0 [s]"][i], sc["t1 [s]"][i - 1], "strides follow each other") end
  end
  T.equal(measured, r.measured)
  T.equal(sc["measured [1]"][1], 0, "the settling stride is not measured")
  T.remove_tree(dir)
end)

T.test("bad run options are errors naming the option", function()
  local a = gait.animal "horse_small"
  T.errors(function() a:trot{ strides = 0 } end, "strides: expected a whole number from 3 to 100000, got 0")
  T.errors(function() a:trot{ strides = 1e9 } end, "strides: expected a whole number from 3 to 100000")
  T.errors(function() a:trot{ dt = 0 } end, "dt: expected a step in %[1e%-6, 0.05%] s, got 0")
  T.errors(function() a:trot{ dt = 1 } end, "dt: expected a step in %[1e%-6, 0.05%] s, got 1")
  T.errors(function() a:trot{ stides = 3 } end, "unknown option 'stides'")
  T.errors(function() gait.run(a, "canter") end, 'gait: expected "trot" or "gallop", got canter')
end)

-- Two results of one run, every field: strides, measures, state.
local function same_run(x, y, what)
  local function walk(p, q, path)
    if type(p) ~= type(q) then T.fail(string.format("%s: %s: %s against %s", what, path, type(p), type(q))) end
    if type(p) == "table" then
      for k, v in pairs(p) do
        if k ~= "model" and k ~= "subject" and k ~= "layout" and k ~= "opts" then walk(v, q[k], path .. "." .. tostring(k)) end
      end
      for k in pairs(q) do
        if p[k] == nil and k ~= "model" then T.fail(string.format("%s: %s.%s only in one", what, path, tostring(k))) end
      end
    elseif type(p) == "number" then
      if not (p == q or (p ~= p and q ~= q)) then
        T.fail(string.format("%s: %s: %.17g against %.17g", what, path, p, q))
      end
    elseif type(p) ~= "userdata" and p ~= q then
      T.fail(string.format("%s: %s: %s against %s", what, path, tostring(p), tostring(q)))
    end
  end
  walk(x, y, "r")
end

T.test("gait.runs: each run is gait.run's to the last bit, batched, on 1 and 2 threads", function()
  local a = gait.animal "horse_small"
  local list = {}
  -- A sweep of the gain and of the limb springs (one body: one batch,
  -- each run with its own springs), the goat (another body: its own
  -- batch), one that falls, and one under a controller written in Lua
  -- (run alone).
  for i = 1, 9 do
    local b = a:copy()
    b.trot.gain = a.trot.gain * (0.84 + 0.04 * i)
    if i % 3 == 0 then
      b.fore.stiffness, b.hind.stiffness = b.fore.stiffness * (0.9 + 0.03 * i), b.hind.stiffness * (1.1 - 0.02 * i)
    end
    list[#list + 1] = b
  end
  local fall = a:copy()
  fall.trot.gain = 0
  list[#list + 1] = fall
  list[#list + 1] = gait.animal "goat"
  local lua_ctl = a:copy()
  lua_ctl.trot.controller = here .. "/../scripts/controllers/trot.lua"
  list[#list + 1] = lua_ctl
  local opts = { strides = 5, settle = 2 }
  local one = {}
  for i, b in ipairs(list) do one[i] = gait.run(b, "trot", opts) end
  T.equal(one[10].status, "fell")
  for _, threads in ipairs{ 1, 2 } do
    local rs = gait.runs(list, "trot", { strides = 5, settle = 2, threads = threads })
    T.equal(#rs, #list)
    for i = 1, #list do
      same_run(one[i], rs[i], string.format("threads %d, run %d", threads, i))
      T.equal(getmetatable(rs[i]), getmetatable(one[i]))
      T.equal(rs[i].animal, list[i].name)
    end
    T.same(rs[1].opts, opts, "a run's options as gait.run's (threads not among them)")
  end
end)

T.test("gait.runs: a run's csv runs it again with a trace, as gait.run's does", function()
  local a = gait.animal "goat"
  local rs = gait.runs({ a, a:copy() }, "trot", { strides = 3, settle = 1, threads = 2 })
  local path = os.tmpname()
  rs[2]:csv(path)
  local f = assert(io.open(path))
  local header = f:read("l")
  f:close()
  os.remove(path)
  T.truthy(header:find("^t %[s%],com_x"), header)
end)

T.test("gait.runs: models the same but for their springs share a batch, no other", function()
  local a = gait.animal "horse_small"
  local b = a:copy()
  b.fore.stiffness = b.fore.stiffness * 1.2
  local c = a:copy()
  c.leg_length = c.leg_length * 1.01
  local ma, mb, mc = gait.quadruped(a, { gait = "trot" }), gait.quadruped(b, { gait = "trot" }), gait.quadruped(c, { gait = "trot" })
  T.equal(gait.core._same_model(ma, gait.quadruped(a:copy(), { gait = "trot" })), true)
  T.equal(gait.core._same_model(ma, mb), false)
  T.equal(gait.core._same_model(ma, mb, false), true)
  T.equal(gait.core._same_model(ma, mc, false), false)
  T.errors(function() gait.core._runs({ ma, mc }, "trot", { a.trot, c.trot }, {}) end,
    "runs: 2: its model is not the first's %(other than in its springs%)")
end)

T.test("gait.runs: bad input is an error naming it", function()
  local a = gait.animal "goat"
  T.errors(function() gait.runs({}, "trot") end, "gait.runs: expected a list of animals, got an empty table")
  T.errors(function() gait.runs({ a }, "canter") end, [[gait.runs: 1: gait: expected "trot" or "gallop", got canter]])
  T.errors(function() gait.runs({ a, 7 }, "trot") end, "gait.runs: 2: expected an animal")
  T.errors(function() gait.runs({ a }, "trot", { trace = true }) end, "gait.runs: 1: opts: unknown option 'trace'")
  T.errors(function() gait.runs({ a }, "trot", { threads = 0 }) end, "runs: threads: expected a whole number from 1 to 64, got 0")
  T.errors(function() gait.runs({ a }, "trot", { strides = 2 }) end, "runs: strides: expected a whole number from 3 to 100000, got 2")
end)
