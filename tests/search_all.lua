-- scripts/search_all.lua: the from-scratch recipe, end to end on one gait,
-- and its command line.  The full twelve-gait run is a measurement (doc/search.md,
-- "The stored gaits"), too long for a test; the large horse's trot is the
-- quickest of the twelve to find, so the suite runs the whole recipe on it:
-- it must start from gait.starting, end on a gait that passes the stored
-- gaits' acceptance and is Floquet-stable, write it outside animals/, and
-- leave the stored animal file alone.
local T = require "gait.test"
local files = require "gait.files"

-- Whether gait g of the animal file at path passes the stored gaits'
-- acceptance, with the speed and k_leg errors for the message.
local function accepted(path, g)
  local a = gait.animal(path)
  local passes, du, dk = gait.accepts(a, g, gait.run(a, g, { strides = 20 }))
  return passes, string.format("speed %s, k_leg %s", tostring(du), tostring(dk)), a
end

T.test("search_all: the recipe finds the large horse's trot from its starting set", function()
  local dir = T.tmpdir()
  local stored = T.read(gait.find_animal("horse_large"))
  local out, err, code = T.run_script("scripts/search_all.lua", "--seed 1 --quiet --out " .. T.shq(dir) .. " horse_large:trot")
  T.equal(code, 0, err)
  T.truthy(out:find("1 of 1 gaits pass"), "the summary line: " .. out)
  local path = dir .. "/horse_large.lua"
  local passes, errors, a = accepted(path, "trot")
  T.truthy(passes, "the written trot passes (" .. errors .. ")")
  local c = gait.cycle(a, "trot")
  T.truthy(c.found and c.stable, "and its cycle is stable (max |multiplier| " .. tostring(c.max_multiplier) .. ")")
  local start = gait.starting(gait.animal "horse_large", "trot")
  T.truthy(a.trot.gain ~= start.trot.gain, "the gain was searched, not copied from the starting set")
  T.equal(T.read(gait.find_animal("horse_large")), stored, "animals/horse_large.lua is untouched")
  T.truthy(files.read(path):find("trot: from gait.starting %(set D5%), seed 1, attempt 1, [0-9]+ s: passes"),
    "the file records where it came from")
  T.remove_tree(dir)
end)

T.test("search_all: --from starts from another animal's gait, moved by gait.transfer", function()
  local dir = T.tmpdir()
  local out, err, code = T.run_script("scripts/search_all.lua",
    "--seed 1 --quiet --from animals/horse_large.lua --out " .. T.shq(dir) .. " horse_small:trot")
  T.equal(code, 0, err)
  T.truthy(out:find("1 of 1 gaits pass"), "the summary line: " .. out)
  local path = dir .. "/horse_small.lua"
  local passes, errors = accepted(path, "trot")
  T.truthy(passes, "the written trot passes (" .. errors .. ")")
  T.truthy(files.read(path):find("trot: from horse_large's trot %(gait.transfer%), seed 1, attempt 1, [0-9]+ s: passes"),
    "the file records the donor")
  -- The donor's stage 1 is left out: the table's row lists the later stages only.
  local row = out:match("\nhorse_small%s+trot%s+horse_large%s+1%s+([^\n]*)")
  T.truthy(row, "a table row naming the donor: " .. out)
  local stages = select(2, row:gsub("%d+/%d+s/", ""))
  T.less(0, stages, "a stage ran: " .. row)
  T.less(stages, 3, "at most stages 2 and 3: " .. row)
  T.remove_tree(dir)
end)

T.test("search_all: the large dog's trot starts from the goat's, found earlier in the same run", function()
  -- With seed 2 the goat's trot is found in seconds; the dog (within 1.5 in
  -- mass, trot Froude speeds 1.29 and 1.31) then takes it as its donor.
  local dir = T.tmpdir()
  local out, err, code = T.run_script("scripts/search_all.lua",
    "--seed 2 --quiet --out " .. T.shq(dir) .. " goat:trot dog_large:trot")
  T.equal(code, 0, err)
  T.truthy(out:find("2 of 2 gaits pass"), "the summary line: " .. out)
  T.truthy(out:find("\ngoat%s+trot%s+D5%s+1%s"), "the goat's from its starting set: " .. out)
  T.truthy(out:find("\ndog_large%s+trot%s+goat%s+1%s"), "the dog's from the goat's: " .. out)
  local passes, errors = accepted(dir .. "/dog_large.lua", "trot")
  T.truthy(passes, "the dog's written trot passes (" .. errors .. ")")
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

T.test("gait.wall_clock: seconds of wall time, not CPU time", function()
  local t0, c0 = gait.wall_clock(), os.clock()
  os.execute("sleep 0.3")
  local dt, dc = gait.wall_clock() - t0, os.clock() - c0
  T.less(0.29, dt, "a 0.3 s sleep")
  T.less(dt, 5, "and not much more")
  T.less(dc, 0.2, "while the process used almost no CPU time")
end)
