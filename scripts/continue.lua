-- scripts/continue.lua: follow a stored gait's stable limit cycle while
-- scaling parameters together, from the command line.
--
--   gait scripts/continue.lua ANIMAL trot|gallop --params a,b [options]
--
--   --params a,b        parameters scaled together (names as in gait.search)
--   --factor F          the last factor to try (1.1; below 1 walks down)
--   --step S            first step of the factor (0.01), halved on failure
--   --speed V           stop once the cycle's speed reaches V m/s
--   --write             write the result into the animal file (atomically,
--                       with a comment recording the walk)
--
-- Each step finds the cycle again by Newton from the last one (gait.continue);
-- the animal ends at the last factor whose cycle is valid and stable.
local gait = require "gait"

local usage = "usage: gait scripts/continue.lua ANIMAL trot|gallop --params a,b [--factor F] [--step S] [--speed V] [--write]"
local function die(msg)
  io.stderr:write("continue.lua: ", msg, "\n", usage, "\n")
  os.exit(2)
end

local animal, g = arg[1], arg[2]
if not animal or (g ~= "trot" and g ~= "gallop") then die("expected an animal and a gait") end
local opts, write = {}, false
local i = 3
while arg[i] do
  local key = arg[i]:match("^%-%-(.+)$")
  if not key then die("unknown argument " .. arg[i]) end
  if key == "write" then
    write, i = true, i + 1
  elseif key == "params" then
    if not arg[i + 1] then die("--params: expected a list of names") end
    opts.params = {}
    for name in arg[i + 1]:gmatch("[^,]+") do opts.params[#opts.params + 1] = name end
    i = i + 2
  elseif key == "factor" or key == "step" or key == "speed" then
    local v = tonumber(arg[i + 1])
    if not v then die("--" .. key .. ": expected a number, got " .. tostring(arg[i + 1])) end
    opts[key], i = v, i + 2
  else
    die("unknown option --" .. key)
  end
end
if not opts.params then die("--params is required") end

local ok, a = pcall(gait.animal, animal)
if not ok then die(tostring(a)) end
local path = gait.continue(a, g, opts)
for _, p in ipairs(path) do
  print(string.format("factor %.5g: speed %.4f m/s, max |multiplier| %.4f, period %.4f s", p.factor, p.speed, p.max_multiplier, p.period))
end
print("stopped: " .. tostring(path.reason))
if write and #path > 1 then
  local last = path[#path]
  -- The walk applied the cycle it followed (c:apply: the gait table's
  -- state), but the file is written without it: the parameters are
  -- written only if they also run from the file's own start, as
  -- tests/gaits.lua will run them.
  a[g].state = nil
  local copy = a:copy()
  local r = gait.run(copy, g, { strides = 20 })
  if not (r.status == "ok" and r.periodic and r.valid) then
    io.stderr:write(string.format("continue.lua: from the file's own start the %s is %s (%s); %s is left as it was\n",
      g, r.status == "ok" and (r.valid and "not periodic" or "not a valid gait") or r.status,
      tostring(r.reason or "see the run"), gait.find_animal(animal)))
    os.exit(1)
  end
  local file = gait.find_animal(animal)
  a:save(file, string.format("%s continued along %s x %.5g (gait.continue): cycle speed %.4f m/s, max |multiplier| %.4f",
    g, table.concat(opts.params, ", "), last.factor, last.speed, last.max_multiplier))
  print("wrote " .. file)
end
