-- tests/jobs_mpi.lua: gait.jobs across Open MPI ranks: one 12-job sweep on
-- 1, 2 and 3 ranks gives byte-identical result files on every rank; only
-- rank 0 prints; a failed job is reported once; a rank killed mid-sweep
-- ends the run with a message and a nonzero status (a timeout catches a
-- hang), and the rerun finishes only the rest from the checkpoint.
-- Skips, saying why, where mpirun or gait's MPI build is missing.
local T = require "gait.test"
local plain = require "gait.plain"

local exe = rawget(_G, "GAIT_EXECUTABLE")
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "tests")
local root_dir = here:match("^(.*)/tests$") or "."
package.path = here .. "/data/?.lua;" .. package.path

local function have_mpirun()
  return os.execute("command -v mpirun >/dev/null 2>&1")
end

-- Ranks run as root only when told so; Open MPI keeps its plugins mapped
-- and the sanitizers unwind fully, so mk/lsan-openmpi.supp can name them.
local ENV = table.concat({
  "OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
  "OMPI_MCA_mca_base_component_disable_dlclose=1",
  "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0\"",
  "LSAN_OPTIONS=\"${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=" .. root_dir .. "/mk/lsan-openmpi.supp:print_suppressions=0\"",
}, " ")
local FORWARD = "-x OMPI_MCA_mca_base_component_disable_dlclose -x ASAN_OPTIONS -x LSAN_OPTIONS"
local TIMEOUT = 180

-- Runs script text on n ranks; returns stdout, stderr, exit status
-- (124: the timeout fired, i.e. a hang).
local function mpirun(n, text, args, env)
  if not exe then T.skip("needs the gait executable") end
  if not have_mpirun() then T.skip("mpirun not found (Debian: openmpi-bin, libopenmpi-dev; mk/deps.sh installs them)") end
  if not gait.mpi.available then T.skip("gait was built without MPI (install libopenmpi-dev and openmpi-bin, then make)") end
  local dir = T.tmpdir()
  local script, out, err = dir .. "/s.lua", dir .. "/out", dir .. "/err"
  T.write(script, "package.path = " .. string.format("%q", here .. "/data/?.lua;") .. " .. package.path\n" .. text)
  local cmd = string.format("%s %s timeout -k 10 %d mpirun --oversubscribe --bind-to none %s -n %d %s %s %s >%s 2>%s </dev/null",
                            ENV, env or "", TIMEOUT, FORWARD, n, T.shq(exe), T.shq(script), args or "", T.shq(out), T.shq(err))
  local _, _, code = os.execute(cmd)
  local o, e = T.read(out) or "", T.read(err) or ""
  T.remove_tree(dir)
  return o, e, code
end

-- The sweep: 12 short runs of three animals at scaled stiffness, through
-- a Lua function (one job at a time per rank) or the module function on
-- threads.  Rank r writes its results to <arg[1]>.<r>; rank 0 prints.
local SWEEP = [[
local plain = require "gait.plain"
local files = require "gait.files"
local animals = { "goat", "dog_small", "horse_small" }
local list = {}
for i = 1, 12 do
  list[i] = { id = i, animal = animals[(i - 1) %% 3 + 1], scale = 0.9 + 0.02 * i, strides = 3, log = arg[2] ~= "" and arg[2] or nil }
end
list[%d].fail = "on purpose"
local fn = arg[3] == "module" and "jobs_sweep.run_or_die" or require("jobs_sweep").run_or_die
local r = gait.jobs(list, fn, { threads = tonumber(arg[4]) or 1, checkpoint = arg[5] })
-- Every rank's own file (gait's writers write on rank 0 only).
local f = assert(io.open(arg[1] .. "." .. gait.mpi.rank, "wb")); f:write(plain.encode(r)); f:close()
print("ranks " .. gait.mpi.size .. ", failed " .. tostring(r[%d].failed))
]]
local FAIL_AT = 7
local sweep = SWEEP:format(FAIL_AT, FAIL_AT)

-- The reference: the same sweep in this process, on threads.
local function reference()
  local animals = { "goat", "dog_small", "horse_small" }
  local list = {}
  for i = 1, 12 do list[i] = { id = i, animal = animals[(i - 1) % 3 + 1], scale = 0.9 + 0.02 * i, strides = 3 } end
  list[FAIL_AT].fail = "on purpose"
  return plain.encode(gait.jobs(list, "jobs_sweep.run_or_die", { threads = 2, quiet = true }))
end

local function q(s) return T.shq(s) end

-- Byte equality of two result texts; the message shows where they part.
local function same_bytes(actual, expected, msg)
  if actual == expected then return end
  actual = actual or ""
  local i = 1
  while i <= #actual and actual:byte(i) == expected:byte(i) do i = i + 1 end
  T.fail(string.format("%s: the results differ from byte %d: expected ...%s..., got ...%s...", msg, i,
                       expected:sub(math.max(1, i - 40), i + 40), actual:sub(math.max(1, i - 40), i + 40)))
