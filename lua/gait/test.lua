-- gait.test: assertions and test registration for the suites in tests/.
--
--   local T = require "gait.test"
--   T.test("name", function() T.equal(1 + 1, 2) end)
--   T.tmpdir(), T.remove_tree(dir), T.read(path), T.write(path, text), T.shq(s)
--                                       -- files for tests that write some
--
-- A suite file only registers tests; tests/run.lua loads each suite, then
-- runs what it registered.  An assertion that fails raises a failure value
-- (not a string): the runner tells failures from errors and finds the line
-- of the suite that failed from the traceback.

local pretty = require "gait.pretty"

local T = {}

-- Failures and skips are tables with these metatables, so that an error a
-- test raises on purpose can never be mistaken for them.
local Failure = { __name = "gait.test.failure" }
Failure.__index = Failure
function Failure.__tostring(f) return f.message end
local Skip = { __name = "gait.test.skip" }
function Skip.__tostring(s) return "skipped: " .. s.reason end

T.Failure, T.Skip = Failure, Skip

-- Values as a failure message shows them: strings quoted, numbers with all
-- their digits, tables through the pretty printer when it is there.
local function show(v)
  local tv = type(v)
  if tv == "string" then return string.format("%q", v) end
  if math.type(v) == "float" then
    if v ~= v or v == math.huge or v == -math.huge then return tostring(v) end
    -- The shortest form that reads back as the same number.
    local s
    for p = 15, 17 do
      s = string.format("%." .. p .. "g", v)
      if tonumber(s) == v then break end
    end
    if not s:find("[.eEn]") then s = s .. ".0" end
    return s
  end
  if tv == "table" then return pretty.format(v, { depth = 2, width = 1e9 }) end
  return tostring(v)
end
T.show = show

local function fail(msg, text)
  if msg ~= nil then text = tostring(msg) .. ": " .. text end
  error(setmetatable({ message = text }, Failure), 0)
end
T.fail = function(text) fail(nil, tostring(text)) end

-- The suite currently collecting tests, set by the runner (tests/run.lua).
T.current = nil

-- Files, for tests of what gait writes.  T.read gives nil for a missing file.
local files = require "gait.files"
T.shq = files.shq
T.read = files.read

function T.write(path, text)
  local f = assert(io.open(path, "wb"))
  f:write(text)
  f:close()
end

-- A fresh empty directory of its own.
function T.tmpdir()
  local path = os.tmpname()
  os.remove(path)
  assert(os.execute("mkdir " .. T.shq(path)), "mkdir " .. path)
  return path
end

function T.remove_tree(dir) os.execute("rm -rf " .. T.shq(dir)) end

-- Runs one of scripts/ with the gait executable running the tests (else
-- ./gait); returns stdout, stderr and the exit code.  Skips the test when
-- there is no executable (the suites also run under stock lua5.4).
function T.run_script(script, args, env)
  local exe = type(GAIT_EXECUTABLE) == "string" and GAIT_EXECUTABLE or nil
  if not exe then
    local f = io.open("./gait", "rb")
    if f then f:close(); exe = "./gait" end
  end
  if not exe then T.skip("no gait executable (./gait) to run " .. script .. " with") end
  local errf = os.tmpname()
  local p = io.popen(string.format("%s%s %s %s 2>%s", env or "", T.shq(exe), T.shq(script), args or "", T.shq(errf)))
  local out = p:read("a")
  local _, _, code = p:close()
  local err = T.read(errf) or ""
  os.remove(errf)
  return out, err, code
end

