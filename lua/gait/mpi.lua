-- gait.mpi: which MPI rank this process is, for scripts and gait.jobs.
--
--   gait.mpi.available   gait was built with Open MPI
--   gait.mpi.rank        0 .. size-1 (0 without mpirun)
--   gait.mpi.size        the number of ranks (1 without mpirun)
--
-- The message calls (send, recv, probe, bcast) are gait.jobs' own; they
-- exist only when size > 1.  See src/lgait_mpi.c.
local core = require "gait.core"
local c = core._mpi

local M = {
  info = { available = c.available, rank = c.rank, size = c.size },
  rank = c.rank,
  size = c.size,
  send = c.send,
  recv = c.recv,
  probe = c.probe,
  bcast = c.bcast,
}

-- gait.jobs running jobs here: searches stay on this rank (c.solo) and
-- files are written on every rank (a job's output is its own).
local in_jobs = 0
function M.solo(on)
  in_jobs = math.max(0, in_jobs + (on and 1 or -1))
  if c.solo then c.solo(on) end
end

-- Whether gait's writers write here: every rank runs the same script, so
-- by default only rank 0 does; jobs, worker threads and
-- GAIT_MPI_OUTPUT=all write on every rank.
function M.writes()
  return c.rank == 0 or c.worker or in_jobs > 0 or os.getenv("GAIT_MPI_OUTPUT") == "all"
end

-- os.exit with a failure status on one rank would finalise MPI, which
-- waits for the other ranks, while they wait for this one's jobs: under
-- mpirun a failure status ends every rank instead, as an error does.
if c.size > 1 and c.abort then
  local exit = os.exit
  os.exit = function(code, close)
    if code == false or (math.type(code) == "integer" and code ~= 0) then
      c.abort(code == false and 1 or code)
    end
    return exit(code, close)
  end
end

return M
