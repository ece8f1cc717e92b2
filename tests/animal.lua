-- gait.animal: loading the six animal files, the sandbox, schema errors,
-- editing, copying and saving.
local T = require "gait.test"
local gait = require "gait"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local root = here:match("^(.*)/tests$") or "."
local bad = here .. "/animal_bad/"

-- Table 1 of Herr, Huang & McMahon (2002): mass (kg), L0 (m), limb stiffness (N/m).
local TABLE1 = {
  chipmunk    = { 0.115, 0.048,    97,    77 },
  dog_small   = { 5.09,  0.20,   1900,  1200 },
  dog_large   = { 23.9,  0.50,   2900,  1900 },
  goat        = { 25.2,  0.48,   4900,  2700 },
  horse_small = { 134,   0.75,  18000,  9100 },
  horse_large = { 676,   1.53,  37000, 22000 },
}
local NAMES = gait.paper_animals

local function read(path) return assert(T.read(path)) end
local write = T.write

local function exists(path)
  local f = io.open(path, "r")
  if f then f:close() end
  return f ~= nil
end

local tmpdir, rmdir_all = T.tmpdir, T.remove_tree
local function listdir(p)
  local out, h = {}, io.popen("ls -A '" .. p .. "'")
  for l in h:lines() do out[#out + 1] = l end
  h:close()
  return out
end

-- The small horse's file as first written (the D5 set of control-notes.md,
-- frozen in tests/animal_bad/ because searches rewrite animals/), with one
-- textual change: a bad variant in a temp file, in step with the schema.
local SRC = root .. "/tests/animal_bad/horse_small_d5.lua"
local function variant(from, to, n)
  local text, count = read(SRC):gsub(from, to, n or 1)
  assert(count >= 1, "variant: pattern not found: " .. from)
  local base = os.tmpname()   -- created by mkstemp: remove it, use a .lua beside it
  os.remove(base)
  local p = base .. ".lua"
  write(p, text)
  return p, text
end

-- Line (1-based) of the first line of text that contains plain string s.
local function line_with(text, s)
  local n = 0
  for l in (text .. "\n"):gmatch("([^\n]*)\n") do
    n = n + 1
    if l:find(s, 1, true) then return n end
  end
end

local function esc(s) return (s:gsub("%p", "%%%0")) end

-- Plain data of an animal (no metatables), for comparisons.
local function plain(v)
  if type(v) ~= "table" then return v end
  local t = {}
  for k, x in next, v do t[k] = plain(x) end
  return t
end

------------------------------------------------------------------------------

