-- scripts/search_seeds.lua: `search_all.lua --seeds 1-5`, one whole
-- search_all run per seed, as the jobs of one gait.jobs sweep.
--
-- Each job runs `gait scripts/search_all.lua --seed S --out DIR/seed_S`
-- with the other arguments as given, as a child process of its own (a
-- search_all run prints, writes files and may exit; a process keeps seeds
-- apart), its output in DIR/seed_S/log.txt.  Seeds run side by side on
-- threads (all cores by default, each child's searches on the cores left
-- to it), and across ranks under mpirun, one seed per rank at a time.  The
-- sweep's checkpoint, DIR/seeds.ckpt, keeps the finished seeds: rerun the
-- same command after a kill and only the rest run (a seed that was running
-- starts again).  At the end rank 0 prints one line per seed.
local files = require "gait.files"

local format = string.format

local M = {}

-- One seed: runs in a worker thread's own Lua state.
function M.run(job)
  files.mkdir_p(job.out, "search_seeds.lua")
  local log = job.out .. "/log.txt"
  local words = { "GAIT_MPI=off", files.shq(job.exe), files.shq(job.script), "--seed", tostring(job.seed),
                  "--out", files.shq(job.out), "--threads", tostring(job.threads) }
  for _, a in ipairs(job.args) do words[#words + 1] = files.shq(a) end
  local ok, how, code = os.execute(table.concat(words, " ") .. " >" .. files.shq(log) .. " 2>&1 </dev/null")
  local text = files.read(log) or ""
  if not ok then
    error(format("seed %d: search_all.lua ended by %s %s; see %s", job.seed, tostring(how), tostring(code), log), 0)
  end
  local passed, total = text:match("(%d+) of (%d+) gaits pass")
  return { seed = job.seed, passed = tonumber(passed), gaits = tonumber(total),
           wall = tonumber(text:match("took (%d+) s")), out = job.out, log = log }
end

-- "1-5", "2,4,7" or "3": the seeds, in order.
function M.parse(text)
  local seeds = {}
  for part in tostring(text):gmatch("[^,]+") do
    local a, b = part:match("^%s*(%d+)%s*%-%s*(%d+)%s*$")
    if not a then a = part:match("^%s*(%d+)%s*$"); b = a end
    if not a or tonumber(a) < 1 or tonumber(b) < tonumber(a) then
      return nil, format("--seeds: expected seeds such as 1-5 or 1,3,5, got '%s'", tostring(text))
    end
    for s = tonumber(a), tonumber(b) do seeds[#seeds + 1] = s end
  end
  if #seeds == 0 then return nil, format("--seeds: expected seeds such as 1-5, got '%s'", tostring(text)) end
  return seeds
end

-- seeds: the list; args: search_all's other arguments (no --seed(s),
-- --out or --threads); out_dir; threads: the machine's cores to use;
-- script: the search_all.lua each seed runs; driver: this file's path.
function M.main(seeds, args, out_dir, threads, script, driver)
  local cores = threads or gait._cores()
  local side_by_side = gait.mpi.size > 1 and 1 or math.min(cores, #seeds)
  local list = {}
  for i, s in ipairs(seeds) do
    list[i] = { seed = s, exe = GAIT_EXECUTABLE or "gait", script = script, out = format("%s/seed_%d", out_dir, s),
                args = args, threads = math.max(1, cores // side_by_side) }
  end
  if gait.mpi.rank == 0 then files.mkdir_p(out_dir, "search_seeds.lua") end
  local started = gait.wall_clock()
  local res = gait.jobs(list, { file = driver, name = "run" },
                        { threads = side_by_side, checkpoint = out_dir .. "/seeds.ckpt" })
  print()
  print(format("%-5s %-12s %-8s %s", "seed", "gaits pass", "wall", "output"))
  local failed = 0
  for _, r in ipairs(res) do
    if r.failed then
      failed = failed + 1
      print(format("%-5d %-12s %-8s %s", r.job.seed, "-", "-", r.error))
    else
      print(format("%-5d %-12s %-8s %s", r.seed, format("%s of %s", tostring(r.passed), tostring(r.gaits)),
                   r.wall and format("%d s", r.wall) or "-", r.out))
    end
  end
  local all = gait.wall_clock() - started
  print(format("\n%d seeds (%d side by side%s); the sweep took %.0f s (%.1f min) of wall time",
               #seeds, side_by_side, gait.mpi.size > 1 and format(" on each of %d ranks", gait.mpi.size) or "",
               all, all / 60))
  if failed > 0 then os.exit(1) end
end

return M
