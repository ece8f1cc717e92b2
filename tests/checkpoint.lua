-- tests/checkpoint.lua: search checkpoints that cannot be hijacked, shared
-- or trusted blindly.  Reproductions of the failures found by attack:
-- a planted symlink at the old fixed temporary name, a second search on
-- the same checkpoint, an animal file given as the checkpoint, a resume
-- of another animal's data, forged costs, a magic line matched by prefix,
-- CRLF line ends; and Ctrl-C during scripts/search.lua --write.
local T = require "gait.test"
local gait = require "gait"

local shq, read, write = T.shq, T.read, T.write
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local root = here .. "/.."

local function exe()
  local e = rawget(_G, "GAIT_EXECUTABLE")
  if type(e) == "string" then return e end
  local f = io.open(root .. "/gait", "rb")
  if f then f:close(); return root .. "/gait" end
  T.skip("needs the gait executable")
end

-- A small search: a few seconds' worth at most.
local function opts(ck, extra)
  local o = { population = 6, generations = 3, strides = 3, settle = 0, threads = 1, seed = 5, quiet = true,
              checkpoint = ck }
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end

local function search(ck, extra, a)
  return gait.search(a or gait.animal("chipmunk"), "trot", opts(ck, extra))
end

local function same_result(s1, s2, what)
  T.equal(s2.cost, s1.cost, what .. ": cost")
  for k, v in pairs(s1.params) do T.equal(s2.params[k], v, what .. ": " .. k) end
  T.equal(#s2.history, #s1.history, what .. ": history length")
  for i, h in ipairs(s1.history) do
    for j = 1, #h do T.equal(s2.history[i][j], h[j], what .. ": history " .. i) end
  end
end

T.test("a symlink planted at <checkpoint>.tmp is never followed", function()
  local dir = T.tmpdir()
  write(dir .. "/victim", "precious\n")
  os.execute("ln -s victim " .. shq(dir .. "/ck.txt.tmp"))
  search(dir .. "/ck.txt", { generations = 1 })
  local victim = read(dir .. "/victim")
  local ck = read(dir .. "/ck.txt")
  T.remove_tree(dir)
  T.equal(victim, "precious\n")
  T.truthy(ck:find("^gait%-checkpoint 1\n"), "the checkpoint is written")
end)

T.test("an animal file given as the checkpoint is not overwritten without force", function()
  local dir = T.tmpdir()
  local goat = read(root .. "/animals/goat.lua")
  write(dir .. "/goat.lua", goat)
  T.errors(function() search(dir .. "/goat.lua", { generations = 1 }) end,
    "checkpoint: .*goat%.lua: expected a gait checkpoint to replace, got another file .*force = true")
  local kept = read(dir .. "/goat.lua")
  local names = io.popen("ls -A " .. shq(dir)):read("a")
  search(dir .. "/goat.lua", { generations = 1, force = true })
  local forced = read(dir .. "/goat.lua")
  T.remove_tree(dir)
  T.equal(kept, goat, "the animal file is intact")
  T.equal(names, "goat.lua\n", "nothing written beside it")
  T.truthy(forced:find("^gait%-checkpoint 1\n"), "force = true replaces it")
end)

T.test("scripts/search.lua --checkpoint on an animal file fails and leaves it", function()
  local dir = T.tmpdir()
  local goat = read(root .. "/animals/goat.lua")
  write(dir .. "/goat.lua", goat)
  local out, err, code = T.run_script(root .. "/scripts/search.lua",
    "goat trot --population 4 --generations 1 --strides 3 --settle 0 --threads 1 --quiet --checkpoint "
    .. shq(dir .. "/goat.lua"))
  local kept = read(dir .. "/goat.lua")
  T.remove_tree(dir)
  T.truthy(code ~= 0, "exit status " .. tostring(code) .. " " .. out)
  T.truthy(err:find("expected a gait checkpoint to replace", 1, true), err)
  T.equal(kept, goat)
end)

T.test("a second search on a checkpoint in use is refused with the pid; kill -9 and resume is bit-identical",
function()
  local dir = T.tmpdir()
  local ck = dir .. "/ck.txt"
  local script = dir .. "/long.lua"
  local long = { population = 6, generations = 12, strides = 3, settle = 0, threads = 1, seed = 5, quiet = true }
  write(script, string.format([[
local o = { population = %d, generations = %d, strides = 3, settle = 0, threads = 1, seed = 5, quiet = true,
            checkpoint = %q }
gait.search(gait.animal("chipmunk"), "trot", o)
]], long.population, long.generations, ck))
  local pid = io.popen(string.format("%s %s >/dev/null 2>&1 & echo $!", shq(exe()), shq(script))):read("l")
  -- Wait (a hang guard, not a timing) for its first checkpoint.
  for _ = 1, 600 do
    if read(ck) then break end
    os.execute("sleep 0.05")
  end
  local ok, err = pcall(gait.search, gait.animal("chipmunk"), "trot", opts(ck, { generations = 12 }))
  local running = os.execute("kill -0 " .. pid .. " 2>/dev/null") == true
  os.execute("kill -9 " .. pid .. " 2>/dev/null")
  os.execute("while kill -0 " .. pid .. " 2>/dev/null; do sleep 0.02; done")
  local partial = read(ck)
  long.checkpoint, long.resume = ck, true
  local resumed = gait.search(gait.animal("chipmunk"), "trot", long)
  long.checkpoint, long.resume = nil, nil
  local whole = gait.search(gait.animal("chipmunk"), "trot", long)
  T.remove_tree(dir)
  T.truthy(partial, "the first search left a checkpoint")
  if running then
    T.equal(ok, false, "the second search is refused")
    T.truthy(tostring(err):find("in use by pid " .. pid, 1, true), tostring(err))
  end
  T.truthy(running, "the first search was still running when the second started (else the test proves nothing)")
  same_result(whole, resumed, "resumed after kill -9")
end)

T.test("a checkpoint of the same animal name with other data (mass) is refused", function()
  local dir = T.tmpdir()
  local ck = dir .. "/ck.txt"
  search(ck, { generations = 1 })
  local a = gait.animal("chipmunk")
  a.mass = a.mass * 2
  local ok, err = pcall(search, ck, { resume = true }, a)
  local ok2, err2 = pcall(search, ck, { resume = true, mutation = 0.3 })
  T.remove_tree(dir)
  T.equal(ok, false)
  T.truthy(tostring(err):find("tag: expected 'chipmunk trot ", 1, true), tostring(err))
  T.equal(ok2, false, "an option that shapes the search is part of the tag")
  T.truthy(tostring(err2):find("tag: expected", 1, true), tostring(err2))
end)

-- Edits the checkpoint's text with gsub(pattern, replacement, 1).
local function edited(ck, pattern, replacement)
  local text = read(ck)
  local new, n = text:gsub(pattern, replacement, 1)
  assert(n == 1, "pattern not found: " .. pattern)
  write(ck, new)
end

T.test("forged costs in a checkpoint are refused: nan, -inf, and a finite lie (recomputed)", function()
  local dir = T.tmpdir()
  local ck = dir .. "/ck.txt"
  search(ck, { generations = 1 })
  local good = read(ck)
  local results = {}
  for _, forged in ipairs{ "nan", "-inf", "-1e308" } do
    write(ck, good)
    edited(ck, "\nind [^ ]+", "\nind " .. forged)
    results[forged] = { pcall(search, ck, { resume = true }) }
  end
  T.remove_tree(dir)
  T.equal(results.nan[1], false)
  T.truthy(tostring(results.nan[2]):find("individual 1: expected a cost", 1, true), tostring(results.nan[2]))
  T.equal(results["-inf"][1], false)
  T.truthy(tostring(results["-inf"][2]):find("expected a cost", 1, true), tostring(results["-inf"][2]))
  T.equal(results["-1e308"][1], false)
  T.truthy(tostring(results["-1e308"][2]):find("recomputes to .* the file says %-1e%+308"),
    tostring(results["-1e308"][2]))
end)

T.test("the magic line must match exactly", function()
  local dir = T.tmpdir()
  local ck = dir .. "/ck.txt"
  search(ck, { generations = 1 })
  edited(ck, "^gait%-checkpoint 1\n", "gait-checkpoint 10\n")
  local ok, err = pcall(search, ck, { resume = true })
  T.remove_tree(dir)
  T.equal(ok, false)
  T.truthy(tostring(err):find("first line exactly 'gait-checkpoint 1'", 1, true), tostring(err))
end)

T.test("a checkpoint with CRLF line ends resumes as the LF one does", function()
  local dir = T.tmpdir()
  local ck = dir .. "/ck.txt"
  search(ck, { generations = 2 })
  local lf = read(ck)
  local from_lf = search(ck, { resume = true })
  write(ck, (lf:gsub("\n", "\r\n")))
  local ok, from_crlf = pcall(search, ck, { resume = true })
  T.remove_tree(dir)
  T.equal(ok, true, tostring(from_crlf))
  if ok then same_result(from_lf, from_crlf, "CRLF") end
end)

-- Ctrl-C during scripts/search.lua --write: the animal file stays.
local function interrupted_search(args)
  local dir = T.tmpdir()
  local goat = read(root .. "/animals/goat.lua")
  write(dir .. "/goat.lua", goat)
  local out, info = dir .. "/out", dir .. "/info"
  local cmd = string.format(
    "%s %s %s trot %s --threads 1 --quiet " ..
    ">%s 2>&1 </dev/null & pid=$!; sleep 1.5; kill -INT $pid; wait $pid; echo $? >%s",
    shq(exe()), shq(root .. "/scripts/search.lua"), shq(dir .. "/goat.lua"), args, shq(out), shq(info))
  os.execute("sh -c " .. shq(cmd))
  local code = tonumber((read(info) or ""):match("%d+"))
  local text, log = read(dir .. "/goat.lua"), read(out) or ""
  T.remove_tree(dir)
  return code, text, goat, log
end

T.test("Ctrl-C during scripts/search.lua --write writes no animal file and exits 130", function()
  exe()
  local code, text, goat, log = interrupted_search("--population 8 --generations 50 --strides 20 --settle 5 --write")
  T.equal(code, 130, log)
  T.equal(text, goat, "the animal file is as it was")
  T.truthy(log:find("left as it was", 1, true), log)
end)

T.test("Ctrl-C with --write-partial writes the best so far and still exits 130", function()
  exe()
  -- Short generations: several are complete when the signal comes; the
  -- first individual is the stored gait, so the best runs.
  local code, text, goat, log = interrupted_search(
    "--population 4 --generations 100000 --strides 3 --settle 0 --write-partial")
  T.equal(code, 130, log)
  T.truthy(text ~= goat and text:find("by gait.animal:save", 1, true), "the animal file is rewritten: " .. log)
end)
