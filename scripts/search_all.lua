-- scripts/search_all.lua: all twelve gaits searched from scratch, timed.
--
--   gait scripts/search_all.lua [--seed N | --seeds 1-5] [--threads N] [--attempts N]
--                               [--candidates N] [--no-polish] [--install]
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
-- When none passes, the one nearest to passing is kept.  When one passes,
-- the rule chooses (lua/gait/rule.lua, doc/search.md): with --candidates N
-- the attempts go on until N have passed (or the attempts end) and the rule
-- picks among them (the trot nearest Farley's k_leg, the gallop with the
-- smallest max |multiplier|); then, unless --no-polish, the gait kept is
-- walked along its family (trot: the limb springs, gallop: the clock's
-- frequency) to the point the rule prefers, stepped back until the
-- acceptance passes there.  A trot searched without its gallop is not
-- walked: its springs carry the gallop.  An animal found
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
-- DIR/NAME.lua (DIR default out/search_all) with a comment per gait, and
-- with --install (make search-all passes it) copied over animals/NAME.lua
-- when the run is the default one and all twelve pass, never otherwise; the table at the end gives the wall time of every
-- stage and gait, whether it passes, and the total.
--
-- The recipe's steps (the stages, the trim, the rescues, the judge) are
-- lua/gait/recipe.lua's, which a:tune runs too; this script is their
-- driver: the starts, the donors, the attempts, the files and the table.
local gait = rawget(_G, "gait") or require "gait"
local files = require "gait.files"
local recipe = require "gait.recipe"

local usage = "usage: gait scripts/search_all.lua [--seed N | --seeds 1-5] [--threads N] [--attempts N] [--candidates N] [--no-polish] [--install] [--out DIR] [--from FILE] [--from-stored] [--quiet] [animal[:gait] ...]"
local function die(msg)
  io.stderr:write("search_all.lua: ", msg, "\n", usage, "\n")
  os.exit(1)
end