T.test("gait.paper_animals: Table 1's six, smallest first", function()
  local n = 0
  for _ in pairs(TABLE1) do n = n + 1 end
  T.equal(#NAMES, n)
  for i, name in ipairs(NAMES) do
    T.truthy(TABLE1[name], name .. " is in Table 1")
    if i > 1 then T.less(TABLE1[NAMES[i - 1]][1], TABLE1[name][1], "by mass") end
  end
end)

T.test("all six animal files load with their Table 1 values", function()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local t1 = TABLE1[n]
    T.equal(a.name, n)
    T.equal(a.mass, t1[1], n .. " mass")
    T.equal(a.leg_length, t1[2], n .. " L0")
    -- The trot's search tunes the limb springs for Farley's k_leg, as the
    -- paper did, from Table 1's within +-40 %; a donor's springs come by
    -- their ratio to its own Table 1 values and the rule moves them +-10 %
    -- more, so they may end 1.6 times Table 1's (the large dog's, from
    -- the goat's trot).  A factor of two either way is a search run away.
    for _, leg in ipairs{ { "fore", t1[3] }, { "hind", t1[4] } } do
      local ratio = a[leg[1]].stiffness / leg[2]
      T.truthy(ratio > 0.5 and ratio < 2, string.format("%s %s stiffness: %.4g N/m, %.3g x Table 1's %.4g",
        n, leg[1], a[leg[1]].stiffness, ratio, leg[2]))
    end
    T.truthy(type(a.trot) == "table" and type(a.gallop) == "table", n .. " has both gaits")
    T.equal(getmetatable(a).__name, "gait.animal")
    T.truthy(a:check())
  end
end)

T.test("the files' dimensionless control sets convert to SI as stated", function()
  -- D5 gain 0.4705 M sqrt(g L0) = 171 N s and delay 0.0203 sqrt(L0/g) = 5.6 ms
  -- for the small horse (control-notes.md); C1's 0.0395 N s for the chipmunk.
  local h = gait.animal(root .. "/tests/animal_bad/horse_small_d5.lua")
  T.rel(h.trot.gain, 0.4705 * 134 * math.sqrt(9.81 * 0.75), 1e-3)
  T.rel(h.trot.delay, 0.0056, 0.01)
  T.rel(h.trot.pd.hip, 63.8, 1e-3)
  T.rel(h.gallop.period, 0.268, 1e-2)
  local c = gait.animal(root .. "/tests/animal_bad/chipmunk_c1.lua")
  T.rel(c.trot.gain, 0.0395, 1e-2)
  T.equal(c.dt, 1e-4)
  T.rel(c.trot.delay, 0.0136, 1e-2)
  -- Table 1 targets with r x omega in the trot (control-notes, third
  -- experiment), each stored target within the factor 1.5 of Table 1's that
  -- the searches' ranges and trims allow (the paper's hind target lies above
  -- the fore; a searched trot need not keep that order: the goat's of
  -- 2026-12-24 runs with its hind target 1 % below its fore).
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local t1 = gait.starting(gait.animal(n), "trot").trot
    T.equal(a.trot.foot_speed, "current", n)
    T.less(t1.fore_target, t1.hind_target, n .. ": Table 1's hind target above fore (the paper)")
    for _, k in ipairs{ "fore_target", "hind_target" } do
      T.less(math.abs(math.log(a.trot[k] / t1[k])), math.log(1.5), n .. ": " .. k .. " near Table 1's")
    end
  end
end)

T.test("tostring is a compact summary with units", function()
  local s = tostring(gait.animal "horse_large")
  T.truthy(s:find("horse_large", 1, true), s)
  T.truthy(s:find("676 kg", 1, true), s)
  T.truthy(s:find("L0 1.53 m", 1, true), s)
  local a = gait.animal "horse_large"
  T.truthy(s:find(string.format("fore %.3g / hind %.3g kN/m", a.fore.stiffness / 1e3, a.hind.stiffness / 1e3), 1, true), s)
  T.truthy(s:find("trot 3.9 m/s", 1, true) and s:find("gallop 5.8 m/s", 1, true), s)
end)

T.test("a path loads as well as a name", function()
  local a = gait.animal(root .. "/animals/goat.lua")
  T.equal(a.name, "goat")
  T.equal(a.mass, 25.2)
end)

T.test("a missing animal is a clear error", function()
  T.errors(function() gait.animal "no_such_animal" end, "no animal 'no_such_animal'")
  T.errors(function() gait.animal(bad .. "no_such_file.lua") end, "no_such_file%.lua")
  T.errors(function() gait.animal(42) end, "expected an animal name, a file path or a table, got 42")
end)

T.test("a syntax error names the file and line", function()
  T.errors(function() gait.animal(bad .. "syntax.lua") end, "syntax%.lua:5: '}' expected")
end)

T.test("a file that does not return a table", function()
  T.errors(function() gait.animal(bad .. "not_table.lua") end,
    "not_table%.lua: expected the animal file to return a table, got 42")
end)

T.test("an error raised by the file keeps its line", function()
  T.errors(function() gait.animal(bad .. "raises.lua") end, "raises%.lua:3: leg length not decided yet")
end)

