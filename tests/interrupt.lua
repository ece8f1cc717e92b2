-- tests/interrupt.lua: SIGINT during long simulations in a script.
--
-- A child `gait script.lua` is started in the background and sent SIGINT
-- after 1 s, as Ctrl-C would: the binding consumes the interrupt and the
-- long call returns its partial result with status "interrupted"; the script
-- prints it and goes on.  The wall time from the signal to
-- the child's exit is measured (GAIT_INTERRUPT_REPORT=1 prints it); it is
-- bounded here only loosely (a functional check, not a benchmark).
local T = require "gait.test"

local exe = rawget(_G, "GAIT_EXECUTABLE")

local quote, write = T.shq, T.write
local function read(path) return T.read(path) or "" end

-- Runs script text in a child, sends `signals` SIGINTs (back to back)
-- after `delay` s; returns stdout, stderr, exit status and the seconds
-- from the first signal to the child's exit.
local function interrupt(text, delay, signals)
  if not exe then T.skip("needs the gait executable") end
  local base = os.tmpname()
  local script, out, err, info = base .. ".lua", base .. ".out", base .. ".err", base .. ".info"
  write(script, text)
  local kills = {}
  for i = 1, signals or 1 do kills[i] = "kill -INT $pid" end
  local sh = string.format(
    "%s %s >%s 2>%s </dev/null & pid=$!; sleep %s; s=$(date +%%s.%%N); %s; wait $pid; rc=$?; " ..
    "e=$(date +%%s.%%N); echo \"$rc $s $e\" >%s",
    quote(exe), quote(script), quote(out), quote(err), tostring(delay), table.concat(kills, "; "), quote(info))
  os.execute("sh -c " .. quote(sh))
  local rc, s, e = read(info):match("^(%d+) ([%d.]+) ([%d.]+)")
  local o, er = read(out), read(err)
  for _, p in ipairs{ base, script, out, err, info } do os.remove(p) end
  local latency = tonumber(e) - tonumber(s)
  if os.getenv("GAIT_INTERRUPT_REPORT") then
    io.stderr:write(string.format("  [interrupt] %s: %.1f ms from SIGINT to exit\n",
      (text:match("%-%- (.-)\n") or "?"), latency * 1e3))
  end
  return o, er, tonumber(rc), latency
end

local PENDULUM = [[
local m = gait.model{ bodies = { { name = "rod", joint = "pin", mass = 1, inertia = 0.1, com = {0, -0.5} } } }
]]

