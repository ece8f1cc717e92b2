-- gait's search recipe, the one scripts/search_all.lua runs on the six
-- animals and a:tune runs on any animal: stages of gait.search (a GA for
-- running that repeats, one for a stable cycle, one for the swing's
-- shape), a trim of the speed and k_leg, a rescue by the simplex
-- (gait.refine) and one on the first failing variant, each scored by the
-- strict objective, and the strict acceptance (gait.acceptance) as judge.
-- doc/search.md describes it; doc/research-log.md (2026-12-24) how it was
-- found.  The numbers of each step are the ones the stored gaits were
-- found with: changing them changes what search_all writes.
--
-- Every step takes o = { seed, threads, quiet [, budget] }.  With
-- o.budget (a:tune's), each step is sized to what is left of it and left
-- out when it does not fit; without one the steps are as search_all
-- always ran them.
local core = require "gait.core"
local run = require "gait.run"
local search = require "gait.search"
local refine = require "gait.refine"
local problem = require "gait.problem"
local starting = require "gait.starting"
local acceptance = require "gait.acceptance"
local cycle = require "gait.cycle"
local animal = require "gait.animal"
local rule = require "gait.rule"

local M = {}

-- The evaluations of one acceptance: its base run and its four variants,
-- each with its cycle certificate.  An evaluation, everywhere here, is one
-- run of the gait (with its certificate when the step asks for one): a
-- search's candidate, a simplex vertex, a trim's probe, an acceptance case.
local JUDGE = 1 + #acceptance.variants

-- The budget hooks; without a budget they let everything through.
local function afford(o, n) return not o.budget or o.budget:left() >= n end
local function spent(o, n) if o.budget then o.budget:spend(n) end end
-- A GA's generations within the budget (each runs the whole population;
-- then the best is run once more, for s.run).
local function generations(o, population, gens)
  if not o.budget then return gens end
  return math.min(gens, math.floor((o.budget:left() - 1) / population))