T.test("the sandbox: no io, os, require, load, dofile, debug, string.dump", function()
  local cases = {
    { "os_execute.lua", "os_execute%.lua:3: attempt to index a nil value %(global 'os'%)" },
    { "io_open.lua", "io_open%.lua:2: attempt to index a nil value %(global 'io'%)" },
    { "require.lua", "require%.lua:2: attempt to call a nil value %(global 'require'%)" },
    { "load.lua", "load%.lua:2: attempt to call a nil value %(global 'load'%)" },
    { "dofile.lua", "dofile%.lua:2: attempt to call a nil value %(global 'dofile'%)" },
    { "debug.lua", "debug%.lua:3: attempt to index a nil value %(global 'debug'%)" },
    { "string_dump.lua", "string_dump%.lua:2: attempt to call a nil value %(field 'dump'%)" },
    { "string_method_dump.lua", "string_method_dump%.lua:3: attempt to call a nil value" },
  }
  for _, c in ipairs(cases) do
    local msg = T.errors(function() gait.animal(bad .. c[1]) end, c[2], c[1])
    T.truthy(msg:find("sandbox", 1, true), c[1] .. ": the message says why: " .. msg)
  end
  T.truthy(not exists("animal_bad_pwned"), "os.execute did not run")
  -- the string metatable is restored after a sandboxed run, error or not
  T.equal(type(("").dump), "function")
  T.equal(("abc"):upper(), "ABC")
end)

T.test("an endless loop stops at the instruction limit", function()
  -- the instruction limit, or on a slow host (valgrind) the wall-clock net
  T.errors(function() gait.animal(bad .. "loop.lua") end, "loop%.lua:%d: %a+ limit.- exceeded: an animal file must be plain data")
  -- and the caller's own code is not limited afterwards
  local n = 0
  for i = 1, 2e7 do n = n + i end
  T.truthy(n > 0)
end)

-- Field errors: `path:line: field.path: expected ..., got ...`, with the line
-- of the field in the file.
T.test("a missing field names the field and the table's line", function()
  local p, text = variant("\n    head_depth = [^\n]*", "")
  local msg = T.errors(function() gait.animal(p) end,
    "^" .. esc(p) .. ":%d+: shape%.head_depth: expected a positive number, got nil %(missing%)$")
  T.equal(tonumber(msg:match(":(%d+):")), line_with(text, "shape = {"))
  os.remove(p)
end)

T.test("a string where a number belongs", function()
  local p, text = variant("    neck = 0.45,", '    neck = "long",')
  local msg = T.errors(function() gait.animal(p) end,
    "^" .. esc(p) .. ":%d+: shape%.neck: expected a positive number, got \"long\" %(a string%)$")
  T.equal(tonumber(msg:match(":(%d+):")), line_with(text, 'neck = "long"'))
  os.remove(p)
end)

T.test("a negative mass", function()
  local p, text = variant("mass = 134,", "mass = -134,")
  local msg = T.errors(function() gait.animal(p) end,
    "^" .. esc(p) .. ":%d+: mass: expected a positive number of at most 1e6 kg, got %-134$")
  T.equal(tonumber(msg:match(":(%d+):")), line_with(text, "mass = -134"))
  os.remove(p)
end)

T.test("NaN and infinity", function()
  local p, text = variant("hip = 63.8,", "hip = 0/0,")
  local msg = T.errors(function() gait.animal(p) end, "^" .. esc(p) .. ":%d+: trot%.pd%.hip: expected a positive number, got nan$")
  -- the trot's pd line, not the gallop's
  T.equal(tonumber(msg:match(":(%d+):")), line_with(text, "hip = 0/0"))
  os.remove(p)
  p = variant("stiffness = 18000", "stiffness = math.huge")
  T.errors(function() gait.animal(p) end, ":%d+: fore%.stiffness: expected a positive number, got inf$")
  os.remove(p)
end)

