-- bench/sweep.lua: the sweep of scripts/bench.lua's section 6, run by it
-- as a child (alone, or on every rank under mpirun).
--
--   gait bench/sweep.lua lua|module|runs THREADS
--
-- Twelve 30-stride (10 settling + 20) trots of the small horse at limb
-- stiffnesses from 0.9 to 1.12 of its own, as jobs of gait.jobs (lua: the
-- function, module: by name) or all in one gait.runs (runs: in the lanes
-- of a batch per thread); rank 0 prints the sweep's wall seconds and a
-- hash of the results ("sweep 4.21 9f..."), the same hash every way.
local plain = require "gait.plain"

local M = {}

local function animal(job)
  local a = gait.animal "horse_small"
  a.fore.stiffness = a.fore.stiffness * job.scale
  a.hind.stiffness = a.hind.stiffness * job.scale
  return a
end

local function summary(r) return { status = r.status, speed = r.speed, cot = r.cot, strides = #r.strides } end

function M.run(job)
  return summary(gait.run(animal(job), "trot", { strides = 20, settle = 10 }))
end

if arg and arg[0] and arg[0]:match("sweep%.lua$") then
  local dir = arg[0]:match("^(.*)/[^/]*$") or "."
  package.path = dir .. "/?.lua;" .. package.path
  local list = {}
  for i = 1, 12 do list[i] = { scale = 0.9 + 0.02 * (i - 1) } end
  local fn = arg[1] == "module" and "sweep.run" or M.run
  local t0 = gait.wall_clock()
  local r
  if arg[1] == "runs" then
    local animals = {}
    for i, job in ipairs(list) do animals[i] = animal(job) end
    r = {}
    for i, x in ipairs(gait.runs(animals, "trot", { strides = 20, settle = 10, threads = tonumber(arg[2]) or 1 })) do
      r[i] = summary(x)
    end
  else
    r = gait.jobs(list, fn, { threads = tonumber(arg[2]) or 1, quiet = true })
  end
  print(string.format("sweep %.6f %s", gait.wall_clock() - t0, plain.hash(plain.encode(r))))
end

return M
