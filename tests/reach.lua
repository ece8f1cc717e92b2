-- The recipe's reach (lua/gait/recipe.lua, recipe.reach): the stage that
-- runs only when every attempt at a gait has failed.  Its entry condition,
-- its ranges against the swing stage's and the rescue's, and its rounds on
-- a failing gait, kept small by a budget (so each step is sized to it).
local T = require "gait.test"
local recipe = require "gait.recipe"
local refine = require "gait.refine"

-- A budget that counts what the recipe's steps spend and always has
-- `left` evaluations left (recipe's o.budget: left(), spend(n)).
local function counting(left)
  return { used = 0, left = function() return left end, spend = function(self, n) self.used = self.used + n end }
end

T.test("recipe.reach: a gait that passes is left as it is, and nothing runs", function()
  local a = gait.animal("chipmunk")
  local o = { seed = 1, threads = 1, quiet = true, budget = counting(10 ^ 6) }
  local row = { passes = true, trim = "", miss = 0 }
  local b, rec = recipe.reach(a, "gallop", row, o)
  T.equal(b, a, "the same animal back")
  T.equal(rec, nil, "no record: the reach did not run")
  T.equal(o.budget.used, 0, "no evaluation spent")
  T.equal(row.trim, "", "the row's log untouched")
end)

T.test("recipe.reach: its ranges reach beyond the swing stage's and the rescue's, around the gait", function()
  local a = gait.animal("chipmunk")
  local o = { seed = 1, threads = 1, quiet = true }
  local wide, best = recipe.around(a, "gallop", true, o)
  local r = recipe.narrowed(wide, best, recipe.reach_defaults.width)
  local swing = recipe.narrowed(wide, best, recipe.stages.gallop[3].width, recipe.stages.gallop[3].params)
  local rescue = refine.refine_defaults(a, "gallop", true)
  for _, name in ipairs{ "lengthen_at", "hip_target", "shoulder_target", "period", "fore_delay" } do
    local lh, v = r[name], a.gallop[name]
    T.truthy(lh and lh[1] <= v and v <= lh[2], name .. ": the gait's own value inside the reach's range")
    if swing[name] then
      T.less(swing[name][2] - swing[name][1], lh[2] - lh[1], name .. ": wider than the swing stage's")
    end
    if rescue[name] then
      T.less(rescue[name][2] - rescue[name][1], lh[2] - lh[1], name .. ": wider than the rescue's")
    end
  end
  -- The chipmunk's hind legs cleared the ground once they lengthened at
  -- 0.9 of the swing from 0.53 (doc/research-log.md): from a gait at 0.53
  -- the swing stage and the rescue stop short of 0.7, one round of the
  -- reach goes past it, and a round centred where that one's range ends
  -- reaches 0.9.
  local b = a:copy()
  b.gallop.lengthen_at = 0.53
  local function top(c, width, only)
    local w, bb = recipe.around(c, "gallop", true, o)
    return recipe.narrowed(w, bb, width, only).lengthen_at[2]
  end
  T.less(top(b, recipe.stages.gallop[3].width, recipe.stages.gallop[3].params), 0.7)
  T.less(refine.refine_defaults(b, "gallop", true).lengthen_at[2], 0.7)
  local one = top(b, recipe.reach_defaults.width)
  T.less(0.7, one)
  b.gallop.lengthen_at = one
  T.less(0.9, top(b, recipe.reach_defaults.width))
end)

T.test("recipe.reach: on a failing gait, rounds while the cost falls, never worse, then judged and kept if nearer", function()
  if os.getenv("GAIT_SANITIZED") == "1" then
    T.skip("certified runs of a GA and an acceptance under the sanitizers: the plain run checks them; " ..
           "the entry and the ranges are checked here")
  end
  -- The chipmunk's gallop with its hind legs lengthening early in the
  -- swing: judged first, as search_all judges an attempt.
  local a = gait.animal("chipmunk")
  a.gallop.lengthen_at = 0.53  -- the hind swing feet then go below the ground
  local o = { seed = 1, threads = 1, quiet = true, budget = counting(12) }
  local row = { trim = "" }
  recipe.judge(a, "gallop", row, o)
  T.truthy(not row.passes, "the constructed gait fails: " .. tostring(row.why))
  local miss0 = row.miss
  -- One round at most when no round can gain enough; the budget keeps the
  -- GA at two generations of 4 and leaves out the trim's search and the simplex.
  local z = { population = 4, generations = 3, stall = 1, width = 0.5, rounds = 3, gain = math.huge }
  o.budget = counting(12)
  local b, rec = recipe.reach(a, "gallop", row, o, z)
  T.truthy(rec, "the reach ran on a failing gait")
  T.equal(#rec.costs, 1, "a round that cannot gain `gain` is the last")
  T.less(0, rec.evaluations)
  T.truthy(row.trim:find("^reach: 1 rounds"), row.trim)
  T.truthy(row.miss <= miss0, "the row's judgement is never further from passing than before")
  T.equal(row.trim:find("not kept", 1, true) ~= nil, b == a, "kept unless not nearer: " .. row.trim)
  -- With gain 0 the rounds go on while the cost falls, each no worse than the last.
  local row2 = { trim = "" }
  recipe.judge(a, "gallop", row2, o)
  z.gain, z.rounds = 0, 2
  o.budget = counting(12)
  local _, rec2 = recipe.reach(a, "gallop", row2, o, z)
  for i = 2, #rec2.costs do T.less(rec2.costs[i], rec2.costs[i - 1] + 1e-12, "round " .. i .. " no worse") end
  for i = 2, #rec2.costs - 1 do T.less(rec2.costs[i], rec2.costs[i - 1], "round " .. i .. " gained, so a next ran") end
  T.less(#rec2.costs, z.rounds + 1)
  -- With a walk: its steps after the rounds, in the row's log.
  local row3 = { trim = "" }
  recipe.judge(a, "gallop", row3, o)
  z.gain, z.rounds, z.walk = math.huge, 1, { { width = 1, evaluations = 2 } }
  o.budget = counting(12)
  local _, rec3 = recipe.reach(a, "gallop", row3, o, z)
  T.truthy(rec3, "the reach ran")
  T.truthy(row3.trim:find("walk: 2 steps", 1, true), row3.trim)
  T.truthy(row3.miss <= miss0, "never further from passing")
end)

T.test("recipe.walk: no step ends above where it started, and a gait that passes stops it at once", function()
  if os.getenv("GAIT_SANITIZED") == "1" then
    T.skip("certified runs and acceptances under the sanitizers: the plain run checks them")
  end
  local o = { seed = 1, threads = 1, quiet = true }
  -- A failing gallop (hind swing feet below the ground): a few steps,
  -- each kept only when it lowers the cost.
  local a = gait.animal("chipmunk")
  a.gallop.lengthen_at = 0.53
  local b, passes, n, cost, c0 = recipe.walk(a, "gallop", o, { phases = { { width = 1, evaluations = 4 } } })
  T.equal(n, 4, "every step taken")
  T.truthy(not passes, "four steps do not make it pass")
  T.less(cost, c0 + 1e-12, "the walk's gait no costlier than the start")
  T.truthy(b ~= a, "a copy, the animal untouched")
  T.equal(a.gallop.lengthen_at, 0.53)
  -- The stored trot passes the acceptance: judged once, no step taken.
  local t = gait.animal("chipmunk")
  local _, tp, tn = recipe.walk(t, "trot", o, { phases = { { width = 1, evaluations = 4 } } })
  T.truthy(tp, "the stored trot passes")
  T.equal(tn, 0, "no step after a passing start")
end)
