-- The rule that chooses the stored gait among those that pass.
--
--   i, why = gait.pick(candidates, g)     -- among attempts that pass
--   b, rep = gait.polish(a, g, opts)      -- along the gait's family
--
-- The search stops at a candidate that passes the acceptance, which is one
-- of many: a family of passing cycles runs through it, and other seeds find
-- other basins.  The rule says which one is the model's gait, and targets
-- nothing the paper did not.  Herr, Huang & McMahon (2002) tuned the trot
-- for periodic running and Farley's k_leg; of the gallop they wrote that the
-- timing of the limbs "was crucial to stability and changed with the size of
-- the model, suggesting that neural pattern generators ... might be tuned
-- for stability as a function of body size".  So:
--
--   trot:   the passing gait whose k_leg is closest to Farley's 0.715 M^0.67
--           kN/m (body-support k_leg), walked along the limb springs;
--   gallop: the passing gait that is most stable (smallest max |multiplier|),
--           walked along the gallop clock's frequency.
--
-- Stride frequency, excursion and duty factor are outputs, never scores.
--
-- polish walks gait.family over [1 - width, 1 + width] of the parameter
-- (levels times, each level over the neighbouring grid steps of the last
-- one's best point, so the resolution is width * (2 / (points - 1))^levels),
-- scores every stable, valid cycle, and then steps back inside the
-- acceptance: the best point is judged by opts.accept, and when it fails,
-- the points between it and the start that score better than the start,
-- nearest the best first, up to opts.tries in all; when none passes the
-- start is kept (it passed).  The
-- family holds the start's speed at every point, so the walk does not trade
-- the speed target for the score.
local family = require "gait.family"
local problem = require "gait.problem"

local M = {}
local format = string.format

-- What each gait's rule minimises on a family point (nil: not scored) and
-- the parameter its family walks.
M.rules = {
  trot = {
    what = "|k_leg / Farley's - 1|",
    param = "k_leg",
    score = function(p) return p.k_leg_ratio and math.abs(p.k_leg_ratio - 1) or nil end,
  },
  gallop = {
    what = "max |multiplier|",
    param = "stride_frequency",
    score = function(p) return p.max_multiplier end,
  },
}

local function rule_of(g, who)
  local r = M.rules[g]
  if not r then error(format('%s: gait: expected "trot" or "gallop", got %s', who, tostring(g)), 3) end
  return r
end

-- The score of a candidate (an attempt's row or a family point) by gait
-- g's rule: rows carry dk (k_leg relative to Farley's) and mu.
local function candidate_score(c, g)
  if g == "trot" then
    local dk = c.dk or (c.k_leg_ratio and c.k_leg_ratio - 1)
    return dk and math.abs(dk) or nil
  end
  return c.mu or c.max_multiplier
end

-- Among candidates (each { passes =, dk = | k_leg_ratio =, mu = |
-- max_multiplier = }), the index of the one the rule keeps: only those
-- that pass count; the lowest score, the first on a tie (the order the
-- recipe tried them).  nil and a reason when none passes.
function M.pick(candidates, g)
  rule_of(g, "gait.pick")
  if type(candidates) ~= "table" then error("gait.pick: candidates: expected a list, got " .. type(candidates), 2) end
  local best, best_score
  for i, c in ipairs(candidates) do
    local s = c.passes and candidate_score(c, g)
    if s and s == s and (not best_score or s < best_score) then best, best_score = i, s end
  end
  if not best then return nil, "no candidate passes" end
  return best, format("%s %.4g, the lowest of %d", M.rules[g].what, best_score, #candidates)
end

local function copy(a)
  if type(a.copy) == "function" then return a:copy() end
  local b = {}
  for k, v in pairs(a) do b[k] = v end
  return b
end

local known = { width = true, points = true, levels = true, tries = true, accept = true, threads = true,
                param = true, score = true, speed = true }

-- Gait g of a (or, with g = "hopper", the hopper's spec with opts.param and
-- opts.score) polished by the rule.  opts.accept(b) -> passes: the judge
-- (the recipe's: gait.acceptance); without one every stable, valid point
-- is accepted.  Returns the chosen animal (a copy; a is left as it was)
-- and a report { moved, value, score, start_score, resolution, cycles,
-- tried, why }, value being the chosen point's parameter relative to a's
-- (a factor for k_leg and stride_frequency).
function M.polish(a, g, opts)
  opts = opts or {}
  if type(opts) ~= "table" then error("gait.polish: opts: expected a table, got " .. type(opts), 2) end
  for k in pairs(opts) do
    if not known[k] then error("gait.polish: opts: unknown option '" .. tostring(k) .. "'", 2) end
  end
  local r = g == "hopper" and { param = opts.param, score = opts.score, what = "score" } or rule_of(g, "gait.polish")
  local param, score = opts.param or r.param, opts.score or r.score
  if type(param) ~= "string" or type(score) ~= "function" then
    error("gait.polish: the hopper needs opts.param and opts.score", 2)
  end
  local width, points, levels, tries = opts.width or 0.1, opts.points or 9, opts.levels or 1, opts.tries or 3
  if not (type(width) == "number" and width > 0 and width < 1) then
    error("gait.polish: width: expected a number in (0, 1), got " .. tostring(width), 2)
  end
  for _, c in ipairs{ { "points", points, 3 }, { "levels", levels, 1 }, { "tries", tries, 1 } } do
    if math.type(c[2]) ~= "integer" or c[2] < c[3] then
      error(format("gait.polish: %s: expected a whole number >= %d, got %s", c[1], c[3], tostring(c[2])), 2)
    end
  end
  if opts.accept ~= nil and type(opts.accept) ~= "function" then
    error("gait.polish: accept: expected a function(animal) -> passes, got " .. type(opts.accept), 2)
  end

  -- A factor parameter is walked relative to the current animal (base 1);
  -- a plain one (the hopper's, a path) around its value.
  local factor = param == "k_leg" or param == "stride_frequency"
  local function value_of(b)
    if g == "hopper" then return b[param] or 0 end
    local top, rest = param:match("^(%a+)%.(.+)$")
    local t, k = problem.slot(b, g, top == g and rest or param)
    return t[k]
  end
  local rep = { cycles = 0, tried = 0, param = param, rule = r.what }
  local cur, scale, best_score, best_value = copy(a), 1, nil, nil
  local start_value
  -- The stable, valid points met, each with its animal and its value
  -- relative to a's (start: 1 for a factor, the start's value else).
  local seen = {}
  for level = 1, levels do
    local f0 = factor and 1 or value_of(cur)
    local w = width * scale * (factor and 1 or math.max(math.abs(f0), 1))
    local fo = { param = param, points = points, threads = opts.threads, from = f0 - w, to = f0 + w,
                 speed = g ~= "hopper" and (opts.speed or rep.speed) or nil }
    local f = family.family(cur, g, fo)
    rep.cycles = rep.cycles + (f.cycles or 0)
    if level == 1 then
      start_value = factor and 1 or f.base
      rep.speed = f.target_speed
    end
    local here, here_score
    for _, p in ipairs(f.points) do
      local s = p.found and p.valid and p.stable and score(p)
      if s and s == s then
        local b = f:apply(copy(cur), p)
        local v = factor and (best_value or 1) * p.value or p.value
        seen[#seen + 1] = { animal = b, score = s, value = v, point = p }
        if not here_score or s < here_score then here, here_score = #seen, s end
        if math.abs(p.value - f0) <= 1e-12 * math.max(1, math.abs(f0)) and level == 1 then rep.start_score = s end
      end
    end
    if not here then
      rep.why = level == 1 and "no stable, valid cycle on the family" or rep.why
      break
    end
    -- The best point is now known to within half of this level's step,
    -- whether or not it moved.
    scale = scale * 2 / (points - 1)
    if best_score and here_score >= best_score then break end
    best_score, best_value = here_score, seen[here].value
    cur = seen[here].animal
  end
  rep.resolution = width * scale * (factor and 1 or math.max(math.abs(start_value or 1), 1))
  if not best_score then
    rep.moved, rep.value, rep.score = false, start_value, rep.start_score
    return copy(a), rep
  end

  if math.abs(best_value - start_value) <= 1e-12 * math.max(1, math.abs(start_value)) then
    rep.moved, rep.value, rep.score = false, start_value, best_score
    rep.why = format("the start is the family's best (%s %.4g)", r.what, best_score)
    return copy(a), rep
  end
  -- Back inside the acceptance: the best, then the points between it and
  -- the start, nearest the best first.
  local order = {}
  local function between(v) return (v - best_value) * (start_value - best_value) > 0 end
  -- Only points the rule prefers to the start: stepping back never keeps
  -- a point it scores worse (the score need not be monotone along the
  -- family).
  local function better(s) return not rep.start_score or s.score < rep.start_score end
  for _, s in ipairs(seen) do
    if s.value == best_value and s.score == best_score then table.insert(order, 1, s)
    elseif between(s.value) and math.abs(s.value - start_value) > 1e-12 and better(s) then order[#order + 1] = s end
  end
  table.sort(order, function(x, y)
    return math.abs(x.value - best_value) < math.abs(y.value - best_value)
  end)
  for _, s in ipairs(order) do
    if rep.tried >= tries then break end
    rep.tried = rep.tried + 1
    if not opts.accept or opts.accept(s.animal) then
      rep.moved, rep.value, rep.score = true, s.value, s.score
      rep.why = format("%s %.4g at %s %s %.6g (start %.4g)", r.what, s.score, param, factor and "x" or "=",
                       s.value, rep.start_score or 0 / 0)
      return s.animal, rep
    end
  end
  rep.moved, rep.value, rep.score = false, start_value, rep.start_score
  rep.why = format("the best %d points fail the acceptance; the start is kept", rep.tried)
  return copy(a), rep
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.pick", "i, why = gait.pick(candidates, \"trot\"|\"gallop\")",
    "the candidate the stored-gait rule keeps among those that pass: trot k_leg closest to Farley's, gallop smallest max |multiplier|")
  pcall(help.register, "gait.polish", "b, rep = gait.polish(animal, \"trot\"|\"gallop\", { accept =, width = 0.1, points = 9, levels = 1, tries = 3 })",
    "walks the gait's family (trot: the limb springs, gallop: the clock) to the point the rule prefers, then steps back until accept(b) passes",
    "rep: moved, value (factor on the parameter), score, start_score, resolution, cycles, tried, why.\n" ..
    "The hopper: gait.polish(spec, \"hopper\", { param = \"lift_gain\", score = function(p) ... end }).")
end

return M
