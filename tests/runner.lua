-- tests/runner.lua: the test runner itself, and gait.test's assertions.
-- The runner is checked from outside: a generated suite runs in a child
-- interpreter (the one running us, with the same LUA_PATH/LUA_CPATH), and
-- its report and exit status are read back.

local T = require "gait.test"

-- The interpreter running this file: the lowest arg index (lua.c's layout).
local function interpreter()
  local i = -1
  while arg and arg[i - 1] do i = i - 1 end
  return arg and arg[i]
end

local function quote(s) return "'" .. s:gsub("'", "'\\''") .. "'" end

-- Writes a suite file and runs tests/run.lua on it; returns output, status.
local function run_suite(source, ...)
  local path = os.tmpname() .. ".lua"
  local f = assert(io.open(path, "w"))
  f:write(source)
  f:close()
  local args = { quote(interpreter()), "tests/run.lua" }
  for _, a in ipairs({ ... }) do args[#args + 1] = quote(a) end
  args[#args + 1] = quote(path)
  local p = io.popen(table.concat(args, " ") .. " 2>&1")
  local out = p:read("a")
  local _, _, code = p:close()
  os.remove(path)
  os.remove(path:sub(1, -5))
  return out, code, path
end

local suite = [[
local T = require "gait.test"
T.test("adds", function() T.equal(1 + 1, 2) end)
T.test("compares", function()
  local x = 3
  T.equal(x, 4, "x")
end)
T.test("is skipped", function() T.skip("not today") end)
T.test("raises", function() local t = nil; return t.field end)
leaked_global = true
]]

T.test("a failing assertion is reported with its line, name and values", function()
  local out, code, path = run_suite(suite)
  T.equal(code, 1, "exit status with a failure")
  T.truthy(out:find("FAIL " .. path .. ":5: compares: x: expected 4, got 3\n", 1, true), out)
  T.truthy(out:find("ERROR " .. path .. ":8: raises: ", 1, true), out)
  T.truthy(out:find("\n1 passed, 2 failed, 1 skipped\n$"), out)
end)

T.test("all passing exits 0; -k filters by name", function()
  local out, code = run_suite(suite, "-k", "^add")
  T.equal(code, 0, out)
  T.truthy(out:find("\n1 passed, 0 failed\n$"), out)
end)

T.test("a suite that does not load counts as a failure", function()
  local out, code = run_suite("this is not lua")
  T.equal(code, 1)
  T.truthy(out:find("suite did not load"), out)
  T.truthy(out:find("\n0 passed, 1 failed\n$"), out)
end)

T.test("suites do not leak globals", function()
  run_suite(suite)
  T.equal(rawget(_G, "leaked_global"), nil)
  leaked_here = 1
  T.equal(rawget(_G, "leaked_here"), nil, "this suite's own global")
end)

T.test("equal, near, rel, less, truthy pass and fail as they should", function()
  T.equal("a", "a"); T.near(1.0, 1.05, 0.1); T.rel(100, 101, 0.02); T.less(1, 2); T.truthy(0)
  T.errors(function() T.equal(1, 2) end, "expected 2, got 1")
  T.errors(function() T.equal("1", 1) end, 'expected 1, got "1"')
  T.errors(function() T.near(1.0, 1.2, 0.1, "speed") end, "^speed: expected 1.2 within 0.1")
  T.errors(function() T.near("x", 1, 0.1) end, "not a number")
  T.errors(function() T.near(0 / 0, 1, 0.1) end, "within")
  T.errors(function() T.rel(100, 110, 0.01) end, "relative")
  T.errors(function() T.less(2, 1) end, "expected 2 < 1")
  T.errors(function() T.less({}, 1) end, "expected")
  T.errors(function() T.truthy(false) end, "true value")
end)

T.test("errors returns the message and fails without an error or on mismatch", function()
  T.equal(T.errors(function() error("bad thing", 0) end, "bad"), "bad thing")
  T.errors(function() T.errors(function() end, "x") end, "got none")
  T.errors(function() T.errors(function() error("abc") end, "xyz") end, 'matching "xyz", got')
end)

T.test("same compares deeply and names the first difference", function()
  T.same({ 1, { a = "x" }, b = true }, { 1, { a = "x" }, b = true })
  T.errors(function() T.same({ 1, { a = "x" } }, { 1, { a = "y" } }) end, 'value%[2%]%.a: expected "y", got "x"')
  T.errors(function() T.same({ 1, 2, 3 }, { 1, 2 }) end, "unexpected 3")
  local c = {}; c.self = c
  local d = {}; d.self = d
  T.same(c, d)
end)
