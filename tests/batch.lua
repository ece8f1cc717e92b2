-- tests/batch.lua: the batched step (gait_batch, src/engine/batch.c) steps
-- every lane exactly as the scalar step steps it alone: the same bits of
-- t, q, qd, contacts and counters, for every lane width the processor
-- runs, with and without the ground, with events in some lanes and not
-- others in the same step.
local T = require "gait.test"
local gait = require "gait"
local B = gait._bench

-- The bench's dropped horse (scripts/bench.lua), its height and hind leg
-- moved by k steps, so lanes touch down at different instants.
local function dropped(m, L, k)
  local s = m:state()
  local q, qd, Q = s.q, s.qd, L.q
  q[Q.y] = L.height + 0.05 + 0.013 * k
  q[Q.pitch] = 0.05 - 0.01 * k; q[Q.back] = 0.1; q[Q.neck] = -0.1
  q[Q.hind_left] = 0.3 + 0.02 * k; q[Q.hind_right] = -0.2; q[Q.fore_left] = -0.25; q[Q.fore_right] = 0.35
  q[Q.hind_left_slide] = -0.02; q[Q.hind_right_slide] = 0.01
  q[Q.fore_left_slide] = -0.01; q[Q.fore_right_slide] = 0.02
  qd[Q.x] = 5; qd[Q.y] = 0.3 - 0.05 * k; qd[Q.pitch] = 0.2; qd[Q.back] = 0.5; qd[Q.neck] = -0.4
  qd[Q.hind_left] = 2; qd[Q.hind_right] = -1.5; qd[Q.fore_left] = 1; qd[Q.fore_right] = -2
  qd[Q.hind_left_slide] = 0.1; qd[Q.hind_right_slide] = -0.1
  qd[Q.fore_left_slide] = 0.05; qd[Q.fore_right_slide] = -0.05
  return s
end

local m, L = gait.quadruped(gait.animal "horse_large")
local widths = B.widths()

-- At a width above 1 most lane steps go through the vectors, and some
-- steps have events in some lanes and not others.
local function mostly_batched(r, w)
  if w == 1 then return end
  T.less(0.9 * (r.batched + r.scalar), r.batched, "width " .. w .. ": most lane steps batched")
  T.less(0, r.mixed, "width " .. w .. ": steps with events in some lanes and not others")
end

