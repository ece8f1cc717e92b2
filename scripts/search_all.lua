-- scripts/search_all.lua: all twelve gaits searched from scratch, timed.
--
--   gait scripts/search_all.lua [--seed N | --seeds 1-5] [--threads N] [--attempts N]
--                               [--out DIR] [--from FILE] [--from-stored] [--quiet]
--                               [animal | animal:gait ...]
--
-- --seeds runs one whole search per seed through gait.jobs (threads, and
-- ranks under mpirun), each in DIR/seed_N; see scripts/search_seeds.lua.
--
-- Every gait starts from gait.starting (Table 1's springs and targets, and
-- control-notes' dimensionless set nearest in Froude speed), never from the
-- stored parameters, and goes through one fixed recipe (the stages below,
-- the same for all six animals), a trim when the speed or k_leg is off
-- its aim, and a rescue by the simplex (gait.refine) when the attempt
-- still fails.  Every stage, trim and rescue scores candidates by the
-- strict objective (gait.search's strict: valid_strict, the acceptance's
-- bounds as walls and its aims inside them, src/analysis/objective.c),
-- with k_leg from the body-support force.
-- Per animal the trot comes first: it sets
-- the limb springs (by k_leg, as the paper did), which the gallop keeps,
-- since one animal has one pair of legs.  Each gait ends with the strict
-- acceptance (gait.acceptance: speed within 3 %, trot k_leg within 10 %,
-- valid_strict, periodic and max |multiplier| <= 0.95 in the base run and
-- in dt/2, ground damping x0.5 and x2 and ground stiffness x0.8, the
-- measures within 5 % of the base); a
-- gait that fails is searched again with the next seeds, up to --attempts
-- (3) in all; the second attempt starts from the other dimensionless set.
-- When none passes, the one nearest to passing is kept.  An animal found
-- earlier in the run of nearly the same size and Froude speed (within 1.5
-- in mass and 10 % in speed: the goat for the large dog's trot) whose gait
-- passed is a donor: the first attempt starts from its gait, moved by
-- gait.transfer, and the starting sets follow.  --from FILE makes that
-- animal file the donor of every gait, at any size.  --from-stored makes
-- each animal's own stored gait (animals/NAME.lua) the start of its first
-- attempt, as a donor's: stage 1 left out, and in the trot the limb
-- springs kept when its k_leg is within the aim (the animal's gallop runs
-- on them).
--
-- The found animal (both gaits, the trot's springs) is written to
-- DIR/NAME.lua (DIR default out/search_all), never over animals/, with a
-- comment per gait; the table at the end gives the wall time of every
-- stage and gait, whether it passes, and the total.
local gait = rawget(_G, "gait") or require "gait"
local files = require "gait.files"

local usage = "usage: gait scripts/search_all.lua [--seed N | --seeds 1-5] [--threads N] [--attempts N] [--out DIR] [--from FILE] [--from-stored] [--quiet] [animal[:gait] ...]"
local function die(msg)
  io.stderr:write("search_all.lua: ", msg, "\n", usage, "\n")
  os.exit(1)
end

local seed, threads, attempts, out_dir, quiet, from_file, from_stored = 1, nil, 3, "out/search_all", false, nil, false
local wanted = {}
-- --seeds 1-5: one run per seed through gait.jobs (scripts/search_seeds.lua),
-- with the other arguments passed on but --out and --threads.
do
  local seeds, pass, dir, cores, one_seed = nil, {}, out_dir, nil, false
  local i = 1
  while arg[i] do
    local a = arg[i]
    if a == "--seeds" then seeds = arg[i + 1] or die("--seeds: expected seeds such as 1-5"); i = i + 2
    elseif a == "--out" then dir = arg[i + 1]; i = i + 2
    elseif a == "--threads" then cores = tonumber(arg[i + 1]); i = i + 2
    else one_seed = one_seed or a == "--seed"; pass[#pass + 1] = a; i = i + 1 end
  end
  if seeds then
    if one_seed then die("--seed and --seeds: give one of them") end
    local script = arg[0] or "scripts/search_all.lua"
    local driver_path = script:gsub("search_all%.lua$", "search_seeds.lua")
    local driver = dofile(driver_path)
    local list, err = driver.parse(seeds)
    if not list then die(err) end
    driver.main(list, pass, dir or out_dir, cores, script, driver_path)
    return
  end
end
do
  local i = 1
  while arg[i] do
    local a = arg[i]
    if a == "--seed" or a == "--threads" or a == "--attempts" then
      local v = tonumber(arg[i + 1])
      if not v or v ~= math.floor(v) or v < 1 then die(a .. ": expected a positive whole number, got " .. tostring(arg[i + 1])) end
      if a == "--seed" then seed = v elseif a == "--threads" then threads = v else attempts = v end
      i = i + 2
    elseif a == "--out" then
      out_dir = arg[i + 1] or die("--out: expected a directory")
      i = i + 2
    elseif a == "--from" then
      from_file = arg[i + 1] or die("--from: expected an animal file")
      i = i + 2
    elseif a == "--quiet" then quiet = true; i = i + 1
    elseif a == "--from-stored" then from_stored = true; i = i + 1
    elseif a:sub(1, 1) == "-" then die("unknown option " .. a)
    else
      local name, g = a:match("^([%w_]+):(%a+)$")
      name = name or a
      if g and g ~= "trot" and g ~= "gallop" then die(a .. ": gait: expected trot or gallop, got " .. g) end
      wanted[#wanted + 1] = { name = name, gait = g }
      i = i + 1
    end
  end
end
-- By default the heaviest first: an animal may start from the gait of one
-- searched before it of nearly its size (see `donor`), and the goat, the
-- large dog's donor, passes more often than the dog from the starting sets.
if #wanted == 0 then
  for _, name in ipairs(gait.paper_animals) do wanted[#wanted + 1] = { name = name } end
  table.sort(wanted, function(x, y) return gait.animal(x.name).mass > gait.animal(y.name).mass end)
end

local sqrt = math.sqrt

-- The search ranges of the first stage, around the starting set p (of
-- animal a): wider than gait.search_defaults, since the starting sets were
-- found for other animals.  Trot: springs within Farley et al.'s band of
-- about +-40 % around Table 1's (the gallop keeps the trot's springs),
-- target speeds -15..+25 %, angles +-0.2 rad.  Gallop: the ranges reach
-- where the stored gallops were found (README "The stored gaits"; their
-- shoulder targets lie 0.1-0.56 rad above the G sets', clock periods at
-- 0.54-1.84 and leg PD frequencies at 1.3-6.4 times theirs).
local function wide_ranges(a, g)
  local p = a[g]
  local T = sqrt(a.leg_length / 9.81)
  local r = {
    fore_target = { 0.85 * p.fore_target, 1.25 * p.fore_target },
    hind_target = { 0.85 * p.hind_target, 1.25 * p.hind_target },
    hip_target = { p.hip_target - 0.2, p.hip_target + 0.2 },
    shoulder_target = { p.shoulder_target - 0.2, p.shoulder_target + 0.2 },
    gain = { 0.5 * p.gain, 2 * p.gain },
    retract_speed = { 0.5 * p.retract_speed, math.min(1.5 * p.retract_speed, 1.2) },
    lengthen_at = { 0.4, 1 },
    swing_length = { 0.5, 0.85 },
    ["pd.leg"] = { p.pd.leg, 3 * p.pd.leg },
  }
  if g == "trot" then
    r["fore.stiffness"] = { 0.6 * a.fore.stiffness, 1.4 * a.fore.stiffness }
    r["hind.stiffness"] = { 0.6 * a.hind.stiffness, 1.4 * a.hind.stiffness }
    r.delay = { 0, 0.15 * T }
    r.lengthen = { 0, 1 }
  else
    local U = sqrt(9.81 * a.leg_length)
    r.fore_target[2] = 1.45 * p.fore_target
    r.hip_target[2] = p.hip_target + 0.3
    r.shoulder_target[2] = p.shoulder_target + 0.6
    r["pd.leg"][2] = 7 * p.pd.leg
    r.period = { 0.5 * p.period, 2 * p.period }
    r.fore_delay = { 0.25 * p.fore_delay, 1.6 * p.fore_delay }
    r.lengthen_at_fore = { 0.4, 1 }
    r["start.vy"] = { -0.2 * U, 0.3 * U }
    r["start.height"] = { 0, 0.08 * a.leg_length }
  end
  return r
end

-- Ranges of a later stage: `width` (a quarter unless given) of each range's
-- width either side of the best so far, inside the range; `only`, if given,
-- keeps just the parameters it names.
local function narrowed(ranges, best, width, only)
  local r = {}
  local keep
  if only then keep = {} for _, n in ipairs(only) do keep[n] = true end end
  for name, lh in pairs(ranges) do
    if keep and not keep[name] then goto skip end
    local w = (width or 0.25) * (lh[2] - lh[1])
    local v = best[name]
    r[name] = { math.max(lh[1], v - w), math.min(lh[2], v + w) }
    ::skip::
  end
  return r
end

-- The recipe: stage 1 looks for running that repeats (short runs, wide
-- ranges, a large population; the gallop's is larger, since almost every
-- random gallop fails in its first stride); stage 2 for a stable cycle near
-- the targets (full runs, the Floquet certificate in the cost).  A stage
-- stops early once its target cost is reached: stage 1 at a periodic valid
-- gait near the targets (trot: 30 e_u^2 + 3 e_k^2 under 0.1, so k_leg
-- counts from the start: at 0.2 the goat's trot stopped at k_leg +24 %,
-- on a gait that fell at 5 % softer springs; gallop: 30 e_u^2 under 0.25,
-- about 9 %), stage 2
-- at a stable one within the acceptance (0.1 max|mu| + 100 e_u^2 + 10 e_k^2
-- under 0.2; the weights in the ratio of the acceptance's bounds squared,
-- 5 % and 15 %, and higher than stage 1's, since a gait that runs fast on a
-- narrow ridge, where slower neighbours land short or fall, is hard to
-- slow afterwards: the large dog's trot, the goat's and the small horse's
-- gallops came out 6-9 % fast so).  Stage 3 runs only when stage 2 ended
-- above cost 1 (not valid, or not stable): candidates that repeat are most often
-- invalid by a little (a swing foot 1-3 % of L0 into the ground, a leg
-- landing short), so it searches the swing's shape alone, a tenth of the
-- first ranges' widths either side of the best, with the speed weighted
-- less (the trim below restores it).
local recipe = {
  trot = {
    { name = "repeat", population = 40, generations = 15, strides = 12, settle = 6, target = 0.1, stall = 8,
      w_speed = 30, w_k_leg = 3, strict = true },
    { name = "stable", population = 24, generations = 10, strides = 20, settle = 10, target = 0.2, stall = 5,
      stability = true, w_speed = 100, w_k_leg = 10, strict = true },
    { name = "clear", population = 16, generations = 8, strides = 20, settle = 10, target = 0.15, stall = 4,
      stability = true, w_speed = 10, w_k_leg = 1, width = 0.1, skip_below = 1, strict = true,
      params = { "swing_length", "lengthen_at", "pd.leg", "retract_speed", "hip_target", "shoulder_target", "delay" } },
  },
  gallop = {
    { name = "repeat", population = 80, generations = 25, strides = 12, settle = 6, target = 0.25, stall = 10,
      w_speed = 30, strict = true },
    { name = "stable", population = 24, generations = 10, strides = 20, settle = 10, target = 0.2, stall = 5,
      stability = true, w_speed = 100, strict = true },
    { name = "clear", population = 16, generations = 8, strides = 20, settle = 10, target = 0.15, stall = 4,
      stability = true, w_speed = 10, width = 0.1, skip_below = 1, strict = true,
      params = { "swing_length", "lengthen_at", "lengthen_at_fore", "pd.leg", "retract_speed", "hip_target",
                 "shoulder_target" } },
  },
}

local function relerr(x, want) return (x - want) / want end

-- For the log of a trim or a rescue of gait g of a: a function that, once
-- a has been moved, tells how far ("targets x f / h", with springs also
-- ", springs x k").
local function moves_from(a, g)
  local fore, hind, k = a[g].fore_target, a[g].hind_target, a.fore.stiffness
  return function(springs)
    return string.format("targets x %.3g / %.3g%s", a[g].fore_target / fore, a[g].hind_target / hind,
      springs and string.format(", springs x %.3g", a.fore.stiffness / k) or "")
  end
end

-- Then the trim: a GA's best lies within its ranges' resolution of the
-- targets, and the speed is what the acceptance judges most finely.  When
-- the run is more than 2 % off the judged speed (or, in the trot, the
-- body-support k_leg more than 7 % off Farley's: the strict objective's
-- aims, inside the acceptance's 3 % and 10 %), a small search (16 x 8) over the two
-- stance targets, the touchdown angles and the retraction speed (in the
-- gallop also the clock period; in the trot the two limb springs when
-- k_leg is off, since it follows them) weighted to those errors.  A
-- search, not a continuation of the limit cycle: its candidates run from
-- the animal's own start, as the stored file will, while a cycle followed
-- by Newton can lie outside that start's basin.
-- Returns what it did, for the log.
local function trim(a, g)
  local r = gait.run(a, g, { strides = 20 })
  if r.status ~= "ok" or not r.speed then return "" end
  local du = relerr(r.speed, a[g].speed)
  local dk = g == "trot" and r.k_leg and relerr(r.k_leg, gait.farley_k_leg(a.mass)) or 0
  if math.abs(du) <= 0.02 and math.abs(dk) <= 0.07 then return "" end
  -- The touchdown angles and the retraction speed with the stance targets:
  -- a gait near a fall at lower targets (the large dog's trot falls at 5 %
  -- lower ones) may run slower once its legs land at other angles; in the
  -- gallop the clock period too (gait.refine_defaults' ranges, the trot's
  -- springs only when k_leg is off).
  local before = moves_from(a, g)
  -- k_leg far off: first both limb springs scaled by Farley's k_leg over
  -- the run's (the paper tuned the springs by k_leg; the body-support
  -- k_leg of a trot follows its stance springs nearly in proportion), kept
  -- if the gait still runs.  A search range alone reaches too little: the
  -- large dog's trot stayed 36 % soft with its springs at 1.4 x Table 1's.
  -- When the whole way falls, half of it (in ratio): the large dog's trot
  -- fell at 1.56 x its springs.
  if g == "trot" and math.abs(dk) > 0.07 then
    for _, f in ipairs{ 1 / (1 + dk), 1 / sqrt(1 + dk) } do
      local b = a:copy()
      b.fore.stiffness, b.hind.stiffness = b.fore.stiffness * f, b.hind.stiffness * f
      if gait.run(b, g, { strides = 20 }).status == "ok" then
        a.fore.stiffness, a.hind.stiffness = b.fore.stiffness, b.hind.stiffness
        break
      end
    end
  end
  local params = gait.refine_defaults(a, g)
  if g == "trot" and math.abs(dk) <= 0.07 then params["fore.stiffness"], params["hind.stiffness"] = nil, nil end
  local s = gait.search(a, g, { params = params, population = 16, generations = 8, stability = true,
                                w_speed = 100, w_k_leg = 10, target = 0.1, seed = seed + 7, strict = true,
                                threads = threads, quiet = quiet })
  s:apply(a)
  return string.format("%s (cost %.3g)", before(params["fore.stiffness"] ~= nil), s.cost)
end

-- After a failure, the rescue: the simplex (gait.refine), from the gait
-- as the trim left it.  The region that passes can be a few per cent wide
-- in a few directions at once, too narrow for a population drawn over
-- ranges: the goat's trot of seed 4 ran 6.6 % fast after the trim (which
-- kept its start) and passes at a 10 % lower hind target alone, where 5 %
-- lower targets on both legs lose periodicity (README, "Searching all
-- twelve").  Over gait.refine_defaults' ranges (the trim's parameters, in
-- the trot always with the limb springs, since k_leg follows them), edges
-- of 15 % of the ranges, downhill in the trim's cost; with `swing` (a run
-- that is not a valid gait) also over the swing's shape (the swing length,
-- when it lengthens, the leg's PD).  Without the Floquet certificate
-- unless the cycle is what fails (`stability`): the candidates lie near a
-- gait that repeats, and the judge certifies the one kept; so one
-- evaluation is a 30-stride run, and 80 take 1-8 s (with the certificate
-- 10-35 s).  Not in place of the trim: a walk downhill from the start does
-- not make the trim's larger moves (the large horse's trot of seed 3
-- passes after the trim's +12 % on the fore target; as the trim, the
-- simplex took it to an unstable cycle).  Returns what it did, for the log.
local function simplex(a, g, swing, stability)
  local before = moves_from(a, g)
  -- The target: without the certificate 0.02, inside the strict aims (a
  -- speed 1.4 % off costs it alone), since a gait the base run passes at
  -- cost 0.09 can still fail its variants (the small dog's gallop of seed
  -- 1: flight 5.5 % in the base, 4.9 % at ground damping x 2); with it
  -- 0.1, as 0.1 max|multiplier| is part of the cost.
  local s = gait.refine(a, g, { params = gait.refine_defaults(a, g, swing), step = 0.15, evaluations = 80,
                                target = stability and 0.1 or 0.02, w_speed = 100, w_k_leg = 10,
                                stability = stability, strict = true,
                                threads = threads })
  s:apply(a)
  return string.format("simplex over %d%s%s, %d evaluations: %s, cost %.3g", #s.names,
    swing and " with the swing" or "", stability and " with the certificate" or "", s.evaluations,
    before(g == "trot"), s.cost)
end

local rows, started = {}, gait.wall_clock()
files.mkdir_p(out_dir)

-- The strict acceptance (gait.acceptance: the base run and its four
-- variants, each certified by gait.cycle), into row, of the animal as its
-- file will hold it: a copy, so neither the runs nor the cycles start from
-- a state a trim's c:apply left on a (that state lives only as long as the
-- animal object, and is never saved).
local function judge(a, g, row)
  a = a:copy()
  local v = gait.acceptance(a, g, { threads = threads })
  local base = v.case.base
  local du = base.speed and relerr(base.speed, a[g].speed) or nil
  local dk = g == "trot" and base.k_leg and relerr(base.k_leg, gait.farley_k_leg(a.mass)) or nil
  row.du, row.dk = du, dk
  row.ran, row.valid = base.status == "ok", base.status == "ok" and base.valid == true
  row.mu = base.max_multiplier
  row.stable = row.mu ~= nil and row.mu <= gait.acceptance_rules.bounds.multiplier
  row.passes = v.passes
  row.verdict = v
  -- Why not, for the log: the failed checks, the base's first.  How far
  -- from passing, to keep the nearest attempt when none passes: a whole
  -- unit for each failed check without a size, and for one with a size
  -- its shortfall relative to its bound (capped at a unit).
  local why, miss = {}, 0
  for _, c in ipairs(v.checks) do
    if not c.pass then
      if #why < 4 then
        why[#why + 1] = type(c.value) == "number" and string.format("%s %.3g", c.name, c.value) or c.name
      end
      local short = type(c.margin) == "number" and type(c.bound) == "number" and c.bound ~= 0 and
        math.min(1, -c.margin / c.bound) or 1
      miss = miss + (short == short and short or 1)
    end
  end
  if #why == 4 then why[#why + 1] = "..." end
  row.why = table.concat(why, ", ")
  row.miss = miss
end

-- The first variant that fails a verdict whose base checks all pass, with
-- whether it fails by validity (or periodicity, or its run) and by its
-- cycle; nil when the base fails or no variant does.
local function failing_variant(v)
  local bad = {}
  for _, c in ipairs(v.checks) do
    if not c.pass then
      local who, what = c.name:match("^(.-): (.*)$")
      if who == "base" then return nil end
      bad[who] = bad[who] or {}
      if what == "max|multiplier|" then bad[who].unstable = true else bad[who].invalid = true end
    end
  end
  for _, var in ipairs(gait.acceptance_rules.variants) do
    local b = bad[var.name]
    if b then return { v = var, invalid = b.invalid or false, unstable = b.unstable or false } end
  end
  return nil
end

-- The judgement of another version of the gait, into row.
local function take_judgement(row, other)
  for _, k in ipairs{ "du", "dk", "mu", "passes", "why", "miss", "ran", "valid", "stable" } do row[k] = other[k] end
end

-- One attempt at gait g of the animal base: the stages, the trim, the
-- simplex after a failure, the acceptance.  Returns the row for the table
-- and the animal found.
--
-- start says where it starts: a dimensionless set (1: the nearest in
-- Froude speed, 2: the other, a different region, where a new seed alone
-- mostly finds the first one's basin again), or a donor, an animal of
-- nearly the same size whose gait g passed earlier in this run, moved to
-- base by gait.transfer with its springs by size.  A donor's gait already
-- repeats near the targets, so stage 1 is left out.
local function attempt(base, g, springs, try, start)
  local a, set, from
  if start == "stored" then
    a, set, from = base:copy(), "stored", string.format("%s's stored %s", base.name, g)
  elseif type(start) == "table" then
    a, set = gait.transfer(start, base, g, "size"), start.name
    from = string.format("%s's %s (gait.transfer)", start.name, g)
  else
    a, set = gait.starting(base, g, start)
    from = string.format("gait.starting (set %s)", set)
  end
  if springs then a.fore.stiffness, a.hind.stiffness = springs[1], springs[2] end
  local row = { animal = base.name, gait = g, set = set, from = from, stages = {}, try = try }
  local wide = wide_ranges(a, g)
  if start == "stored" and g == "trot" then
    -- The stored trot's springs carry the animal's gallop: they stay when
    -- its k_leg is within the aim, and move only when they must.
    local r = gait.run(a, g, { strides = 20 })
    local dk = r.k_leg and relerr(r.k_leg, gait.farley_k_leg(a.mass))
    if dk and math.abs(dk) <= 0.07 then wide["fore.stiffness"], wide["hind.stiffness"] = nil, nil end
  end
  local ranges, best, cost = wide, nil, math.huge
  if type(start) == "table" or start == "stored" then
    best = {}
    for name in pairs(wide) do
      local t, k = gait.parameter_slot(a, g, name)
      best[name] = name == "lengthen" and (t[k] == "aerial" and 0.75 or 0.25) or t[k]
    end
  end
  for k, st in ipairs(recipe[g]) do
    if st.skip_below and cost < st.skip_below then break end
    if k == 1 and best then goto next_stage end
    if k > 1 then ranges = narrowed(st.params and wide or ranges, best, st.width, st.params) end
    local s = gait.search(a, g, {
      params = ranges, population = st.population, generations = st.generations,
      strides = st.strides, settle = st.settle, target = st.target, stall = st.stall,
      stability = st.stability, w_speed = st.w_speed, w_k_leg = st.w_k_leg, strict = st.strict,
      seed = seed + 100 * k + 1000 * (try - 1), threads = threads, quiet = quiet,
    })
    s:apply(a)
    best, cost = s.params, s.cost
    row.stages[#row.stages + 1] = { name = st.name, cost = s.cost, generations = s.generations,
                                    evaluations = s.evaluations, wall = s.wall_time }
    ::next_stage::
  end
  local t0 = gait.wall_clock()
  local untrimmed = a:copy()
  row.trim = trim(a, g)
  judge(a, g, row)
  if not row.passes and row.trim ~= "" then
    -- A trim that lost the gait (gait.cycle's certificate can disagree
    -- with the search's at a non-smooth orbit) is undone if the gait
    -- passed without it.
    local before = {}
    judge(untrimmed, g, before)
    if before.passes then
      a = untrimmed
      take_judgement(row, before)
      row.trim = row.trim .. "; undone"
    end
  end
  -- The rescue, with the swing's shape when the run is not a valid gait,
  -- and with the Floquet certificate when the cycle is what fails.
  local cycle_fails = row.ran and row.valid and not row.stable
  if not row.passes and row.ran then
    local rescued = a:copy()
    local what = "rescue: " .. simplex(rescued, g, not row.valid, cycle_fails)
    local after = {}
    judge(rescued, g, after)
    if after.passes or after.miss < row.miss then
      a = rescued
      take_judgement(row, after)
    else
      what = what .. ", not kept"
    end
    row.trim = row.trim == "" and what or row.trim .. "; " .. what
  end
  -- A gait whose base run passes but a variant fails sits near a bound
  -- that the variant moves (the small horse's gallop of seed 1 landed
  -- lengthening at 0.012 sqrt(g L0) at ground damping x0.5, against
  -- 0.01): the simplex again, on the first failing variant's animal (its
  -- ground, or its step), with the swing or the certificate as that
  -- variant fails; kept if the gait, judged on the base again, is nearer
  -- to passing.
  local variant = not row.passes and row.verdict and failing_variant(row.verdict)
  if variant then
    local b = a:copy()
    local o = { dt = b.dt }
    variant.v.apply(b, o)
    b.dt = o.dt
    local what = "on " .. variant.v.name .. ": " .. simplex(b, g, variant.invalid, variant.unstable)
    local moved = a:copy()
    moved[g] = b[g]
    if g == "trot" then moved.fore.stiffness, moved.hind.stiffness = b.fore.stiffness, b.hind.stiffness end
    local after = {}
    judge(moved, g, after)
    if after.passes or after.miss < row.miss then
      a = moved
      take_judgement(row, after)
    else
      what = what .. ", not kept"
    end
    row.trim = row.trim == "" and what or row.trim .. "; " .. what
  end
  row.trim_wall = gait.wall_clock() - t0
  return row, a
end

-- "generations, wall time, cost" of each stage, for the log and the table.
local function stages_text(row)
  local t = {}
  for _, st in ipairs(row.stages) do t[#t + 1] = string.format("%d/%.0fs/%.3g", st.generations, st.wall, st.cost) end
  return table.concat(t, " ")
end

-- The donor of gait g for animal a: of the other animals found earlier in
-- this run whose gait g passed from the written file, the nearest in mass,
-- if within a factor 1.5 and if the two run g at Froude speeds (Table 1's
-- u / sqrt(g L0)) within 10 % of each other.  Only near sizes: transfers
-- across the factor-5 steps between the other animals ran 9-15 % off in
-- speed or lost k_leg (README, "Searching all twelve"); and only like
-- gaits, since the transfer keeps the gait's dimensionless form: the goat
-- and the large dog trot at Froude speeds 1.29 and 1.31 but gallop at
-- 1.47 and 1.81, and their gallops, moved either way, failed in all three
-- tries.  entries: one per animal, in the order searched.
local entries = {}

local function froude(a, g) return a[g].speed / sqrt(9.81 * a.leg_length) end

local from_animal
if from_file then
  local ok, a = pcall(gait.animal, from_file)
  if not ok then die("--from: " .. tostring(a)) end
  -- gait.transfer moves gaits between Table 1's animals only.
  local moved, err = pcall(gait.transfer, a, a, a.trot and "trot" or "gallop")
  if not moved then die("--from " .. from_file .. ": " .. tostring(err)) end
  from_animal = a
end

local function donor(a, g)
  if from_animal then return type(from_animal[g]) == "table" and from_animal or nil end
  local best, ratio = nil, 1.5
  for _, e in ipairs(entries) do
    local d = e.saved
    local r = d and math.max(d.mass / a.mass, a.mass / d.mass)
    if d and d.name ~= a.name and e.rows[g] and e.rows[g].file_passes and r <= ratio and
       math.abs(froude(d, g) / froude(a, g) - 1) <= 0.1 then
      best, ratio = d, r
    end
  end
  return best
end

-- The log line of an attempt that failed, wall seconds into its gait.
local function report_failed(row, wall)
  io.write(string.format("%-12s %-6s   attempt %d (from %s, %.0f s): %s; stages %s%s\n", row.animal, row.gait,
    row.try, row.set, wall, row.why, stages_text(row), row.trim ~= "" and " [" .. row.trim .. "]" or ""))
end

-- Gait g of base, attempt after attempt until one passes: from the donor
-- first, when there is one (`tried` holds those already tried, which are
-- left out), then the starting sets: the nearest, the other, the nearest
-- again.  Returns the row (the attempt that passed, or the nearest to
-- passing) and the animal found.
local function search_gait(base, g, springs, tried)
  local t0 = gait.wall_clock()
  local starts = { 1, 2, 1 }
  local d = donor(base, g)
  if d and not tried[d.name] then
    table.insert(starts, 1, d)
    tried[d.name] = true
  end
  if from_stored then table.insert(starts, 1, "stored") end
  local row, a
  for try = 1, attempts do
    local r_try, a_try = attempt(base, g, springs, try, starts[try] or 1)
    if not row or r_try.passes or r_try.miss < row.miss then row, a = r_try, a_try end
    if r_try.passes then break end
    report_failed(r_try, gait.wall_clock() - t0)
  end
  row.wall = gait.wall_clock() - t0
  return row, a
end

-- The log line of a gait's outcome.
local function report(row)
  io.write(string.format("%-12s %-6s %s; stages %s, trim %.1f s [%s]; max|mu| %s, speed %s, k_leg %s\n",
    row.animal, row.gait, row.note, stages_text(row), row.trim_wall, row.trim,
    row.mu and string.format("%.3f", row.mu) or "-",
    row.du and string.format("%+.1f %%", 100 * row.du) or "-", row.dk and string.format("%+.1f %%", 100 * row.dk) or "-"))
  io.flush()
end

-- Puts the gait found (row, a) into the animal's entry: its parameters,
-- and for the trot the limb springs, which the gallop keeps.
local function record(e, g, row, a)
  if g == "trot" then
    e.springs = { a.fore.stiffness, a.hind.stiffness }
    e.found.fore.stiffness, e.found.hind.stiffness = e.springs[1], e.springs[2]
  end
  e.found[g] = a:copy()[g]
  row.note = string.format("%s: from %s, seed %d, attempt %d, %.0f s: %s", g, row.from,
    seed, row.try, row.wall, row.passes and "passes" or "does not pass")
  row.index = e.rows[g] and e.rows[g].index or #rows + 1  -- a second chance replaces its row
  rows[row.index] = row
  e.rows[g] = row
  report(row)
end

-- Writes the animal's file and judges its gaits from it, read back, as
-- tests/gaits.lua and tests/cycle.lua would judge it if it replaced
-- animals/NAME.lua.
local function write_and_judge(e)
  local path = string.format("%s/%s.lua", out_dir, e.base.name)
  local notes = {}
  for _, g in ipairs(e.gaits) do notes[#notes + 1] = e.rows[g].note end
  e.found:save(path, "scripts/search_all.lua\n" .. table.concat(notes, "\n"))
  e.saved = gait.animal(path)
  for _, g in ipairs(e.gaits) do
    local from_file = {}
    judge(e.saved, g, from_file)
    e.rows[g].file_passes = from_file.passes
  end
end

for _, want in ipairs(wanted) do
  local ok_a, base = pcall(gait.animal, want.name)
  if not ok_a then die(tostring(base)) end
  -- The trot's springs, for the gallop; a gallop searched alone keeps the
  -- animal's own, the ones its trot in the written file runs with.
  local e = { base = base, found = base:copy(), rows = {}, tried = { trot = {}, gallop = {} },
              gaits = want.gait and { want.gait } or { "trot", "gallop" },
              springs = want.gait == "gallop" and { base.fore.stiffness, base.hind.stiffness } or nil }
  entries[#entries + 1] = e
  for _, g in ipairs(e.gaits) do record(e, g, search_gait(base, g, e.springs, e.tried[g])) end
  write_and_judge(e)
end

-- A second chance, from a donor found after the gait was searched (the
-- large dog's gallop for the goat's, searched before it): one attempt per
-- new donor.  A trot found so brings new springs, so the animal's gallop
-- is judged again with them and, if it no longer passes, searched again.
for _, e in ipairs(entries) do
  for _, g in ipairs(e.gaits) do
    local d = donor(e.base, g)
    if not e.rows[g].file_passes and d and not e.tried[g][d.name] then
      e.tried[g][d.name] = true
      local t0 = gait.wall_clock()
      local row, a = attempt(e.base, g, g == "gallop" and e.springs or nil, attempts + 1, d)
      row.wall = gait.wall_clock() - t0
      if row.passes then
        record(e, g, row, a)
        write_and_judge(e)
        local other = e.rows.gallop
        if g == "trot" and other and not other.file_passes then
          record(e, "gallop", search_gait(e.base, "gallop", e.springs, e.tried.gallop))
          write_and_judge(e)
        end
      else
        report_failed(row, row.wall)
      end
    end
  end
end

print()
print(string.format("%-12s %-6s %-11s %-3s %-40s %-7s %-7s %-7s %-8s %-7s %s", "animal", "gait", "from", "try",
  "stages (generations/wall/cost)", "trim", "speed", "k_leg", "max|mu|", "wall", "verdict"))
local passed = 0
for _, row in ipairs(rows) do
  local function pct(x) return x and string.format("%+.1f%%", 100 * x) or "-" end
  print(string.format("%-12s %-6s %-11s %-3d %-40s %-7s %-7s %-7s %-8s %-7s %s", row.animal, row.gait, row.set,
    row.try, stages_text(row), string.format("%.1f s", row.trim_wall), pct(row.du), pct(row.dk),
    row.mu and string.format("%.3f", row.mu) or "-", string.format("%.0f s", row.wall),
    row.file_passes and "passes" or row.passes and "fails from the file" or "fails"))
  if row.file_passes then passed = passed + 1 end
end
local all = gait.wall_clock() - started
print(string.format("\n%d of %d gaits pass; the whole script took %.0f s (%.1f min) of wall time", passed, #rows, all, all / 60))
