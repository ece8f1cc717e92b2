-- tests/search_seeds.lua: `search_all.lua --seeds`: one search_all run per
-- seed through gait.jobs, each in its own directory, a table of them at the
-- end, and a checkpoint that makes a rerun run nothing again.  A whole
-- search per seed takes minutes, so the driver is run here on a stand-in
-- for search_all.lua that prints what a run prints; the command line
-- itself is checked on search_all.lua.
local T = require "gait.test"

-- Prints search_all's summary line; fails for seed 3; logs each run.
local STAND_IN = [[
local seed, out, threads, rest = nil, nil, nil, {}
local i = 1
while arg[i] do
  if arg[i] == "--seed" then seed = tonumber(arg[i + 1]); i = i + 2
  elseif arg[i] == "--out" then out = arg[i + 1]; i = i + 2
  elseif arg[i] == "--threads" then threads = arg[i + 1]; i = i + 2
  else rest[#rest + 1] = arg[i]; i = i + 1 end
end
local f = assert(io.open(out .. "/../runs", "a")); f:write(seed, "\n"); f:close()
if seed == 3 then io.stderr:write("seed 3 gives up\n"); os.exit(2) end
print(string.format("args %s threads %s mpi %s", table.concat(rest, " "), threads, tostring(os.getenv("GAIT_MPI"))))
print(string.format("\n%d of 2 gaits pass; the whole script took %d s (0.0 min) of wall time", seed % 2 + 1, seed))
]]

local function driver_run(dir, seeds)
  T.write(dir .. "/fake_search_all.lua", STAND_IN)
  local wrapper = dir .. "/run.lua"
  T.write(wrapper, string.format([[
    local d = dofile("scripts/search_seeds.lua")
    d.main(assert(d.parse(%q)), { "--quiet", "horse_large:trot" }, %q, 2, %q, "scripts/search_seeds.lua")
  ]], seeds, dir .. "/out", dir .. "/fake_search_all.lua"))
  return T.run_script(wrapper, "")
end

T.test("search_seeds: one run per seed, in its own directory, listed in seed order", function()
  local dir = T.tmpdir()
  local out, err, code = driver_run(dir, "1-2,5")
  T.equal(code, 0, err)
  local o = dir .. "/out"
  T.truthy(out:find("\n1     2 of 2       1 s      " .. o .. "/seed_1\n2     1 of 2       2 s      " .. o ..
                    "/seed_2\n5     2 of 2       5 s      " .. o .. "/seed_5\n", 1, true), out)
  T.truthy(out:find("3 seeds (2 side by side); the sweep took", 1, true), out)
  for _, s in ipairs({ 1, 2, 5 }) do
    local log = T.read(o .. "/seed_" .. s .. "/log.txt") or ""
    -- The other arguments passed on; the cores shared out; MPI kept out of the child.
    T.truthy(log:find("args --quiet horse_large:trot threads 1 mpi off", 1, true), log)
  end
  -- The rerun: every seed in the checkpoint, none run again.
  local runs = T.read(o .. "/runs")
  local out2, err2, code2 = driver_run(dir, "1-2,5")
  T.equal(code2, 0, err2)
  T.equal(T.read(o .. "/runs"), runs, "no seed ran again")
  T.equal(out2:gsub("took %d+ s %([%d.]+ min%)", ""), out:gsub("took %d+ s %([%d.]+ min%)", ""))
  T.remove_tree(dir)
end)

T.test("search_seeds: a seed whose run fails is listed with its log, the others finish, status 1", function()
  local dir = T.tmpdir()
  local out, err, code = driver_run(dir, "2-4")
  T.equal(code, 1)
  T.truthy(out:find("\n3     -            -        seed 3: search_all.lua ended by exit 2; see " .. dir .. "/out/seed_3/log.txt\n", 1, true), out)
  T.truthy(out:find("\n4     1 of 2", 1, true), out)
  T.truthy(err:find("gait.jobs: job 2 ", 1, true), err)
  T.truthy((T.read(dir .. "/out/seed_3/log.txt") or ""):find("seed 3 gives up", 1, true))
  T.remove_tree(dir)
end)

T.test("search_all --seeds: bad seeds and --seed with --seeds are errors", function()
  local _, err, code = T.run_script("scripts/search_all.lua", "--seeds 3-1 horse_large:trot")
  T.equal(code, 1)
  T.truthy(err:find("--seeds: expected seeds such as 1-5 or 1,3,5, got '3-1'", 1, true), err)
  _, err, code = T.run_script("scripts/search_all.lua", "--seeds 1-2 --seed 4 horse_large:trot")
  T.equal(code, 1)
  T.truthy(err:find("--seed and --seeds: give one of them", 1, true), err)
end)