T.test("the processor runs the scalar step and at least one batch width", function()
  T.equal(widths[#widths], 1, "1 (scalar) is always a width: " .. table.concat(widths, " "))
  for i = 2, #widths do T.less(widths[i], widths[i - 1], "widest first") end
  T.errors(function() B.batch(m, { states = { m:state() }, duration = 0.01, width = 3 }) end,
    "width 3: this processor and build run widths", "an unknown width is refused, with the ones there are")
end)

-- n lanes, every third one with the ground off (it never has an event).
local N = 11   -- not a multiple of any width: a group runs short
local states, grounds = {}, {}
for k = 1, N do
  states[k] = dropped(m, L, k - 1)
  grounds[k] = k % 3 ~= 0
end

T.test("each lane's 10 s of a dropped quadruped equals the scalar run's, bit for bit", function()
  local ref = {}
  for k = 1, N do
    local o = { state = states[k], duration = 10 }
    if not grounds[k] then o.ground = false end
    ref[k] = B.run(m, o)
    T.equal(ref[k].status, "ok")
  end
  for _, w in ipairs(widths) do
    local r = B.batch(m, { states = states, grounds = grounds, duration = 10, width = w })
    T.equal(r.width, w)
    for k = 1, N do
      local what = string.format("width %d (%s), lane %d", w, r.isa, k)
      T.equal(r.status[k], "ok", what)
      T.equal(r.hashes[k], ref[k].hash, what .. ": t, q, qd, contacts")
      T.equal(r.steps[k], ref[k].steps, what .. ": steps")
      T.equal(r.events[k], ref[k].events, what .. ": events")
      T.equal(r.evaluations[k], ref[k].evaluations, what .. ": evaluations")
    end
    mostly_batched(r, w)
    -- the lanes kept level (batch_plan.c): not ceil(N / w) groups each a
    -- run's length, the last one short, but the lane steps over w
    local total = 0
    for k = 1, N do total = total + r.steps[k] end
    if w > 1 then
      T.less(r.groups, total / w + 1024, string.format("width %d: %d group steps for %d lane steps", w, r.groups, total))
    end
  end
  local events = 0
  for k = 1, N do events = events + ref[k].events end
  T.less(N, events, "the lanes on the ground have contact events")
end)

-- Ten of the dropped starts on five grounds: the Hunt-Crossley law with
-- friction and without, friction low enough to slide, a soft ground with
-- its own horizontal spring, and the model's (true).
local function mixed_grounds()
  local g0 = gait.animal("horse_large").ground
  local kinds = {
    { model = "hunt-crossley", stiffness = g0.stiffness, dissipation = 0.8, friction = 0.7 },
    { stiffness = g0.stiffness, damping = g0.damping, friction = 0.15 },
    { stiffness = 0.6 * g0.stiffness, damping = 1.3 * g0.damping, stiffness_x = 0.3 * g0.stiffness },
    { model = "hunt-crossley", stiffness = 1.5 * g0.stiffness, dissipation = 0.3 },
    true,
  }
  local st, gr = {}, {}
  for k = 1, 10 do
    st[k] = states[k]
    gr[k] = kinds[(k - 1) % #kinds + 1]
  end
  return st, gr
end

-- The ground's force over lanes (batch_lanes.h, where the build rounds
-- ground.c's products on their own): lanes on the Hunt-Crossley law, on
-- friction low enough to slide, and on the plain ground, in one batch.
T.test("lanes on different grounds (Hunt-Crossley, sliding friction, none) equal their scalar runs", function()
  local st, gr = mixed_grounds()
  local ref = {}
  for k = 1, #st do
    local o = { state = st[k], duration = 3 }
    if gr[k] ~= true then o.ground = gr[k] end
    ref[k] = B.run(m, o)
  end
  for _, w in ipairs(widths) do
    local r = B.batch(m, { states = st, grounds = gr, duration = 3, width = w })
    for k = 1, #st do
      local what = string.format("width %d, lane %d", w, k)
      T.equal(r.status[k], ref[k].status, what)
      T.equal(r.hashes[k], ref[k].hash, what .. ": t, q, qd, contacts")
      T.equal(r.events[k], ref[k].events, what .. ": events")
    end
    mostly_batched(r, w)
  end
end)

-- The feet's forces a batched step leaves in the contacts (over lanes where
-- the ground has no Coulomb bound, per lane by ground.c where it has) are
-- what gait__ground_forces gives at the state reached, on every ground
-- above, after every step; the state's hash does not see them.
T.test("after every batched step each lane's contact forces are ground.c's at its state", function()
  local st, gr = mixed_grounds()
  for _, w in ipairs(widths) do
    local r = B.batch(m, { states = st, grounds = gr, steps = 4000, width = w, check_forces = true })
    T.equal(r.forces_checked, 4000 * 10 * 4, "every lane's four feet after every step")
    T.equal(r.forces_differ, 0, string.format("width %d: forces that differ from ground.c's", w))
  end
end)

T.test("the trajectories, hashed every 0.1 s, do not depend on the width", function()
  local r1 = B.batch(m, { states = states, grounds = grounds, duration = 3, checkpoints = 30, width = 1 })
  for _, w in ipairs(widths) do
    local r = B.batch(m, { states = states, grounds = grounds, duration = 3, checkpoints = 30, width = w })
    for k = 1, N do T.equal(r.trajectories[k], r1.trajectories[k], string.format("width %d, lane %d", w, k)) end
  end
end)

T.test("in the air every lane step is batched, and lanes may share one state", function()
  local same = {}
  for k = 1, 8 do same[k] = states[1] end
  for _, w in ipairs(widths) do
    if w > 1 then
      local r = B.batch(m, { states = same, grounds = { false, false, false, false, false, false, false, false },
        duration = 0.5, width = w })
      T.equal(r.scalar, 0, "width " .. w .. ": no lane went scalar")
      for k = 2, 8 do T.equal(r.hashes[k], r.hashes[1], "width " .. w .. ": lane " .. k) end
    end
  end
end)

T.test("gait_batch_step, one step at a time, is gait_step on each lane", function()
  local ref = {}
  for k = 1, N do
    local o = { state = states[k], steps = 3000 }
    if not grounds[k] then o.ground = false end
    ref[k] = B.run(m, o)
  end
  local events = 0
  for k = 1, N do events = events + ref[k].events end
  T.less(N, events, "touchdowns and lift-offs within the 3000 steps")
  for _, w in ipairs(widths) do
    local r = B.batch(m, { states = states, grounds = grounds, steps = 3000, width = w })
    for k = 1, N do
      local what = string.format("width %d, lane %d", w, k)
      T.equal(r.hashes[k], ref[k].hash, what)
      T.equal(r.steps[k], 3000, what .. ": steps")
      T.equal(r.events[k], ref[k].events, what .. ": events")
    end
  end
end)

-- The goat's stored trot under its controller (gait_run), from starts of
-- different speeds and heights, so that the lanes' touchdowns, lift-offs
-- and controller events fall in different steps: each run on the batch
-- (gait_run_batch: the controller's force per lane at each stage, its
-- guards per lane at the step's ends) equals gait_run alone, bit for bit:
-- the final state and every stride's record.
local goat = gait.animal "goat"
local gm = gait.quadruped(goat, { gait = "trot" })
local P = goat.trot
local starts = {}
for k = 1, 11 do
  starts[k] = { speed = P.start.speed * (1 + 0.004 * k), height = P.start.height * (1 + 0.006 * k), vy = P.start.vy }
end

T.test("controlled runs on a batch equal gait_run alone, bit for bit, at every width", function()
  local ref = B.runs(gm, "trot", P, { starts = starts, strides = 5, dt = goat.dt, batch = false })
  local events = 0
  for k = 1, #starts do
    T.equal(ref.lanes[k].status, "ok", "lane " .. k)
    T.equal(ref.lanes[k].strides, 5, "lane " .. k .. ": strides")
    T.less(1, ref.lanes[k].time, "lane " .. k .. ": over a second simulated")
    events = events + ref.lanes[k].events
    if k > 1 then T.less(0, math.abs(ref.lanes[k].time - ref.lanes[1].time), "lane " .. k .. " runs its own time") end
  end
  T.less(40 * #starts, events, "touchdowns, lift-offs and controller events in every lane")
  for _, w in ipairs(widths) do
    local r = B.runs(gm, "trot", P, { starts = starts, strides = 5, dt = goat.dt, width = w })
    T.equal(r.width, w)
    for k = 1, #starts do
      local what = string.format("width %d (%s), lane %d", w, r.isa, k)
      local x, y = r.lanes[k], ref.lanes[k]
      T.equal(x.hash, y.hash, what .. ": state and strides")
      T.equal(x.status, y.status, what)
      T.equal(x.steps, y.steps, what .. ": steps")
      T.equal(x.events, y.events, what .. ": events")
      T.equal(x.time, y.time, what .. ": time")
      T.equal(x.energy_error, y.energy_error, what .. ": the energy watch's worst residual")
    end
    mostly_batched(r, w)
  end
end)

-- A sampler after each step (gait_run_opts.sample) may read any body's
-- kinematics (gait_eval_*): a batched run's must be gait_run's, every
-- body's, though without a sampler the lanes hand back only the bodies
-- the run's checks read.
T.test("a sampler sees every body's kinematics after each batched step as after gait_run's", function()
  local few = { starts[1], starts[4], starts[7] }
  local ref = B.runs(gm, "trot", P, { starts = few, strides = 3, dt = goat.dt, batch = false, sample = true })
  for _, w in ipairs(widths) do
    local r = B.runs(gm, "trot", P, { starts = few, strides = 3, dt = goat.dt, width = w, sample = true })
    for k = 1, #few do
      T.equal(r.lanes[k].hash, ref.lanes[k].hash, "width " .. w .. ", lane " .. k .. ": state and strides")
      T.equal(r.lanes[k].sample_hash, ref.lanes[k].sample_hash, "width " .. w .. ", lane " .. k .. ": what the sampler read")
    end
  end
end)

-- A batch that refuses its data partway (here one data given to two runs)
-- stops every run under way as an error, and hands each data back to its
-- controller, not to the run states it frees: every data then steps again
-- (under the sanitizers a callback into a freed run state would be caught).
T.test("runs a batch refuses end as errors, their data their controllers' again", function()
  if widths[1] == 1 then T.skip("no batch width above 1: one lane at a time never holds the data twice") end
  local r = B.runs(gm, "trot", P, { starts = { starts[1], starts[2], starts[3] }, strides = 2, dt = goat.dt, twice = true })
  T.equal(r.rc, "einval", "gait_run_batch refuses one data twice")
  for k = 1, 3 do
    T.equal(r.lanes[k].status, "error", "run " .. k)
    T.truthy(r.lanes[k].reason:find("the batch refused the data", 1, true), "run " .. k .. ": " .. r.lanes[k].reason)
  end
end)

-- gait_run_batch gives its lanes to the runs that have taken the fewest
-- steps, so that runs of like length end together: one run more than the
-- width, all alike, take about (W + 1) / W of a run's steps in group
-- steps, where filling the lanes in the runs' order took two runs'
-- lengths (the last run alone after the first W).  Each is still
-- gait_run's to the last bit.
T.test("a batch's runs are kept level: one run more than its lanes takes not two runs' length", function()
  local ref = B.runs(gm, "trot", P, { starts = { starts[1] }, strides = 5, dt = goat.dt, batch = false }).lanes[1]
  T.equal(ref.status, "ok", "the goat's trot runs its 5 strides")
  for _, w in ipairs(widths) do
    if w > 1 then
      local like = {}
      for k = 1, w + 1 do like[k] = starts[1] end
      local r = B.runs(gm, "trot", P, { starts = like, strides = 5, dt = goat.dt, width = w })
      for k = 1, w + 1 do T.equal(r.lanes[k].hash, ref.hash, "width " .. w .. ", run " .. k .. ": gait_run's") end
      T.less(r.groups, 1.75 * ref.steps, string.format("width %d: %d group steps for %d runs of %d steps",
        w, r.groups, w + 1, ref.steps))
      T.less((w + 1) * ref.steps, r.groups * w + 1, "width " .. w .. ": no more lanes a group step than the width")
    end
  end
end)

-- gait.search evaluates a generation's candidates in the lanes of a batch
-- per thread (gait_evaluator_group): the same costs to the last bit as
-- one by one (batch = false), so the same best candidate, cost and
-- history, on one thread and on two.
T.test("a search with the batch gives the same best candidate and cost as without it", function()
  local o = { population = 12, generations = 2, strides = 4, settle = 1, quiet = true, seed = 3 }
  local function search(batch, threads)
    local p = { batch = batch, threads = threads }
    for k, v in pairs(o) do p[k] = v end
    return gait.search(goat, "trot", p)
  end
  local s0 = search(false, 1)
  T.less(0, s0.cost, "a cost")
  for _, threads in ipairs({ 1, 2 }) do
    local s = search(true, threads)
    local what = threads .. " thread(s)"
    T.equal(s.cost, s0.cost, what .. ": best cost")
    T.equal(s.evaluations, s0.evaluations, what .. ": evaluations")
    for k, v in pairs(s0.params) do T.equal(s.params[k], v, what .. ": best " .. k) end
    for g = 1, #s0.history do
      for k, v in pairs(s0.history[g]) do T.equal(s.history[g][k], v, what .. ": generation " .. g .. " " .. k) end
    end
  end
end)

-- With stability the candidates' certificates start where their batched
-- runs left them: those end states must be gait_run's to the last bit too.
T.test("a search with stability, near the stored trot, is the same with and without the batch", function()
  if os.getenv("GAIT_SANITIZED") == "1" then
    T.skip("8 certified 30-stride trots twice under the sanitizers: the plain run checks it")
  end
  local g = goat.trot.gain
  local function search(batch)
    return gait.search(goat, "trot", { params = { gain = { 0.97 * g, 1.03 * g } }, population = 8, generations = 1,
      threads = 1, quiet = true, stability = true, batch = batch })
  end
  local s0, s1 = search(false), search(true)
  T.less(s0.cost, 1, "a stable, valid, periodic best (the certificate ran)")
  T.equal(s1.cost, s0.cost, "best cost")
  T.equal(s1.params.gain, s0.params.gain, "best gain")
end)

-- The certificate's finite-difference columns: each Jacobian worker maps
-- its columns in the lanes of its own batch (quad_map_many); each map is
-- gait_cycle_map's, so the fixed point, the Jacobian and the multipliers
-- are the same to the last bit, on 1 and 2 threads.
T.test("gait.cycle's Jacobian columns in a batch give the same multipliers as one by one", function()
  local ref = gait.cycle(goat, "trot", { threads = 1, batch = false })
  T.truthy(ref.found, "the goat's trot has a cycle")
  T.less(4, #ref.multipliers, "multipliers")
  for _, threads in ipairs({ 1, 2 }) do
    local c = gait.cycle(goat, "trot", { threads = threads })
    local what = threads .. " thread(s)"
    T.equal(c.found, ref.found, what)
    T.equal(c.residual, ref.residual, what .. ": residual")
    T.equal(c.period, ref.period, what .. ": period")
    T.equal(c.evaluations, ref.evaluations, what .. ": maps")
    T.equal(c.max_multiplier, ref.max_multiplier, what .. ": max |multiplier|")
    for i, mu in ipairs(ref.multipliers) do
      T.equal(c.multipliers[i].re, mu.re, what .. ": multiplier " .. i .. " (re)")
      T.equal(c.multipliers[i].im, mu.im, what .. ": multiplier " .. i .. " (im)")
    end
  end
end)

-- The built-in controller's force over a batch's lanes (control_lanes.c,
-- one call per stage for all lanes) against its scalar force, lane by
-- lane, bit for bit: lanes in every phase of each leg (a leg's laws are
-- taken for the phases some lane is in, each lane keeping its own), with
-- and without feet down (the back and neck held only in the air), their
-- own gains, speed radius, stiffness, states, in the same call.
T.test("the controller's force over lanes is the scalar force per lane, bit for bit, in mixed phases", function()
  local seed = 12345
  local function rnd()
    seed = (seed * 1103515245 + 12345) % 2147483648
    return seed / 2147483648
  end
  local names = { "stance", "swing", "retract" }
  local base = gm:state()
  local lanes = {}
  for k = 1, 27 do
    local s = { q = {}, qd = {} }
    for i, v in ipairs(base.q) do s.q[i] = v + (rnd() - 0.5) * 0.4 end
    for i, v in ipairs(base.qd) do s.qd[i] = v + (rnd() - 0.5) * 4 end
    local p = {}
    for key, v in pairs(P) do p[key] = v end
    p.gain = P.gain * (0.8 + 0.4 * rnd())
    p.hip_target = P.hip_target * (0.9 + 0.2 * rnd())
    if k % 4 == 0 then p.foot_speed = "rest" end
    local lane = { state = s, params = p, phases = {}, lengthening = {}, contacts = {}, stiffness = 0.7 + 0.6 * rnd() }
    for leg = 1, 4 do
      -- lane k's leg: phase by the digits of k in base 3, so the 27 lanes
      -- hold every combination of two legs' phases, and the rest at random
      local ph = leg <= 2 and ((k - 1) // (leg == 1 and 1 or 3)) % 3 + 1 or 1 + math.floor(3 * rnd())
      lane.phases[leg] = names[ph]
      lane.lengthening[leg] = rnd() < 0.5
      lane.contacts[leg] = k % 3 ~= 0 and names[ph] == "stance"
    end
    lanes[k] = lane
  end
  local r = B.lane_force(gm, "trot", P, lanes)
  if not r.offered then T.skip("this build fuses control.c's products: its batches call the force per lane") end
  T.equal(#r.scalar, #lanes)
  local differ = 0
  for k = 2, #lanes do differ = differ + (r.scalar[k] ~= r.scalar[1] and 1 or 0) end
  T.equal(differ, #lanes - 1, "every lane's forces its own")
  T.less(0, #r.widths + (widths[1] == 1 and 1 or 0), "a width above 1, or none on this processor")
  for _, wr in ipairs(r.widths) do
    for k = 1, #lanes do
      local what = string.format("width %d (%s), lane %d (%s)", wr.width, wr.isa, k, table.concat(lanes[k].phases, " "))
      T.equal(wr.acts[k], r.scalar[k], what)
      T.equal(wr.power[k], r.power[k], what .. ": positive power")
    end
  end
  -- the test can fail: forces that differ in their last bits are told apart
  local one = { lanes[5] }
  local moved = { state = { q = {}, qd = lanes[5].state.qd }, params = lanes[5].params, phases = lanes[5].phases,
    lengthening = lanes[5].lengthening, contacts = lanes[5].contacts, stiffness = lanes[5].stiffness }
  for i, v in ipairs(lanes[5].state.q) do moved.state.q[i] = v end
  moved.state.q[L.q.hind_left] = moved.state.q[L.q.hind_left] * (1 + 2 ^ -40)
  one[2] = moved
  local r2 = B.lane_force(gm, "trot", P, one)
  T.truthy(r2.scalar[1] ~= r2.scalar[2], "a hip angle moved by 2^-40 of itself changes the forces' bits")
end)

-- What a batch hands a controlled run after a step (gait_run_batch takes
-- them instead of computing them): the actuators' positive power from the
-- lane law, the motion energy and the centre of mass from the vector
-- kinematics, each the run's own number (gait_controller_positive_power,
-- gait__motion_energy, gait_eval_com at the lane's state) to the last bit,
-- and so are the largest speeds the runaway check reads
-- (gait__runaway_speeds), at every step the vectors took.
T.test("a batch's power and energy at a step's end are the run's own, bit for bit", function()
  local r = B.batch_reports(gm, "trot", P, starts, 3000)
  local probe = B.lane_force(gm, "trot", P, { { state = gm:state(), phases = { "stance", "swing", "swing", "stance" } } })
  if not probe.offered or widths[1] == 1 then
    T.equal(r.compared, 0, "no batch law in this build: nothing handed over")
    return
  end
  T.less(3000 * #starts * 0.9, r.compared, "most lane steps compared")
  T.equal(r.energy_differ, 0, "motion energy and centre of mass")
  T.equal(r.power_differ, 0, "positive power")
  T.equal(r.speeds_differ, 0, "the runaway check's largest speeds")
end)
