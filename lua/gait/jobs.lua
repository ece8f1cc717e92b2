-- gait.jobs: independent jobs run on threads and across MPI ranks.
--
--   res = gait.jobs(list, fn, opts)
--
-- list: an array of plain tables, each describing one job (an animal, a
-- gait, a seed, a parameter value).  fn(job) returns a plain result table
-- (numbers, strings, booleans, tables of them).  fn is either
--   a Lua function: run in this state, one job at a time (per MPI rank), or
--   "module.function" or { file = path, name = "function" }: loaded by each
--   worker thread into a Lua state of its own, so jobs run in parallel.
-- res[i] is fn's result for list[i], in job order and bit-identical for any
-- number of threads or ranks; a job whose fn raised an error has
-- res[i] = { failed = true, error = message, job = list[i] }, is reported
-- on stderr with its description, and the other jobs still finish.
--
-- opts: checkpoint (a file rewritten after each finished job, locked while
-- the sweep runs and tagged with a hash of the job list and fn's name: a
-- rerun skips the jobs it holds), threads (worker threads per rank for a
-- module function; default all cores on one process, 1 per rank under
-- mpirun), progress (true/false: the progress line on stderr; default on
-- when stderr is a terminal), quiet (no progress, no failure reports).
--
-- Under mpirun every rank calls gait.jobs with the same list: rank 0 deals
-- the unfinished jobs out round-robin, runs its share too, collects every
-- result (and writes the checkpoint), and all ranks return the full list.
local core = require "gait.core"
local plain = require "gait.plain"
local files = require "gait.files"
local mpi = require "gait.mpi"
-- A job's function may live in a user's module, named at run time: that
-- require is the job's, not a dependency of this module on another.
local load_user_module = require

local format, concat = string.format, table.concat

local M = {}

local WHO = "gait.jobs"
local CHECKPOINT_FORMAT = "gait.jobs checkpoint"

local function fail(fmt, ...) error(WHO .. ": " .. format(fmt, ...), 0) end

-- A job as a short line for messages.
local function describe(text)
  if #text > 160 then return text:sub(1, 157) .. "..." end
  return text
end

-- The function "module.function" or { file, name } names, in this state.
local function resolve(spec)
  if type(spec) == "string" then
    local mod, name = spec:match("^(.+)%.([%a_][%w_]*)$")
    if not mod then fail("fn: expected \"module.function\", got '%s'", spec) end
    local ok, m = pcall(load_user_module, mod)
    if not ok then fail("fn '%s': cannot load module '%s': %s", spec, mod, tostring(m)) end
    if type(m) ~= "table" or type(m[name]) ~= "function" then
      fail("fn '%s': module '%s' has no function '%s'", spec, mod, name)
    end
    return m[name]
  end
  local chunk, err = loadfile(spec.file, "t")
  if not chunk then fail("fn.file: %s", tostring(err)) end
  local ok, m = pcall(chunk)
  if not ok then fail("fn.file %s: %s", spec.file, tostring(m)) end
  if type(m) ~= "table" or type(m[spec.name]) ~= "function" then
    fail("fn.file %s: returns no table with a function '%s'", spec.file, spec.name)
  end
  return m[spec.name]
end

-- job text -> ok, result text (or the error message).  SIGINT's
-- "interrupted!" stops the sweep instead of failing one job.
function M.runner(f)
  return function(job_text)
    local job = plain.decode(job_text, "job")
    local ok, r = pcall(f, job)
    if not ok then
      if r == "interrupted!" then error(r, 0) end
      return false, tostring(r)
    end
    if type(r) ~= "table" then
      return false, format("returned %s; a job's function must return a plain table", type(r))
    end
    local eok, text = pcall(plain.encode, r, "result")
    if not eok then return false, text end
    return true, text
  end
end

-- "gait.jobs.shell": a job that is a shell command, { command = "..." };
-- the result is { ok, exit = "exit" | "signal", code }.  A gait the
-- command starts stays out of this rank's MPI job (GAIT_MPI=off).
function M.shell(job)
  if type(job.command) ~= "string" then
    error(format("gait.jobs.shell: command: expected a shell command, got %s", type(job.command)), 0)
  end
  local ok, how, code = os.execute("export GAIT_MPI=off; " .. job.command)
  return { ok = ok == true, exit = how, code = code }
end

-- Called by src/lgait_jobs.c in each worker thread's own state.
function M.worker(spec_text)
  local spec = assert(plain.decode(spec_text, "job function"))
  return M.runner(resolve(spec.fn))
end

