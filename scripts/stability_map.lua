-- scripts/stability_map.lua: where stable running begins (make map).
--
--   gait scripts/stability_map.lua [--out DIR] [--points N] [--jobs N]
--                                  [--animals a,b,...] [--families k_leg,delay,gallop]
--                                  [--tolerance T] [--no-figures]
--
-- For each animal, three families of limit cycles at the stored gait's own
-- speed (gait.family; lua/gait/stability.lua says which ranges): the trot
-- along k_leg (0.5x to 2x Farley's), the trot along trot.delay (which
-- moves its stride frequency), the gallop along its clock's frequency
-- (0.6x to 1.6x the data line 269 M^-0.14 /min).  The families run as
-- independent jobs (gait.jobs, --jobs workers, default all cores), each on
-- one thread; the points do not depend on how they are shared out.
--
-- Writes into DIR (default out/), each file atomically:
--   map_points.csv        every point of every family
--   map.md                the table of lowest stable k_leg and stride
--                         frequency, the power-law fits and the timing
--   map_k_leg.png/.svg, map_stride_frequency.png/.svg, map_cot.png/.svg
local gait = require "gait"
local S = require "gait.stability"
local files = require "gait.files"

local usage = "usage: gait scripts/stability_map.lua [--out DIR] [--points N] [--jobs N] [--animals a,b] [--families k_leg,delay,gallop] [--tolerance T] [--no-figures]"
local function die(msg)
  io.stderr:write("stability_map.lua: ", msg, "\n", usage, "\n")
  os.exit(2)
end

local out, points, jobs, animals, figures, tolerance, kinds = "out", 25, nil, gait.paper_animals, true, 0.005, nil
local i = 1
while arg[i] do
  local a = arg[i]
  if a == "--out" then out = arg[i + 1] or die("--out: expected a directory"); i = i + 2
  elseif a == "--points" then points = math.tointeger(tonumber(arg[i + 1] or "")) or die("--points: expected a whole number"); i = i + 2
  elseif a == "--jobs" then jobs = math.tointeger(tonumber(arg[i + 1] or "")) or die("--jobs: expected a whole number"); i = i + 2
  elseif a == "--tolerance" then tolerance = tonumber(arg[i + 1] or "") or die("--tolerance: expected a number"); i = i + 2
  elseif a == "--animals" then
    animals = {}
    for n in (arg[i + 1] or ""):gmatch("[^,]+") do animals[#animals + 1] = n end
    if #animals == 0 then die("--animals: expected a list of names") end
    i = i + 2
  elseif a == "--families" then
    kinds = {}
    for n in (arg[i + 1] or ""):gmatch("[^,]+") do
      if not S.labels[n] then die("--families: expected names from k_leg, delay, gallop, got " .. n) end
      kinds[#kinds + 1] = n
    end
    if #kinds == 0 then die("--families: expected a list of names") end
    i = i + 2
  elseif a == "--no-figures" then figures = false; i = i + 1
  else die("unknown argument " .. a) end
end
if points < 2 then die("--points: expected at least 2") end

files.mkdir_p(out, "stability_map.lua")
local cores = #gait.core._bench.cpus()
local list = S.jobs(animals, points, 1, tolerance, kinds)
local clock0 = os.time()
local opts = { threads = jobs or cores }
local results = gait.jobs(list, "gait.stability.job", opts)
local seconds = os.difftime(os.time(), clock0)
local failed = 0
for k, r in ipairs(results) do
  if r.failed then
    failed = failed + 1
    io.stderr:write(string.format("stability_map.lua: %s %s failed: %s\n", list[k].animal, list[k].kind, tostring(r.error)))
  end
end

-- Every point, one CSV.
local header = { "animal", "kind", "gait", "param", "value", "found", "max_multiplier", "stable", "valid", "failing",
                 "speed", "target_speed", "target_factor", "k_leg", "k_leg_ratio", "k_vert", "stride_frequency",
                 "stride_frequency_ratio", "duty_factor_1", "duty_factor_2", "duty_factor_3", "duty_factor_4",
                 "cot", "cot_work", "cot_taylor", "residual", "period", "reason" }
local rows = {}
for _, r in ipairs(results) do
  if not r.failed then
    for _, p in ipairs(r.points) do
      local row = {}
      for k, v in pairs(p) do row[k] = v end
      row.animal, row.kind, row.gait, row.param = r.animal, r.kind, r.gait, r.param
      for j = 1, 4 do row["duty_factor_" .. j] = p.duty_factor and p.duty_factor[j] end
      rows[#rows + 1] = row
    end
  end
end
files.write_atomic(out .. "/map_points.csv", files.csv_text(header, rows), "stability_map.lua")

local summary = S.summary(results)
local fits = S.fits(summary)
local text = S.report(results, summary, fits, seconds, opts.threads, os.clock())
files.write_atomic(out .. "/map.md", text, "stability_map.lua")
io.write(text)
if figures then
  local written, msg = S.figures(results, out)
  if not written then io.stderr:write("stability_map.lua: no figures: ", tostring(msg), "\n")
  else print("wrote " .. table.concat(written, " ")) end
end
print(string.format("wrote %s/map_points.csv, %s/map.md", out, out))
if failed > 0 then os.exit(1) end
