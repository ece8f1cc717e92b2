-- a:tune: search_all's recipe (lua/gait/recipe.lua) on an animal nobody
-- tuned.  The mass, 36.84 kg, is one of scripts/allometry.lua's ten, not
-- in Table 1; gait.allometric's trot there (the goat's, moved by size)
-- runs and repeats but 4.8 % off the judged speed, beyond the strict
-- acceptance's 3 % (doc/animals.md), so the tuner has work to do.  (The
-- 110.7 kg animal served until the run of record's gaits made it pass
-- untuned.)  The
-- verdict that counts is gait.acceptance's on the animal read back from
-- the file it saves, not the tuner's own report; the evaluations are
-- counted here by wrapping the functions that run the model.
local T = require "gait.test"
local run, search, refine = require "gait.run", require "gait.search", require "gait.refine"

local MASS = 36.84

-- Runs fn with every run of the model counted: each gait.run (an
-- acceptance case, a trim's probe, a search's run of its best) and each
-- candidate of gait.search and gait.refine.  Returns fn's results and the
-- count.
local function counted(fn)
  local n = 0
  local r0, s0, f0 = run.run, search.search, refine.refine
  run.run = function(...) n = n + 1 return r0(...) end
  search.search = function(...) local s = s0(...) n = n + s.evaluations return s end
  refine.refine = function(...) local s = f0(...) n = n + s.evaluations return s end
  local ok, res = pcall(fn)
  run.run, search.search, refine.refine = r0, s0, f0
  if not ok then error(res, 0) end
  return res, n
end

local function failed_names(v)
  local t = {}
  for _, c in ipairs(v.checks) do if not c.pass then t[#t + 1] = c.name end end
  return t
end

-- What a:tune may change (the gait's table, the limb springs) and what it
-- must not (the rest), as text.
local function snapshot(a)
  local b = a:copy()
  return { trot = b.trot, gallop = b.gallop, fore = b.fore.stiffness, hind = b.hind.stiffness, mass = b.mass,
           leg_length = b.leg_length, dt = b.dt }
end

T.test("a:tune: with too small a budget, the failing checks are reported and the animal is left as it was", function()
  local a = gait.allometric{ mass = MASS }
  local before = snapshot(a)
  local v = gait.acceptance(a, "trot")
  T.truthy(not v.passes, "the untuned trot fails the strict acceptance (else choose another mass)")
  local rep, n = counted(function() return a:tune("trot", { budget = { evaluations = 5 }, threads = 2 }) end)
  T.equal(rep.passed, false)
  T.same(rep.failing, failed_names(v), "the failing checks are gait.acceptance's")
  T.equal(rep.evaluations, 5, "one acceptance fits, nothing else")
  T.equal(n, rep.evaluations, "the evaluations counted outside")
  T.same(snapshot(a), before, "the animal is unchanged")
  T.truthy(rep.best ~= nil and rep.best ~= a, "the nearest gait found is returned as a copy")
  T.equal(rep.seed, 1)
end)

T.test("a:tune: a budget of 0 s judges the gait as it is and nothing more", function()
  local a = gait.allometric{ mass = MASS }
  local rep, n = counted(function() return a:tune("trot", { budget = 0, threads = 2 }) end)
  T.equal(rep.evaluations, 5)
  T.equal(n, 5)
  T.equal(rep.budget, 0)
end)

T.test("a:tune: a budget of evaluations is kept, counted from outside", function()
  local a = gait.allometric{ mass = MASS }
  local before = snapshot(a)
  local rep, n = counted(function() return a:tune("trot", { budget = { evaluations = 40 }, threads = 2 }) end)
  T.equal(n, rep.evaluations, "the report counts every run")
  T.truthy(rep.evaluations <= 40, "within the budget: " .. rep.evaluations)
  T.truthy(rep.evaluations > 5, "more than the first acceptance was tried: " .. rep.evaluations)
  if not rep.passed then T.same(snapshot(a), before, "a failed tune leaves the animal as it was") end
end)

T.test("a:tune: a trot at a mass not in Table 1 is tuned to pass the strict acceptance, from its file", function()
  local a = gait.allometric{ mass = MASS }
  local gallop = a:copy().gallop
  local rep, n = counted(function() return a:tune("trot", { budget = { evaluations = 400 }, seed = 1, threads = 2 }) end)
  T.truthy(rep.passed, "passes: failing " .. table.concat(rep.failing, "; ") .. "\n" .. table.concat(rep.steps, "\n"))
  T.same(rep.failing, {})
  T.truthy(rep.evaluations <= 400 and n == rep.evaluations, "budget kept and counted: " .. rep.evaluations .. ", " .. n)
  T.truthy(rep.seconds > 0)
  local dir = T.tmpdir()
  local path = dir .. "/tuned.lua"
  a:save(path)
  local back = gait.animal(path)
  local v = gait.acceptance(back, "trot")
  T.truthy(v.passes, "the saved animal's trot passes: failing " .. table.concat(failed_names(v), "; "))
  T.same(back.gallop, gallop, "the gallop is left as it was")
  T.remove_tree(dir)
end)

T.test("a:tune: bad arguments name the option", function()
  local a = gait.allometric{ mass = MASS }
  T.errors(function() a:tune("walk") end, "gait: expected \"trot\" or \"gallop\"")
  T.errors(function() a.tune("trot") end, "expected an animal")
  T.errors(function() a:tune("trot", 5) end, "opts: expected a table")
  T.errors(function() a:tune("trot", { budjet = 5 }) end, "unknown option budjet")
  T.errors(function() a:tune("trot", { budget = -1 }) end, "budget: expected seconds >= 0")
  T.errors(function() a:tune("trot", { budget = 0 / 0 }) end, "budget: expected seconds >= 0")
  T.errors(function() a:tune("trot", { budget = "fast" }) end, "budget: expected seconds")
  T.errors(function() a:tune("trot", { budget = { evaluations = 4 } }) end, "budget.evaluations: expected a whole number >= 5")
  T.errors(function() a:tune("trot", { budget = { evaluations = 10.5 } }) end, "budget.evaluations")
  T.errors(function() a:tune("trot", { budget = { seconds = 10 } }) end, "budget: unknown field seconds")
  T.errors(function() a:tune("trot", { seed = 0 }) end, "seed: expected a whole number >= 1")
  T.errors(function() a:tune("trot", { threads = 1.5 }) end, "threads: expected a whole number >= 1")
  local b = a:copy()
  b.gallop = nil
  T.errors(function() b:tune("gallop") end, "has no gallop parameters")
end)
