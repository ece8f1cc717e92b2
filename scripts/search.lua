-- scripts/search.lua: a parameter search from the command line.
--
--   gait scripts/search.lua ANIMAL trot|gallop [options]
--
--   --seed N            random seed (1)
--   --generations N     generations (20)
--   --population N      population (24)
--   --threads N         evaluation threads (all cores)
--   --strides N         measured strides per evaluation (20)
--   --settle N          settling strides before them (10)
--   --params a,b,c      search only these parameters (default ranges of
--                       gait.search_defaults); --fixed-table1 leaves out
--                       the limb stiffnesses and target speeds of Table 1
--   --checkpoint FILE   checkpoint after every generation; --resume continues
--   --write             write the best parameters back into the animal file
--                       (atomically, with a comment recording seed and cost);
--                       not after Ctrl-C: an interrupted search writes
--                       nothing and exits 130, unless --write-partial
--   --write-partial     write even the best of an interrupted search
--   --force             let --checkpoint replace a file that is not a
--                       checkpoint
--   --stability         certify candidates by their limit cycle's Floquet
--                       multipliers (slower: a Newton solve per periodic one)
--   --quiet             no progress line
local gait = rawget(_G, "gait") or require "gait"

local usage = "usage: gait scripts/search.lua ANIMAL trot|gallop [--seed N] [--generations N] " ..
  "[--population N] [--threads N] [--strides N] [--settle N] [--params a,b] [--fixed-table1] " ..
  "[--checkpoint FILE] [--resume] [--force] [--stability] [--write] [--write-partial] [--quiet]"

local function die(msg)
  io.stderr:write("search.lua: ", msg, "\n", usage, "\n")
  os.exit(1)
end

local animal, g = arg[1], arg[2]
if not animal or not g then die("expected an animal and a gait") end
if g ~= "trot" and g ~= "gallop" then die("gait: expected trot or gallop, got " .. g) end

local opts, write, only, fixed, partial = {}, false, nil, false, false
local numeric = { seed = true, generations = true, population = true, threads = true, strides = true, settle = true }
local i = 3
while arg[i] do
  local a = arg[i]
  local key = a:match("^%-%-([%w-]+)$")
  if not key then die("unknown argument " .. a) end
  if numeric[key] then
    local v = tonumber(arg[i + 1])
    if not v then die("--" .. key .. ": expected a number, got " .. tostring(arg[i + 1])) end
    opts[key] = v
    i = i + 2
  elseif key == "checkpoint" then
    if not arg[i + 1] then die("--checkpoint: expected a file") end
    opts.checkpoint = arg[i + 1]
    i = i + 2
  elseif key == "params" then
    if not arg[i + 1] then die("--params: expected a comma-separated list") end
    only = {}
    for name in arg[i + 1]:gmatch("[^,]+") do only[#only + 1] = name end
    i = i + 2
  elseif key == "resume" then opts.resume = true; i = i + 1
  elseif key == "write" then write = true; i = i + 1
  elseif key == "write-partial" then write, partial = true, true; i = i + 1
  elseif key == "force" then opts.force = true; i = i + 1
  elseif key == "quiet" then opts.quiet = true; i = i + 1
  elseif key == "stability" then opts.stability = true; i = i + 1
  elseif key == "fixed-table1" then fixed = true; i = i + 1
  else die("unknown option --" .. key) end
end

local a = gait.animal(animal)
local defaults = gait.search_defaults(a, g)
local ranges = {}
if only then
  for _, name in ipairs(only) do
    if not defaults[name] then
      local t = {}
      for k in pairs(defaults) do t[#t + 1] = k end
      table.sort(t)
      die("--params: unknown parameter '" .. name .. "' (known: " .. table.concat(t, ", ") .. ")")
    end
    ranges[name] = defaults[name]
  end
else
  for k, v in pairs(defaults) do ranges[k] = v end
end
if fixed then
  for _, k in ipairs{ "fore.stiffness", "hind.stiffness", "fore_target", "hind_target" } do ranges[k] = nil end
end
opts.params = ranges

local t0 = os.time()
local s = gait.search(a, g, opts)
print(s)
local interrupted = s.status == "interrupted"
if interrupted then
  print("interrupted: the best so far is above" .. (opts.checkpoint and "; resume with --resume" or ""))
  if write and not partial then
    io.stderr:write("search.lua: interrupted: the animal file is left as it was (--write-partial writes the best so far)\n")
    os.exit(130)
  end
end
if write then
  if not s.run or s.run.status ~= "ok" then
    io.stderr:write("search.lua: the best candidate does not run; the animal file is left as it was\n")
    os.exit(1)
  end
  s:apply(a)
  local path = gait.find_animal(animal)
  local r = s.run
  local note = string.format("search %s: seed %d, %d generations x %d, cost %.4g, %d s; speed %.3f m/s, periodic %s%s",
    g, s.seed, s.generations, s.population, s.cost, os.time() - t0, r.speed or 0, tostring(r.periodic),
    r.k_leg and string.format(", k_leg %.1f kN/m", r.k_leg / 1e3) or "")
  a:save(path, note)
  print("wrote " .. path .. " (" .. note .. ")")
end
-- 128 + SIGINT, as a shell reports a command Ctrl-C stopped.
if interrupted then os.exit(130) end
