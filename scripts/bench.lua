-- scripts/bench.lua: gait's benchmark (`make bench`).
--
--   gait scripts/bench.lua [--reps N] [--only LIST] [--mujoco PATH | --no-mujoco REASON]
--
-- --only runs just the sections whose number is in LIST (e.g. "1,2"): the
-- dynamics figures take seconds, the search and cycle sections minutes.
--
-- Every timing is the median of N repetitions (default 7); each repetition
-- is one timed loop in C (gait._bench), so Lua's overhead is not measured.
-- The machine may be shared (other builds and tests running): medians, not
-- means, of the thread's CPU time (which leaves out time spent waiting for
-- a core), with the spread (min..max) and the wall-time median noted.
--
-- Sections run in order; a later issue appends its own with section(...).
-- Each section function returns rows {label, value, unit, note}, printed as
-- one table per section; numbers other sections may use go into `results`.

local gait = require "gait"
local B = gait._bench

local opts = { reps = 7, mujoco = nil, no_mujoco = nil, only = nil }
do
  local i = 1
  while arg and arg[i] do
    local a = arg[i]
    if a == "--reps" then opts.reps = assert(tonumber(arg[i + 1]), "--reps: expected a number"); i = i + 1
    elseif a == "--only" then
      opts.only = {}
      for n in assert(arg[i + 1], "--only: expected a list such as 1,2"):gmatch("[^,]+") do opts.only[n] = true end
      i = i + 1
    elseif a == "--mujoco" then opts.mujoco = arg[i + 1]; i = i + 1
    elseif a == "--no-mujoco" then opts.no_mujoco = arg[i + 1] or "not built"; i = i + 1
    else error("bench.lua: unknown argument '" .. a .. "'") end
    i = i + 1
  end
end

-- ---- helpers ------------------------------------------------------------

