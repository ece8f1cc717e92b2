-- scripts/search_all.lua: the recipe, end to end on one gait, and its
-- command line.  The full twelve-gait run is a measurement (doc/search.md, "The
-- stored gaits", doc/research-log.md), too long for a test.  A gait the
-- recipe calls found must pass the strict acceptance (gait.acceptance,
-- the four variants included) from the file it wrote; whether a gait is
-- found from scratch in one attempt is a measurement, so these tests hold
-- the recipe to its own word: the summary's count is the written files'
-- verdicts, the file says where its gait came from, and animals/ is never
-- written.  A stored gait that passes, searched again from itself
-- (--from-stored), is found passing.
local T = require "gait.test"
local files = require "gait.files"

-- The strict verdict on gait g of the animal file at path, with the
-- failed checks for the message.
local function accepted(path, g)
  local a = gait.animal(path)
  local v = gait.acceptance(a, g)
  local failed = {}
  for _, c in ipairs(v.checks) do if not c.pass then failed[#failed + 1] = c.name end end
  return v.passes, table.concat(failed, "; "), a
end

-- The count of the summary line, "N of M gaits pass".
local function passed(out)
  local n, m = out:match("\n(%d+) of (%d+) gaits pass")
  return tonumber(n), tonumber(m)
end

T.test("search_all: the recipe on the large horse's trot from its starting set; its count is the file's verdict", function()
  if os.getenv("GAIT_SANITIZED") == "1" then
    T.skip("a whole search run under the sanitizers: the plain run checks it; the --from-stored run covers the recipe here")
  end
  local dir = T.tmpdir()
  local stored = T.read(gait.find_animal("horse_large"))
  local out, err, code = T.run_script("scripts/search_all.lua",
    "--seed 1 --attempts 1 --quiet --out " .. T.shq(dir) .. " horse_large:trot")
  T.equal(code, 0, err)
  local n, m = passed(out)
  T.equal(m, 1, "the summary line: " .. out)
  local path = dir .. "/horse_large.lua"
  local passes, failed, a = accepted(path, "trot")
  T.equal(passes, n == 1, "the summary says " .. tostring(n) .. " of 1; the written trot's strict verdict: " ..
    tostring(passes) .. " (" .. failed .. ")")
  local start = gait.starting(gait.animal "horse_large", "trot")
  T.truthy(a.trot.gain ~= start.trot.gain, "the gain was searched, not copied from the starting set")
  T.equal(T.read(gait.find_animal("horse_large")), stored, "animals/horse_large.lua is untouched")
  T.truthy(files.read(path):find("trot: from gait.starting %(set D5%), seed 1, attempt 1, [0-9]+ s: " ..
    (passes and "passes" or "does not pass")), "the file records where it came from and its verdict")
  T.remove_tree(dir)
end)

T.test("search_all: --from-stored starts from the animal's own stored gait; one that passes is found passing", function()
  local base = gait.animal("horse_small")
  local before = gait.acceptance(base, "trot")
  T.truthy(before.passes, "the stored small horse's trot passes the strict acceptance")
  local dir = T.tmpdir()
  local stored = T.read(gait.find_animal("horse_small"))
  local out, err, code = T.run_script("scripts/search_all.lua",
    "--seed 1 --attempts 1 --from-stored --install --quiet --out " .. T.shq(dir) .. " horse_small:trot")
  T.equal(code, 0, err)
  T.equal(passed(out), 1, "the summary line: " .. out)
  local path = dir .. "/horse_small.lua"
  -- The header make verify-gaits reads: this run's options and code class,
  -- so not the run of record; and --install moves nothing from it.
  local text = T.read(path)
  T.truthy(text:find("scripts/search_all.lua (seed 1, --attempts 1 --from-stored only horse_small:trot; code class " ..
                     gait.code_class() .. ")", 1, true), text:sub(1, 3000))
  local V = dofile("scripts/verify_gaits.lua")
  T.equal(V.provenance(text).recipe, false)
  T.truthy(out:find("--install: animals/ left as it was: this run is not the default one", 1, true), out)
  T.equal(T.read(gait.find_animal("horse_small")), stored, "animals/horse_small.lua is untouched by --install")
  local passes, failed, a = accepted(path, "trot")
  T.truthy(passes, "the written trot passes (" .. failed .. ")")
  T.truthy(files.read(path):find("trot: from horse_small's stored trot, seed 1, attempt 1, [0-9]+ s: passes"),
    "the file records its start")
  local row = out:match("\nhorse_small%s+trot%s+stored%s+1%s+([^\n]*)")
  T.truthy(row, "a table row naming the stored start: " .. out)
  local stages = select(2, row:gsub("%d+/%d+s/", ""))
  T.less(stages, 3, "stage 1 left out: " .. row)
  T.equal(a.fore.stiffness, base.fore.stiffness, "its k_leg within the aim: the springs the gallop runs on are kept")
  T.equal(a.hind.stiffness, base.hind.stiffness)
  T.remove_tree(dir)
end)

T.test("search_all: --from starts from another animal's gait, moved by gait.transfer", function()
  if os.getenv("GAIT_SANITIZED") == "1" then
    T.skip("a whole search run under the sanitizers: the plain run checks it; the --from-stored run covers the recipe here")
  end
  local dir = T.tmpdir()
  local out, err, code = T.run_script("scripts/search_all.lua",
    "--seed 1 --attempts 1 --quiet --from animals/horse_large.lua --out " .. T.shq(dir) .. " horse_small:trot")
  T.equal(code, 0, err)
  local n, m = passed(out)
  T.equal(m, 1, "the summary line: " .. out)
  local path = dir .. "/horse_small.lua"
  local passes, failed = accepted(path, "trot")
  T.equal(passes, n == 1, "the summary and the written trot's strict verdict agree (" .. failed .. ")")
  T.truthy(files.read(path):find("trot: from horse_large's trot %(gait.transfer%), seed 1, attempt 1, [0-9]+ s: "),
    "the file records the donor")
  -- The donor's stage 1 is left out: the table's row lists the later stages only.
  local row = out:match("\nhorse_small%s+trot%s+horse_large%s+1%s+([^\n]*)")
  T.truthy(row, "a table row naming the donor: " .. out)
  local stages = select(2, row:gsub("%d+/%d+s/", ""))
  T.less(0, stages, "a stage ran: " .. row)
  T.less(stages, 3, "at most stages 2 and 3: " .. row)
  T.remove_tree(dir)
end)

T.test("search_all: bad arguments are errors naming the argument", function()
  local _, err, code = T.run_script("scripts/search_all.lua", "--seed zero")
  T.equal(code, 1)
  T.truthy(err:find("--seed: expected a positive whole number, got zero", 1, true), err)
  _, err, code = T.run_script("scripts/search_all.lua", "--frobnicate")
  T.equal(code, 1)
  T.truthy(err:find("unknown option --frobnicate", 1, true), err)
  _, err, code = T.run_script("scripts/search_all.lua", "goat:canter")
  T.equal(code, 1)
  T.truthy(err:find("goat:canter: gait: expected trot or gallop, got canter", 1, true), err)
  _, err, code = T.run_script("scripts/search_all.lua", "--from /nonexistent/wolf.lua goat")
  T.equal(code, 1)
  T.truthy(err:find("--from: ", 1, true) and err:find("wolf.lua", 1, true), err)
  _, err, code = T.run_script("scripts/search_all.lua", "--out /tmp zebra")
  T.equal(code, 1)
  T.truthy(err:find("zebra", 1, true), err)
end)

T.test("recipe: the trim's k_leg moves reach Farley's k_leg through the sweep of k_leg's definition", function()
  local recipe = require "gait.recipe"
  local L0, F = 0.5, 425
  -- A trot 10 % soft with a sweep of 0.60 rad: k_leg = F / (dy + L0 (1 - cos theta)).
  local theta, dy = 0.60, 0.02
  local dl = dy + L0 * (1 - math.cos(theta))
  local k, want = F / dl, F / dl / 0.9
  local moves = recipe.k_leg_moves({ touchdown_angle = theta, dl = dl, dy = dy }, k / want - 1, L0)
  -- First the touchdown targets alone: the same F and dy over the new sweep give want.
  T.equal(moves[1].springs, 1, "the first move keeps the springs")
  T.rel(F / (dy + L0 * (1 - math.cos(theta + moves[1].angle))), want, 1e-9, "k_leg after the angle move")
  T.less(moves[1].angle, 0, "a soft trot lands steeper")
  -- Then springs x want / k, with the sweep's share of dl scaled by k / want as dy is.
  T.rel(moves[2].springs, want / k, 1e-12)
  T.rel(1 - math.cos(theta + moves[2].angle), (1 - math.cos(theta)) * k / want, 1e-9)
  T.equal(moves[3].springs, moves[2].springs)
  T.equal(moves[3].angle, 0, "then the springs alone")
  T.rel(moves[4].springs, math.sqrt(want / k), 1e-12, "then half the way, in ratio")
  -- 40 % soft: the angle alone would take more than 0.1 rad, so the springs move first.
  local soft = recipe.k_leg_moves({ touchdown_angle = theta, dl = dl, dy = dy }, -0.4, L0)
  T.truthy(soft[1].springs > 1, "a trot 40 % soft: the springs move in the first move")
  T.equal(#soft, 4)
  -- Without a sweep measured (a run that fell before a stride): the springs alone.
  local blind = recipe.k_leg_moves({}, -0.4, L0)
  T.equal(#blind, 2)
  T.equal(blind[1].angle, 0)
end)

T.test("gait.wall_clock: seconds of wall time, not CPU time", function()
  local t0, c0 = gait.wall_clock(), os.clock()
  os.execute("sleep 0.3")
  local dt, dc = gait.wall_clock() - t0, os.clock() - c0
  T.less(0.29, dt, "a 0.3 s sleep")
  T.less(dt, 5, "and not much more")
  T.less(dc, 0.2, "while the process used almost no CPU time")
end)
