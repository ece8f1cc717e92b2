-- The experiment of doc/controllers.md: the trot of horse_small and the
-- chipmunk under pitch_trot.lua at several pitch gains, against the
-- built-in trot: run measures (20 strides after 10) and the limit cycle's
-- largest Floquet multiplier.
--   ./gait scripts/controllers/pitch_experiment.lua
local gait = require "gait"
local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local path = here .. "pitch_trot.lua"

local function row(name, label, r, c)
  print(string.format("%-12s %-9s %-5s %7.4f %7.4f %7.3f %7.4f  %-5s %-5s %s", name, label, r.status,
    r.speed or 0 / 0, r.stride_frequency or 0 / 0, r.cot_work or 0 / 0,
    r.validity and r.validity.swing_depth / r.leg_length * 100 or 0 / 0,
    tostring(r.valid), tostring(c.found and c.valid),
    c.found and string.format("%.4f", c.max_multiplier) or ("not found: " .. tostring(c.reason):sub(1, 60))))
end

print(string.format("%-12s %-9s %-5s %7s %7s %7s %7s  %-5s %-5s %s", "animal", "k_pitch", "run", "u m/s",
  "f Hz", "COT", "swing%", "valid", "cycle", "max |multiplier|"))
for _, name in ipairs{ "horse_small", "chipmunk" } do
  local a = gait.animal(gait.find_animal(name))
  row(name, "built-in", gait.run(a, "trot"), gait.cycle(a, "trot", { section = "touchdown" }))
  for _, k in ipairs{ 0, 0.1, 0.25, 0.5, 1 } do
    a.trot.controller = path
    a.trot.controller_params = { k_pitch = k }
    row(name, tostring(k), gait.run(a, "trot"), gait.cycle(a, "trot"))
  end
end
