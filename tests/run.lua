-- tests/run.lua: runs the test suites.
--
--   gait tests/run.lua [-k pattern] [-v] [suite.lua ...]
--
-- With no suite named, runs every tests/*.lua but this file.  -k keeps the
-- tests whose name matches the Lua pattern; -v also lists skipped tests and
-- prints the traceback of errors.  Prints one line per failing test, a line
-- per suite and finally "N passed, N failed[, N skipped]"; exits non-zero if
-- anything failed.  Under stock lua5.4 the module comes from gait.so
-- (LUA_CPATH) and `gait` is made a global as the executable makes it.

local T = require "gait.test"
if gait == nil then gait = require "gait" end

local usage = "usage: tests/run.lua [-k pattern] [-v] [suite.lua ...]"
local pattern, verbose, files = nil, false, {}
local i = 1
while arg[i] do
  local a = arg[i]
  if a == "-k" then
    pattern = arg[i + 1]
    if not pattern then io.stderr:write("run.lua: -k needs a pattern\n", usage, "\n"); os.exit(2) end
    i = i + 1
  elseif a == "-v" then
    verbose = true
  elseif a == "-h" then
    print(usage); os.exit(0)
  elseif a:sub(1, 1) == "-" then
    io.stderr:write("run.lua: unknown option ", a, "\n", usage, "\n"); os.exit(2)
  else
    files[#files + 1] = a
  end
  i = i + 1
end

-- Every suite next to this file.
if #files == 0 then
  local dir = (arg[0] or "tests/run.lua"):match("^(.*)/[^/]*$") or "."
  local p = io.popen('ls "' .. dir .. '"/*.lua 2>/dev/null')
  for f in p:lines() do
    if not f:match("/run%.lua$") then files[#files + 1] = f end
  end
  p:close()
  table.sort(files)
end

local total = { passed = 0, failed = 0, skipped = 0 }

local function runsuite(file)
  local counts = { passed = 0, failed = 0, skipped = 0 }
  local suite = { file = file, tests = {} }
  -- A fresh environment per suite: globals a suite sets stay in it.
  local env = setmetatable({}, { __index = _G })
  local chunk, err = loadfile(file, "t", env)
  if chunk then
    T.current = suite
    local ok, e = xpcall(chunk, debug.traceback)
    T.current = nil
    if not ok then err = e end
  end
  if err then
    print(("FAIL %s: suite did not load: %s"):format(file, (tostring(err):match("^[^\n]*"))))
    if verbose then print(err) end
    counts.failed = 1
  end
  for _, t in ipairs(suite.tests) do
    if not pattern or t.name:find(pattern) then
      local r = T.run_one(t.name, t.fn, file)
      if r.status == "ok" then
        counts.passed = counts.passed + 1
      elseif r.status == "skip" then
        counts.skipped = counts.skipped + 1
        if verbose then print(("skip %s:%d: %s: %s"):format(file, t.line, t.name, r.message)) end
      else
        counts.failed = counts.failed + 1
        local msg = r.message:match("^[^\n]*")
        print(("%s %s: %s: %s"):format(r.status, r.where or (file .. ":" .. t.line), t.name, msg))
        if verbose and r.status == "ERROR" then print(r.message) end
      end
    end
  end
  local line = ("%-28s %3d passed, %d failed"):format(file, counts.passed, counts.failed)
  if counts.skipped > 0 then line = line .. (", %d skipped"):format(counts.skipped) end
  print(line)
  for k, v in pairs(counts) do total[k] = total[k] + v end
end

for _, f in ipairs(files) do runsuite(f) end

local last = ("%d passed, %d failed"):format(total.passed, total.failed)
if total.skipped > 0 then last = last .. (", %d skipped"):format(total.skipped) end
print(last)
io.stdout:flush()
os.exit(total.failed == 0 and 0 or 1, true)