local function check_fn(fn)
  if type(fn) == "function" then return nil end
  if type(fn) == "string" then
    if not fn:match("^(.+)%.([%a_][%w_]*)$") then fail("fn: expected \"module.function\", got '%s'", fn) end
    return fn
  end
  if type(fn) == "table" then
    if type(fn.file) ~= "string" then fail("fn.file: expected a file name, got %s", type(fn.file)) end
    if type(fn.name) ~= "string" then fail("fn.name: expected a function name, got %s", type(fn.name)) end
    return { file = fn.file, name = fn.name }
  end
  fail("fn: expected a function, \"module.function\" or { file = ..., name = ... }, got %s", type(fn))
end

local OPTS = { checkpoint = "string", threads = "number", progress = "boolean", quiet = "boolean" }

local function check_opts(opts)
  if opts == nil then return {} end
  if type(opts) ~= "table" then fail("opts: expected a table, got %s", type(opts)) end
  for k, v in pairs(opts) do
    local want = OPTS[k]
    if not want then fail("opts.%s: unknown option (known: checkpoint, threads, progress, quiet)", tostring(k)) end
    if type(v) ~= want then fail("opts.%s: expected a %s, got %s", k, want, type(v)) end
  end
  if opts.threads and (math.type(opts.threads) ~= "integer" or opts.threads < 1) then
    fail("opts.threads: expected a whole number >= 1, got %s", tostring(opts.threads))
  end
  return opts
end

-- The checkpoint: { format, version, tag, n, done = { [i] = result } }.
local function read_checkpoint(path, tag, n)
  local text = files.read(path)
  if not text then return {} end
  local function bad(why) fail("checkpoint %s: not a gait.jobs checkpoint of this sweep: %s", path, why) end
  local c, err = plain.decode(text, path)
  if type(c) ~= "table" then bad(err or "not a table") end
  if c.format ~= CHECKPOINT_FORMAT or c.version ~= 1 then bad("no 'format = \"" .. CHECKPOINT_FORMAT .. "\", version = 1'") end
  if c.tag ~= tag then
    fail("checkpoint %s: written for another job list or function (tag %s, this sweep's %s); remove it or name another file",
         path, tostring(c.tag), tag)
  end
  if c.n ~= n or type(c.done) ~= "table" then bad(format("n: expected %d jobs and a done table", n)) end
  local done = {}
  for i, r in pairs(c.done) do
    if math.type(i) ~= "integer" or i < 1 or i > n or type(r) ~= "table" then
      bad("done[" .. tostring(i) .. "]: expected a job number 1.." .. n .. " and its result table")
    end
    done[i] = plain.encode(r)
  end
  return done
end

