-- make verify-gaits (scripts/verify_gaits.lua): the stored gaits compared
-- with what the recipe writes.  The recipe itself takes as long as
-- make search-all, so these tests compare directories they write: a file
-- as search_all saves it, the same file with one number moved by 1e-9, one
-- from another code class, one from another seed.
local T = require "gait.test"
local V = dofile("scripts/verify_gaits.lua")

local class = gait.code_class()
local other = class == "x86-64-v3" and "x86-64" or "x86-64-v3"

local function header(seed_text, cls)
  return string.format("scripts/search_all.lua (%s; code class %s)\n", seed_text, cls) ..
    "trot: from gait.starting (set D5), seed 1, attempt 1, 26 s: passes\n" ..
    "gallop: from gait.starting (set G3), seed 1, attempt 2, 260 s: passes"
end

-- Saves the goat into dir with the given header, after edit(a) if given.
local function save_goat(dir, seed_text, cls, edit)
  local a = gait.animal("goat")
  if edit then edit(a) end
  local path = dir .. "/goat.lua"
  a:save(path, header(seed_text, cls))
  return path
end

local function verify(args)
  return T.run_script("scripts/verify_gaits.lua", args)
end

T.test("provenance: the recipe's run with the default seed and options, both gaits, and its code class", function()
  local dir = T.tmpdir()
  local p = V.provenance(T.read(save_goat(dir, "seed 1, defaults", class)))
  T.equal(p.recipe, true, p.why)
  T.equal(p.class, class)
  p = V.provenance(T.read(save_goat(dir, "seed 2, defaults", class)))
  T.equal(p.recipe, false)
  T.truthy(p.why:find("not with the default seed", 1, true), p.why)
  p = V.provenance("-- saved 2026-12-24 07:01 UTC by gait.animal:save from x:\n--   scripts/search_all.lua " ..
                   "(seed 1, defaults; code class x86-64)\n--   trot: from D5: passes\nreturn {}\n")
  T.equal(p.recipe, false)
  T.truthy(p.why:find("one gait", 1, true), p.why)
  p = V.provenance("-- goat\nreturn {}\n")
  T.equal(p.recipe, false)
  -- Only the last save counts: a hand edit saved after the recipe's.
  local text = T.read(save_goat(dir, "seed 1, defaults", class)) ..
    "-- saved 2026-12-25 10:00 UTC by gait.animal:save from animals/goat.lua: hand edit\n"
  T.equal(V.provenance(text).recipe, false)
  T.remove_tree(dir)
end)

T.test("verify: the same file agrees; one number 1e-9 off differs at 1e-12", function()
  local stored, out = T.tmpdir(), T.tmpdir()
  save_goat(stored, "seed 1, defaults", class)
  save_goat(out, "seed 1, defaults", class)
  local o, err, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 0, o .. err)
  T.truthy(o:find("goat%s+agrees"), o)
  T.truthy(o:find("1 of 1 animals agree", 1, true), o)
  save_goat(out, "seed 1, defaults", class, function(a) a.trot.gain = a.trot.gain * (1 + 1e-9) end)
  o, err, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 1, o .. err)
  T.truthy(o:find("goat%s+differs%s+1e%-09%s+trot%.gain"), o)
  T.remove_tree(stored)
  T.remove_tree(out)
end)

T.test("verify: a file stored on another code class is compared to 1e-6, and says so", function()
  local stored, out = T.tmpdir(), T.tmpdir()
  save_goat(stored, "seed 1, defaults", other)
  save_goat(out, "seed 1, defaults", class, function(a) a.trot.gain = a.trot.gain * (1 + 1e-9) end)
  local o, err, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 0, o .. err)
  T.truthy(o:find("stored on code class " .. other:gsub("%-", "%%-") .. ", compared on " ..
                  class:gsub("%-", "%%-") .. ": to 1e%-6"), o)
  save_goat(out, "seed 1, defaults", class, function(a) a.trot.gain = a.trot.gain * (1 + 1e-5) end)
  o, err, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 1, o .. err)
  T.remove_tree(stored)
  T.remove_tree(out)
end)

T.test("verify: a stored file not written by the default run differs even with equal numbers", function()
  local stored, out = T.tmpdir(), T.tmpdir()
  save_goat(stored, "seed 2, --from-stored", class)
  save_goat(out, "seed 1, defaults", class)
  local o, err, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 1, o .. err)
  T.truthy(o:find("not with the default seed and options", 1, true), o)
  T.remove_tree(stored)
  T.remove_tree(out)
end)

T.test("verify: a word that differs, a missing file, bad arguments", function()
  local stored, out = T.tmpdir(), T.tmpdir()
  save_goat(stored, "seed 1, defaults", class)
  save_goat(out, "seed 1, defaults", class, function(a)
    a.trot.lengthen = a.trot.lengthen == "aerial" and "swing" or "aerial"
  end)
  local o, _, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " goat")
  T.equal(code, 1)
  T.truthy(o:find("trot.lengthen: stored", 1, true), o)
  o, _, code = verify("--compare " .. T.shq(out) .. " --stored " .. T.shq(stored) .. " chipmunk")
  T.equal(code, 1)
  T.truthy(o:find("chipmunk%s+missing"), o)
  local _, err
  _, err, code = verify("--frobnicate")
  T.equal(code, 2)
  T.truthy(err:find("unknown option --frobnicate", 1, true), err)
  _, err, code = verify("--compare " .. T.shq(out) .. " cat")
  T.equal(code, 2)
  T.truthy(err:find("cat: expected one of", 1, true), err)
  T.remove_tree(stored)
  T.remove_tree(out)
end)

T.test("verify: the recipe runs as the run of record, all six unnamed, in search_all's order", function()
  local line = V.recipe_command("./gait", "scripts/search_all.lua", "out/v", nil, gait.paper_animals)
  T.equal(line, "'./gait' 'scripts/search_all.lua' --out 'out/v'", "all six: no names, the default run")
  local some = V.recipe_command("./gait", "scripts/search_all.lua", "out/v", 2, { "goat", "chipmunk" })
  T.equal(some, "'./gait' 'scripts/search_all.lua' --out 'out/v' --threads 2 'goat' 'chipmunk'")
  -- search_all searches the heaviest first however the animals are named,
  -- so that donors come as in the run of all six.
  local recipe = require "gait.recipe"
  local mass = { chipmunk = 0.115, goat = 25.2, dog_large = 23.9, horse_large = 676 }
  local w = recipe.heaviest_first({ { name = "chipmunk" }, { name = "goat" }, { name = "horse_large" },
                                    { name = "dog_large" } }, function(n) return mass[n] end)
  local names = {}
  for i, x in ipairs(w) do names[i] = x.name end
  T.same(names, { "horse_large", "goat", "dog_large", "chipmunk" })
  local tie = recipe.heaviest_first({ { name = "b" }, { name = "a" }, { name = "c" } },
                                    function(n) return n == "c" and 2 or 1 end)
  T.same({ tie[1].name, tie[2].name, tie[3].name }, { "c", "b", "a" }, "equal masses keep the order given")
end)
