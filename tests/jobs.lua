-- tests/jobs.lua: gait.jobs on threads: results in job order and identical
-- bit for bit for any thread count and for a Lua function, failed jobs
-- recorded while the others finish, checkpoints that resume a killed sweep
-- and refuse a corrupt or foreign file, and bad input named.  The MPI side
-- is tests/jobs_mpi.lua.
local T = require "gait.test"
local plain = require "gait.plain"

local exe = rawget(_G, "GAIT_EXECUTABLE")
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "tests")
local sweep_mod = here .. "/data/jobs_sweep.lua"
package.path = here .. "/data/?.lua;" .. package.path
local sweep = require "jobs_sweep"

local function sweep_list(n, extra)
  local animals = { "goat", "dog_small", "horse_small" }
  local list = {}
  for i = 1, n do
    list[i] = { id = i, animal = animals[(i - 1) % 3 + 1], gait = "trot", scale = 0.9 + 0.02 * i, strides = 3 }
    for k, v in pairs(extra or {}) do list[i][k] = v end
  end
  return list
end

-- Runs Lua text in a child gait; returns stdout, stderr, exit status.
local function child(text, env)
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  local script = dir .. "/s.lua"
  T.write(script, "package.path = " .. string.format("%q", here .. "/data/?.lua;") .. " .. package.path\n" .. text)
  local out, err, code = T.run_script(script, "", env)
  T.remove_tree(dir)
  return out, err, code
end

T.test("plain: numbers keep their bits and their kind; keys come out sorted", function()
  local v = { 0.1, -0.0, 1 / 0, -1 / 0, 3.0, 3, math.maxinteger, math.mininteger, 1e-310, 2 ^ 60,
              b = "x\n\"y\"\0", a = true, [10] = false, ["not a name"] = { {} } }
  local text = plain.encode(v)
  local back = assert(plain.decode(text))
  for i = 1, 10 do
    T.equal(math.type(back[i]), math.type(v[i]), "kind of " .. i)
    T.equal(string.pack("<n", back[i] or 0), string.pack("<n", v[i] or 0), "bits of " .. i)
  end
  T.equal(1 / back[2], -1 / 0, "-0.0 keeps its sign")
  T.same(back, v)
  T.equal(plain.encode(back), text, "canonical: encoding twice gives the same bytes")
  T.truthy(text:find("a=true,b=", 1, true), text)
  local nan = assert(plain.decode(plain.encode({ 0 / 0 })))
  T.truthy(nan[1] ~= nan[1], "nan stays nan")
end)

T.test("plain: functions, userdata, cycles and metatables are refused with their path", function()
  T.errors(function() plain.encode({ a = { print } }, "job") end, "^job%.a%[1%]: a function is not plain data")
  T.errors(function() plain.encode({ f = io.stdout }) end, "^value%.f: a userdata is not plain data")
  local c = {}; c.self = c
  T.errors(function() plain.encode(c) end, "contains itself")
  T.errors(function() plain.encode(setmetatable({}, {})) end, "metatable")
  T.errors(function() plain.encode({ [true] = 1 }) end, "a boolean key")
  local v, err = plain.decode("{os.exit(1)}", "x")
  T.equal(v, nil); T.truthy(err:find("os"), err)
  v, err = plain.decode("{(function() while true do end end)()}", "x")
  T.equal(v, nil); T.truthy(err:find("too long"), err)
end)