end

T.test("a 12-job sweep on 1, 2 and 3 ranks: the same result file, byte for byte, on every rank", function()
  local dir = T.tmpdir()
  local ref = reference()
  for _, n in ipairs({ 1, 2, 3 }) do
    local res = dir .. "/res" .. n
    local out, err, code = mpirun(n, sweep, q(res) .. " ''")
    T.equal(code, 0, err)
    T.equal(out, "ranks " .. n .. ", failed true\n", "printed once, by rank 0")
    local _, reports = err:gsub("gait.jobs: job " .. FAIL_AT .. " {", "")
    T.equal(reports, 1, "the failed job reported once: " .. err)
    T.truthy(err:find("job asked to fail: on purpose", 1, true), err)
    for r = 0, n - 1 do same_bytes(T.read(res .. "." .. r), ref, n .. " ranks, rank " .. r) end
  end
  T.remove_tree(dir)
end)

T.test("module functions on 2 ranks of 2 threads give the same bytes", function()
  local dir = T.tmpdir()
  local res = dir .. "/res"
  local _, err, code = mpirun(2, sweep, q(res) .. " '' module 2")
  T.equal(code, 0, err)
  local ref = reference()
  same_bytes(T.read(res .. ".0"), ref, "rank 0")
  same_bytes(T.read(res .. ".1"), ref, "rank 1")
  T.remove_tree(dir)
end)

T.test("a rank killed mid-sweep ends the run nonzero with a message; the rerun finishes only the rest", function()
  local dir = T.tmpdir()
  local res, log, ckpt = dir .. "/res", dir .. "/log", dir .. "/sweep.ckpt"
  -- Rank 1 runs jobs 2, 4, 6, 8, ... and dies in job 8.
  local _, err, code = mpirun(2, sweep, table.concat({ q(res), q(log), "lua 1", q(ckpt) }, " "),
                              "GAIT_JOBS_DIE_AT=8 GAIT_JOBS_DIE_RANK=1")
  T.truthy(code ~= 0 and code ~= 124, "a nonzero status, not the timeout: " .. tostring(code))
  T.truthy(err:find("signal 9") or err:find("Killed"), err)
  local c = assert(plain.decode(T.read(ckpt), "checkpoint"))
  local done, first = 0, {}
  for i in pairs(c.done) do done = done + 1; first[i] = true end
  T.truthy(done >= 1 and done < 12, "some jobs finished before the death: " .. done)
  T.equal(first[8], nil, "the dying job is not recorded")
  -- The rerun: every job not in the checkpoint, and no other.
  os.remove(log)
  local out, err2, code2 = mpirun(2, sweep, table.concat({ q(res), q(log), "lua 1", q(ckpt) }, " "))
  T.equal(code2, 0, err2)
  T.equal(out, "ranks 2, failed true\n")
  local rerun = {}
  for id in (T.read(log) or ""):gmatch("(%d+)\n") do
    id = tonumber(id)
    T.equal(first[id], nil, "job " .. id .. " was finished already")
    T.equal(rerun[id], nil, "job " .. id .. " ran twice")
    rerun[id] = true
  end
  for i = 1, 12 do T.truthy(first[i] or rerun[i], "job " .. i .. " finished") end
  -- Logged jobs carry a log field: compare with a reference that has it.
  local animals = { "goat", "dog_small", "horse_small" }
  local list = {}
  for i = 1, 12 do list[i] = { id = i, animal = animals[(i - 1) % 3 + 1], scale = 0.9 + 0.02 * i, strides = 3, log = log } end
  list[FAIL_AT].fail = "on purpose"
  local ref = plain.encode(gait.jobs(list, "jobs_sweep.run", { threads = 2, quiet = true }))
  same_bytes(T.read(res .. ".0"), ref, "rank 0")
  same_bytes(T.read(res .. ".1"), ref, "rank 1")
  T.remove_tree(dir)
end)

T.test("a rank that raises an error ends every rank with a nonzero status, not a hang", function()
  local _, err, code = mpirun(3, [[
    if gait.mpi.rank == 2 then error("rank two gives up") end
    gait.jobs({ { id = 1, animal = "goat", strides = 3 } }, require("jobs_sweep").run)
  ]])
  T.truthy(code ~= 0 and code ~= 124, "a nonzero status, not the timeout: " .. tostring(code))
  T.truthy(err:find("rank two gives up", 1, true), err)
  -- os.exit with a failure status on one rank, likewise.
  local _, err2, code2 = mpirun(2, [[
    if gait.mpi.rank == 1 then io.stderr:write("rank one exits\n"); os.exit(3) end
    gait.jobs({ { id = 1, animal = "goat", strides = 3 } }, require("jobs_sweep").run)
  ]])
  T.truthy(code2 ~= 0 and code2 ~= 124, "a nonzero status, not the timeout: " .. tostring(code2))
  T.truthy(err2:find("rank one exits", 1, true), err2)
  -- A rank whose job list differs from rank 0's.
  local _, err3, code3 = mpirun(2, [[
    gait.jobs({ { id = 1, animal = "goat", strides = 3 + gait.mpi.rank } }, require("jobs_sweep").run)
  ]])
  T.truthy(code3 ~= 0 and code3 ~= 124, "a nonzero status, not the timeout: " .. tostring(code3))
  T.truthy(err3:find("gait.jobs: rank 1's job list or function differs from rank 0's", 1, true), err3)
end)