T.test("fractions, ranges and enumerations", function()
  local cases = {
    { "upper_leg = 0.65,", "upper_leg = 1.2,", "mass_fraction%.upper_leg: expected a fraction in %(0, 1%), got 1%.2" },
    { "dt = 0.0004,", "dt = 0.5,", "dt: expected a time step in %[1e%-6, 0%.01%] s, got 0%.5" },
    { "dt = 0.0004,", "dt = 1e-300,", "dt: expected a time step in %[1e%-6, 0%.01%] s, got 1e%-300" },
    { 'foot_speed = "current"', 'foot_speed = "now"', 'trot%.foot_speed: expected "current" or "rest", got "now" %(a string%)' },
    { 'foot_speed = "current"', 'foot_speed = "current", lengthen = "late"', 'trot%.lengthen: expected "swing" or "aerial", got "late" %(a string%)' },
    { "friction = false", "friction = true", "ground%.friction: expected false %(no limit%) or a positive number, got true" },
    { "friction = false", 'friction = false, model = "hertz"', 'ground%.model: expected "linear" or "hunt%-crossley", got "hertz" %(a string%)' },
    { "friction = false", "friction = false, dissipation = -1", "ground%.dissipation: expected a number >= 0, got %-1" },
    { "hip_target = 0.717", "hip_target = 7.17", "trot%.hip_target: expected an angle in %[%-pi/2, pi/2%] rad, got 7%.17" },
    { 'name = "horse_small"', 'name = "horse small"', 'name: expected a name %(letters, digits, _ or %-%), got "horse small" %(a string%)' },
    { "fore = { stiffness = 18000 }", "fore = 18000", "fore: expected a table, got 18000" },
  }
  for _, c in ipairs(cases) do
    local p = variant(esc(c[1]), c[2])
    T.errors(function() gait.animal(p) end, "^" .. esc(p) .. ":%d+: " .. c[3] .. "$", c[2])
    os.remove(p)
  end
end)

T.test("relations between fields", function()
  local p = variant("head_neck = 0.12,", "head_neck = 0.13,")
  T.errors(function() gait.animal(p) end,
    ":%d+: mass_fraction: expected head_neck %+ front_trunk %+ rear_trunk %+ 2 fore_leg %+ 2 hind_leg = 1, got 1%.01")
  os.remove(p)
  p = variant("back_pin = 0.3,", "back_pin = 0.9,")
  T.errors(function() gait.animal(p) end, ":%d+: shape%.back_pin: expected a number below shape%.shoulder_hip %(0%.85%), got 0%.9")
  os.remove(p)
end)

T.test("an unknown field, with a suggestion", function()
  local p, text = variant("hip_target = 0.717", "hip_targte = 0.717")
  local msg = T.errors(function() gait.animal(p) end,
    "^" .. esc(p) .. ":%d+: trot%.hip_targte: unknown field %(did you mean 'hip_target'%?%)$")
  T.equal(tonumber(msg:match(":(%d+):")), line_with(text, "hip_targte"))
  os.remove(p)
  p = variant("\n  dt = ", "\n  colour = \"bay\",\n  dt = ")
  T.errors(function() gait.animal(p) end, ":%d+: colour: unknown field$")
  os.remove(p)
  p = variant("\n  dt = ", "\n  trott = {},\n  dt = ")
  T.errors(function() gait.animal(p) end, ":%d+: trott: unknown field %(did you mean 'trot'%?%)$")
  os.remove(p)
end)

T.test("a table is checked like a file", function()
  local a = gait.animal "goat"
  local t = plain(a)
  local b = gait.animal(t)
  T.same(plain(b), t)
  local k = t.fore.stiffness
  b.fore.stiffness = 1
  T.equal(t.fore.stiffness, k, "the animal does not alias the table it was made from")
  t.mass = -1
  T.errors(function() gait.animal(t) end, "^gait%.animal: mass: expected a positive number of at most 1e6 kg, got %-1$")
  t.mass, t.gallop, t.trot = 25.2, nil, nil
  T.errors(function() gait.animal(t) end, "trot: expected a table %(an animal needs trot or gallop parameters%)")
end)

T.test("fields are editable and edits are checked before use", function()
  local a = gait.animal "horse_small"
  a.fore.stiffness = 40e3
  local _, L = a:model()
  T.equal(L.legs[3].stiffness, 40e3)
  a.trot.gain = -1
  T.errors(function() a:check() end, "^animal 'horse_small': trot%.gain: expected a number >= 0, got %-1$")
  T.errors(function() a:trot{ strides = 1 } end, "trot%.gain: expected a number >= 0, got %-1")
  local dir = tmpdir()
  T.errors(function() a:save(dir .. "/h.lua") end, "trot%.gain: expected a number >= 0")
  T.same(listdir(dir), {}, "an invalid animal writes nothing")
  rmdir_all(dir)
  a.trot.gain = 171
  a.mass = "heavy"
  T.errors(function() a:model() end, "mass: expected a positive number of at most 1e6 kg, got \"heavy\"")
end)