T.test("SIGINT during a long m:simulate returns the partial result; the script goes on", function()
  local out, err, rc, latency = interrupt([[
-- m:simulate
]] .. PENDULUM .. [[
local r = m:simulate{ duration = 1e4, dt = 1e-4, sample = 1 }
print(r.status, r.time, r.reason)
print(#r:trace().t > 1, r.state.q[1] == r.state.q[1])
local again = m:simulate{ duration = 0.1, dt = 1e-3 }
print("after", again.status)
]], 1)
  T.equal(rc, 0, "exit status (stderr: " .. err .. ")")
  local status, t, reason = out:match("^(%S+)\t(%S+)\t([^\n]*)\n")
  T.equal(status, "interrupted", out)
  T.truthy(tonumber(t) > 0 and tonumber(t) < 1e4, "partial time " .. tostring(t))
  T.truthy(reason:find("interrupted at t = ", 1, true), reason)
  T.truthy(out:find("\ntrue\ttrue\n", 1, true), "the trace and the state are there: " .. out)
  T.truthy(out:find("after\tok", 1, true), "a later simulation runs normally: " .. out)
  T.less(latency, 2, "the call returned soon after the signal")
end)

T.test("SIGINT during a long run (a:trot{strides = 100000}) returns the partial run", function()
  local out, err, rc, latency = interrupt([[
-- a:trot
local a = gait.animal "horse_small"
local r = a:trot{ strides = 100000 }
print(r.status, r.time, #r.strides, r.reason)
print(tostring(r):match("^gait.run: horse_small trot, interrupted") ~= nil)
]], 1)
  T.equal(rc, 0, "exit status (stderr: " .. err .. ")")
  local status, t = out:match("^(%S+)\t(%S+)\t")
  T.equal(status, "interrupted", out .. err)
  T.truthy(tonumber(t) > 0, "partial time")
  T.truthy(out:find("\ntrue\n", 1, true), "the result prints: " .. out)
  T.less(latency, 2, "the run returned soon after the signal")
end)

T.test("SIGINT during gait.search and gait.refine returns the best so far with status \"interrupted\"", function()
  -- Each is long enough (minutes) that the signal after 1 s falls inside it.
  local out, err, rc, latency = interrupt([[
-- gait.search, gait.refine
local a = gait.animal "horse_small"
local s = gait.search(a, "trot", { population = 40, generations = 1000, seed = 1, quiet = true })
-- A best exists once a generation is complete (under the sanitizers the
-- first may not be, 1 s in).
print("search", s.status, s.generations < 1000, s.generations == 0 or s.cost < math.huge)
io.stdout:flush()
]], 1)
  T.equal(rc, 0, "exit status (stderr: " .. err .. ")")
  T.truthy(out:find("^search\tinterrupted\ttrue\ttrue\n"), out .. err)
  T.less(latency, 5, "the search returned soon after the signal")
  out, err, rc, latency = interrupt([[
-- gait.refine
local a = gait.animal "horse_small"
local s = gait.refine(a, "trot", { evaluations = 100000, tolerance = 1e-12, stability = true })
print("refine", s.status, s.evaluations < 100000, s.evaluations == 0 or s.cost < math.huge)
local after = gait.run(a, "trot", { strides = 3 })
print("after", after.status)
]], 1)
  T.equal(rc, 0, "exit status (stderr: " .. err .. ")")
  T.truthy(out:find("^refine\tinterrupted\ttrue\ttrue\n"), out .. err)
  T.truthy(out:find("after\tok", 1, true), "a later run goes normally: " .. out)
  T.less(latency, 5, "the refinement returned soon after the signal")
end)

T.test("SIGINT in plain Lua code raises 'interrupted!' (exit status 1)", function()
  local out, err, rc = interrupt("-- Lua loop\nwhile true do end\n", 1)
  T.equal(rc, 1)
  T.truthy(err:find("interrupted!", 1, true), err)
  T.equal(out, "")
end)

-- A second SIGINT while the first is still pending (C code that reaches no
-- hook) exits at once with 130: tests/cli.lua.  Once a simulation has taken
-- the first one, the next SIGINT interrupts the next simulation (a script
-- looping over runs needs one Ctrl-C per run): see the issue 6 report.

T.test("a second SIGINT in a script exits at once, even after a simulation took the first", function()
  if not exe then T.skip("needs the gait executable") end
  -- The first signal stops the first simulation (its partial result is
  -- printed); the second, sent half a second later, ends the script.
  local base = os.tmpname()
  local script, out, info = base .. ".lua", base .. ".out", base .. ".info"
  write(script, PENDULUM .. [[
local r = m:simulate{ duration = 1e4, dt = 1e-4, sample = 1 }
print(r.status)
io.stdout:flush()
local r2 = m:simulate{ duration = 1e4, dt = 1e-4, sample = 1 }
print("not reached", r2.status)
]])
  local sh = string.format("%s %s >%s 2>/dev/null </dev/null & pid=$!; sleep 1; kill -INT $pid; sleep 0.5; " ..
    "kill -INT $pid; wait $pid; echo $? >%s", quote(exe), quote(script), quote(out), quote(info))
  os.execute("sh -c " .. quote(sh))
  local o, rc = read(out), tonumber(read(info):match("%d+"))
  for _, p in ipairs{ base, script, out, info } do os.remove(p) end
  T.equal(rc, 130, "exit status 128 + SIGINT")
  T.truthy(o:find("^interrupted\n"), "the first simulation was interrupted: " .. o)
  T.truthy(not o:find("not reached", 1, true), "the script ended at the second signal")
end)
