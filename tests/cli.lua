-- tests/cli.lua: the gait executable's command line, run as a child
-- process: options, scripts, arg, stdin, errors and exit statuses, SIGINT.

local T = require "gait.test"

local exe = rawget(_G, "GAIT_EXECUTABLE")

local function quote(s) return "'" .. s:gsub("'", "'\\''") .. "'" end

-- Runs gait with a shell-quoted argument list; returns stdout+stderr and
-- the exit status.  `input` is fed on stdin (never a terminal here).
local function gait_run(args, input)
  if not exe then T.skip("needs the gait executable") end
  local q = {}
  for i, a in ipairs(args) do q[i] = quote(a) end
  local cmd = quote(exe) .. " " .. table.concat(q, " ")
  if input then
    local f = os.tmpname()
    local h = assert(io.open(f, "w")); h:write(input); h:close()
    cmd = cmd .. " < " .. quote(f)
    local p = io.popen(cmd .. " 2>&1")
    local out = p:read("a")
    local _, _, code = p:close()
    os.remove(f)
    return out, code
  end
  local p = io.popen(cmd .. " </dev/null 2>&1")
  local out = p:read("a")
  local _, _, code = p:close()
  return out, code
end

local function script(text)
  local f = os.tmpname()
  local h = assert(io.open(f, "w")); h:write(text); h:close()
  return f
end

T.test("-v prints the version; -h the usage", function()
  local out, code = gait_run({ "-v" })
  T.equal(code, 0)
  T.truthy(out:match("^gait " .. gait.version:gsub("%.", "%%.") .. " %(Lua 5%.4%.%d+%)\n$"), out)
  out, code = gait_run({ "-h" })
  T.equal(code, 0)
  T.truthy(out:find("usage: gait %[options%] %[script %[args%]%]"), out)
end)

T.test("bad options and missing scripts fail with a message and status 1", function()
  local out, code = gait_run({ "-x" })
  T.equal(code, 1); T.truthy(out:find("unrecognized option '%-x'"), out)
  out, code = gait_run({ "-e" })
  T.equal(code, 1); T.truthy(out:find("'%-e' needs argument"), out)
  out, code = gait_run({ "/nonexistent/script.lua" })
  T.equal(code, 1); T.truthy(out:find("cannot open /nonexistent/script.lua"), out)
end)

T.test("a script gets arg like lua, and gait is preloaded as a global", function()
  local f = script("print(arg[0] == ..., select('#', ...), arg[1], arg[2], #arg, type(gait), gait == require 'gait')")
  local out, code = gait_run({ f, "a", "b c" })
  os.remove(f)
  T.equal(code, 0, out)
  T.equal(out, "false\t2\ta\tb c\t2\ttable\ttrue\n")
end)

T.test("-e and -l run in order before the script", function()
  local out, code = gait_run({ "-e", "x = 1", "-l", "gait.pretty", "-e", "print(x, type(pretty))" })
  T.equal(code, 0, out)
  T.equal(out, "1\tnil\n")
  out, code = gait_run({ "-e", "print(type(require('gait.pretty').format))" })
  T.equal(out, "function\n")
end)

T.test("a runtime error prints message and traceback, exits 1", function()
  local f = script("local function deep() error('kaboom') end\ndeep()\n")
  local out, code = gait_run({ f })
  os.remove(f)
  T.equal(code, 1)
  T.truthy(out:find("^gait: [^\n]*:1: kaboom\n  [^\n]*:1: in local 'deep'\n  [^\n]*:2: in main chunk\n$"), out)
end)

