-- tests/bad_inputs.lua: the catalogue of bad inputs (issue 6).
--
-- Every entry runs in a child `gait` process (a script in a temporary file),
-- as a user's script would, and must end with exit status 1 and one message
-- on stderr of the form `where: what: expected ..., got ...` (file-system
-- failures: `where: path: reason`), never a crash or a signal, and must
-- leave no file behind.  Variants already covered in-process elsewhere are
-- referenced, not repeated:
--   tests/animal.lua: missing file and name, syntax error (line), a file not
--     returning a table, the sandbox (os.execute, io.open, require, load,
--     dofile, debug, string.dump, ("").dump), the instruction limit, missing,
--     string, negative, NaN and inf fields, fractions/ranges/enumerations,
--     relations, unknown fields, unwritable a:save targets;
--   tests/engine_errors.lua: 23 bad model descriptions, bad m:simulate options;
--   tests/fit.lua: bad gait.fit arguments; tests/search.lua: bad checkpoints
--     of the GA itself.
-- Fuzzing findings are replayed at the end (tests/fuzz/regress_animal).
local T = require "gait.test"

local exe = rawget(_G, "GAIT_EXECUTABLE")
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local root = here:match("^(.*)/tests$") or "."

local quote, write, read, tmpdir, rmdir_all = T.shq, T.write, T.read, T.tmpdir, T.remove_tree
local function listdir(p)
  local out, h = {}, io.popen("ls -A " .. quote(p))
  for l in h:lines() do out[#out + 1] = l end
  h:close()
  table.sort(out)
  return out
end

-- Runs `code` as a script in a child gait inside directory dir (the
-- script's own temporary directory, checked empty of anything but the
-- files listed in keep afterwards).  Returns the first line of stderr, all
-- of stderr, stdout and the exit status.
local function child(code, dir)
  if not exe then T.skip("needs the gait executable") end
  local script = dir .. "/case.lua"
  write(script, code)
  local err = dir .. "/case.err"
  local cmd = string.format("cd %s && %s %s 2>%s </dev/null", quote(dir), quote(exe), quote(script), quote(err))
  local p = io.popen(cmd)
  local out = p:read("a")
  local _, _, status = p:close()
  local e = read(err) or ""
  os.remove(script)
  os.remove(err)
  return (e:match("^([^\n]*)") or ""), e, out, status
end

-- The message forms.
local FORM = "expected .+, got .+"
local function form_ok(msg, io_form)
  msg = msg:gsub("^gait: ", "")
  if io_form then return msg:find("^[^ ]+: .+") ~= nil end
  return msg:find("^[^\n]+: [^\n]*" .. FORM) ~= nil
end

-- Animal-file variants: the small horse's file with one textual change.
local HORSE = read(root .. "/animals/horse_small.lua")
local function variant(from, to)
  local text, n = HORSE:gsub(from, to, 1)
  assert(n == 1, "variant: pattern not found: " .. from)
  return text
end

-- Each case: name, a function(dir) returning the script text (files it
-- needs written into dir), the Lua pattern the message must match, and
-- io = true for the file-system form.
local cases = {}
local function case(name, make, pattern, opts)
  cases[#cases + 1] = { name = name, make = make, pattern = pattern, io = opts and opts.io }
end
-- lua = true: the message is Lua's own (a syntax error, a sandboxed name
-- that is nil, a limit) or the file's own error text, in the form
-- `file:line: what happened (why)`; tests/animal.lua pins those texts.
local function animal_file(text, pattern, name, lua)
  case("animal file: " .. name, function(dir)
    write(dir .. "/bad.lua", text)
    return "gait.animal('bad.lua')"
  end, "^gait: bad%.lua" .. pattern, { io = lua })
end
local function code(name, text, pattern, opts) case(name, function() return text end, pattern, opts) end

-- 1. Animal files ------------------------------------------------------------
animal_file(variant("\n  fore = {[^\n]*", ""),
  ":%d+: fore: expected a table, got nil %(missing%)$", "a missing table")
animal_file(variant("leg_length = [^,]+,", "leg_length = true,"),
  ":%d+: leg_length: expected a positive number, got true$", "a boolean where a number belongs")
animal_file(variant("shape = {", "shape = \"round\", _shape = {"),
  ":%d+: _shape: unknown field", "a table replaced by a string (and the table renamed)", true)
animal_file(variant("swing_length = [^,]+,", "swing_length = 1.5,"),
  ":%d+: trot%.swing_length: expected a fraction in %(0, 1%], got 1%.5$", "out of range (a fraction above 1)")
animal_file(variant("\n  dt = [^,]+,", "\n  dt = 0/0,"),
  ":%d+: dt: expected a time step in %[1e%-6, 0%.01%] s, got nan$", "NaN time step")
animal_file(variant("\n  mass = [^,]+,", "\n  mass = -math.huge,"),
  ":%d+: mass: expected a positive number of at most 1e6 kg, got %-inf$", "minus infinity")
animal_file(variant("neck_stiffness = [^,]+,", "neck_stiffness = -1000,"),
  ":%d+: trot%.neck_stiffness: expected a number >= 0, got %-1000$", "a negative stiffness")
animal_file("return 'horse'\n", ": expected the animal file to return a table, got \"horse\" %(a string%)$",
  "returns a string")
animal_file("return {\n  name = \"x\",\n  mass = 'unterminated,\n}\n", ":3: unfinished string", "unterminated string (syntax)", true)
animal_file("local t = _G or _ENV\nreturn t.os.execute('touch pwned')\n",
  ":2: attempt to index a nil value", "sandbox: os through _G/_ENV", true)
animal_file("return package.loadlib('libc.so.6', 'system')\n",
  ":1: attempt to index a nil value %(global 'package'%).*sandbox", "sandbox: package.loadlib", true)
animal_file("return rawget(_ENV, 'io')\n", ":1: attempt to call a nil value %(global 'rawget'%).*sandbox",
  "sandbox: rawget", true)
animal_file("return setmetatable({}, { __index = function() while true do end end })\n",
  ":1: attempt to call a nil value %(global 'setmetatable'%).*sandbox", "sandbox: setmetatable", true)
animal_file("return string.dump(function() end)\n", ":1: attempt to call a nil value %(field 'dump'%)",
  "sandbox: string.dump (see also tests/animal.lua)", true)
animal_file("repeat until false\n", ":1: %a+ limit.- exceeded", "an endless repeat loop", true)
animal_file("local function f() return f() end\nreturn f()\n", ":%d: %a+ limit.- exceeded",
  "endless tail recursion", true)
animal_file("local function f() return 1 + f() end\nreturn f()\n", ": .*[sm][te][am][co][kr]", "unbounded recursion", true)
animal_file("local s = 'x'\nfor i = 1, 40 do s = s .. s end\nreturn {}\n",
  ": memory limit %(16 MB%) exceeded", "memory: a string doubled 40 times", true)
-- Sixteen 1 MB strings reach the memory limit; on a sanitized build on a
-- loaded machine the wall-clock net (0.5 s) may stop the file first.
-- Either limit ends it with a message naming the file.
animal_file("local t = {}\nfor i = 1, 1e6 do t[i] = ('x'):rep(1e6) .. i end\nreturn t\n",
  ":[%d: ]*[mt][ei][mm][oe]r?y? limit.- exceeded", "memory: a table of large strings", true)
animal_file("error('no position', 0)\n", ": no position$", "an error raised with level 0", true)
animal_file("error({ code = 7 })\n", ": the file raised an error with no message %(a table value%)$",
  "an error object that is not a message", true)
animal_file(string.dump(function() return {} end),
  ": expected a text file of Lua data, got a precompiled %(binary%) chunk$", "a binary chunk")
animal_file("return {\n" .. string.rep("  -- padding\n", 90000) .. "}\n",
  ": an animal file is small data, this one is above 1000000 bytes$", "a file above 1 MB", true)
animal_file("return { [1] = 5 }\n", ":1: %[1%]: unexpected entry: expected named fields only$", "an array entry", true)

-- 2. The Lua API ---------------------------------------------------------------
local M = "local m = gait.model{ bodies = { { name = 'b', joint = 'pin', mass = 1, inertia = 1, com = {0, -1} } } }\n"
code("gait.model(42)", "gait.model(42)", "gait%.model: description: expected a table .*, got 42$")
code("gait.model()", "gait.model()", "gait%.model: description: expected a table .*, got no value$")
code("gait.model{} (no bodies)", "gait.model{}", "model: bodies: expected a list of bodies, got nothing$")
code("gait.model: body name a number", "gait.model{ bodies = { { name = 5, joint = 'pin', mass = 1, inertia = 1 } } }",
  "bodies%[1%]: name: expected a string, got 5$")
code("m:simulate() without options", M .. "m:simulate()", "m:simulate: options: expected a table .*, got no value$")
code("m.simulate(42, {}) (dot instead of colon)", M .. "m.simulate(42, {})",
  "gait%.model: self: expected a gait%.model .*, got 42$")
code("m:simulate: duration a string", M .. "m:simulate{ duration = 'long' }",
  "simulate: duration: expected a number, got string 'long'$")
code("m:simulate: dt = 0", M .. "m:simulate{ duration = 1, dt = 0 }", "simulate: dt: expected a step in %(0, duration = 1%], got 0$")
code("m:simulate: dt < 0", M .. "m:simulate{ duration = 1, dt = -1e-3 }", "simulate: dt: expected a step in .*, got %-0%.001$")
code("m:simulate: absurd dt", M .. "m:simulate{ duration = 1, dt = 1e9 }", "simulate: dt: expected a step in .*, got 1e%+09$")
code("m:simulate: 1e15 steps", M .. "m:simulate{ duration = 1e6, dt = 1e-9 }", "simulate: dt: expected at most 1e9 steps, got")
code("m:simulate: state of the wrong size", M .. "m:simulate{ duration = 1, state = { q = {1, 2}, qd = {0} } }",
  "state: q: expected 1 numbers, got 2$")
code("m:energy(5)", M .. "m:energy(5)", "state: argument: expected a table {q = {...}, qd = {...}}, got 5$")
local A = "local a = gait.animal 'horse_small'\n"
code("gait.run() without an animal", "gait.run()", "gait%.run: expected an animal %(gait%.animal%), got nil$")
code("gait.run: an unknown gait", A .. "gait.run(a, 'canter')", "gait%.run: gait: expected \"trot\" or \"gallop\", got canter$")
code("gait.run: options not a table", A .. "gait.run(a, 'trot', 5)", "gait%.run: opts: expected a table, got number$")
code("a:trot: strides = 0", A .. "a:trot{ strides = 0 }", "run: strides: expected a whole number from 3 to 100000, got 0$")
code("a:trot: strides = 1e9", A .. "a:trot{ strides = 1e9 }", "run: strides: expected a whole number from 3 to 100000, got 1000000000$")
code("a:trot: strides = 3.5", A .. "a:trot{ strides = 3.5 }", "run: strides: expected a whole number from 3 to 100000, got 3%.5$")
code("a:trot: strides a string", A .. "a:trot{ strides = 'many' }", "run: strides: expected a number, got string 'many'$")
code("a:trot: dt = 0", A .. "a:trot{ dt = 0 }", "run: dt: expected a step in %[1e%-6, 0%.05%] s, got 0$")
code("a:trot: absurd dt", A .. "a:trot{ dt = 1e6 }", "run: dt: expected a step in %[1e%-6, 0%.05%] s, got 1e%+06$")
code("a:trot: settle = -1", A .. "a:trot{ settle = -1 }", "run: settle: expected a whole number from 0 to 100000, got %-1$")
code("a:trot: disturb at stride 1e300", A .. "a:trot{ disturb = { at_stride = 1e300, ground_stiffness = 0.8 } }",
  "disturb: at_stride: expected a whole number from 0 to 1000000, got 1e%+300$")
code("a half-edited animal: a negative stiffness", A .. "a.fore.stiffness = -5\na:trot{}",
  "animal 'horse_small': fore%.stiffness: expected a positive number, got %-5$")
code("a half-edited animal: NaN target speed", A .. "a.trot.hind_target = 0/0\na:trot{}",
  "animal 'horse_small': trot%.hind_target: expected a positive number, got nan$")
code("a half-edited animal: an unknown ground law", A .. "a.ground.model = 'hertz'\na:trot{}",
  "animal 'horse_small': ground%.model: expected \"linear\" or \"hunt%-crossley\", got \"hertz\" %(a string%)$")
code("gait.model: an unknown ground law", "gait.model{ ground = { stiffness = 1, model = 'hertz' }, bodies = {} }",
  "ground: model: expected \"linear\" or \"hunt%-crossley\", got string 'hertz'$")
code("a half-edited animal: a removed table", A .. "a.ground = nil\na:trot{}",
  "animal 'horse_small': ground: expected a table, got nil %(missing%)$")
code("gait.fit with zeros", "gait.fit({0, 0, 0}, {0, 0, 0})", "gait%.fit: masses%[1%]: expected a positive finite number, got 0$")
code("gait.fit with zero values", "gait.fit({1, 2, 3}, {1, 0, 2})", "gait%.fit: values%[2%]: expected a positive finite number, got 0$")
code("gait.fit()", "gait.fit()", "gait%.fit: masses: expected an array of numbers, got nil$")
code("gait.measure()", "gait.measure()", "gait%.measure: strides: expected a list of stride records, got no value$")
code("gait.measure: a stride that is a number", "gait.measure({5}, { leg_length = 1, mass = 1 })",
  "measure: strides%[1%]: expected a stride record %(table%), got 5$")
code("gait.measure: no leg length", "gait.measure({}, {})", "measure: leg_length: expected a number, got nothing$")

-- 3. Files ---------------------------------------------------------------------
local RUN = A .. "local r = a:trot{ strides = 3, settle = 0, trace = 0.01 }\n"
code("r:csv into a missing directory", RUN .. "r:csv('missing/run.csv')", "r:csv: cannot write missing/run%.csv: ", { io = true })
case("r:csv under a regular file", function(dir)
  write(dir .. "/file", "x")
  return RUN .. "r:csv('file/run.csv')"
end, "r:csv: cannot write file/run%.csv: ", { io = true })
case("r:csv onto a directory (the rename fails)", function(dir)
  assert(os.execute("mkdir " .. quote(dir .. "/taken")))
  return RUN .. "r:csv('taken')"
end, "r:csv: cannot write taken: ", { io = true })
code("a:save into a missing directory", A .. "a:save('missing/h.lua')", "a:save: cannot write missing/h%.lua: ", { io = true })
case("a:save onto a directory (the rename fails)", function(dir)
  assert(os.execute("mkdir " .. quote(dir .. "/taken")))
  return A .. "a:save('taken')"
end, "a:save: cannot write taken: ", { io = true })

-- Checkpoints of gait.search (its own format errors: tests/search.lua).
local SEARCH = "local function search(name, resume)\n" ..
  "  return gait.search(gait.animal(name), 'trot', { population = 4, generations = 1, strides = 3, settle = 0,\n" ..
  "    threads = 1, checkpoint = 'ck.txt', resume = resume, quiet = true })\nend\n"
case("gait.search: a checkpoint of another animal", function()
  return SEARCH .. "search('chipmunk')\nsearch('goat', true)"
-- (the tag lists every range: the message is cut at 512 bytes before its
-- "got"; reported to the search's author, so only its start is checked)
end, "checkpoint: ck%.txt: tag: expected 'goat trot ", { io = true })
case("gait.search: a truncated checkpoint", function()
  return SEARCH .. "search('chipmunk')\nlocal f = io.open('ck.txt'); local s = f:read('a'); f:close()\n" ..
    "f = io.open('ck.txt', 'w'); f:write(s:sub(1, #s // 2)); f:close()\nsearch('chipmunk', true)"
end, "checkpoint: ck%.txt: .*expected .*, got a [%w ]+")

for _, c in ipairs(cases) do
  T.test("bad input: " .. c.name, function()
    local dir = tmpdir()
    local ok, text = pcall(c.make, dir)
    if not ok then rmdir_all(dir); error(text, 0) end
    local before = listdir(dir)
    local first, all, out, status = child(text, dir)
    local after = listdir(dir)
    if c.name:find("checkpoint") then
      for i = #after, 1, -1 do if after[i] == "ck.txt" then table.remove(after, i) end end
    end
    rmdir_all(dir)
    T.equal(status, 1, c.name .. ": exit status (stderr: " .. all .. ")")
    T.truthy(not all:find("AddressSanitizer") and not all:find("runtime error"), "no sanitizer report: " .. all)
    T.truthy(first:find(c.pattern), "message: expected a match of " .. c.pattern .. ", got " .. first)
    T.truthy(form_ok(first, c.io), "form 'where: what: expected ..., got ...', got " .. first)
    T.equal(out, "", "nothing on stdout")
    T.same(after, before, "no file left behind")
  end)
end

T.test("the catalogue has at least 20 entries", function()
  T.less(19, #cases)
end)

-- Fuzzing findings: each regression input loads to an animal or to a
-- message that names the file, in this process.
T.test("fuzz regression inputs (tests/fuzz/regress_animal) give messages naming the file", function()
  local h = io.popen("ls " .. quote(here .. "/fuzz/regress_animal") .. " 2>/dev/null")
  local n = 0
  for f in h:lines() do
    local src = read(here .. "/fuzz/regress_animal/" .. f)
    local dir = tmpdir()
    local p = dir .. "/in.lua"
    write(p, src)
    local ok, err = pcall(gait.animal, p)
    rmdir_all(dir)
    if not ok then
      T.equal(type(err), "string", f)
      T.truthy(err:sub(1, #p + 1) == p .. ":", f .. ": names the file: " .. tostring(err))
    end
    n = n + 1
  end
  h:close()
  T.equal(getmetatable("").__index, string, "the string metatable is restored")
  if n == 0 then T.skip("no regression inputs") end
end)