T.test("gait methods: colon calls, missing gaits", function()
  local a = gait.animal "dog_small"
  T.errors(function() a.trot{ strides = 1 } end, "a:trot%(opts%), with a colon")
  a.gallop = nil
  T.errors(function() a:gallop{} end, "animal 'dog_small' has no gallop parameters")
  -- a gait table put back later is callable again
  a.gallop = plain(gait.animal("dog_small").gallop)
  T.truthy(getmetatable(a.gallop) and getmetatable(a.gallop).__call, "callable again")
  if type(gait.run) ~= "function" then
    T.errors(function() a:trot{} end, "gait%.run is not available")
  end
end)

T.test("copy is deep and independent", function()
  local a = gait.animal "goat"
  local b = a:copy()
  T.same(plain(b), plain(a))
  b.trot.pd.hip = 1
  b.shape.neck = 2
  T.truthy(a.trot.pd.hip ~= 1 and a.shape.neck ~= 2)
  T.equal(getmetatable(b), getmetatable(a))
end)

T.test("save then load gives the same animal, with comments kept", function()
  local dir = tmpdir()
  local a = gait.animal "chipmunk"
  a.fore.stiffness = 120
  a.trot.pd.hip = 0.1 + 0.2   -- a number that needs 17 digits
  a.trot.start.vy = -1e-3
  a.ground.friction = 0.8
  local p = dir .. "/chip.lua"
  T.equal(a:save(p, "search seed 7, cost 0.31"), p)
  local b = gait.animal(p)
  T.same(plain(b), plain(a))
  T.equal(math.type(b.dt), math.type(a.dt))
  local text = read(p)
  T.truthy(text:find("search seed 7, cost 0.31", 1, true), "the provenance comment")
  T.truthy(text:find("Table 1", 1, true), "the source's comments")
  T.truthy(text:find("stiffness was 97", 1, true), "changes are recorded")
  -- a second save keeps the first one's provenance
  b:save(p, "second save")
  local text2 = read(p)
  T.truthy(text2:find("search seed 7, cost 0.31", 1, true) and text2:find("second save", 1, true))
  T.same(plain(gait.animal(p)), plain(a))
  T.same(listdir(dir), { "chip.lua" }, "no temporary file left")
  rmdir_all(dir)
end)

T.test("every animal file survives a save round trip", function()
  local dir = tmpdir()
  for _, n in ipairs(NAMES) do
    local a = gait.animal(n)
    local p = dir .. "/" .. n .. ".lua"
    a:save(p)
    T.same(plain(gait.animal(p)), plain(a), n)
  end
  rmdir_all(dir)
end)

T.test("saving where it cannot write is a clear error and leaves nothing", function()
  local a = gait.animal "goat"
  local dir = tmpdir()
  -- a missing directory
  T.errors(function() a:save(dir .. "/missing/goat.lua") end, "a:save: cannot write .*missing/goat%.lua")
  -- a path under a regular file (fails even for root)
  write(dir .. "/file", "x")
  T.errors(function() a:save(dir .. "/file/goat.lua") end, "a:save: cannot write .*file/goat%.lua")
  -- the target is a directory: the rename fails, the temporary file goes
  assert(os.execute("mkdir '" .. dir .. "/taken'"))
  T.errors(function() a:save(dir .. "/taken") end, "a:save: cannot write .*taken")
  T.same(listdir(dir), { "file", "taken" }, "no partial or temporary file")
  T.same(listdir(dir .. "/taken"), {})
  T.errors(function() a:save() end, "a:save: expected a file path %(string%), got nil")
  rmdir_all(dir)
end)
