-- scripts/verify_gaits.lua: are the stored gaits what the recipe writes?
--
--   gait scripts/verify_gaits.lua [--threads N] [--out DIR] [--compare DIR] [--stored DIR] [animal ...]
--
-- Runs the recipe (scripts/search_all.lua) with the default seed and no
-- options into DIR (default out/verify_gaits), then compares every animal
-- it wrote with animals/NAME.lua: every number of both gaits and the limb
-- springs, relatively, and every word.  --compare DIR skips the search and
-- compares a directory search_all wrote earlier; --stored DIR compares
-- with DIR/NAME.lua instead of the stored animals (gait.find_animal).
-- Animals named: the recipe runs for those alone, which is another run
-- than the stored one when fewer than six are named (an animal may start
-- from a gait found earlier in the same run).
--
-- Runs agree to the last bit only on one class of compiled code
-- (gait.code_class: the hot functions are built for any x86-64 and for
-- x86-64-v3 with FMA, which rounds once where a multiply and an add round
-- twice; a search amplifies that).  search_all writes its class into each
-- file's last "saved" line; where the stored file's class is this
-- machine's the bound is 1e-12, else 1e-6, and the script says so.  A
-- stored file whose last save is not the recipe's (search_all with the
-- default seed and options) fails: a hand edit or another seed came after.
--
-- Exit status 0 when every animal agrees, 1 otherwise (2: bad arguments).
local gait = rawget(_G, "gait") or require "gait"
local files = require "gait.files"

local usage = "usage: gait scripts/verify_gaits.lua [--threads N] [--out DIR] [--compare DIR] [--stored DIR] [animal ...]"
local function die(msg)
  io.stderr:write("verify_gaits.lua: ", msg, "\n", usage, "\n")
  os.exit(2)
end

local M = {}

-- The numbers and words of animal a that the recipe writes: both gait
-- tables, whole, and the limb springs; path -> value.
local function leaves(t, prefix, out)
  for k, v in pairs(t) do
    local p = prefix .. "." .. tostring(k)
    if type(v) == "table" then leaves(v, p, out) else out[p] = v end
  end
  return out
end

function M.written(a)
  local out = { ["fore.stiffness"] = a.fore.stiffness, ["hind.stiffness"] = a.hind.stiffness }
  for _, g in ipairs{ "trot", "gallop" } do
    if type(a[g]) == "table" then leaves(a[g], g, out) end
  end
  return out
end

