-- scripts/continue.lua --write: the file it leaves always runs from its
-- own start.  A walk follows the cycle by Newton and applies each one
-- (c:apply); the script drops the applied state and writes only
-- parameters that also run periodically and validly from the file's start.
local T = require "gait.test"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"

-- Walks the trot's stance targets of a copy of animals/NAME.lua (or of the
-- file `from`) up to factor with --write; check(path, out, err, code,
-- before) runs on the copy.
local function walk(name, factor, check, from)
  local dir = T.tmpdir()
  local path = dir .. "/" .. name .. ".lua"
  local before = T.read(from or gait.find_animal(name))
  T.write(path, before)
  local out, err, code = T.run_script("scripts/continue.lua",
    T.shq(path) .. " trot --params fore_target,hind_target --factor " .. factor .. " --step 0.01 --write")
  local ok, msg = pcall(check, path, out, err, code, before)
  T.remove_tree(dir)
  if not ok then error(msg, 0) end
end

T.test("continue.lua --write: a walk that still runs from the file's start is written", function()
  walk("horse_large", 1.01, function(path, out, err, code)
    T.equal(code, 0, err)
    T.truthy(out:find("wrote ", 1, true), out)
    local a = gait.animal(path)
    T.rel(a.trot.fore_target, 1.01 * gait.animal("horse_large").trot.fore_target, 1e-12, "the factor was applied")
    local r = gait.run(a, "trot", { strides = 20 })
    T.truthy(r.status == "ok" and r.periodic and r.valid, "the written file trots from its own start")
  end)
end)

T.test("continue.lua --write: a walk whose cycle only the applied state reaches is not written", function()
  -- The goat's trot of 2026-12-20 (tests/data/stored_1220, max |mu| 0.91)
  -- with its targets 2 % up: the cycle is stable, but 20 strides from the
  -- file's start are not yet periodic.
  walk("goat", 1.02, function(path, _, err, code, before)
    T.equal(code, 1, err)
    T.truthy(err:find("from the file's own start the trot is not periodic", 1, true), err)
    T.equal(T.read(path), before, "the file is left as it was")
  end, here .. "/data/stored_1220/goat.lua")
end)
