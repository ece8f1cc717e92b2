-- gait.mpi: which MPI rank this process is, for scripts and gait.jobs.
--
--   gait.mpi.available   gait was built with Open MPI
--   gait.mpi.rank        0 .. size-1 (0 without mpirun)
--   gait.mpi.size        the number of ranks (1 without mpirun)
--
-- The message calls (send, recv, probe, bcast) are gait.jobs' own; they
-- exist only when size > 1.  See src/lgait_mpi.c.
local gait = require "gait"
local c = gait._mpi

local M = {
  info = { available = c.available, rank = c.rank, size = c.size },
  rank = c.rank,
  size = c.size,
  send = c.send,
  recv = c.recv,
  probe = c.probe,
  bcast = c.bcast,
  solo = c.solo,
}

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