-- The last "saved" block of an animal file's text (the "saved" line and
-- the comment lines under it), and what it says of the recipe: the code
-- class, and whether one run of search_all with the default seed (1) and
-- options wrote both gaits.
function M.provenance(text)
  local block
  for line in text:gmatch("[^\n]+") do
    if line:match("^%-%- saved ") then block = { line }
    elseif block and line:match("^%-%-") and not block.closed then block[#block + 1] = line
    elseif block then block.closed = true end
  end
  if not block then return { recipe = false, why = "no \"saved\" line" } end
  local all = table.concat(block, "\n")
  local p = { text = all, class = all:match("code class ([%w%-]+)") }
  local by_recipe = all:find("scripts/search_all.lua", 1, true) ~= nil
  local defaults = all:find("seed 1, defaults", 1, true) ~= nil
  local both = all:find("trot: ", 1, true) ~= nil and all:find("gallop: ", 1, true) ~= nil
  p.recipe = by_recipe and defaults and both
  if not by_recipe then p.why = "its last save is not scripts/search_all.lua's"
  elseif not defaults then p.why = "its last save is scripts/search_all.lua's, but not with the default seed and options"
  elseif not both then p.why = "its last save by scripts/search_all.lua wrote one gait, not both" end
  return p
end

-- Compares the recipe's animal b (file text btext) with the stored a
-- (text atext): { agree, bound, worst, where, differences, note }.
function M.compare(a, atext, b, btext, class)
  local pa, pb = M.provenance(atext), M.provenance(btext)
  local r = { differences = {}, worst = 0 }
  local same_class = pa.class ~= nil and pa.class == (pb.class or class)
  r.bound = same_class and 1e-12 or 1e-6
  if not same_class then
    r.note = pa.class and string.format("stored on code class %s, compared on %s: to 1e-6", pa.class, tostring(pb.class or class))
      or "the stored file records no code class: to 1e-6"
  end
  local wa, wb = M.written(a), M.written(b)
  local keys = {}
  for k in pairs(wa) do keys[k] = true end
  for k in pairs(wb) do keys[k] = true end
  local sorted = {}
  for k in pairs(keys) do sorted[#sorted + 1] = k end
  table.sort(sorted)
  for _, k in ipairs(sorted) do
    local x, y = wa[k], wb[k]
    if type(x) == "number" and type(y) == "number" then
      local d = x == y and 0 or math.abs(x - y) / math.max(math.abs(x), math.abs(y))
      if d ~= d then d = math.huge end
      if d > r.worst then r.worst, r.where = d, k end
      if d > r.bound then r.differences[#r.differences + 1] = string.format("%s: stored %.17g, recipe %.17g", k, x, y) end
    elseif x ~= y then
      r.differences[#r.differences + 1] = string.format("%s: stored %s, recipe %s", k, tostring(x), tostring(y))
      r.worst, r.where = math.huge, k
    end
  end
  if not pa.recipe then table.insert(r.differences, 1, "animals file: " .. pa.why) end
  r.agree = #r.differences == 0
  return r
end

-- The recipe's command line: search_all with the default seed and
-- options into out_dir; the animals only when some are named, since the
-- run of all six is what the stored files are (their donors included).
function M.recipe_command(exe, script, out_dir, threads, wanted)
  local cmd = { files.shq(exe), files.shq(script), "--out", files.shq(out_dir) }
  if threads then cmd[#cmd + 1] = "--threads " .. threads end
  if #wanted < #gait.paper_animals then
    for _, n in ipairs(wanted) do cmd[#cmd + 1] = files.shq(n) end
  end
  return table.concat(cmd, " ")
end

-- Is this file run as a script (not loaded by a test for M)?
if not (arg and arg[0] and arg[0]:find("verify_gaits%.lua$")) then return M end

local threads, out_dir, compare_dir, stored_dir = nil, "out/verify_gaits", nil, nil
local wanted = {}
do
  local i = 1
  while arg[i] do
    local a = arg[i]
    if a == "--threads" then
      threads = math.tointeger(tonumber(arg[i + 1]))
      if not threads or threads < 1 then die("--threads: expected a positive whole number, got " .. tostring(arg[i + 1])) end
      i = i + 2
    elseif a == "--out" then out_dir = arg[i + 1] or die("--out: expected a directory"); i = i + 2
    elseif a == "--compare" then compare_dir = arg[i + 1] or die("--compare: expected a directory"); i = i + 2
    elseif a == "--stored" then stored_dir = arg[i + 1] or die("--stored: expected a directory"); i = i + 2
    elseif a:sub(1, 1) == "-" then die("unknown option " .. a)
    else
      local known = false
      for _, n in ipairs(gait.paper_animals) do known = known or n == a end
      if not known then die(a .. ": expected one of " .. table.concat(gait.paper_animals, ", ")) end
      wanted[#wanted + 1] = a
      i = i + 1
    end
  end
end
if #wanted == 0 then for _, n in ipairs(gait.paper_animals) do wanted[#wanted + 1] = n end end

local class = gait.code_class()
local dir = compare_dir or out_dir
if not compare_dir then
  files.mkdir_p(out_dir)
  local line = M.recipe_command(arg[-1] or "./gait", (arg[0]:gsub("verify_gaits%.lua$", "search_all.lua")),
                                out_dir, threads, wanted)
  print("verify_gaits: " .. line)
  io.flush()
  local ok = os.execute(line)
  if not ok then io.stderr:write("verify_gaits.lua: the recipe's run failed: ", line, "\n"); os.exit(1) end
end

print(string.format("\n%-12s %-8s %-10s %s", "animal", "verdict", "worst", "where / why"))
local failed = 0
for _, n in ipairs(wanted) do
  local stored_path = stored_dir and stored_dir .. "/" .. n .. ".lua" or gait.find_animal(n)
  local path = dir .. "/" .. n .. ".lua"
  local btext = files.read(path)
  if not btext then
    failed = failed + 1
    print(string.format("%-12s %-8s %-10s %s", n, "missing", "-", "the recipe wrote no " .. path))
  else
    local r = M.compare(gait.animal(stored_path), files.read(stored_path), gait.animal(path), btext, class)
    if not r.agree then failed = failed + 1 end
    print(string.format("%-12s %-8s %-10s %s%s", n, r.agree and "agrees" or "differs",
      r.worst == math.huge and "word" or string.format("%.2g", r.worst), r.where or "",
      r.note and " (" .. r.note .. ")" or ""))
    for k = 1, math.min(#r.differences, 5) do print("    " .. r.differences[k]) end
    if #r.differences > 5 then print(string.format("    ... %d more", #r.differences - 5)) end
  end
end
print(string.format("\n%d of %d animals agree with what the recipe writes (code class %s)", #wanted - failed, #wanted, class))
os.exit(failed == 0 and 0 or 1)