end
-- A simplex's evaluations within the budget, or nil when it does not fit.
-- gait.refine checks its count between iterations, and one iteration (a
-- shrink) evaluates up to n + 2 points, and it starts with n + 2: so at
-- most max + n + 2 are run, and max must be at least n + 1; then the best
-- is run once more, for s.run.
local function simplex_evaluations(o, params, max)
  if not o.budget then return max end
  local n = 0
  for _ in pairs(params) do n = n + 1 end
  local cap = math.min(max, o.budget:left() - (n + 3))
  if cap < n + 2 then return nil end
  return cap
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
local stages = {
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

-- The trim's moves of a trot whose body-support k_leg is off by dk (run
-- r, leg length L0), in the order tried: { springs = factor, angle = shift
-- of both touchdown targets, rad }.  k_leg = F / (dy + L0 (1 - cos theta))
-- (src/quadruped/metrics.c) is set by the stance sweep theta as much as by
-- the spring: the large dog's trot, its springs x 1.3, still ran 29 %
-- soft, since its legs swept 0.59 rad; at 0.2 rad steeper touchdown
-- targets and springs x 1.6 it ran 5 % soft.  So: first the touchdown
-- targets alone, moved so that the sweep gives Farley's k_leg at the same
-- F and dy, when that takes at most 0.1 rad (the springs, which the
-- animal's gallop runs on, then stay); then the springs by Farley's over
-- the run's, with the targets moved so that the sweep's share of dl
-- scales as dy does (by one over the springs' factor), then the springs
-- alone; then half of each (in ratio).
local TARGET_GRID = { 1, 0.95, 1.05, 0.9, 1.1 }
local function k_leg_moves(r, dk, L0)
  local moves = {}
  local theta, dl, dy = r.touchdown_angle, r.dl, r.dy
  local known = theta and dl and dy and theta == theta
  local function shifted(f)
    if not known then return nil end
    local c = 1 - (1 - math.cos(theta)) / f
    if c < -1 or c > 1 then return nil end
    return math.acos(c) - theta
  end
  if known then
    local c = 1 - (dl * (1 + dk) - dy) / L0
    local d = c >= -1 and c <= 1 and math.acos(c) - theta
    if d and math.abs(d) <= 0.1 then moves[#moves + 1] = { springs = 1, angle = d } end
  end
  for _, f in ipairs{ 1 / (1 + dk), 1 / sqrt(1 + dk) } do
    local d = shifted(f)
    if d then moves[#moves + 1] = { springs = f, angle = d } end
    moves[#moves + 1] = { springs = f, angle = 0 }
  end
  return moves
end

-- Then the trim: a GA's best lies within its ranges' resolution of the
-- targets, and the speed is what the acceptance judges most finely.  When
-- the run is more than 2 % off the judged speed (or, in the trot, the
-- body-support k_leg more than 7 % off Farley's: the strict objective's
-- aims, inside the acceptance's 3 % and 10 %), a small search (16 x 8) over the two
-- stance targets, the touchdown angles and the retraction speed (in the
-- gallop also the clock period; in the trot the two limb springs when
-- k_leg is off and a move changed them) weighted to those errors.  A
-- search, not a continuation of the limit cycle: its candidates run from
-- the animal's own start, as the stored file will, while a cycle followed
-- by Newton can lie outside that start's basin.
-- limit: none when the trot's |k_leg error| is at least this (a repeat
-- that did not come nearer).  Returns what it did, for the log, and the
-- k_leg error it started from.
local function trim_once(a, g, o, limit)
  if not afford(o, 1) then return "" end
  local r = run.run(a, g, { strides = 20 })
  spent(o, 1)
  if r.status ~= "ok" or not r.speed then return "" end
  local du = relerr(r.speed, a[g].speed)
  local dk = g == "trot" and r.k_leg and relerr(r.k_leg, run.farley_k_leg(a.mass)) or 0
  if math.abs(du) <= 0.02 and math.abs(dk) <= 0.07 then return "" end
  if limit and math.abs(dk) >= limit then return "" end
  -- The touchdown angles and the retraction speed with the stance targets:
  -- a gait near a fall at lower targets (the large dog's trot falls at 5 %
  -- lower ones) may run slower once its legs land at other angles; in the
  -- gallop the clock period too (gait.refine_defaults' ranges, the trot's
  -- springs only when k_leg is off).
  local before = moves_from(a, g)
  -- k_leg far off: first a k_leg move (k_leg_moves: the sweep, the
  -- springs, or both; the paper tuned the springs by k_leg), kept if the
  -- gait still runs.  A search range alone reaches too little: the large
  -- dog's trot stayed 36 % soft with its springs at 1.4 x Table 1's.  Each
  -- move is probed over a grid of the stance targets, since a move that
  -- falls at the gait's targets can run at others (the large dog's trot
  -- fell at springs x 1.74 and, at x 1.32 with 0.09 rad steeper touchdown
  -- targets, ran only with both stance targets 10 % faster);
  -- the first move with a probe that runs is kept, at its probe nearest
  -- the speed and k_leg.
  local reach, springs_kept
  if g == "trot" and math.abs(dk) > 0.07 then
    local moves = k_leg_moves(r, dk, a.leg_length)
    for _, m in ipairs(moves) do if m.springs ~= 1 and m.angle ~= 0 then reach = m break end end
    local farley = run.farley_k_leg(a.mass)
    for _, m in ipairs(moves) do
      local best, score
      for _, ff in ipairs(TARGET_GRID) do
        for _, fh in ipairs(TARGET_GRID) do
          if not afford(o, 1) then break end
          local b = a:copy()
          b.fore.stiffness, b.hind.stiffness = b.fore.stiffness * m.springs, b.hind.stiffness * m.springs
          b[g].hip_target, b[g].shoulder_target = b[g].hip_target + m.angle, b[g].shoulder_target + m.angle
          b[g].fore_target, b[g].hind_target = b[g].fore_target * ff, b[g].hind_target * fh
          local q = run.run(b, g, { strides = 20 })
          spent(o, 1)
          if q.status == "ok" and q.speed and q.k_leg then
            local sc = (relerr(q.speed, a[g].speed) / 0.03) ^ 2 + (relerr(q.k_leg, farley) / 0.1) ^ 2 +
              (q.periodic and 0 or 100) + (q.valid and 0 or 10)
            if not score or sc < score then best, score = b, sc end
          end
        end
      end
      if best then
        a.fore.stiffness, a.hind.stiffness = best.fore.stiffness, best.hind.stiffness
        for _, n in ipairs{ "hip_target", "shoulder_target", "fore_target", "hind_target" } do a[g][n] = best[g][n] end
        reach, springs_kept = nil, m.springs == 1
        break
      end
    end
  end
  local params = refine.refine_defaults(a, g)
  if g == "trot" and (math.abs(dk) <= 0.07 or springs_kept) then
    params["fore.stiffness"], params["hind.stiffness"] = nil, nil
  end
  -- When every move fell, the search's ranges reach from the gait to the
  -- springs and touchdown targets of the whole move (springs and sweep
  -- together): a move that falls from one point of the stance targets runs
  -- from another (the large dog's trot fell at springs x 1.74 with 0.16
  -- rad steeper targets, and ran 1.4 % soft so after the rescue had moved
  -- its fore target +10 %).
  if reach then
    for _, n in ipairs{ "fore.stiffness", "hind.stiffness" } do
      local t, k = problem.slot(a, g, n)
      local lh = params[n]
      params[n] = { math.min(lh[1], t[k] * reach.springs), math.max(lh[2], t[k] * reach.springs) }
    end
    for _, n in ipairs{ "hip_target", "shoulder_target" } do
      local lh, v = params[n], a[g][n] + reach.angle
      params[n] = { math.min(lh[1], v), math.max(lh[2], v) }
    end
  end
  local gens = generations(o, 16, 8)
  if gens < 1 then return before(params["fore.stiffness"] ~= nil) .. " (no search: budget)", dk end
  local s = search.search(a, g, { params = params, population = 16, generations = gens, stability = true,
                                w_speed = 100, w_k_leg = 10, target = 0.1, seed = o.seed + 7, strict = true,
                                threads = o.threads, quiet = o.quiet })
  spent(o, s.evaluations + (s.run and 1 or 0))
  s:apply(a)
  return string.format("%s (cost %.3g)", before(params["fore.stiffness"] ~= nil), s.cost), dk
end

-- The trim, again from where it left the trot while its k_leg is still
-- off and came nearer (at most three times): one k_leg move is often
-- only part of the way, since a move that falls from the gait runs from
-- the one a search around a smaller move finds (the large dog's trot,
-- -43 % soft: one pass brought it to -25 %).
local function trim(a, g, o)
  local done, last = {}, nil
  for _ = 1, g == "trot" and 3 or 1 do
    local what, dk = trim_once(a, g, o, last)
    if what == "" then break end
    done[#done + 1] = what
    if math.abs(dk) <= 0.07 then break end
    last = math.abs(dk)
  end
  return table.concat(done, "; then ")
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
local function simplex(a, g, swing, stability, o)
  local before = moves_from(a, g)
  -- The target: without the certificate 0.02, inside the strict aims (a
  -- speed 1.4 % off costs it alone), since a gait the base run passes at
  -- cost 0.09 can still fail its variants (the small dog's gallop of seed
  -- 1: flight 5.5 % in the base, 4.9 % at ground damping x 2); with it
  -- 0.1, as 0.1 max|multiplier| is part of the cost.
  local params = refine.refine_defaults(a, g, swing)
  local evaluations = simplex_evaluations(o, params, 80)
  if not evaluations then return "no simplex: budget" end
  local s = refine.refine(a, g, { params = params, step = 0.15, evaluations = evaluations,
                                target = stability and 0.1 or 0.02, w_speed = 100, w_k_leg = 10,
                                stability = stability, strict = true,
                                threads = o.threads })
  spent(o, s.evaluations + (s.run and 1 or 0))
  s:apply(a)
  return string.format("simplex over %d%s%s, %d evaluations: %s, cost %.3g", #s.names,
    swing and " with the swing" or "", stability and " with the certificate" or "", s.evaluations,
    before(g == "trot"), s.cost)
end


-- The strict acceptance (gait.acceptance: the base run and its four
-- variants, each certified by gait.cycle), into row, of the animal as its
-- file will hold it: a copy, so neither the runs nor the cycles start from
-- a state a trim's c:apply left on a (that state lives only as long as the
-- animal object, and is never saved).
local function judge(a, g, row, o)
  a = a:copy()
  local v = acceptance.acceptance(a, g, { threads = o.threads })
  spent(o, JUDGE)
  local base = v.case.base
  local du = base.speed and relerr(base.speed, a[g].speed) or nil
  local dk = g == "trot" and base.k_leg and relerr(base.k_leg, run.farley_k_leg(a.mass)) or nil
  row.du, row.dk = du, dk
  row.ran, row.valid = base.status == "ok", base.status == "ok" and base.valid == true
  row.mu = base.max_multiplier
  row.stable = row.mu ~= nil and row.mu <= acceptance.bounds.multiplier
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
  for _, var in ipairs(acceptance.variants) do
    local b = bad[var.name]
    if b then return { v = var, invalid = b.invalid or false, unstable = b.unstable or false } end
  end
  return nil
end

-- The judgement of another version of the gait, into row.
local function take_judgement(row, other)
  for _, k in ipairs{ "du", "dk", "mu", "passes", "why", "miss", "ran", "valid", "stable", "verdict" } do row[k] = other[k] end
end

-- Keeps candidate, judged as `after`, if it passes or is nearer to
-- passing than row; returns the animal kept and logs the step `what` in
-- row.trim.
local function keep_judged(row, a, candidate, after, what)
  if after.passes or after.miss < row.miss then
    a = candidate
    take_judgement(row, after)
  else
    what = what .. ", not kept"
  end
  row.trim = (row.trim or "") == "" and what or row.trim .. "; " .. what
  return a
end

-- Judges candidate (the gait after a rescue step that row's gait went
-- into) and keeps it as keep_judged does.
local function keep_if_nearer(row, a, candidate, g, what, o)
  local after = {}
  judge(candidate, g, after, o)
  return keep_judged(row, a, candidate, after, what)
end

-- The ranges of stage 1 and, for a start that already runs near the
-- targets (a donor's gait, the stored one, the animal's present one), its
-- parameters as the best so far, in the search's terms (a switch as a
-- number).  keep_springs: the trot's springs carry the animal's gallop:
-- they stay when its k_leg is within the aim, and move only when they must.
local function around(a, g, keep_springs, o)
  local wide = wide_ranges(a, g)
  if keep_springs and g == "trot" then
    local r = run.run(a, g, { strides = 20 })
    spent(o, 1)
    local dk = r.k_leg and relerr(r.k_leg, run.farley_k_leg(a.mass))
    -- Kept also when the touchdown targets alone, moved at most 0.1 rad,
    -- would give Farley's k_leg (the trim's first k_leg move, below):
    -- the small dog's trot passed with its springs x 1.17, on which no
    -- gallop passed, from a stored trot 10 % soft.
    local sweep = dk and r.status == "ok" and k_leg_moves(r, dk, a.leg_length)[1]
    if dk and (math.abs(dk) <= 0.07 or sweep and sweep.springs == 1) then
      wide["fore.stiffness"], wide["hind.stiffness"] = nil, nil
    end
  end
  local best = {}
  for name in pairs(wide) do
    local t, k = problem.slot(a, g, name)
    best[name] = name == "lengthen" and (t[k] == "aerial" and 0.75 or 0.25) or t[k]
  end
  return wide, best
end

-- The stages on a (moved in place), from ranges wide and, when given, the
-- best so far (then stage 1 is left out); each stage's record into row.
-- Returns the best parameters and their cost.
local function searches(a, g, row, wide, best, try, o)
  local ranges, cost = wide, math.huge
  for k, st in ipairs(stages[g]) do
    if st.skip_below and cost < st.skip_below then break end
    if k == 1 and best then goto next_stage end
    if k > 1 then ranges = narrowed(st.params and wide or ranges, best, st.width, st.params) end
    do
      local gens = generations(o, st.population, st.generations)
      if gens < 1 then break end
      local s = search.search(a, g, {
        params = ranges, population = st.population, generations = gens,
        strides = st.strides, settle = st.settle, target = st.target, stall = st.stall,
        stability = st.stability, w_speed = st.w_speed, w_k_leg = st.w_k_leg, strict = st.strict,
        seed = o.seed + 100 * k + 1000 * (try - 1), threads = o.threads, quiet = o.quiet,
      })
      spent(o, s.evaluations + (s.run and 1 or 0))
      s:apply(a)
      best, cost = s.params, s.cost
      row.stages[#row.stages + 1] = { name = st.name, cost = s.cost, generations = s.generations,
                                      evaluations = s.evaluations, wall = s.wall_time }
    end
    ::next_stage::
  end
  return best, cost
end

-- The rescues of a gait the trim left failing (row its judgement, moved
-- in place; a the gait): returns the gait kept.
local function rescues(a, g, row, o)
  -- The rescue, with the swing's shape when the run is not a valid gait,
  -- and with the Floquet certificate when the cycle is what fails.
  local cycle_fails = row.ran and row.valid and not row.stable
  if not row.passes and row.ran then
    local rescued = a:copy()
    local what = "rescue: " .. simplex(rescued, g, not row.valid, cycle_fails, o)
    a = keep_if_nearer(row, a, rescued, g, what, o)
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
    -- The variant's run options (its step) go into b; o stays the
    -- recipe's, so the simplex and the judge keep its threads, quiet and
    -- budget (a:tune counts these evaluations too).
    local vo = { dt = b.dt }
    variant.v.apply(b, vo)
    b.dt = vo.dt
    local what = "on " .. variant.v.name .. ": " .. simplex(b, g, variant.invalid, variant.unstable, o)
    local moved = a:copy()
    moved[g] = b[g]
    if g == "trot" then moved.fore.stiffness, moved.hind.stiffness = b.fore.stiffness, b.hind.stiffness end
    a = keep_if_nearer(row, a, moved, g, what, o)
  end
  return a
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
local function attempt(base, g, springs, try, start, o)
  local a, set, from
  if start == "stored" then
    a, set, from = base:copy(), "stored", string.format("%s's stored %s", base.name, g)
  elseif type(start) == "table" then
    a, set = starting.transfer(start, base, g, "size"), start.name
    from = string.format("%s's %s (gait.transfer)", start.name, g)
  else
    a, set = starting.starting(base, g, start)
    from = string.format("gait.starting (set %s)", set)
  end
  if springs then a.fore.stiffness, a.hind.stiffness = springs[1], springs[2] end
  local row = { animal = base.name, gait = g, set = set, from = from, stages = {}, try = try }
  local wide, best = nil, nil
  if type(start) == "table" or start == "stored" then wide, best = around(a, g, start == "stored", o)
  else wide = wide_ranges(a, g) end

  searches(a, g, row, wide, best, try, o)
  local t0 = core.wall_clock()
  local untrimmed = a:copy()
  row.trim = trim(a, g, o)
  judge(a, g, row, o)
  if not row.passes and row.trim ~= "" then
    -- A trim that lost the gait (gait.cycle's certificate can disagree
    -- with the search's at a non-smooth orbit) is undone if the gait
    -- passed without it.
    local before = {}
    judge(untrimmed, g, before, o)
    if before.passes then
      a = untrimmed
      take_judgement(row, before)
      row.trim = row.trim .. "; undone"
    end
  end
  a = rescues(a, g, row, o)
  row.trim_wall = core.wall_clock() - t0
  return row, a
end

-- The walk, the reach's last step for a gait its rounds left failing: a
-- random walk from the gait, every candidate a Gaussian step of about half
-- the controller's parameters (0.015 rad in a touchdown angle, 5 % of the
-- value elsewhere, times the phase's width), kept when it lowers a cost
-- that is smooth across the validity checks: each strict shortfall by its
-- size (a foot below the ground over 0.15 % of L0, the gallop's flight,
-- gaps, lags and duty factor short of theirs with a margin, the speed
-- beyond 1.2 %), the cycle's max |multiplier| beyond 0.88 for every gait
-- that runs, valid or not, in the base and, once it is near, in each of
-- the acceptance's variants, and near passing the acceptance's failed
-- checks.
-- The GA's objective certifies only valid gaits, so a search there walks
-- toward clearance blind to the stability it loses on the way; the
-- chipmunk's gallops of seed 1 were found so 0.8 % of L0 deep at max
-- |multiplier| 0.97, and the walk from there reached clear, stable
-- gallops (doc/research-log.md, 2026-12-24).  Phases of widths 1, 0.5 and
-- 0.3; stops at the first gait the acceptance passes.  Returns the gait
-- reached (a copy), whether it passes, the steps taken, its cost and the
-- cost it started from.
M.walk_defaults = { phases = { { width = 1, evaluations = 3000 }, { width = 0.5, evaluations = 1500 },
                               { width = 0.3, evaluations = 1500 } } }
local walk_names = { "hip_target", "shoulder_target", "retract_speed", "gain", "hind_target", "fore_target", "period",
  "fore_delay", "delay", "lengthen_at", "lengthen_at_fore", "swing_length", "pd.hip", "pd.shoulder" }
local function walk(a, g, o, z)
  z = z or M.walk_defaults
  local L0 = a.leg_length
  -- Its own generator (xorshift64*), so the walk is the same for a seed
  -- whatever else drew from math.random.
  local state = (o.seed or 1) * 0x9E3779B97F4A7C15 + 7001
  local function uniform()
    state = state ~ (state >> 12); state = state ~ (state << 25); state = state ~ (state >> 27)
    return (((state * 0x2545F4914F6CDD1D) >> 11) + 0.5) / 2 ^ 53
  end
  local function gauss() return math.sqrt(-2 * math.log(uniform())) * math.cos(2 * math.pi * uniform()) end
  local names, sd = {}, {}
  for _, n in ipairs(walk_names) do
    local ok, t, k = pcall(problem.slot, a, g, n)
    if ok and t and type(t[k]) == "number" and (t[k] ~= 0 or n:match("target")) then
      names[#names + 1] = n
      sd[n] = (n == "hip_target" or n == "shoulder_target") and 0.015 or 0.05 * math.abs(t[k])
    end
  end
  -- The shortfalls of one run (dt: a variant's step), speed only in the base.
  local function shortfall(b, dt, base)
    local ok, r = pcall(run.run, b, g, { strides = 20, dt = dt })
    spent(o, 1)
    if not ok or r.status ~= "ok" then return 20 end
    local v = r.validity
    local depth = math.max(v.swing_depth, v.touchdown_depth) / L0
    local c = 10 * math.max(0, depth - 0.0015) / 0.01 + (r.periodic and 0 or 3)
    local gg = v.gallop
    if g == "gallop" and gg then
      c = c + math.max(0, 0.07 - gg.flight_min) / 0.05 * 2 + math.max(0, 0.065 - gg.gap_min) / 0.05 * 2 +
          math.max(0, 0.02 - gg.lag_min) / 0.01 + math.max(0, gg.duty_max - 0.47) / 0.03 + (gg.order and 0 or 2)
    end
    c = c + (v.full_length and 0 or 2) + (v.touchdowns_retracting and 0 or 2) + (r.valid_strict and 0 or 1)
    if base then c = c + math.max(0, math.abs(relerr(r.speed, b[g].speed)) - 0.012) / 0.01 end
    local mu = 2
    if c < 12 then
      local okc, cy = pcall(cycle.cycle, b, g, { dt = dt, threads = o.threads })
      spent(o, 1)
      if okc and cy.found then mu = cy.max_multiplier end
    end
    return c + 5 * math.max(0, mu - 0.88)
  end
  -- The base's shortfalls, then (once the base is near) each variant's,
  -- an unrun variant counted at 1.5; near passing the acceptance's failed
  -- checks, which also compare the variants' measures with the base's.
  local function cost(b)
    local c = shortfall(b, b.dt, true)
    if c >= 1 then return c + 1.5 * #acceptance.variants, false end
    for _, var in ipairs(acceptance.variants) do
      local vb, vo = b:copy(), { dt = b.dt }
      var.apply(vb, vo)
      c = c + shortfall(vb, vo.dt, false)
    end
    if c >= 1 then return c, false end
    local verdict = acceptance.acceptance(b:copy(), g, { threads = o.threads })
    spent(o, JUDGE)
    local failed = 0
    for _, ck in ipairs(verdict.checks) do if not ck.pass then failed = failed + 1 end end
    return c + 0.3 * failed, failed == 0
  end
  local best = a:copy()
  local bc, passes = cost(best)
  local c0, n = bc, 0
  for _, ph in ipairs(z.phases) do
    for _ = 1, ph.evaluations do
      if passes or not afford(o, 2 + JUDGE) then break end
      local b = best:copy()
      for _, nm in ipairs(names) do
        if uniform() < 0.5 then
          local t, k = problem.slot(b, g, nm)
          local x = t[k] + ph.width * sd[nm] * gauss()
          if nm:match("^lengthen_at") then x = math.min(x, 1) end
          t[k] = x
        end
      end
      n = n + 1
      local c, p = cost(b)
      if c < bc then best, bc, passes = b, c, p end
    end
  end
  return best, passes, n, bc, c0
end
M.walk = walk

-- The reach, for a gait that every attempt left failing (search_all runs
-- it on the nearest attempt only then, so no gait that passes within its
-- attempts is searched otherwise): rounds of a GA at half the width of
-- stage 1's ranges either side of the gait, those ranges centred anew on
-- each round's best, so the walk can go beyond any one range (the swing
-- stage's +-0.06 and the rescue's +-0.1 in the lengthening points and
-- touchdown angles), scored as the swing stage (the certificate, the
-- speed weighted less); the gait itself is the GA's first candidate, so
-- no round ends worse than it began.  The chipmunk's gallops of seed 1
-- fly 10-12 % of every stride but land the second hind foot 4.6 % of L0
-- below the ground (it waits at full length for the first to pass the
-- perpendicular); the rescue's simplex, repeated from its own best, stays
-- there; rounds of this search took it to 0.8 % in eleven (flying 14.5 %),
-- still short of the 0.2 % allowed (doc/research-log.md, 2026-12-24).  The
-- rounds go on while a round lowers the cost by at least `gain` and the
-- cost is that of an invalid, aperiodic or unstable gait (1 and above), at
-- most `rounds`; then the trim, the acceptance and the rescues, as in an
-- attempt.  Kept if it passes or comes nearer to passing than row; row
-- takes its judgement.  Returns the gait kept and the reach's record
-- (nil when row passes: nothing runs).
M.reach_defaults = { population = 40, generations = 20, stall = 10, width = 0.5, rounds = 8, gain = 0.002,
                     walk = M.walk_defaults.phases }
local function reach(a, g, row, o, z)
  if row.passes then return a, nil end
  z = z or M.reach_defaults
  local t0 = core.wall_clock()
  local b = a:copy()
  local rec = { costs = {}, evaluations = 0 }
  local cost = math.huge
  for k = 1, z.rounds do
    local wide, best = around(b, g, true, o)
    local ranges = narrowed(wide, best, z.width)
    local gens = generations(o, z.population, z.generations)
    if gens < 1 then break end
    local s = search.search(b, g, {
      params = ranges, population = z.population, generations = gens, strides = 20, settle = 10,
      target = 0.15, stall = z.stall, stability = true, w_speed = 10, w_k_leg = g == "trot" and 1 or nil,
      strict = true, seed = o.seed + 5000 + 100 * k, threads = o.threads, quiet = o.quiet,
    })
    spent(o, s.evaluations + (s.run and 1 or 0))
    rec.evaluations = rec.evaluations + s.evaluations
    rec.ranges = ranges
    local gained = s.cost < cost - z.gain
    if s.cost <= cost then s:apply(b) cost = s.cost end
    rec.costs[#rec.costs + 1] = s.cost
    if not gained or cost < 1 then break end
  end
  local r = { trim = "" }
  r.trim = trim(b, g, o)
  judge(b, g, r, o)
  b = rescues(b, g, r, o)
  local walked
  if not r.passes and z.walk then
    local w, _, wn, wc = walk(b, g, o, { phases = z.walk })
    local wr = { trim = r.trim }
    judge(w, g, wr, o)
    walked = string.format("walk: %d steps, cost %.3g%s", wn, wc, wr.passes and ", passes" or "")
    if wr.passes or wr.miss < r.miss then b, r = w, wr else walked = walked .. ", not kept" end
  end
  local costs = {}
  for i, c in ipairs(rec.costs) do costs[i] = string.format("%.3g", c) end
  local what = string.format("reach: %d rounds (costs %s)%s", #rec.costs, table.concat(costs, ", "),
    r.trim ~= "" and ", then " .. r.trim or "") .. (walked and ", then " .. walked or "")
  rec.passes, rec.best, rec.why = r.passes, b, r.why
  a = keep_judged(row, a, b, r, what)
  rec.wall = core.wall_clock() - t0
  row.reach = rec
  return a, rec
end

-- The rule's choice along the family of a gait that passes
-- (lua/gait/rule.lua: the trot's springs to the k_leg nearest Farley's, the
-- gallop's clock to the smallest max |multiplier|; +-10 % in two levels of
-- nine points, to 0.6 %), stepped back until the acceptance passes again.  Returns the animal kept; row takes its
-- judgement and the polish's report (row.polish).
local function choose(a, g, row, o)
  local judged = {}
  local b, rep = rule.polish(a, g, { threads = o.threads, levels = 2, accept = function(c)
    local r = {}
    judge(c, g, r, o)
    judged[c] = r
    return r.passes
  end })
  if rep.moved then
    take_judgement(row, judged[b])
    row.verdict = judged[b].verdict
  end
  row.polish = rep
  return b
end

-- a:tune's budget: seconds of wall time or { evaluations = N }.  left()
-- keeps back one acceptance, the verdict on what the step being sized
-- finds.  In seconds, evaluations are converted at the slowest rate any
-- step so far ran at (the first acceptance, which always runs, gives the
-- first one), not the mean: a gait that falls early is judged fast, and a
-- search around it runs many candidates to the end.  A step is sized to
-- end within the budget, never cut short, so the end can pass it by what
-- that estimate misses.
local function new_budget(spec)
  local now = core.wall_clock()
  local b = { used = 0, t0 = now, last = now, rate = 0 }
  if type(spec) == "number" then b.seconds = spec else b.evaluations = spec.evaluations end
  function b.spend(self, n)
    local t = core.wall_clock()
    self.used = self.used + n
    if n > 0 then self.rate = math.max(self.rate, (t - self.last) / n) end
    self.last = t
  end
  function b.left(self)
    if self.evaluations then return self.evaluations - self.used - JUDGE end
    if self.used == 0 then return math.huge end
    local wall = core.wall_clock() - self.t0
    return math.floor((self.seconds - wall) / math.max(self.rate, wall / self.used)) - JUDGE
  end
  return b
end

local tune_opts = { budget = true, seed = true, threads = true, quiet = true }

local function whole(v, lo) return math.type(v) == "integer" and v >= lo or
  type(v) == "number" and v == math.floor(v) and v >= lo and v < 2 ^ 31 end

local function check_tune(a, g, opts)
  local function bad(fmt, ...) error(string.format("a:tune: " .. fmt, ...), 4) end
  if getmetatable(a) ~= animal.Animal then
    bad("expected an animal (call it as a:tune(gait, opts)), got %s", type(a))
  end
  if g ~= "trot" and g ~= "gallop" then bad("gait: expected \"trot\" or \"gallop\", got %s", tostring(g)) end
  if type(rawget(a, g)) ~= "table" then bad("gait: %s has no %s parameters", tostring(a.name), g) end
  if opts == nil then opts = {} end
  if type(opts) ~= "table" then bad("opts: expected a table, got %s", type(opts)) end
  for k in pairs(opts) do
    if not tune_opts[k] then bad("unknown option %s (expected budget, seed, threads, quiet)", tostring(k)) end
  end
  local budget = opts.budget == nil and 120 or opts.budget
  if type(budget) == "number" then
    -- 0 s: the acceptance of the gait as it is, which always runs (a
    -- driver's share of a total can run out).
    if not (budget >= 0 and budget < math.huge) then
      bad("budget: expected seconds >= 0 (or { evaluations = N }), got %s", tostring(budget))
    end
  elseif type(budget) == "table" then
    for k in pairs(budget) do
      if k ~= "evaluations" then bad("budget: unknown field %s (expected { evaluations = N })", tostring(k)) end
    end
    if not whole(budget.evaluations, JUDGE) then
      bad("budget.evaluations: expected a whole number >= %d (one acceptance: the base run and its %d variants), got %s",
        JUDGE, JUDGE - 1, tostring(budget.evaluations))
    end
  else
    bad("budget: expected seconds (a number) or { evaluations = N }, got %s", type(budget))
  end
  if opts.seed ~= nil and not whole(opts.seed, 1) then
    bad("seed: expected a whole number >= 1, got %s", tostring(opts.seed))
  end
  if opts.threads ~= nil and not whole(opts.threads, 1) then
    bad("threads: expected a whole number >= 1, got %s", tostring(opts.threads))
  end
  return budget, opts
end

-- rep = a:tune(g, opts): the recipe from the animal's present gait, for an
-- animal nobody tuned (gait.allometric, gait.scale, a user's own).  First
-- the acceptance of the gait as it is; then the trim, the rescue and the
-- rescue on a failing variant, each kept when it brings the gait nearer to
-- passing; then, while the budget lasts, the stages from the best so far
-- (stage 1 left out, as for a donor's gait: it already runs), each round
-- with new seeds, followed by the trim and the rescues again.  Stops at
-- the first gait that passes.  Only a[g] and, in the trot, the limb
-- springs are searched (the trot sets them, by k_leg, as in search_all);
-- they are written into a only when the gait found passes.
local function tune(a, g, opts)
  local spec
  spec, opts = check_tune(a, g, opts)
  local o = { seed = opts.seed or 1, threads = opts.threads, quiet = opts.quiet ~= false, budget = new_budget(spec) }
  local t0 = core.wall_clock()
  local steps = {}
  local best, row = a:copy(), {}
  judge(best, g, row, o)
  steps[1] = "as it is: " .. (row.passes and "passes" or row.why)
  -- Keeps (b, r) when it is nearer to passing than the best so far.
  local function consider(b, r, what)
    local kept = r.passes or r.miss < row.miss
    if kept then best, row = b, r end
    steps[#steps + 1] = string.format("%s: %s%s", what, r.passes and "passes" or r.why, kept and "" or " (not kept)")
    return kept
  end
  -- The trim and the two rescues of attempt(), on cur (judged as cur_row),
  -- each from the last one that came nearer.
  local function polish(cur, cur_row)
    local function step(b, what)
      local r = {}
      judge(b, g, r, o)
      if consider(b, r, what) or r.miss < cur_row.miss then cur, cur_row = b, r end
    end
    if not cur_row.passes and afford(o, 1 + JUDGE) then
      local b = cur:copy()
      local what = trim(b, g, o)
      if what ~= "" then step(b, "trim: " .. what) end
    end
    if not cur_row.passes and cur_row.ran and afford(o, JUDGE + 1) then
      local b = cur:copy()
      local what = simplex(b, g, not cur_row.valid, cur_row.valid and not cur_row.stable, o)
      if what ~= "no simplex: budget" then step(b, "rescue: " .. what) end
    end
    local variant = not cur_row.passes and cur_row.verdict and failing_variant(cur_row.verdict)
    if variant and afford(o, JUDGE + 1) then
      local b = cur:copy()
      local vo = { dt = b.dt }
      variant.v.apply(b, vo)
      b.dt = vo.dt
      local what = simplex(b, g, variant.invalid, variant.unstable, o)
      if what ~= "no simplex: budget" then
        local moved = cur:copy()
        moved[g] = b[g]
        if g == "trot" then moved.fore.stiffness, moved.hind.stiffness = b.fore.stiffness, b.hind.stiffness end
        step(moved, "on " .. variant.v.name .. ": " .. what)
      end
    end
  end
  if not row.passes then polish(best, row) end
  local try = 1
  while not row.passes and afford(o, stages[g][2].population + 1) do
    local b = best:copy()
    local srow = { stages = {} }
    local wide, from = around(b, g, true, o)
    searches(b, g, srow, wide, from, try, o)
    if #srow.stages == 0 then break end
    local r = {}
    judge(b, g, r, o)
    local names = {}
    for _, st in ipairs(srow.stages) do names[#names + 1] = string.format("%s %.3g", st.name, st.cost) end
    consider(b, r, string.format("stages (seeds of try %d): %s", try, table.concat(names, ", ")))
    if not r.passes then polish(b, r) end
    try = try + 1
  end
  local failing = {}
  for _, c in ipairs(row.verdict.checks) do if not c.pass then failing[#failing + 1] = c.name end end
  if row.passes then
    local found = best:copy()
    a[g] = found[g]
    if g == "trot" then a.fore.stiffness, a.hind.stiffness = found.fore.stiffness, found.hind.stiffness end
  end
  return { passed = row.passes == true, failing = failing, seconds = core.wall_clock() - t0,
           evaluations = o.budget.used, seed = o.seed, budget = spec, steps = steps,
           best = not row.passes and best or nil }
end

M.stages, M.wide_ranges, M.narrowed, M.relerr, M.moves_from = stages, wide_ranges, narrowed, relerr, moves_from
M.k_leg_moves = k_leg_moves
M.trim, M.simplex, M.judge, M.failing_variant, M.take_judgement = trim, simplex, judge, failing_variant, take_judgement
M.around, M.searches, M.attempt, M.tune, M.choose = around, searches, attempt, tune, choose
M.reach, M.rescues = reach, rescues

-- The order search_all searches animals in: the heaviest first, equal
-- masses in the order given.  An animal may start from the gait of one
-- searched before it of nearly its size (search_all's donors), so the
-- order is part of the run: the six named in any order are the run of
-- all six.  wanted: { { name = ... }, ... } (sorted in place); mass_of:
-- name -> kg.
function M.heaviest_first(wanted, mass_of)
  local mass, given = {}, {}
  for i, w in ipairs(wanted) do mass[w], given[w] = mass_of(w.name), i end
  table.sort(wanted, function(x, y)
    if mass[x] ~= mass[y] then return mass[x] > mass[y] end
    return given[x] < given[y]
  end)
  return wanted
end

-- An animal's method, added here since this module requires the animal's
-- (through the searches) and not the other way round.
animal.methods.tune = tune

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "a:tune", "rep = a:tune(\"trot\"|\"gallop\", { budget = seconds | { evaluations = N }, seed, threads, quiet })",
    "search_all's recipe from the animal's present gait until it passes gait.acceptance or the budget (default 120 s) ends",
    "The acceptance of the gait as it is, then the trim, the simplex rescue and the rescue on a failing variant, then\n" ..
    "rounds of the stable and swing stages from the best so far (new seeds each round), each followed by the trim and\n" ..
    "the rescues. rep = { passed, failing (names of the checks that fail), seconds, evaluations, seed, steps }; an\n" ..
    "evaluation is one run (with its certificate when asked): a candidate, a simplex point, an acceptance case.\n" ..
    "When it passes, a's gait (and for the trot the limb springs) are set in place; otherwise a is unchanged and\n" ..
    "rep.best holds the nearest gait found (a copy of the animal).  A budget in seconds sizes each step by the time\n" ..
    "evaluations took so far; { evaluations = N } is kept exactly (at least 5: one acceptance).")
end

return M
