-- tests/data/jobs_sweep.lua: a job function module for tests/jobs*.lua
-- and the bench's sweep: a short run of an animal at a scaled stiffness.
-- job = { animal = name, gait = "trot" | "gallop", scale = factor,
--         strides = n, fail = true (raise), log = path (append the job) }
local M = {}

function M.run(job)
  if job.log then
    local f = assert(io.open(job.log, "a"))
    f:write(job.id or "?", "\n")
    f:close()
  end
  if job.fail then error("job asked to fail: " .. tostring(job.fail)) end
  local a = gait.animal(job.animal)
  a.fore.stiffness = a.fore.stiffness * (job.scale or 1)
  a.hind.stiffness = a.hind.stiffness * (job.scale or 1)
  local r = gait.run(a, job.gait or "trot", { strides = job.strides or 4 })
  local heights = {}
  for i, s in ipairs(r.strides) do heights[i] = s.height end
  return { status = r.status, speed = r.speed, cot = r.cot, strides = #r.strides, heights = heights }
end

-- As run, then the job whose id is $GAIT_JOBS_DIE_AT (on rank
-- $GAIT_JOBS_DIE_RANK, if set) kills its own process with SIGKILL: a rank
-- or a whole run dying mid-sweep.  From the environment, not the job, so
-- the rerun's job list is the same.
function M.run_or_die(job)
  local r = M.run(job)
  local at, rank = tonumber(os.getenv("GAIT_JOBS_DIE_AT")), tonumber(os.getenv("GAIT_JOBS_DIE_RANK"))
  if at and job.id == at and (rank == nil or rank == gait.mpi.rank) then
    os.execute("kill -9 $PPID")
  end
  return r
end

return M