function T.test(name, fn)
  if type(name) ~= "string" then error("T.test: name must be a string", 2) end
  if type(fn) ~= "function" then error("T.test: '" .. name .. "' needs a function", 2) end
  local suite = T.current
  if suite == nil then
    -- A suite run on its own (gait tests/foo.lua): run the test right away.
    local result = T.run_one(name, fn)
    io.write(result.status, " ", name, result.message and (": " .. result.message) or "", "\n")
    return
  end
  suite.tests[#suite.tests + 1] = { name = name, fn = fn, line = debug.getinfo(2, "l").currentline }
end

function T.equal(actual, expected, msg)
  if actual ~= expected then
    fail(msg, "expected " .. show(expected) .. ", got " .. show(actual))
  end
end

local function number(v, what, msg)
  if type(v) ~= "number" then fail(msg, what .. " is not a number: " .. show(v)) end
end

function T.near(actual, expected, tol, msg)
  number(actual, "actual", msg); number(expected, "expected", msg)
  local d = math.abs(actual - expected)
  if not (d <= tol) then
    fail(msg, ("expected %s within %s, got %s (off by %.3g)"):format(show(expected), show(tol), show(actual), d))
  end
end

function T.rel(actual, expected, tol, msg)
  number(actual, "actual", msg); number(expected, "expected", msg)
  local d = math.abs(actual - expected)
  if not (d <= tol * math.abs(expected)) then
    local r = expected ~= 0 and d / math.abs(expected) or math.huge
    fail(msg, ("expected %s within %s relative, got %s (off by %.3g relative)"):format(
      show(expected), show(tol), show(actual), r))
  end
end

function T.truthy(v, msg)
  if not v then fail(msg, "expected a true value, got " .. show(v)) end
end

function T.less(a, b, msg)
  local ok, lt = pcall(function() return a < b end)
  if not (ok and lt) then fail(msg, "expected " .. show(a) .. " < " .. show(b)) end
end

function T.errors(fn, pattern, msg)
  local ok, err = pcall(fn)
  if ok then fail(msg, "expected an error matching " .. show(pattern) .. ", got none") end
  local text = tostring(err)
  if getmetatable(err) == Failure then text = err.message end
  if pattern ~= nil and not text:find(pattern) then
    fail(msg, "expected an error matching " .. show(pattern) .. ", got " .. show(text))
  end
  return text
end

-- Deep equality; on a difference, names the path to it.
local function diff(a, b, path, seen)
  if a == b then return nil end
  if type(a) ~= "table" or type(b) ~= "table" then
    return path .. ": expected " .. show(b) .. ", got " .. show(a)
  end
  seen[a] = seen[a] or {}
  if seen[a][b] then return nil end
  seen[a][b] = true
  for k, v in pairs(b) do
    local sub = path .. (type(k) == "string" and k:match("^[%a_][%w_]*$") and ("." .. k) or ("[" .. show(k) .. "]"))
    local d = diff(a[k], v, sub, seen)
    if d then return d end
  end
  for k, v in pairs(a) do
    if b[k] == nil then
      local sub = path .. (type(k) == "string" and ("." .. k) or ("[" .. show(k) .. "]"))
      return sub .. ": unexpected " .. show(v)
    end
  end
  return nil
end

function T.same(t1, t2, msg)
  local d = diff(t1, t2, "value", {})
  if d then fail(msg, d) end
end

function T.skip(reason)
  error(setmetatable({ reason = tostring(reason or "no reason given") }, Skip), 0)
end

-- Runs one test; returns { status = "ok"|"FAIL"|"ERROR"|"skip", message,
-- where }.  `file` is the suite's path, used to find the failing line in it.
function T.run_one(name, fn, file)
  local where
  local function handler(e)
    if getmetatable(e) == Skip then return e end
    -- The innermost frame in the suite file is the failing line; without a
    -- file, the first frame outside this module.
    for level = 2, 60 do
      local info = debug.getinfo(level, "Sl")
      if not info then break end
      local src = info.short_src
      if info.currentline and info.currentline > 0 and
         ((file and (info.source == "@" .. file or src == file)) or
          (not file and info.what ~= "C" and not src:find("gait/test%.lua$"))) then
        where = src .. ":" .. info.currentline
        break
      end
    end
    if getmetatable(e) ~= Failure then
      e = debug.traceback(tostring(e), 2)
    end
    return e
  end
  local ok, e = xpcall(fn, handler)
  if ok then return { status = "ok" } end
  if getmetatable(e) == Skip then return { status = "skip", message = e.reason } end
  if getmetatable(e) == Failure then return { status = "FAIL", message = e.message, where = where } end
  return { status = "ERROR", message = tostring(e), where = where }
end

return T