local seed, threads, attempts, out_dir, quiet, from_file, from_stored = 1, nil, 3, "out/search_all", false, nil, false
local candidates, polish, install = 1, true, false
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
    if a == "--seed" or a == "--threads" or a == "--attempts" or a == "--candidates" then
      local v = tonumber(arg[i + 1])
      if not v or v ~= math.floor(v) or v < 1 then die(a .. ": expected a positive whole number, got " .. tostring(arg[i + 1])) end
      v = math.tointeger(v)
      if a == "--seed" then seed = v elseif a == "--threads" then threads = v
      elseif a == "--candidates" then candidates = v else attempts = v end
      i = i + 2
    elseif a == "--no-polish" then polish = false; i = i + 1
    elseif a == "--install" then install = true; i = i + 1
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
-- The heaviest first, however they were named (recipe.heaviest_first):
-- an animal may start from the gait of one searched before it of nearly
-- its size (see `donor`), and the goat, the large dog's donor, passes
-- more often than the dog from the starting sets.
local any_gait_named = false
for _, w in ipairs(wanted) do any_gait_named = any_gait_named or w.gait ~= nil end
if #wanted == 0 then
  for _, name in ipairs(gait.paper_animals) do wanted[#wanted + 1] = { name = name } end
end
recipe.heaviest_first(wanted, function(name)
  local ok, a = pcall(gait.animal, name)
  if not ok then die(tostring(a)) end
  return a.mass
end)

-- How this run was asked for, for each file's header: "seed 1, defaults"
-- only for the run that writes the stored gaits (make verify-gaits looks
-- for it), else the seed and the options that change what is found.
local options_text
do
  local t = {}
  if attempts ~= 3 then t[#t + 1] = "--attempts " .. attempts end
  if candidates ~= 1 then t[#t + 1] = "--candidates " .. candidates end
  if not polish then t[#t + 1] = "--no-polish" end
  if from_file then t[#t + 1] = "--from " .. from_file end
  if from_stored then t[#t + 1] = "--from-stored" end
  -- An animal searched with the others may start from their gaits
  -- (donors), so a run of some of them is not the run of all six.
  if #wanted < #gait.paper_animals or any_gait_named then
    local names = {}
    for _, w in ipairs(wanted) do names[#names + 1] = w.gait and w.name .. ":" .. w.gait or w.name end
    t[#t + 1] = "only " .. table.concat(names, " ")
  end
  options_text = string.format("seed %d, %s", seed, #t == 0 and "defaults" or table.concat(t, " "))
end

-- The recipe (lua/gait/recipe.lua, shared with a:tune): its steps take
-- this run's seed, threads and quiet.
local o = { seed = seed, threads = threads, quiet = quiet }
local function attempt(base, g, springs, try, start) return recipe.attempt(base, g, springs, try, start, o) end
local function judge(a, g, row) return recipe.judge(a, g, row, o) end
local sqrt = math.sqrt

local rows, started = {}, gait.wall_clock()
files.mkdir_p(out_dir)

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
local function search_gait(base, g, springs, tried, polish_it)
  local t0 = gait.wall_clock()
  local starts = { 1, 2, 1 }
  local d = donor(base, g)
  if d and not tried[d.name] then
    table.insert(starts, 1, d)
    tried[d.name] = true
  end
  if from_stored then table.insert(starts, 1, "stored") end
  local row, a
  local passing, failed = {}, {}
  for try = 1, attempts do
    local r_try, a_try = attempt(base, g, springs, try, starts[try] or 1)
    if r_try.passes then
      passing[#passing + 1] = { row = r_try, animal = a_try, passes = true, dk = r_try.dk, mu = r_try.mu }
      if #passing >= candidates then break end
    else
      if not row or r_try.miss < row.miss then row, a = r_try, a_try end
      failed[#failed + 1] = { row = r_try, animal = a_try }
      report_failed(r_try, gait.wall_clock() - t0)
    end
  end
  -- None passed: the reach (recipe.reach), a wider walk than any
  -- attempt's, from the failed attempt whose search ended at the lowest
  -- strict cost (the objective grades how far an invalid gait is from
  -- valid, where `miss` counts the acceptance's failed checks).  It runs
  -- only here, so a gait that passes within its attempts is found as before.
  if #passing == 0 and #failed > 0 then
    local function cost(r) return r.stages[#r.stages] and r.stages[#r.stages].cost or math.huge end
    local from = failed[1]
    for _, f in ipairs(failed) do if cost(f.row) < cost(from.row) then from = f end end
    local ra = recipe.reach(from.animal, g, from.row, o)
    if from.row.passes then
      passing[1] = { row = from.row, animal = ra, passes = true, dk = from.row.dk, mu = from.row.mu }
    else
      report_failed(from.row, gait.wall_clock() - t0)
      if from.row.miss < row.miss then row, a = from.row, ra end
    end
  end
  -- The rule (lua/gait/rule.lua): of the attempts that passed, the trot
  -- nearest Farley's k_leg or the most stable gallop; then along its family
  -- to the point the rule prefers, back inside the acceptance.
  if #passing > 0 then
    local i, why = gait.pick(passing, g)
    row, a = passing[i].row, passing[i].animal
    row.picked = #passing > 1 and why or nil
    if polish_it then a = recipe.choose(a, g, row, o) end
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
  row.note = string.format("%s: from %s, seed %d, attempt %d, %.0f s: %s%s", g, row.from,
    seed, row.try, row.wall, row.passes and "passes" or "does not pass",
    row.polish and "; rule: " .. row.polish.why or "")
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
  e.found:save(path, string.format("scripts/search_all.lua (%s; code class %s)\n", options_text, gait.code_class()) ..
    table.concat(notes, "\n"))
  e.saved = gait.animal(path)
  for _, g in ipairs(e.gaits) do
    local from_file = {}
    judge(e.saved, g, from_file)
    e.rows[g].file_passes = from_file.passes
  end
end

-- Whether the rule may walk gait g of entry e along its family: the
-- trot's walk moves the limb springs, which the animal's gallop runs on,
-- so a trot is polished only when its gallop is searched after it.
local function may_polish(e, g)
  if not polish then return false end
  if g == "gallop" then return true end
  for _, h in ipairs(e.gaits) do if h == "gallop" then return true end end
  return false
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
  for _, g in ipairs(e.gaits) do record(e, g, search_gait(base, g, e.springs, e.tried[g], may_polish(e, g))) end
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
        if may_polish(e, g) then a = recipe.choose(a, g, row, o) end
        record(e, g, row, a)
        write_and_judge(e)
        local other = e.rows.gallop
        if g == "trot" and other and not other.file_passes then
          record(e, "gallop", search_gait(e.base, "gallop", e.springs, e.tried.gallop, may_polish(e, "gallop")))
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

-- --install: the stored gaits are what this run wrote, or nothing moves.
-- Only the run of record may replace them (all six animals, the default
-- seed and options: what make verify-gaits reruns), and only when all
-- twelve pass from their written files; each file goes in by an atomic
-- rename, so animals/ never holds half a file.
if install then
  local why
  if options_text ~= "seed 1, defaults" then why = "this run is not the default one (" .. options_text .. ")"
  elseif passed < #rows or #rows < 2 * #gait.paper_animals then
    why = string.format("%d of %d gaits pass; all %d must", passed, #rows, 2 * #gait.paper_animals)
  end
  if why then
    print("--install: animals/ left as it was: " .. why)
  else
    for _, e in ipairs(entries) do
      local from = string.format("%s/%s.lua", out_dir, e.base.name)
      local to = gait.find_animal(e.base.name)
      files.write_atomic(to, assert(files.read(from)), "search_all.lua")
      print(string.format("--install: %s -> %s", from, to))
    end
  end
end