T.test("results come in job order, identical bit for bit on 1, 2 and 3 threads and in this state", function()
  local list = sweep_list(7)
  local ref = plain.encode(gait.jobs(list, sweep.run, { quiet = true }))
  for _, n in ipairs({ 1, 2, 3 }) do
    local r = gait.jobs(list, "jobs_sweep.run", { threads = n, quiet = true })
    T.equal(#r, 7)
    T.equal(plain.encode(r), ref, n .. " threads")
  end
  local r = gait.jobs(list, { file = sweep_mod, name = "run" }, { threads = 2, quiet = true })
  T.equal(plain.encode(r), ref, "{ file, name }")
  -- In order, and each the job's own result.
  local direct = sweep.run(list[5])
  T.equal(plain.encode(r[5]), plain.encode(direct))
  T.equal(r[5].status, "ok")
  T.truthy(r[2].speed ~= r[5].speed)
end)

T.test("an empty list gives an empty result", function()
  T.same(gait.jobs({}, "jobs_sweep.run", { quiet = true }), {})
  T.same(gait.jobs({}, sweep.run, { quiet = true }), {})
end)

T.test("a job that raises is marked failed with its job; the others finish", function()
  for _, fn in ipairs({ "jobs_sweep.run", sweep.run }) do
    local list = sweep_list(5)
    list[3].fail = "on purpose"
    local r = gait.jobs(list, fn, { threads = 2, quiet = true })
    T.equal(r[3].failed, true)
    T.truthy(r[3].error:find("job asked to fail: on purpose", 1, true), r[3].error)
    T.same(r[3].job, list[3])
    for _, i in ipairs({ 1, 2, 4, 5 }) do
      T.equal(r[i].failed, nil, "job " .. i)
      T.equal(type(r[i].status), "string", "job " .. i)
    end
  end
  -- A result that is not plain data fails its job too.
  local r = gait.jobs({ { n = 1 }, { n = 2 } }, function(j) return j.n == 2 and { f = print } or { n = j.n } end,
                      { quiet = true })
  T.equal(r[1].n, 1)
  T.equal(r[2].failed, true)
  T.truthy(r[2].error:find("result.f: a function is not plain data", 1, true), r[2].error)
end)

T.test("a failed job is reported on stderr with its description; quiet silences it", function()
  local text = [[
    local list = { { id = 1, animal = "goat", strides = 3 }, { id = 2, animal = "goat", fail = "badly" } }
    local r = gait.jobs(list, "jobs_sweep.run", { threads = 2, quiet = (arg[1] == "quiet") })
    print(r[1].status, r[2].failed)
  ]]
  local out, err, code = child(text)
  T.equal(code, 0, err)
  T.equal(out, "ok\ttrue\n")
  T.truthy(err:find('gait.jobs: job 2 {animal="goat",fail="badly",id=2,} failed: ', 1, true), err)
  T.truthy(err:find("job asked to fail: badly", 1, true), err)
end)

T.test("progress = true prints jobs done, rate and time left on stderr", function()
  local _, err, code = child([[
    local list = {}
    for i = 1, 3 do list[i] = { id = i, animal = "goat", strides = 3 } end
    gait.jobs(list, "jobs_sweep.run", { threads = 1, progress = true })
  ]])
  T.equal(code, 0, err)
  T.truthy(err:find("gait.jobs: 3/3 jobs done, [%d.e+]+ jobs/s, about 0 s left"), err)
end)

T.test("bad lists, functions and options are errors that name them", function()
  T.errors(function() gait.jobs(5, sweep.run) end, "gait.jobs: list: expected an array of job tables, got number")
  T.errors(function() gait.jobs({ 1 }, sweep.run) end, "gait.jobs: list%[1%]: expected a job table, got number")
  T.errors(function() gait.jobs({ { f = print } }, sweep.run) end, "gait.jobs: list%[1%]%.f: a function is not plain data")
  T.errors(function() gait.jobs({ {} }, 7) end, "gait.jobs: fn: expected a function")
  T.errors(function() gait.jobs({ {} }, "nodots") end, "fn: expected \"module.function\", got 'nodots'")
  T.errors(function() gait.jobs({ {} }, "no_such_module_x.run", { quiet = true }) end,
           "fn 'no_such_module_x.run': cannot load module 'no_such_module_x'")
  T.errors(function() gait.jobs({ {} }, "jobs_sweep.nothing", { quiet = true }) end,
           "fn 'jobs_sweep.nothing': module 'jobs_sweep' has no function 'nothing'")
  T.errors(function() gait.jobs({ {} }, { file = "/nonexistent/m.lua", name = "run" }) end,
           "gait.jobs: fn.file: cannot open /nonexistent/m.lua")
  T.errors(function() gait.jobs({ {} }, { file = sweep_mod }) end, "fn.name: expected a function name, got nil")
  T.errors(function() gait.jobs({ {} }, sweep.run, { thread = 2 }) end, "opts.thread: unknown option")
  T.errors(function() gait.jobs({ {} }, sweep.run, { threads = 0 }) end, "opts.threads: expected a whole number >= 1, got 0")
  T.errors(function() gait.jobs({ {} }, sweep.run, { checkpoint = 3 }) end, "opts.checkpoint: expected a string, got number")
end)

T.test("a checkpoint holds every finished job; a rerun runs none and returns the same", function()
  local dir = T.tmpdir()
  local path = dir .. "/sweep.ckpt"
  local list = sweep_list(4)
  local calls = 0
  local function counted(job) calls = calls + 1; return sweep.run(job) end
  local r1 = gait.jobs(list, counted, { checkpoint = path, quiet = true })
  T.equal(calls, 4)
  T.truthy(T.read(path):find("^%-%- gait.jobs checkpoint: 4 of 4 jobs finished\n"))
  local r2 = gait.jobs(list, counted, { checkpoint = path, quiet = true })
  T.equal(calls, 4, "nothing rerun")
  T.equal(plain.encode(r2), plain.encode(r1))
  -- Module functions share the checkpoint format but not the tag.
  T.errors(function() gait.jobs(list, "jobs_sweep.run", { checkpoint = path, quiet = true }) end,
           "checkpoint " .. path:gsub("%p", "%%%0") .. ": written for another job list or function")
  T.remove_tree(dir)
end)

T.test("a sweep killed by SIGKILL resumes from its checkpoint: only the rest runs, same results", function()
  local dir = T.tmpdir()
  local ckpt, log = dir .. "/k.ckpt", dir .. "/log"
  local text = string.format([[
    local list = {}
    for i = 1, 8 do
      list[i] = { id = i, animal = "goat", scale = 0.9 + 0.02 * i, strides = 3, log = %q }
    end
    local r = gait.jobs(list, require("jobs_sweep").run_or_die, { checkpoint = %q, quiet = true })
    io.write(require("gait.plain").encode(r))
  ]], log, ckpt)
  local script = dir .. "/s.lua"
  T.write(script, "package.path = " .. string.format("%q", here .. "/data/?.lua;") .. " .. package.path\n" .. text)
  local _, _, code = T.run_script(script, "", "GAIT_JOBS_DIE_AT=5 ")
  T.equal(code, 137, "killed by SIGKILL")
  T.equal(T.read(log), "1\n2\n3\n4\n5\n")
  T.truthy(T.read(ckpt):find("4 of 8 jobs finished", 1, true), "job 5 died before it was recorded")
  local out, err, code2 = T.run_script(script, "")
  T.equal(code2, 0, err)
  T.equal(T.read(log), "1\n2\n3\n4\n5\n5\n6\n7\n8\n", "only the rest ran")
  -- The same as one uninterrupted run.
  local list = {}
  for i = 1, 8 do list[i] = { id = i, animal = "goat", scale = 0.9 + 0.02 * i, strides = 3, log = log } end
  T.equal(out, plain.encode(gait.jobs(list, sweep.run_or_die, { quiet = true })))
  T.remove_tree(dir)
end)

T.test("a corrupt, foreign or locked checkpoint is an error naming the file", function()
  local dir = T.tmpdir()
  local path = dir .. "/c.ckpt"
  local pat = path:gsub("%p", "%%%0")
  local list = sweep_list(2)
  T.write(path, "{format=\"gait.jobs checkpoint\",version=1,tag=")
  T.errors(function() gait.jobs(list, sweep.run, { checkpoint = path }) end,
           "^gait.jobs: checkpoint " .. pat .. ": not a gait.jobs checkpoint of this sweep")
  T.write(path, "return 42")
  T.errors(function() gait.jobs(list, sweep.run, { checkpoint = path }) end, "checkpoint " .. pat .. ": not a gait.jobs")
  T.write(path, "{1, 2, 3}")
  T.errors(function() gait.jobs(list, sweep.run, { checkpoint = path }) end, "checkpoint " .. pat .. ": not a gait.jobs")
  -- A checkpoint of another list: refused, and left as it was.
  local other = dir .. "/other.ckpt"
  gait.jobs({ { id = 1, animal = "goat", strides = 3 } }, sweep.run, { checkpoint = other, quiet = true })
  local before = T.read(other)
  T.errors(function() gait.jobs(list, sweep.run, { checkpoint = other, quiet = true }) end,
           "checkpoint " .. other:gsub("%p", "%%%0") .. ": written for another job list or function")
  T.equal(T.read(other), before)
  -- A done entry out of range.
  T.write(path, before:gsub("%[1%]=", "[7]="))
  T.errors(function() gait.jobs({ { id = 1, animal = "goat", strides = 3 } }, sweep.run, { checkpoint = path }) end,
           "done%[7%]: expected a job number 1..1")
  -- Held by another run.
  local lock = gait._jobs_lock(path .. ".lock")
  T.errors(function() gait.jobs(list, sweep.run, { checkpoint = path }) end, pat .. "%.lock: locked: another run")
  lock:unlock()
  T.remove_tree(dir)
end)

T.test("a job's error inside the checkpointed sweep is kept in the checkpoint as failed", function()
  local dir = T.tmpdir()
  local path = dir .. "/f.ckpt"
  local list = sweep_list(3)
  list[2].fail = "kept"
  local r = gait.jobs(list, "jobs_sweep.run", { checkpoint = path, quiet = true, threads = 2 })
  T.equal(r[2].failed, true)
  local again = gait.jobs(list, "jobs_sweep.run", { checkpoint = path, quiet = true, threads = 2 })
  T.equal(plain.encode(again), plain.encode(r))
  T.remove_tree(dir)
end)

T.test("gait.mpi without mpirun: rank 0 of 1", function()
  T.equal(gait.mpi.rank, 0)
  T.equal(gait.mpi.size, 1)
  T.equal(type(gait.mpi.available), "boolean")
end)

-- SIGINT stops a sweep: the jobs cut short are not recorded as finished,
-- the checkpoint keeps only whole jobs, and the error says so.
for _, how in ipairs({ "module", "lua" }) do
  T.test("SIGINT during a sweep (" .. how .. " function): an error, and no cut-short job in the checkpoint", function()
    if not exe then T.skip("needs the gait executable") end
    local dir = T.tmpdir()
    local ckpt = dir .. "/i.ckpt"
    local script = dir .. "/s.lua"
    T.write(script, string.format([[
      package.path = %q .. package.path
      local list = {}
      for i = 1, 6 do list[i] = { id = i, animal = "goat", strides = i == 1 and 3 or 2000 } end
      local fn = %q == "module" and "jobs_sweep.run" or require("jobs_sweep").run
      gait.jobs(list, fn, { threads = 2, checkpoint = %q, quiet = true })
      print("not reached")
    ]], here .. "/data/?.lua;", how, ckpt))
    local out, err = dir .. "/out", dir .. "/err"
    os.execute(string.format("sh -c %s", T.shq(string.format(
      "%s %s >%s 2>%s </dev/null & pid=$!; sleep 2; kill -INT $pid; wait $pid; echo $? >%s",
      T.shq(exe), T.shq(script), T.shq(out), T.shq(err), T.shq(dir .. "/rc")))))
    local rc = tonumber(T.read(dir .. "/rc"))
    local e = T.read(err) or ""
    T.truthy(rc ~= 0, "nonzero exit: " .. tostring(rc))
    T.equal(T.read(out), "")
    T.truthy(e:find("gait.jobs: interrupted after 1 of 6 jobs; " .. ckpt .. " keeps them", 1, true), e)
    local c = assert(plain.decode(T.read(ckpt) or "", "checkpoint"))
    T.truthy(c.done[1], "the short job 1 was recorded")
    for i, r in pairs(c.done) do T.truthy(r.status ~= "interrupted", "job " .. i .. " cut short but recorded") end
    T.remove_tree(dir)
  end)
end

T.test("gait.jobs.shell: commands as jobs, their exit status as the result", function()
  local dir = T.tmpdir()
  local list = {
    { command = "echo one >" .. T.shq(dir .. "/one") },
    { command = "exit 3" },
    { command = "echo $GAIT_MPI >" .. T.shq(dir .. "/env") },
    { nothing = true },
  }
  local r = gait.jobs(list, "gait.jobs.shell", { threads = 2, quiet = true })
  T.same(r[1], { ok = true, exit = "exit", code = 0 })
  T.same(r[2], { ok = false, exit = "exit", code = 3 })
  T.equal(T.read(dir .. "/one"), "one\n")
  T.equal(T.read(dir .. "/env"), "off\n", "a gait started by the command stays out of MPI")
  T.equal(r[4].failed, true)
  T.truthy(r[4].error:find("gait.jobs.shell: command: expected a shell command, got nil", 1, true), r[4].error)
  T.remove_tree(dir)
end)