T.test("gait.mpi under mpirun: every rank its number, one size; rank 0 prints and writes", function()
  local dir = T.tmpdir()
  local out, err, code = mpirun(3, string.format([[
    local files = require "gait.files"
    io.stderr:write(string.format("rank %%d of %%d %%s\n", gait.mpi.rank, gait.mpi.size, tostring(gait.mpi.available)))
    print("printed")
    files.write_atomic(%q, "written by rank " .. gait.mpi.rank .. "\n")
    -- A job's files are written on its own rank.
    gait.jobs({ { n = 1 }, { n = 2 }, { n = 3 } }, function(job)
      files.write_atomic(%q .. job.n, "job " .. job.n .. " on rank " .. gait.mpi.rank .. "\n")
      return {}
    end)
  ]], dir .. "/one", dir .. "/job"))
  T.equal(code, 0, err)
  T.equal(out, "printed\n", "stdout of rank 0 only")
  for r = 0, 2 do T.truthy(err:find("rank " .. r .. " of 3 true", 1, true), err) end
  T.equal(T.read(dir .. "/one"), "written by rank 0\n")
  for n = 1, 3 do T.equal(T.read(dir .. "/job" .. n), "job " .. n .. " on rank " .. (n - 1) .. "\n") end
  T.remove_tree(dir)
end)

-- The GA on ranks: gait.search on every rank shares each generation's
-- candidates among them; the best cost and parameters must not depend on
-- how many ranks (or threads) evaluated them.
local GA = [[
local a = gait.animal "goat"
-- With a checkpoint: rank 0 alone locks and writes it.
local s = gait.search(a, "trot", { population = 8, generations = 3, seed = 5, strides = 4, settle = 2,
                                   quiet = true, threads = tonumber(arg[2]) or 1, checkpoint = arg[1] .. ".ckpt" })
local p = {}
for k, v in pairs(s.params) do p[#p + 1] = string.format("%s=%a", k, v) end
table.sort(p)
local t = gait._ga_test{ fn = "rosenbrock", shift = { 0.1, 0.2, 0.3 }, lo = { -2, -2, -2 }, hi = { 2, 2, 2 },
                         population = 20, generations = 15, seed = 3, threads = 1 }
-- Inside a job a search is the rank's own.
local inside = gait.jobs({ { seed = 1 }, { seed = 2 }, { seed = 3 } }, function(job)
  local r = gait._ga_test{ fn = "sphere", shift = { 0.5, -0.5 }, lo = { -2, -2 }, hi = { 2, 2 },
                           population = 10, generations = 5, seed = job.seed, threads = 1 }
  return { cost = r.cost, best = r.best, ranks = r.ranks }
end)
local f = assert(io.open(arg[1] .. "." .. gait.mpi.rank, "w"))
f:write(string.format("search cost %a %s\nga_test cost %a best %a %a %a\n", s.cost, table.concat(p, " "),
                      t.cost, t.best[1], t.best[2], t.best[3]))
for i, r in ipairs(inside) do f:write(string.format("job %d cost %a ranks %d\n", i, r.cost, r.ranks)) end
f:close()
io.stderr:write("ga_test ranks " .. t.ranks .. "\n")
]]

T.test("the GA on 1, 2 and 3 ranks: the same best cost and parameters, bit for bit, on every rank", function()
  local dir = T.tmpdir()
  local ref
  for _, n in ipairs({ 1, 2, 3 }) do
    local res = dir .. "/ga" .. n
    local _, err, code = mpirun(n, GA, q(res) .. (n == 3 and " 2" or " 1"))
    T.equal(code, 0, err)
    local _, shared = err:gsub("ga_test ranks " .. n .. "\n", "")
    T.equal(shared, n, "every rank's search was shared among the " .. n .. " ranks: " .. err)
    ref = ref or T.read(res .. ".0")
    for r = 0, n - 1 do same_bytes(T.read(res .. "." .. r), ref, n .. " ranks, rank " .. r) end
  end
  T.truthy(ref:find("job 3 cost 0x[%x.p+-]+ ranks 1\n"), "searches inside jobs stay on their rank: " .. ref)
  T.remove_tree(dir)
end)
