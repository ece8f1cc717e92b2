-- Hostile animal files (tests/hostile/) and hostile callbacks: each once
-- ran shell commands, hung the loader or used freed memory (issue 16).
-- Every hostile load runs in a child gait under `timeout`, which is there
-- only to turn a hang into a failure: no test here measures a time.
local T = require "gait.test"
local gait = require "gait"

local exe = rawget(_G, "GAIT_EXECUTABLE")
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local dir = here .. "/hostile/"
local quote, write, tmpdir, rmdir_all = T.shq, T.write, T.tmpdir, T.remove_tree

-- A hang is 120 s without an answer: generous even under valgrind.
local HANG = 120

-- Runs code in a child gait; returns its stdout and whether it finished.
local function child(code)
  if not exe then T.skip("needs the gait executable") end
  local p = io.popen(string.format("timeout %d %s -e %s 2>&1 </dev/null", HANG, quote(exe), quote(code)))
  local out = p:read("a")
  local _, _, status = p:close()
  T.truthy(status ~= 124, "the child hung (killed after " .. HANG .. " s): " .. code)
  return out, status
end

-- Loads path in a child; returns the error message (the load must fail)
-- and what ('abc'):upper() and ('a b'):gsub(' ', '_') give afterwards.
local function load_in_child(path)
  local out = child(string.format([[
local ok, err = pcall(gait.animal, %q)
io.write(tostring(ok), "\n", tostring(err):gsub("\n", " "), "\n", ("abc"):upper(), "\n",
  (("a b"):gsub(" ", "_")), "\n")]], path))
  local ok, err, upper, gsub = out:match("^(%a+)\n([^\n]*)\n([^\n]*)\n([^\n]*)\n$")
  T.truthy(ok, "the child answered: " .. out)
  T.equal(ok, "false", path .. " must not load")
  T.equal(upper, "ABC", path .. ": string.upper afterwards")
  T.equal(gsub, "a_b", path .. ": string.gsub afterwards")
  T.truthy(err:sub(1, #path + 1) == path .. ":", "the message names the file: " .. err)
  return err
end

-- The instruction limit, or on a slow host (valgrind) the wall-clock net:
-- which comes first depends on the machine, not on the code.
local LIMIT = "%a+ limit.- exceeded: an animal file must be plain data"
local cases = {
  { "many_results.lua", "memory limit %(16 MB%) exceeded" },
  { "rep_maxinteger.lua", ":2: " .. LIMIT },
  { "rep_1e15.lua", ":2: " .. LIMIT },
  { "move_maxinteger.lua", ":2: " .. LIMIT },
  { "find_backtrack.lua", ":2: string%.find: this pattern on a 3000%-byte string could take up to" },
  { "gsub_lazy.lua", ":2: string%.gsub: this pattern on a 100000%-byte string could take up to" },
  { "insert_shift.lua", ":4: " .. LIMIT },
  { "sort_long_strings.lua", ":5: " .. LIMIT },
  { "pcall_loop.lua", ":2: attempt to call a nil value %(global 'pcall'%).*sandbox" },
  { "gc_loop.lua", ":2: attempt to call a nil value %(global 'setmetatable'%).*sandbox" },
  { "returns_function.lua", ": the returned value at f is a function: an animal file must return plain data" },
  { "returns_cycle.lua", ": the returned value at .*self.* is nested too deep" },
  { "returns_shared.lua", ": the returned value at .* is past the size limit" },
  { "string_library.lua", ":4: mass: expected a positive number of at most 1e6 kg, got nil" },
}

for _, c in ipairs(cases) do
  T.test("hostile file " .. c[1] .. ": a clear error, and the main state untouched", function()
    local err = load_in_child(dir .. c[1])
    T.truthy(err:find(c[2]), c[1] .. ": expected a match of " .. c[2] .. ", got " .. err)
  end)
end

-- The wall-clock net: a loop whose every instruction copies 4 MB ends by
-- one limit or the other (which comes first depends on the machine).
T.test("hostile file concat_loop.lua: ends at a limit", function()
  local err = load_in_child(dir .. "concat_loop.lua")
  T.truthy(err:find(":3: " .. LIMIT), err)
end)

T.test("after hostile files fail to load, the main state's strings and globals are as before", function()
  local function snapshot()
    local s = { mt = getmetatable(""), index = getmetatable("").__index }
    for k, v in pairs(string) do s["string." .. k] = v end
    for k, v in pairs(_G) do s["_G." .. tostring(k)] = v end
    return s
  end
  local before = snapshot()
  for _, c in ipairs(cases) do
    -- the slow ones run in the child cases above; these end fast
    if not c[1]:find("sort") and not c[1]:find("insert") then
      T.truthy(not pcall(gait.animal, dir .. c[1]), c[1])
    end
  end
  local after = snapshot()
  for k, v in pairs(before) do T.equal(after[k], v, k) end
  for k, v in pairs(after) do T.equal(before[k], v, k) end
  T.equal(("abc"):upper(), "ABC")
  T.equal(select(1, ("a b"):gsub(" ", "_")), "a_b")
end)

T.test("a file that is not a regular file is refused, a FIFO without blocking", function()
  local d = tmpdir()
  local fifo = d .. "/fifo.lua"
  if not os.execute("mkfifo " .. quote(fifo)) then rmdir_all(d) T.skip("no mkfifo") end
  local err = load_in_child(fifo)
  T.truthy(err:find(": expected an animal file %(a regular text file%), got a FIFO"), err)
  err = load_in_child(d)
  T.truthy(err:find(": expected an animal file %(a regular text file%), got a directory"), err)
  rmdir_all(d)
end)

-- Root reads a mode-000 file, so there the load is tried in a child gait
-- that has dropped to the user nobody (util-linux's setpriv), the only way
-- the refusal can be seen where CI runs.
local function load_as_nobody(path)
  if not exe then return nil, "needs the gait executable" end
  if not os.execute("command -v setpriv >/dev/null 2>&1") then return nil, "no setpriv" end
  local code = string.format("local ok, e = pcall(gait.animal, %q) io.write(tostring(ok), ' ', tostring(e))", path)
  local p = io.popen(string.format("timeout %d setpriv --reuid=65534 --regid=65534 --clear-groups %s -e %s 2>&1 </dev/null",
    HANG, quote(exe), quote(code)))
  local out = p:read("a")
  p:close()
  local ok, err = out:match("^(%a+) (.*)$")
  if not ok then return nil, "the user nobody cannot run " .. exe .. ": " .. out end
  return ok == "true", err
end

T.test("an unreadable file says why", function()
  local d = tmpdir()
  local p = d .. "/secret.lua"
  write(p, "return {}\n")
  os.execute("chmod 755 " .. quote(d) .. " && chmod 000 " .. quote(p))
  local f = io.open(p, "r")
  local ok, err
  if f then
    f:close()
    ok, err = load_as_nobody(p)
    if ok == nil then rmdir_all(d) T.skip("root reads a mode-000 file, and " .. err) end
  else
    ok, err = pcall(gait.animal, p)
  end
  rmdir_all(d)
  T.equal(ok, false)
  T.truthy(err:find("cannot open .*secret%.lua: Permission denied"), err)
end)

T.test("patterns of bounded cost still work in an animal file", function()
  local d = tmpdir()
  local p = d .. "/names.lua"
  local src = assert(T.read(here .. "/../animals/goat.lua"))
  -- the name is computed with gsub, find and match on a short string
  src = src:gsub('name = "goat"', 'name = ("a_goat"):gsub("^a_", ""):match("(%%a+)") .. ' ..
    '(("x"):find("x", 1, true) == 1 and "" or "?")', 1)
  write(p, src)
  local a = gait.animal(p)
  rmdir_all(d)
  T.equal(a.name, "goat")
end)

-- A model closed by Lua code that a C call on it runs.
local function closing_index(m, value)
  return { __index = function() getmetatable(m).__close(m) return value end }
end

T.test("closing a model from inside m:simulate is an error, not a use after free", function()
  local m = gait.animal("goat"):model("trot")
  local opts = setmetatable({ duration = 0.01 }, closing_index(m))
  T.errors(function() m:simulate(opts) end, "cannot close a model while a call on it runs")
  -- the model is still whole, and can be closed once the call is over
  T.equal(type(m:energy(m:state()).kinetic), "number")
  getmetatable(m).__close(m)
  T.errors(function() m:state() end, "closed")
end)

T.test("closing a model from inside m:energy is an error, not a use after free", function()
  local m = gait.animal("goat"):model("trot")
  local s = m:state()
  local q = s.q
  s.q = nil
  setmetatable(s, closing_index(m, q))
  T.errors(function() m:energy(s) end, "cannot close a model while a call on it runs")
  T.equal(m:energy(m:state()).potential, m:energy(m:state()).potential)
end)

T.test("a run has a bounded number of steps and a bounded trace", function()
  local a = gait.animal "goat"
  T.errors(function() a:trot{ dt = 1e-300 } end, "run: dt: expected a step in %[1e%-6, 0%.05%] s, got 1e%-300")
  T.errors(function() a:trot{ dt = 1e-6, max_time = 1e4 } end,
    "run: max_time: expected a positive time of at most 1e9 steps")
  -- a trace of every step of 40 strides is far above 1 MB
  T.errors(function() a:trot{ strides = 40, trace = true, trace_bytes = 2^20 } end,
    "run: trace: the trace reached its cap %(trace_bytes = 1048576 bytes")
end)

T.test("messages name the real cause, the file and the field", function()
  local d = tmpdir()
  local p = d .. "/heavy.lua"
  local src = assert(T.read(here .. "/../animals/goat.lua"))
  write(p, (src:gsub("\n  mass = [^,]+,", "\n  mass = 1e308,", 1)))
  T.errors(function() gait.animal(p) end, "^" .. p:gsub("%p", "%%%0") ..
    ":%d+: mass: expected a positive number of at most 1e6 kg, got 1e308$")
  rmdir_all(d)
  T.errors(function()
    gait.model{ bodies = { { name = "a", parent = "a", joint = "pin", mass = 1, inertia = 1 } } }
  end, "bodies%[1%] %(a%): parent: expected another body listed earlier, got 'a' %(the body itself%)")
  local _, err = pcall(gait.search, gait.animal "goat", "trot", { threads = 0 / 0, generations = 1 })
  T.truthy(err:find("^gait%.search: threads: expected a finite number, got %-?nan"), err)
end)

T.test("SIGINT stops a load that no limit would stop for an hour", function()
  if not exe then T.skip("needs the gait executable") end
  local base = os.tmpname()
  local script, out = base .. ".lua", base .. ".out"
  write(script, string.format([[
local A = require "gait.animal"
A.instruction_limit, A.time_limit = 1e12, 3600
io.write("loading\n") io.flush()
local ok, err = pcall(gait.animal, %q)
print(ok, err)
print(("abc"):upper())
]], here .. "/animal_bad/loop.lua"))
  -- the signal goes once the script says it is loading (a slow start under
  -- valgrind would otherwise take it before its handler is in place).
  -- --foreground: without it timeout passes a SIGINT on to the child and
  -- again to its process group, and a script exits at its second Ctrl-C.
  os.execute(string.format("sh -c %s", quote(string.format(
    "timeout --foreground %d %s %s >%s 2>&1 </dev/null & pid=$!; n=0; " ..
    "while ! grep -q loading %s && [ $n -lt 1200 ]; do sleep 0.1; n=$((n+1)); done; " ..
    "sleep 0.5; kill -INT $pid; wait $pid",
    HANG, quote(exe), quote(script), quote(out), quote(out)))))
  local text = (T.read(out) or ""):gsub("^loading\n", "")
  os.remove(base) os.remove(script) os.remove(out)
  T.truthy(text:find("^false\t[^\n]*interrupted"), "the load stopped on SIGINT: " .. text)
  T.truthy(text:find("\nABC\n"), "and the script went on: " .. text)
end)

T.test("a library error in a file names its line and the function", function()
  local d = tmpdir()
  local p = d .. "/fmt.lua"
  write(p, "local x = 1\nreturn { name = string.format('%d', 'x') }\n")
  T.errors(function() gait.animal(p) end, "fmt%.lua:2: bad argument #2 to 'format' %(number expected, got string%)")
  rmdir_all(d)
end)