local function median(xs)
  local t = {}
  for i, x in ipairs(xs) do t[i] = x end
  table.sort(t)
  local n = #t
  if n % 2 == 1 then return t[(n + 1) // 2] end
  return 0.5 * (t[n // 2] + t[n // 2 + 1])
end

local function minmax(xs)
  local lo, hi = math.huge, -math.huge
  for _, x in ipairs(xs) do lo = math.min(lo, x); hi = math.max(hi, x) end
  return lo, hi
end

-- Runs f(r) for r = 1..reps; f returns wall seconds, CPU seconds and
-- anything else (kept from the last call).  Returns
-- { wall = median, cpu = median, walls = {...}, cpus = {...} } and the extra.
local function repeat_timed(n, f)
  local walls, cpus, extra = {}, {}, nil
  for r = 1, n do
    walls[r], cpus[r], extra = f(r)
  end
  return { wall = median(walls), cpu = median(cpus), walls = walls, cpus = cpus }, extra
end

local function fmt_si(x, digits)
  return string.format("%." .. (digits or 4) .. "g", x)
end

-- "lo..hi" of a list of seconds, scaled (e.g. to ns per step).
local function spread(times, scale)
  local lo, hi = minmax(times)
  return string.format("%s..%s", fmt_si(lo * scale, 4), fmt_si(hi * scale, 4))
end

-- A timing row: CPU median as the value, wall median and CPU spread noted.
local function time_row(label, T, scale, unit)
  return { label, fmt_si(T.cpu * scale), unit,
    string.format("CPU spread %s; wall median %s", spread(T.cpus, scale), fmt_si(T.wall * scale)) }
end

local sections = {}
local function section(title, fn) sections[#sections + 1] = { title = title, fn = fn } end

local function print_table(title, rows)
  local w1, w2, w3 = 1, 1, 1
  for _, r in ipairs(rows) do
    w1 = math.max(w1, #r[1]); w2 = math.max(w2, #r[2]); w3 = math.max(w3, #(r[3] or ""))
  end
  print(title)
  print(string.rep("-", #title))
  for _, r in ipairs(rows) do
    local line = string.format("  %-" .. w1 .. "s  %" .. w2 .. "s  %-" .. w3 .. "s", r[1], r[2], r[3] or "")
    if r[4] and r[4] ~= "" then line = line .. "  " .. r[4] end
    print((line:gsub("%s+$", "")))
  end
  print()
end

-- ---- models -------------------------------------------------------------

-- The 13-coordinate quadruped of the paper, the 676 kg horse.
local function horse()
  local m, L = gait.quadruped(gait.animal "horse_large")
  local s = m:state()
  local q, qd, Q = s.q, s.qd, L.q
  -- A state in motion: every coordinate away from rest, every rate nonzero.
  q[Q.y] = L.height + 0.05
  q[Q.pitch] = 0.05; q[Q.back] = 0.1; q[Q.neck] = -0.1
  q[Q.hind_left] = 0.3; q[Q.hind_right] = -0.2; q[Q.fore_left] = -0.25; q[Q.fore_right] = 0.35
  q[Q.hind_left_slide] = -0.02; q[Q.hind_right_slide] = 0.01
  q[Q.fore_left_slide] = -0.01; q[Q.fore_right_slide] = 0.02
  qd[Q.x] = 5; qd[Q.y] = 0.3; qd[Q.pitch] = 0.2; qd[Q.back] = 0.5; qd[Q.neck] = -0.4
  qd[Q.hind_left] = 2; qd[Q.hind_right] = -1.5; qd[Q.fore_left] = 1; qd[Q.fore_right] = -2
  qd[Q.hind_left_slide] = 0.1; qd[Q.hind_right_slide] = -0.1
  qd[Q.fore_left_slide] = 0.05; qd[Q.fore_right_slide] = -0.05
  return m, s, L
end

-- The planar chain of the MuJoCo comparison: n uniform rods of length l and
-- mass mr on pin joints, hanging from a fixed pivot at the origin.  Each rod
-- hangs along its local -y (angle 0: straight down); released horizontal
-- means the first angle at pi/2 (the chain along +x), the others 0, at rest.
local ROD = { n = 11, l = 0.1, m = 1.0 }
local function chain()
  local bodies = {}
  for i = 1, ROD.n do
    bodies[i] = {
      name = "rod" .. i,
      parent = i > 1 and ("rod" .. (i - 1)) or nil,
      joint = "pin",
      at = i > 1 and { 0, -ROD.l } or { 0, 0 },
      mass = ROD.m,
      inertia = ROD.m * ROD.l ^ 2 / 12,
      com = { 0, -ROD.l / 2 },
    }
  end
  local m = gait.model { gravity = 9.81, bodies = bodies }
  local s = m:state()
  s.q[1] = math.pi / 2
  return m, s
end

-- Tip of the last rod in the world at state s.
local function chain_tip(m, s)
  local p = m:poses(s)[ROD.n]
  local ang = p.angle
  -- local point {0, -l} rotated by the body's angle
  return p.x + ROD.l * math.sin(ang), p.y - ROD.l * math.cos(ang)
end

local DT = 4e-4
local reps = opts.reps

-- ---- 1. quadruped: forward dynamics, RK4 step, 10 s run ------------------

local results = {}   -- numbers later sections and the summary read

section("1. Quadruped (horse_large, 11 bodies, 13 coordinates), passive, in the air (ground off)", function()
  local m, s = horse()
  local nf = 200000
  local TF = repeat_timed(reps, function() return B.forward(m, s, nf, false) end)
  local nstep = math.floor(10 / DT + 0.5)
  local TS, r = repeat_timed(reps, function()
    local r = B.run(m, { state = s, duration = 10, dt = DT, ground = false })
    assert(r.status == "ok", "quadruped air run: " .. r.status)
    return r.seconds, r.cpu_seconds, r
  end)
  assert(r.steps == nstep, "quadruped air run: expected one step per 0.4 ms")
  local ns_step = TS.cpu / nstep * 1e9
  results.ns_eval, results.ns_step = TF.cpu / nf * 1e9, ns_step
  results.rtf_air = 10 / TS.wall
  local rows = {
    time_row("gait_forward", TF, 1e9 / nf, "ns/eval"),
    time_row("gait_step (RK4, dt = 0.4 ms)", TS, 1e9 / nstep, "ns/step"),
    { "evaluations per step", fmt_si(r.evaluations / r.steps), "", "the 4 RK4 stages" },
    { "10 s run", fmt_si(TS.wall * 1e3), "ms wall", string.format("%d steps; CPU %.4g ms", nstep, TS.cpu * 1e3) },
    { "real-time factor", fmt_si(10 / TS.wall), "x", string.format("simulated s per wall s (per CPU s: %.4g)", 10 / TS.cpu) },
  }
  -- The step on each CPU in turn: where the scheduler puts an unpinned
  -- thread decides the figure above when the CPUs differ in speed (on the
  -- README's machine by up to a third, and which one is the slower changes
  -- over hours), so each is timed pinned and named, next to a fixed kernel
  -- that is not gait's (gait._bench.probe: throughput-bound multiply-adds).
  -- When the step's ratio to the probe is the same on every CPU, a slower
  -- CPU is the host's doing (a busy sibling of its physical core), not the
  -- code's.
  local cpus, met, fastest = B.cpus(), 0, nil
  local NPROBE = 5e6
  local ratios = {}
  for _, k in ipairs(#cpus > 1 and cpus or {}) do
    if B.pin(k) then
      local TK = repeat_timed(reps, function()
        local rk = B.run(m, { state = s, duration = 10, dt = DT, ground = false })
        return rk.seconds, rk.cpu_seconds
      end)
      local TP = repeat_timed(reps, function() return B.probe(NPROBE) end)
      local ns = TK.cpu / nstep * 1e9
      if ns <= 1000 then met = met + 1 end
      fastest = math.min(fastest or ns, ns)
      ratios[#ratios + 1] = string.format("CPU %d: %.1f", k, ns / (TP.cpu / NPROBE * 1e9))
      rows[#rows + 1] = time_row(string.format("gait_step pinned to CPU %d", k), TK, 1e9 / nstep, "ns/step")
      rows[#rows + 1] = time_row(string.format("probe kernel on CPU %d", k), TP, 1e9 / NPROBE, "ns/round")
    end
  end
  B.pin(nil)
  if fastest then
    results.ns_step_fastest = fastest
    rows[#rows + 1] = { "step / probe round", "", "", table.concat(ratios, ", ") ..
      ": equal ratios mean the CPUs differ, not the code" }
    rows[#rows + 1] = { "target: step <= 1 us (2500x)", met > 0 and "met" or "NOT met", "",
      string.format("on %d of %d CPUs; %.2fx the budget on the fastest (CPU time)", met, #cpus, fastest / 1000) }
  else
    rows[#rows + 1] = { "target: step <= 1 us (2500x)", ns_step <= 1000 and "met" or "NOT met", "",
      string.format("%.2fx the budget (CPU time)", ns_step / 1000) }
  end
  return rows
end)

section("1b. Quadruped, passive, dropped on the ground (contacts and located events)", function()
  local m, s = horse()
  local nstep = math.floor(10 / DT + 0.5)
  local TS, r = repeat_timed(reps, function()
    local r = B.run(m, { state = s, duration = 10, dt = DT })
    return r.seconds, r.cpu_seconds, r
  end)
  results.ground_run = r
  results.rtf_ground = 10 / TS.wall
  return {
    time_row("time per 0.4 ms simulated", TS, 1e9 / nstep, "ns"),
    { "steps taken", string.format("%d", r.steps), "", string.format("%d more than 10 s / 0.4 ms: steps cut at events", r.steps - nstep) },
    { "evaluations per step", fmt_si(r.evaluations / r.steps), "", string.format("%d contact events", r.events) },
    { "10 s run", fmt_si(TS.wall * 1e3), "ms wall", string.format("status %s, %d feet down at the end; CPU %.4g ms", r.status, r.contacts, TS.cpu * 1e3) },
    { "real-time factor", fmt_si(10 / TS.wall), "x", string.format("per CPU s: %.4g", 10 / TS.cpu) },
  }
end)

-- ---- 2. the chain against MuJoCo -----------------------------------------

local function read_peer(path, n)
  local p = io.popen(string.format("%q %d 2>&1", path, n))
  local out = p:read("a")
  local ok = p:close()
  local t = {}
  for k, v in out:gmatch("([%w_]+) = ([^\n]*)") do t[k] = tonumber(v) or v end
  if not ok or not t.steps_per_second then return nil, out end
  return t
end

section("2. Chain of 11 rods (0.1 m, 1 kg), released horizontal, 10 s, RK4 at 0.4 ms, vs MuJoCo", function()
  local m, s = chain()
  local nstep = math.floor(10 / DT + 0.5)
  local at1 = B.run(m, { state = s, duration = 1, dt = DT })
  local gx, gy = chain_tip(m, at1.state)
  -- gait and the peer take turns, so both see the same load on a shared
  -- machine; the ratio is the median of the per-turn ratios of CPU times.
  local gw, gc, pw, pc, ratios, peer, err = {}, {}, {}, {}, {}, nil, nil
  for r = 1, reps do
    local g = B.run(m, { state = s, duration = 10, dt = DT })
    assert(g.status == "ok" and g.steps == nstep, "chain run: " .. g.status)
    gw[r], gc[r] = g.seconds, g.cpu_seconds
    if opts.mujoco then
      peer, err = read_peer(opts.mujoco, 1)
      if not peer then break end
      pw[r], pc[r] = peer.median_s, peer.median_cpu_s
      ratios[r] = pc[r] / gc[r]   -- equal step counts: time ratio = speed ratio
    end
  end
  local G = { wall = median(gw), cpu = median(gc), walls = gw, cpus = gc }
  local g_sps = nstep / G.cpu
  local rows = {
    { "gait steps per second", fmt_si(g_sps), "steps/s", string.format("%.4g ns/step", G.cpu / nstep * 1e9) },
    time_row("gait step", G, 1e9 / nstep, "ns"),
    { "gait tip at t = 1 s (x, y)", string.format("%.12f, %.12f", gx, gy), "m", "" },
  }
  results.chain_sps = g_sps
  if opts.mujoco and not peer then
    rows[#rows + 1] = { "MuJoCo peer", "failed", "", ((err or ""):gsub("\n", " ")) }
  elseif opts.mujoco then
    local P = { wall = median(pw), cpu = median(pc), walls = pw, cpus = pc }
    local p_sps = peer.steps / P.cpu
    local dx, dz = gx - peer.tip_x, gy - peer.tip_z
    local ratio = median(ratios)
    results.mujoco_sps, results.ratio = p_sps, ratio
    rows[#rows + 1] = { "MuJoCo " .. tostring(peer.version) .. " steps per second", fmt_si(p_sps), "steps/s",
      string.format("%.4g ns/step; mj_step, integrator RK4", P.cpu / peer.steps * 1e9) }
    rows[#rows + 1] = time_row("MuJoCo step", P, 1e9 / peer.steps, "ns")
    rows[#rows + 1] = { "MuJoCo tip at t = 1 s (x, z)", string.format("%.12f, %.12f", peer.tip_x, peer.tip_z), "m", "" }
    rows[#rows + 1] = { "tip distance gait - MuJoCo", fmt_si(math.sqrt(dx * dx + dz * dz), 3), "m", "" }
    rows[#rows + 1] = { "speed ratio gait / MuJoCo", fmt_si(ratio, 3), "x", "median of " .. #ratios .. " alternating turns, CPU time" }
    rows[#rows + 1] = { "target: gait >= 10x MuJoCo", ratio >= 10 and "met" or "NOT met", "", "" }
  else
    rows[#rows + 1] = { "MuJoCo peer", "skipped", "", opts.no_mujoco or
      "MuJoCo not found (Debian package libmujoco-dev; make bench builds build/mujoco_chain when it is installed)" }
  end
  return rows
end)

-- ---- 3. determinism --------------------------------------------------------

section("3. Determinism: FNV-1a of the final state of the 10 s passive quadruped run on the ground", function()
  local m, s = horse()
  local m2, s2 = horse()   -- a second model and data built from scratch
  local a = B.run(m, { state = s, duration = 10, dt = DT })
  local b = B.run(m2, { state = s2, duration = 10, dt = DT })
  local same = a.hash == b.hash
  local prev = results.ground_run and results.ground_run.hash
  if prev then same = same and prev == a.hash end
  results.hash, results.deterministic = a.hash, same
  return {
    { "hash (t, q, qd, contacts)", a.hash, "", string.format("t = %.6g s, %d steps, %d events", a.t, a.steps, a.events) },
    { "runs agree", same and "yes" or "NO", "", prev and "3 runs: section 1b's and two more" or "2 runs" },
  }
end)

-- ---- 4. the search ----------------------------------------------------------

-- Evaluations per second of 20-stride (plus 10 settling) trots of the small
-- horse, through gait.search itself, on 1 and on 2 threads; wall time, as a
-- user waits for it.  One generation of a population of 24 each (a real
-- search's: with fewer, uneven evaluation times leave a thread idle).
section("4. Search: 30-stride horse_small trots per second, 1 and 2 threads", function()
  local a = gait.animal "horse_small"
  local params = { gain = { 0.9 * a.trot.gain, 1.1 * a.trot.gain } }
  local function rate(threads)
    local T = repeat_timed(math.max(1, reps // 2), function()
      local t0 = B.now()
      local s = gait.search(a, "trot", { params = params, population = 24, generations = 1, seed = 1,
                                         threads = threads, quiet = true })
      return B.now() - t0, B.now() - t0, s
    end)
    return 24 / T.wall, T
  end
  local r1 = rate(1)
  local r2 = rate(2)
  local t0 = B.now()
  local s = gait.search(a, "trot", { params = params, population = 16, generations = 3, seed = 1, threads = 2, quiet = true })
  local wall = B.now() - t0
  results.search_rate1, results.search_rate2 = r1, r2
  return {
    { "evaluations per second, 1 thread", fmt_si(r1, 3), "eval/s", "wall; each a 30-stride run, about 22 s simulated" },
    { "evaluations per second, 2 threads", fmt_si(r2, 3), "eval/s", "" },
    { "scaling 2 / 1 threads", fmt_si(r2 / r1, 3), "x", "target >= 1.9" },
    { "one search, 16 x 3 generations", fmt_si(wall, 3), "s", string.format("%d evaluations, best cost %.4g", s.evaluations, s.cost) },
    { "12 gaits x 20 x 12 evaluations at this rate", fmt_si(12 * 240 / r2 / 60, 3), "min", "target <= 10 min" },
  }
end)

-- ---- 5. limit cycles (issue 7: tests/cycle.lua, src/analysis/shooting.c, snapshot.c, return_map.c) ---------------
--
-- Finding and certifying one cycle of the 134 kg horse trot: settle 10
-- strides, Newton on the stride return map (Broyden between Jacobians),
-- then the central-difference Jacobian at the fixed point and its
-- eigenvalues; wall time, as a user waits for it.  Target under 2 s on 2
-- threads.
section("5. Limit cycle: find and certify the horse_small trot (gait.cycle)", function()
  local a = gait.animal "horse_small"
  local function timed(threads)
    return repeat_timed(math.max(1, math.min(reps, 3)), function()
      local t0 = B.now()
      local c = gait.cycle(a, "trot", { threads = threads })
      local w = B.now() - t0
      return w, w, c
    end)
  end
  local T1 = timed(1)
  local T2, c = timed(2)
  local per_map = c.evaluations > 0 and T1.wall / c.evaluations or 0
  return {
    { "find and certify, 2 threads", fmt_si(T2.wall, 3), "s",
      string.format("target < 2 s; %s, residual %.2g, max |multiplier| %.4g", c.found and "found" or "NOT found",
        c.residual or 0, c.max_multiplier or 0 / 0) },
    { "find and certify, 1 thread", fmt_si(T1.wall, 3), "s", string.format("scaling %.3g x", T1.wall / T2.wall) },
    { "return maps evaluated", tostring(c.evaluations), "", string.format("%d iterations, %d Jacobians of %d columns",
      c.iterations, c.jacobians, c.n) },
    { "one stride map (1 thread, settling included)", fmt_si(per_map * 1e3, 3), "ms", string.format("period %.4g s, dt %g ms", c.period, c.dt * 1e3) },
  }
end)

-- ---- 6. sweeps (issue 26: gait.jobs, bench/sweep.lua) ----------------------

-- bench/sweep.lua's 12 jobs, each a 30-stride horse_small trot, run as a
-- child: on 1 rank with 1 thread, on 1 rank with 2 worker threads (a module
-- function), and under mpirun on 2 ranks of 1 thread (a Lua function, one
-- job at a time per rank).  The sweep's own wall time on rank 0 (mpirun's
-- start-up is left out), median of the repetitions; the results' hash must
-- agree across the three.
section("6. Sweep: 12 30-stride horse_small trots through gait.jobs (1 and 2 ranks, 2 threads) and gait.runs", function()
  local exe = GAIT_EXECUTABLE or "./gait"
  local dir = (arg and arg[0] or "scripts/bench.lua"):match("^(.*)/scripts/[^/]*$") or "."
  local sweep = dir .. "/bench/sweep.lua"
  local q = function(s) return "'" .. s:gsub("'", "'\\''") .. "'" end
  local mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none"
  local has_mpi = gait.mpi.available and os.execute("command -v mpirun >/dev/null 2>&1")
  local function timed(prefix, how, threads)
    local hash
    local T = repeat_timed(math.max(1, reps // 2), function()
      local p = io.popen(string.format("%s%s %s %s %d 2>&1", prefix, q(exe), q(sweep), how, threads))
      local out = p:read("a")
      p:close()
      local wall, h = out:match("sweep ([%d.]+) (%x+)")
      if not wall then error("bench: sweep failed: " .. out, 0) end
      hash = hash or h
      if h ~= hash then hash = "differ" end
      return tonumber(wall), tonumber(wall)
    end)
    return T, hash
  end
  local one, h1 = timed("", "lua", 1)
  local threads2, h2 = timed("", "module", 2)
  local batched1, h4 = timed("", "runs", 1)
  local batched2, h5 = timed("", "runs", 2)
  local rows = {
    { "1 rank, 1 thread", fmt_si(one.wall, 3), "s", "wall, spread " .. spread(one.walls, 1) },
    { "1 rank, 2 threads", fmt_si(threads2.wall, 3), "s",
      string.format("speed-up %.3g x; spread %s", one.wall / threads2.wall, spread(threads2.walls, 1)) },
    { "gait.runs, 1 thread (a batch's lanes)", fmt_si(batched1.wall, 3), "s",
      string.format("speed-up %.3g x; spread %s", one.wall / batched1.wall, spread(batched1.walls, 1)) },
    { "gait.runs, 2 threads", fmt_si(batched2.wall, 3), "s",
      string.format("speed-up %.3g x; spread %s", one.wall / batched2.wall, spread(batched2.walls, 1)) },
  }
  local same = h1 == h2 and h1 == h4 and h1 == h5
  if has_mpi then
    local ranks2, h3 = timed(mpirun .. " -n 2 ", "lua", 1)
    same = same and h1 == h3
    rows[#rows + 1] = { "2 ranks, 1 thread each", fmt_si(ranks2.wall, 3), "s",
      string.format("speed-up %.3g x (target >= 1.8); spread %s", one.wall / ranks2.wall, spread(ranks2.walls, 1)) }
  else
    rows[#rows + 1] = { "2 ranks", "-", "", "skipped: gait built without MPI or mpirun missing" }
  end
  rows[#rows + 1] = { "results identical", same and "yes" or "NO", "", "hash of the 12 results, every run" }
  if not same then results.deterministic = false end
  return rows
end)

-- ---- 7. controllers written in Lua (issue 28: doc/controllers.md) ---------

-- One 30-stride horse_small trot (10 settling) under the built-in trot, the
-- same trot written in Lua (scripts/controllers/trot.lua: Lua called at
-- events only) and that trot with a step callback (Lua called before every
-- step, setting one torque of 0).  The first two runs are the same run bit
-- for bit; the factors are the Lua controllers' cost.  Through gait.run, so
-- the CPU time includes its few Lua calls.
section("7. Controllers in Lua: 30-stride horse_small trot, built-in vs Lua (event-only, per-step)", function()
  local dir = (arg and arg[0] or "scripts/bench.lua"):match("^(.*)/scripts/[^/]*$") or "."
  local trot_path = dir .. "/scripts/controllers/trot.lua"
  local spec = dofile(trot_path)
  local stepping = {}
  for k, v in pairs(spec) do stepping[k] = v end
  stepping.name = "trot_lua_step"
  stepping.step = function() return { back = 0 } end
  gait.controller(stepping)
  local a = gait.animal "horse_small"
  local function timed(controller)
    a.trot.controller = controller
    return repeat_timed(reps, function()
      local t0, c0 = B.now(), B.cpu()
      local r = gait.run(a, "trot", { strides = 20, settle = 10 })
      return B.now() - t0, B.cpu() - c0, r
    end)
  end
  local TC, rc = timed(nil)
  local TE, re = timed(trot_path)
  local TS, rs = timed("trot_lua_step")
  local same = rc.status == "ok" and re.status == "ok" and rs.status == "ok" and rc.speed == re.speed
  return {
    { "built-in trot", fmt_si(TC.cpu * 1e3, 3), "ms", string.format("%d steps; wall %s ms", rc.steps, fmt_si(TC.wall * 1e3, 3)) },
    { "Lua trot, event-only", fmt_si(TE.cpu * 1e3, 3), "ms",
      string.format("factor %.3g x (target <= 1.2); the same run: %s", TE.cpu / TC.cpu, same and "yes" or "NO") },
    { "Lua trot with a step callback", fmt_si(TS.cpu * 1e3, 3), "ms",
      string.format("factor %.3g x; %.3g us per step callback", TS.cpu / TC.cpu, (TS.cpu - TE.cpu) / rs.steps * 1e6) },
  }
end)

-- ---- 8. the batch (issue 27: doc/performance.md) --------------------------

-- The passive 10 s quadruped run of section 1 (in the air) as 16 lanes of
-- one gait_batch, against the scalar step, repetitions of the two
-- interleaved on one CPU, so the ratio is of one run and one core.  Each
-- lane's result is the scalar run's bit for bit (tests/batch.lua); the
-- check here is the lanes' hashes against the scalar run's.  Then the
-- same on the ground (section 1b's dropped run: its events go to the
-- scalar located step, lane by lane), and every width the CPU runs.
section("8. Batched step: the quadruped's lanes in vectors (gait_batch), one thread", function()
  local m, s = horse()
  local widths = B.widths()
  local NL = 16
  local states, air = {}, {}
  for k = 1, NL do states[k] = s; air[k] = false end
  local cpus = B.cpus()
  local pinned = #cpus > 1 and B.pin(cpus[1])
  local nstep = math.floor(10 / DT + 0.5)
  local function pair(width, ground)
    local sc, bc, rs, rb = {}, {}, nil, nil
    for r = 1, reps do
      rs = B.run(m, { state = s, duration = 10, dt = DT, ground = ground })
      rb = B.batch(m, { states = states, grounds = ground == false and air or nil, duration = 10, dt = DT, width = width })
      sc[r], bc[r] = rs.cpu_seconds / rs.steps, rb.cpu_seconds / (NL * rs.steps)
    end
    local same = true
    for k = 1, NL do same = same and rb.hashes[k] == rs.hash and rb.steps[k] == rs.steps end
    return median(sc), median(bc), rb, same, rs
  end
  local rows, all_same = {}, true
  local s1, b1, rb, same = pair(0, false)
  all_same = all_same and same
  local sps, speedup = 1 / b1, s1 / b1
  rows[#rows + 1] = { "scalar step, in the air", fmt_si(s1 * 1e9), "ns/step", string.format("%d steps per 10 s run", nstep) }
  rows[#rows + 1] = { "batched step, in the air", fmt_si(b1 * 1e9), "ns/lane step",
    string.format("%s, %d lanes; %.4g M steps/s; lanes = scalar run: %s", rb.isa, NL, sps / 1e6, same and "yes" or "NO") }
  for _, w in ipairs(widths) do
    if w > 1 and w ~= rb.width then
      local sw, bw, rw, samew = pair(w, false)
      all_same = all_same and samew
      rows[#rows + 1] = { string.format("  width %d", w), fmt_si(bw * 1e9), "ns/lane step",
        string.format("%s: %.3gx the scalar step; lanes = scalar run: %s", rw.isa, sw / bw, samew and "yes" or "NO") }
    end
  end
  local sg, bg, rg, sameg, rsg = pair(0, nil)
  all_same = all_same and sameg
  rows[#rows + 1] = { "on the ground (dropped, events)", fmt_si(bg * 1e9), "ns/lane step",
    string.format("%.3gx the scalar step (%s ns); %d of %d lane steps scalar (events); lanes = scalar run: %s",
      sg / bg, fmt_si(sg * 1e9), rg.scalar, rg.scalar + rg.batched, sameg and "yes" or "NO") }
  -- The 11-rod chain of section 2 (no feet, no events) in lanes too.
  local mc, sc = chain()
  local cstates = {}
  for k = 1, NL do cstates[k] = sc end
  local cs, cb = {}, {}
  local rcs, rcb
  for r = 1, reps do
    rcs = B.run(mc, { state = sc, duration = 10, dt = DT, ground = false })
    rcb = B.batch(mc, { states = cstates, duration = 10, dt = DT })
    cs[r], cb[r] = rcs.cpu_seconds / rcs.steps, rcb.cpu_seconds / (NL * rcs.steps)
  end
  local csame = true
  for k = 1, NL do csame = csame and rcb.hashes[k] == rcs.hash end
  all_same = all_same and csame
  local cs1, cb1 = median(cs), median(cb)
  local vs = results.mujoco_sps and string.format("; %.3gx MuJoCo's RK4 (section 2)", 1 / cb1 / results.mujoco_sps) or ""
  rows[#rows + 1] = { "chain of 11 rods, batched", fmt_si(cb1 * 1e9), "ns/lane step",
    string.format("%.3gx its scalar step (%s ns)%s; lanes = scalar run: %s", cs1 / cb1, fmt_si(cs1 * 1e9), vs, csame and "yes" or "NO") }
  rows[#rows + 1] = { "target: 3.5x the scalar step in the air", speedup >= 3.5 and "met" or "NOT met", "",
    string.format("%.3gx; %s", speedup, pinned and ("pinned to CPU " .. cpus[1]) or "not pinned") }
  B.pin(nil)
  if not all_same then results.deterministic = false end
  results.lines = {
    string.format("batched quadruped RK4 steps/s per core  %.0f", sps),
    string.format("batched speed-up over the scalar step  %.2fx", speedup),
  }
  return rows
end)

-- gait.search's evaluations per second on one thread, its candidates in
-- the lanes of a batch (the default) and one by one (batch = false),
-- repetitions of the two interleaved on one CPU: section 4's 30-stride
-- trots of the small horse, one generation of 24.  The rate is the
-- evaluations over their CPU time (s.cpu_time, the scoring's own); the
-- whole call's CPU time, which adds the rerun of the best (one scalar run,
-- a twentieth of a twenty-generation search's), is noted.  The two must
-- find the same best candidate and cost (tests/batch.lua checks it too).
-- Each side is rated by its fastest repetition: on this shared machine
-- the same search's CPU time ranged 1.60-3.00 s within one run, the
-- neighbours' load adding to it, never taking from it, so the least is
-- the code's own time; the medians' ratio is printed beside it.
section("9. Batched search: 30-stride horse_small trots per second, one thread, with and without the batch", function()
  local a = gait.animal "horse_small"
  local params = { gain = { 0.9 * a.trot.gain, 1.1 * a.trot.gain }, hip_target = { 0.9 * a.trot.hip_target, 1.1 * a.trot.hip_target } }
  local cpus = B.cpus()
  local pinned = #cpus > 1 and B.pin(cpus[1])
  local P = 24
  local function one(batch)
    local c0 = B.cpu()
    local s = gait.search(a, "trot", { params = params, population = P, generations = 1, seed = 1, threads = 1,
                                       quiet = true, batch = batch })
    return s.cpu_time, B.cpu() - c0, s
  end
  local ts, tb, ws, wb, ss, sb = {}, {}, {}, {}, nil, nil
  for r = 1, reps do
    ts[r], ws[r], ss = one(false)
    tb[r], wb[r], sb = one(true)
  end
  B.pin(nil)
  local same = ss.cost == sb.cost
  for k, v in pairs(ss.params) do same = same and sb.params[k] == v end
  if not same then results.deterministic = false end
  local rs, rb = P / math.min(table.unpack(ts)), P / math.min(table.unpack(tb))
  results.lines = {
    string.format("batched search evaluations/s on one thread  %.3g", rb),
    string.format("batched search speed-up over one by one  %.2fx", rb / rs),
  }
  return {
    { "one by one (batch = false)", fmt_si(rs, 3), "eval/s",
      string.format("CPU time %s s; with the best's rerun %s s", spread(ts, 1), spread(ws, 1)) },
    { "in a batch's lanes", fmt_si(rb, 3), "eval/s",
      string.format("%d lanes; CPU time %s s; with the best's rerun %s s", B.widths()[1], spread(tb, 1), spread(wb, 1)) },
    { "  whole calls, rerun included", string.format("%.2f", math.min(table.unpack(ws)) / math.min(table.unpack(wb))), "x", "" },
    { "  medians' ratio", string.format("%.2f", median(ts) / median(tb)), "x", "the scoring's CPU time, every repetition's median" },
    { "same best candidate and cost", same and "yes" or "NO", "", string.format("cost %.6g", sb.cost) },
    { "target: 2.5x one by one", rb / rs >= 2.5 and "met" or "NOT met", "",
      string.format("%.3gx; %s", rb / rs, pinned and ("pinned to CPU " .. cpus[1]) or "not pinned") },
  }
end)

-- ---- report ---------------------------------------------------------------

print(string.format("gait %s benchmark: medians of %d repetitions, one thread.", gait.version, reps))
print("Times are CPU time of the benchmark thread (wall time noted): the machine may be shared.")
print()
for _, sec in ipairs(sections) do
  if not opts.only or opts.only[sec.title:match("^(%w+)%.")] then
    local rows = sec.fn()
    print_table(sec.title, rows)
    -- figures to compare from run to run, each on a line of its own
    for _, line in ipairs(results.lines or {}) do print(line) end
    if results.lines then print() end
    results.lines = nil
    io.stdout:flush()
  end
end
if results.deterministic == false then os.exit(1) end
