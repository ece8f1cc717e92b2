-- The second experiment of doc/controllers.md: horse_small's trot searched
-- again under pitch_trot.lua, once with the pitch gain among the
-- parameters (controller_params.k_pitch in [0, 1]) and once with it held
-- at 0, the rest of gait.search_defaults the same, two seeds each
-- (population 16, 8 generations, the stability certificate on).
--   ./gait scripts/controllers/pitch_search.lua [threads]
local gait = require "gait"
local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local path = here .. "pitch_trot.lua"
local threads = tonumber(arg and arg[1]) or 2

local function search(with_k, seed)
  local a = gait.animal(gait.find_animal("horse_small"))
  a.trot.controller = path
  local ranges = gait.search_defaults(a, "trot")
  if not with_k then
    ranges["controller_params.k_pitch"] = nil
    a.trot.controller_params = { k_pitch = 0 }
  end
  local w0 = gait.wall_clock()
  local s = gait.search(a, "trot", { params = ranges, population = 16, generations = 8, seed = seed,
                                     threads = threads, stability = true, quiet = true })
  local b = s:apply(a:copy())
  local c = gait.cycle(b, "trot", { section = "touchdown" })
  local r = s.run
  print(string.format("%-8s %4d %8.5f %8.4f %-5s %6.3f %7.0f %-5s %s %5.0f",
    with_k and "searched" or "0", seed, s.cost, b.trot.controller_params.k_pitch, tostring(r and r.valid),
    r and r.speed or 0 / 0, r and r.k_leg or 0 / 0, tostring(c.found and c.valid),
    c.found and string.format("%.4f", c.max_multiplier) or "none", gait.wall_clock() - w0))
end

print(string.format("%-8s %4s %8s %8s %-5s %6s %7s %-5s %s %5s", "k_pitch", "seed", "cost", "k_pitch", "valid",
  "u m/s", "k_leg", "cycle", "max |mu|", "wall"))
for _, seed in ipairs{ 1, 2 } do
  search(true, seed)
  search(false, seed)
end