-- A script's error inside gait: gait's public entry point by its name,
-- not Lua's guess from package.loaded ("gait.run.run"), and the front
-- end's own C frames left out; gait.traceback = "full" shows gait's frames.
T.test("a script's traceback names gait's entry point, at most 5 lines", function()
  local call = "local a = gait.animal 'goat'\nlocal function go() a:trot{ strides = 1 } end\ngo()\n"
  local f = script(call)
  local out, code = gait_run({ f })
  T.equal(code, 1)
  local lines = {}
  for l in out:gmatch("[^\n]+") do lines[#lines + 1] = l end
  T.truthy(#lines <= 5, out)
  T.truthy(out:find("^gait: run: strides: expected a whole number from 3 to 100000, got 1\n" ..
    "  in a:trot %(animal%.lua:%d+%)\n  [^\n]*:2: in local 'go'\n  [^\n]*:3: in main chunk\n$"), out)
  f = script("gait.traceback = 'full'\n" .. call)
  out = gait_run({ f })
  os.remove(f)
  T.truthy(out:find("\n  in gait%.run %(run%.lua:%d+%)\n  in a:trot"), out)
  T.truthy(not out:find("gait.run.run", 1, true), out)
end)

T.test("stdin runs as a script when it is not a terminal, and with -", function()
  local out, code = gait_run({}, "print(1 + 1)\n")
  T.equal(code, 0); T.equal(out, "2\n")
  out, code = gait_run({ "-", "z" }, "print(arg[1])\n")
  T.equal(code, 0); T.equal(out, "z\n")
  out, code = gait_run({}, "error('e')\n")
  T.equal(code, 1); T.truthy(out:find("stdin:1: e"), out)
end)

T.test("REPL history is private and bounded to 1000 lines", function()
  if not exe then T.skip("needs the gait executable") end
  local hist = os.tmpname()
  os.remove(hist)
  local lines = {}
  for i = 1, 1010 do lines[i] = "v = " .. i end
  local input = os.tmpname()
  local f = assert(io.open(input, "w")); f:write(table.concat(lines, "\n"), "\n"); f:close()
  local p = io.popen(("GAIT_HISTORY=%s %s -i < %s >/dev/null 2>&1; stat -c %%a %s; wc -l < %s; tail -n 1 %s")
    :format(quote(hist), quote(exe), quote(input), quote(hist), quote(hist), quote(hist)))
  local out = p:read("a")
  p:close()
  os.remove(input); os.remove(hist)
  T.equal(out, "600\n1000\nv = 1010\n")
end)

T.test("LUA_INIT runs first unless -E", function()
  if not exe then T.skip("needs the gait executable") end
  local p = io.popen("LUA_INIT='init_ran = gait.version' " .. quote(exe) ..
    " -e 'print(init_ran)' 2>&1; LUA_INIT='init_ran = 1' " .. quote(exe) .. " -E -e 'print(init_ran)' 2>&1")
  local out = p:read("a")
  p:close()
  T.equal(out, gait.version .. "\nnil\n")
end)

T.test("-- ends options", function()
  local f = script("print(arg[1])")
  local out, code = gait_run({ "--", f, "-v" })
  os.remove(f)
  T.equal(code, 0); T.equal(out, "-v\n")
end)

T.test("-i runs the REPL after the script, reading piped lines", function()
  local f = script("answer = 42")
  local out, code = gait_run({ "-i", f }, "answer\n")
  os.remove(f)
  T.equal(code, 0, out)
  T.truthy(out:find("\n42\n"), out)
end)

-- Runs code in gait, sends SIGINT at the given delays (seconds), then
-- SIGKILL as a safety net so that a broken handler cannot hang the tests.
local function interrupt(code, ...)
  if not exe then T.skip("needs the gait executable") end
  local kills = {}
  for _, d in ipairs({ ... }) do kills[#kills + 1] = ("sleep %s; kill -INT $pid 2>/dev/null;"):format(d) end
  local p = io.popen(quote(exe) .. " -e " .. quote(code) .. " 2>&1 & pid=$!; " .. table.concat(kills) ..
    " sleep 1; kill -KILL $pid 2>/dev/null; wait $pid; echo status=$?")
  local out = p:read("a")
  p:close()
  return out
end

T.test("SIGINT stops a script with 'interrupted!' and status 1", function()
  local out = interrupt("while true do end", 0.3)
  T.truthy(out:find("interrupted!", 1, true), out)
  T.truthy(out:find("status=1\n", 1, true), out)
end)

T.test("a second SIGINT while the first is pending exits at once with 130", function()
  -- A long pattern match is C code that never reaches a hook: the first
  -- interrupt stays pending and the second ends the program.
  local out = interrupt("local s = string.rep('a', 30000) print(s:find('.-.-.-b'))", 0.3, 0.1)
  T.truthy(out:find("status=130\n", 1, true), out)
end)