local function checkpoint_text(tag, n, done, count)
  local out = { format("-- gait.jobs checkpoint: %d of %d jobs finished\n", count, n),
                format("{format=%q,version=1,tag=%q,n=%d,done={\n", CHECKPOINT_FORMAT, tag, n) }
  for i = 1, n do
    if done[i] then out[#out + 1] = format("[%d]=%s,\n", i, done[i]) end
  end
  out[#out + 1] = "}}\n"
  return concat(out)
end

local function progress_line(count, total, started)
  local dt = core.wall_clock() - started
  local rate = count / math.max(dt, 1e-9)
  local left = (total - count) / math.max(rate, 1e-12)
  io.stderr:write(format("\r%s: %d/%d jobs done, %.3g jobs/s, about %.0f s left   ", WHO, count, total, rate, left))
  if count == total then io.stderr:write("\n") end
end

-- Runs the jobs idx[1..] here: on threads for a module function, in this
-- state for a Lua function; on_done(i, ok, text) for each as it finishes.
local function run_here(idx, texts, fn, fnspec, threads, on_done)
  if #idx == 0 then return true end
  if fnspec then
    local sub = {}
    for k, i in ipairs(idx) do sub[k] = texts[i] end
    local spec = plain.encode({ fn = fnspec })
    return core._jobs_threads(spec, sub, threads, function(k, ok, text) on_done(idx[k], ok, text) end)
  end
  local run = M.runner(fn)
  for _, i in ipairs(idx) do
    local seen = core._interrupts()
    local ok, text = run(texts[i])
    -- SIGINT during the job: its runs were cut short; not recorded.
    if core._interrupts() ~= seen then return false end
    on_done(i, ok, text)
  end
  return true
end

local function pack_result(i, ok, text) return string.pack("<i8B", i, ok and 1 or 0) .. text end
local function unpack_result(msg)
  local i, ok, pos = string.unpack("<i8B", msg)
  return i, ok == 1, msg:sub(pos)
end

function M.run(list, fn, opts)
  if type(list) ~= "table" then fail("list: expected an array of job tables, got %s", type(list)) end
  local fnspec = check_fn(fn)
  opts = check_opts(opts)
  local n = #list
  local texts = {}
  for i = 1, n do
    if type(list[i]) ~= "table" then fail("list[%d]: expected a job table, got %s", i, type(list[i])) end
    local ok, t = pcall(plain.encode, list[i], "list[" .. i .. "]")
    if not ok then fail("%s", t) end
    texts[i] = t
  end
  local tag = plain.hash(plain.encode({ jobs = texts, fn = fnspec or "a Lua function" }))
  local root = mpi.rank == 0
  local quiet = opts.quiet or not root
  local show_progress = not quiet and opts.progress ~= false and (opts.progress or core._isatty(2))
  local threads = opts.threads or (mpi.size > 1 and 1 or core._cores())

  -- Rank 0 alone reads and writes the checkpoint, and holds its lock.
  local results, count, lock = {}, 0, nil
  local path = opts.checkpoint
  if path and root then
    lock = core._jobs_lock(path .. ".lock")
    local ok, done = pcall(read_checkpoint, path, tag, n)
    if not ok then lock:unlock(); error(done, 0) end
    results = done
    for _ in pairs(results) do count = count + 1 end
  end
  local pending = {}
  for i = 1, n do if not results[i] then pending[#pending + 1] = i end end

  -- The unfinished jobs from rank 0; a rank with another job list stops.
  if mpi.size > 1 then
    local deal = mpi.bcast(root and plain.encode({ tag = tag, pending = pending }) or nil)
    local d = plain.decode(deal, "rank 0's job deal")
    if d.tag ~= tag then
      fail("rank %d's job list or function differs from rank 0's (tag %s, rank 0's %s)", mpi.rank, tag, d.tag)
    end
    pending = d.pending
  end
  local mine = {}
  for k, i in ipairs(pending) do
    if (k - 1) % mpi.size == mpi.rank then mine[#mine + 1] = i end
  end

  local started = core.wall_clock()
  local function record(i, ok, text)
    if not ok then
      local msg = text
      text = plain.encode({ failed = true, error = msg, job = plain.decode(texts[i], "job") })
      if not quiet then
        io.stderr:write(format("%s%s: job %d %s failed: %s\n", show_progress and "\n" or "", WHO, i, describe(texts[i]), msg))
      end
    end
    results[i] = text
    count = count + 1
    if path and root then files.write_atomic(path, checkpoint_text(tag, n, results, count), WHO) end
    if show_progress then progress_line(count, n, started) end
  end
  local function drain()
    while mpi.probe() do record(unpack_result(select(2, mpi.recv()))) end
  end

  -- A search inside a job is the rank's own, not shared among the ranks,
  -- and a job's files are written on its rank.
  mpi.solo(true)
  local ok, complete = pcall(run_here, mine, texts, fn, fnspec, threads, function(i, jok, text)
    if root then
      record(i, jok, text)
      if mpi.size > 1 then drain() end
    else
      mpi.send(0, pack_result(i, jok, text))
    end
  end)
  mpi.solo(false)
  if ok and complete and root and mpi.size > 1 then
    ok, complete = pcall(function()
      while count < n do record(unpack_result(select(2, mpi.recv()))) end
      return true
    end)
  end
  if lock then lock:unlock() end
  if not ok then error(complete, 0) end
  if not complete then
    fail("interrupted after %d of %d jobs%s", count, n, path and ("; " .. path .. " keeps them") or "")
  end

  local all
  if mpi.size > 1 then
    all = mpi.bcast(root and ("{" .. concat(results, ",", 1, n) .. "}") or nil)
  else
    all = "{" .. concat(results, ",", 1, n) .. "}"
  end
  local res = plain.decode(all, "results")
  return res
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.jobs", "res = gait.jobs(list, fn, opts)",
    "independent jobs (plain tables) on threads and MPI ranks; res[i] = fn(list[i]), in job order",
    "fn: a Lua function, \"module.function\" or { file = ..., name = ... } (one Lua state per thread); " ..
    "a job that raises gives { failed = true, error, job }; opts: checkpoint, threads, progress, quiet (doc/sweeps.md)")
  pcall(help.options, "gait.jobs", OPTS)
  pcall(help.register, "gait.mpi", "gait.mpi.rank, gait.mpi.size, gait.mpi.available",
    "this process's MPI rank (0 of 1 without mpirun); available: gait was built with Open MPI")
end

return M
