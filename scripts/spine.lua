-- scripts/spine.lua: does a flexing back give the small animals their
-- gallop stride frequency? (make spine; issue 21, doc/spine.md)
--
--   gait scripts/spine.lua [--out DIR] [--animals a,b,...] [--values N]
--                          [--high K] [--low K] [--points N] [--quick]
--                          [--tune] [--budget S | --evaluations N] [--no-frequency] [--no-figures]
--                          [--threads N]
--
-- Back stiffness in units of M g L0 per radian (K).  The grid: N (7)
-- values spaced evenly in log K from --high (default the chipmunk's Table
-- 1 gallop value, about 37: a rigid back) to --low (default the large
-- horse's Table 1 gallop value, about 1.7), the same for every animal.
--
-- For each animal (default chipmunk, dog_small and goat, the goat the
-- control: a large animal whose gallop is near the data line) its stored
-- gallop's limit cycle is followed along gallop.back_stiffness with
-- gait.family, the speed held at the stored gait's, by short families
-- chained from the animal's own K to each grid value in turn (up and
-- down), each of --points (4) values evenly spaced between its two ends;
-- the animal is moved to each reached value with fam:apply and starts its
-- next runs on that cycle (gallop.state).  At each value:
--   - the strict acceptance (gait.acceptance: speed within 3 % of Table 1,
--     the base and four nuisance variants ok, periodic, valid_strict,
--     stable, measures within 5 %), with the checks that failed;
--   - a traced run of 20 strides (after 10): stride frequency, hind-limb
--     excursion, fore duty factor, flight (mean and the shortest stride's
--     aerial fraction), F/Mg, COT, the back joint's range of motion per
--     stride (front_trunk.angle, max - min in each stride; mean and
--     largest), and the cycle's max |multiplier|;
--   - (not with --no-frequency) the gallop's clock: the gallop controller
--     sets the stride frequency by its clock period, so the back at a held
--     clock cannot move it; a second family along "stride_frequency" (a
--     factor on the clock's frequency) from 1 down past the data line
--     finds the lowest stride frequency at which the cycle at this back is
--     still stable and valid (the family's boundary), and the lowest of
--     its grid points whose 20-stride run is also valid_strict (a gallop
--     by the definition, legs landing at full length).
-- --tune: where a point fails the acceptance, a:tune("gallop", { budget =
-- S }) (--budget, 60 s, or --evaluations N for a budget that does not
-- depend on the machine's load; lua/gait/recipe.lua) from it, its result a row of
-- its own ("tuned") beside the family's; where the chain's cycle is lost,
-- a:tune from the last reached point moved to the value (from the
-- animal's start), the chain going on from the tuned gait if it passes.
--
-- Writes into DIR/spine (DIR default out/), each file atomically:
--   table.txt   what is printed: one row per animal and value
--   spine.csv   the same rows, every field
--   <animal>_K<K>.lua  each tuned gait that passes (--tune), as a:save
--               writes it
--   spine.png/.svg  stride frequency and hind excursion over their data
--               lines, flight and max |multiplier|, against K (not with
--               --no-figures)
-- --quick: 2 points per chained family, 3 on the clock's family.
-- Changes no stored animal: every animal is a copy.
local gait = rawget(_G, "gait") or require "gait"
local files = require "gait.files"
local reference = require "gait.reference"

local format = string.format
local WHO = "spine.lua"
local usage = [==[usage: gait scripts/spine.lua [--out DIR] [--animals a,b,...] [--values N] [--high K] [--low K]
       [--points N] [--quick] [--tune] [--budget S | --evaluations N] [--no-frequency] [--no-figures] [--threads N]]==]

local function die(msg)
  io.stderr:write(WHO, ": ", msg, "\n", usage, "\n")
  os.exit(2)
end

local G = gait.defaults and gait.defaults.gravity or 9.81
local function unit(a) return a.mass * G * a.leg_length end       -- N m per (M g L0 / rad)
local function K_of(a) return a.gallop.back_stiffness / unit(a) end

local o = { out = "out", animals = { "chipmunk", "dog_small", "goat" }, values = 7, points = 4, fpoints = 7,
            tune = false, budget = 60, frequency = true, figures = true, threads = 2 }
do
  local i = 1
  local function value(name)
    local v = arg[i + 1]
    if v == nil or v:sub(1, 2) == "--" then die(name .. ": expected a value") end
    i = i + 1
    return v
  end
  local function whole(name, lo, hi)
    local v = math.tointeger(tonumber(value(name)))
    if not v or v < lo or v > hi then die(format("%s: expected a whole number from %d to %d", name, lo, hi)) end
    return v
  end
  local function positive(name)
    local s = value(name)
    local v = tonumber(s)
    if not v or v ~= v or v <= 0 or v == math.huge then die(format("%s: expected a positive number, got %q", name, s)) end
    return v
  end
  while arg[i] do
    local a = arg[i]
    if a == "--out" then o.out = value(a)
    elseif a == "--animals" then
      o.animals = {}
      for n in value(a):gmatch("[^,]+") do o.animals[#o.animals + 1] = n end
    elseif a == "--values" then o.values = whole(a, 2, 50)
    elseif a == "--high" then o.high = positive(a)
    elseif a == "--low" then o.low = positive(a)
    elseif a == "--points" then o.points = whole(a, 2, 50)
    elseif a == "--threads" then o.threads = whole(a, 1, 16)
    elseif a == "--quick" then o.points, o.fpoints = 2, 3
    elseif a == "--tune" then o.tune = true
    elseif a == "--budget" then o.budget = positive(a)
    elseif a == "--evaluations" then o.budget = { evaluations = whole(a, 6, 1e6) }
    elseif a == "--no-frequency" then o.frequency = false
    elseif a == "--no-figures" then o.figures = false
    else die("unknown option " .. a) end
    i = i + 1
  end
end

local animals = {}
for _, n in ipairs(o.animals) do
  local ok, a = pcall(gait.animal, n)
  if not ok then die(format("--animals: %s", tostring(a))) end
  if type(a.gallop) ~= "table" or type(a.gallop.back_stiffness) ~= "number" then
    die(format("--animals: %s has no gallop with a back stiffness", n))
  end
  animals[#animals + 1] = a
end
o.high = o.high or K_of(gait.animal("chipmunk"))
o.low = o.low or K_of(gait.animal("horse_large"))
if o.high == o.low then die("--high, --low: expected two different stiffnesses") end
local grid = {}
for i = 1, o.values do
  grid[i] = o.high * (o.low / o.high) ^ ((i - 1) / (o.values - 1))
end

local dir = o.out .. "/spine"
files.mkdir_p(dir, WHO)

local lines = {}
local function line(fmt, ...)
  local s = format(fmt, ...)
  print(s)
  io.stdout:flush()
  lines[#lines + 1] = s
end

local function finite(x) return type(x) == "number" and x == x and x > -math.huge and x < math.huge end
local function deg(x) return finite(x) and x * 180 / math.pi or nil end
local function mean(t)
  if type(t) ~= "table" or #t == 0 then return nil end
  local s = 0
  for _, x in ipairs(t) do s = s + x end
  return s / #t
end

-- The data lines, in the script's units (/min, deg).
local excursion_data
for _, r in ipairs(reference.rows) do
  if r[1] == "hind_excursion_angle" and r[2] == "gallop" and r[3] == "data" then excursion_data = r end
end
local function f_line(m) return 60 * gait.stride_frequency_line(m) end
local function x_line(m) return excursion_data.a * m ^ excursion_data.b end

-- The back joint's range of motion in each stride of a traced run (rad).
local function back_rom(r)
  local tr = r:trace()
  local k
  for i, n in ipairs(tr.names) do if n == "front_trunk.angle" then k = i end end
  if not k then return nil end
  local q, t = tr.q[k], tr.t
  local roms, j = {}, 1
  for _, s in ipairs(r.strides) do
    local lo, hi = math.huge, -math.huge
    while j <= #t and t[j] < s.t0 do j = j + 1 end
    local jj = j
    while jj <= #t and t[jj] <= s.t1 do
      lo, hi = math.min(lo, q[jj]), math.max(hi, q[jj])
      jj = jj + 1
    end
    if hi >= lo then roms[#roms + 1] = hi - lo end
  end
  local m = 0
  for _, x in ipairs(roms) do m = math.max(m, x) end
  return mean(roms), #roms > 0 and m or nil
end

-- The measures of animal b's gallop (a 20-stride traced run).
local function measure(b, row)
  local ok, r = pcall(gait.run, b, "gallop", { strides = 20, trace = true, quiet = true })
  if not ok then row.run = tostring(r); return end
  row.run = r.status
  if r.status ~= "ok" then return end
  row.speed = r.speed
  row.stride_frequency = finite(r.stride_frequency) and 60 * r.stride_frequency or nil
  row.hind_excursion = deg(r.hind_excursion)
  row.fore_duty_factor = r.fore_duty_factor
  row.flight = r.aerial_fraction
  local lo
  for _, s in ipairs(r.strides) do
    if finite(s.aerial_fraction) then lo = math.min(lo or math.huge, s.aerial_fraction) end
  end
  row.flight_min = lo
  row.force_per_weight = r.force_per_weight
  row.cot = r.cot
  row.valid_strict = r.valid_strict
  -- The stride's geometry, per hind leg: its contact length is DF u / f
  -- (DF the hind legs' duty factor), and over a planted foot the hip
  -- travels 2 l sin(alpha / 2) at most, l the hip-toe length (L0 here):
  -- f_geom is the stride frequency of that chord, and leg_need the l (in
  -- L0) the data line's frequency needs at this DF and excursion.
  local dfh = r.duty_factor and finite(r.duty_factor[1]) and finite(r.duty_factor[2])
    and 0.5 * (r.duty_factor[1] + r.duty_factor[2]) or nil
  row.hind_duty_factor = dfh
  if dfh and finite(r.hind_excursion) and finite(r.speed) then
    local chord = 2 * b.leg_length * math.sin(r.hind_excursion / 2)
    row.f_geom = 60 * r.speed * dfh / chord
    local c_need = dfh * r.speed / (f_line(b.mass) / 60)
    row.contact_need = c_need / b.leg_length
    row.leg_need = c_need / (2 * math.sin(r.hind_excursion / 2)) / b.leg_length
  end
  local rm, rx = back_rom(r)
  row.back_rom, row.back_rom_max = deg(rm), deg(rx)
end

local function judge(b, row)
  local ok, v = pcall(gait.acceptance, b, "gallop", { threads = o.threads })
  if not ok then row.passes, row.failing = false, "acceptance: " .. tostring(v); return end
  row.passes = v.passes
  local bad = {}
  for _, c in ipairs(v.checks) do if not c.pass then bad[#bad + 1] = c.name end end
  row.failing = table.concat(bad, "; ")
  row.judged_mu = v.case.base.max_multiplier
end

-- The lowest stride frequency the cycle at this back reaches, stable and
-- valid, by a family along the clock's frequency.
local function clock_family(b, row, vtarget)
  local f0 = row.stride_frequency
  if not f0 then return end
  local lo = math.min(0.8, 0.85 * f_line(b.mass) / f0)
  local ok, fam = pcall(gait.family, b, "gallop", { param = "stride_frequency", from = 1, to = lo,
    points = o.fpoints, speed = vtarget, threads = o.threads, tolerance = 0.01,
    stable_below = gait.acceptance_rules.bounds.multiplier })
  if not ok then row.f_min_note = tostring(fam); return end
  local bt = fam.boundaries and fam.boundaries.to
  if bt then
    row.f_min = f0 * bt.value
    row.f_min_kind = bt.kind .. (bt.failing and #bt.failing > 0 and (" " .. table.concat(bt.failing, " ")) or "")
  elseif fam.stable_to and math.abs(fam.stable_to - lo) < 1e-9 then
    row.f_min, row.f_min_kind = f0 * lo, "none to the range's end"
  else
    row.f_min_kind = fam.boundary and (fam.boundary.kind .. (fam.boundary.note and (": " .. fam.boundary.note) or "")) or "?"
  end
  -- The lowest grid point, in the good run from the base, whose run is a
  -- gallop by the strict judgement.
  for _, p in ipairs(fam.points) do
    if not (p.found and p.valid and p.stable) then break end
    local c = b:copy()
    fam:apply(c, p)
    c.gallop.state = p.state
    local okr, r = pcall(gait.run, c, "gallop", { strides = 20, quiet = true })
    if okr and r.status == "ok" and r.valid_strict then
      row.f_strict = 60 * r.stride_frequency
      row.f_strict_excursion = deg(r.hind_excursion)
      row.f_strict_flight = r.aerial_fraction
      row.f_strict_duty = r.fore_duty_factor
      row.f_strict_mu = p.max_multiplier
    end
  end
end

local rows = {}
local t_start = os.time()

local function record(a, b, K, p, how, vtarget)
  local row = { animal = a.name, mass = a.mass, K = K, back_stiffness = K * unit(a), how = how,
                reached = p ~= nil and p.found or false, stored_K = K_of(a) }
  if row.reached then
    row.max_multiplier, row.family_valid, row.target_factor = p.max_multiplier, p.valid, p.target_factor
    row.failing_cycle = table.concat(p.failing or {}, " ")
    measure(b, row)
    judge(b, row)
    if o.frequency then clock_family(b, row, vtarget) end
  else
    row.passes = false
    row.failing = "lost: " .. tostring(p and p.reason or how)
  end
  row.line = f_line(a.mass)
  row.excursion_line = x_line(a.mass)
  rows[#rows + 1] = row
  line("%-9s K %6.2f %-9s f %5s /min (line %3.0f) exc %5s deg (%2.0f) duty %5s flight %5s min %5s F/Mg %5s cot %5s " ..
       "mu %5s rom %5s deg f_min %5s strict %5s  %s",
    a.name, K, how, row.stride_frequency and format("%.0f", row.stride_frequency) or "-", row.line,
    row.hind_excursion and format("%.1f", row.hind_excursion) or "-", row.excursion_line,
    row.fore_duty_factor and format("%.3f", row.fore_duty_factor) or "-",
    row.flight and format("%.3f", row.flight) or "-", row.flight_min and format("%.3f", row.flight_min) or "-",
    row.force_per_weight and format("%.2f", row.force_per_weight) or "-", row.cot and format("%.2f", row.cot) or "-",
    row.max_multiplier and format("%.3f", row.max_multiplier) or "-",
    row.back_rom and format("%.1f", row.back_rom) or "-",
    row.f_min and format("%.0f", row.f_min) or "-", row.f_strict and format("%.0f", row.f_strict) or "-",
    row.passes and "passes" or ("fails: " .. tostring(row.failing)))
  return row
end

-- a:tune (lua/gait/recipe.lua) on c, an animal moved to a value; the
-- tuned animal, or nil, and what it did.
local function tune_from(c)
  local ok, t = pcall(c.tune, c, "gallop", { budget = o.budget, threads = o.threads })
  if not ok then return nil, "a:tune: " .. tostring(t) end
  local what = format("a:tune (%d evaluations, %.0f s)", t.evaluations, t.seconds)
  if not t.passed then return nil, what .. " fails: " .. table.concat(t.failing, "; "), t.best end
  return c, what .. " passes"
end

-- A tuned gait's row, on its own cycle.
local function record_tuned(a, c, K, note)
  local okc, cy = pcall(gait.cycle, c, "gallop", { threads = o.threads })
  -- Measured and judged even without a cycle of its own (then no max
  -- |multiplier|): the acceptance says what fails.
  local pt = { found = true, failing = { "found" } }
  if okc and cy.found then
    c.gallop.state = cy.run_state
    pt = { found = true, max_multiplier = cy.max_multiplier, valid = cy.valid, failing = {} }
  end
  local row = record(a, c, K, pt, "tuned", nil)
  row.tune = note
  -- A tuned gait that passes is kept, outside animals/, to be run again.
  if row.passes then
    local path = format("%s/%s_K%.3g.lua", dir, a.name, K)
    local oks, why = pcall(c.save, c, path, format("scripts/spine.lua: gallop at back stiffness %.3g M g L0 / rad, %s", K, note))
    row.saved = oks and path or ("not saved: " .. tostring(why))
  end
  return row, okc and cy.found and cy.speed or nil
end

-- A reached point's row and, with --tune where it fails, the recipe from
-- it in a row beside it (the chain goes on along the family).
local function record_and_tune(a, b, K, p, how, vtarget)
  local row = record(a, b, K, p, how, vtarget)
  if o.tune and not row.passes then
    local c, what, best = tune_from(b:copy())
    row.tune = what
    line("%-9s K %6.2f %s", a.name, K, what)
    -- What the recipe reached, passing or its nearest.
    if c or best then record_tuned(a, c or best, K, what) end
  end
end

-- One direction of the chain from the animal's own value through values.
local function chain(a, values, vtarget)
  local b = a:copy()
  local cur = b.gallop.back_stiffness
  for _, K in ipairs(values) do
    local to = K * unit(a)
    local ok, fam = pcall(gait.family, b, "gallop", { param = "gallop.back_stiffness", from = cur, to = to,
      points = o.points, speed = vtarget, threads = o.threads })
    local p = ok and fam.points[#fam.points] or nil
    if p and math.abs(p.value - to) > 1e-9 * to then p = nil end
    if p and p.found then
      fam:apply(b, p)
      b.gallop.state = p.state
      cur = to
      record_and_tune(a, b, K, p, "family", vtarget)
    else
      local why = ok and (p and p.reason or fam.reason or "not reached") or tostring(fam)
      -- Lost: the recipe from the last reached point moved to this value,
      -- from the animal's start; the chain goes on from it if it passes.
      local c, what
      if o.tune then
        local m = b:copy()
        m.gallop.back_stiffness = to
        m.gallop.state = nil
        local best
        c, what, best = tune_from(m)
        if not c and best then record_tuned(a, best, K, what) end
      end
      local row = record(a, b, K, { found = false, reason = why }, "lost", vtarget)
      row.tune = what
      if what then line("%-9s K %6.2f %s", a.name, K, what) end
      if not c then return end
      -- On from the tuned gait, at its own speed (Table 1's within 3 %).
      local _, v = record_tuned(a, c, K, what)
      b, cur, vtarget = c, to, v or vtarget
    end
  end
end

line("spine: back stiffness K in M g L0 / rad, %d values from %.3g to %.3g; animals %s%s%s", o.values, o.high, o.low,
  table.concat(o.animals, ", "), o.tune and format("; a:tune (%s) where a point fails",
  type(o.budget) == "table" and (o.budget.evaluations .. " evaluations") or (o.budget .. " s")) or "", o.frequency and "" or "; no clock families")
for _, a in ipairs(animals) do
  local K0 = K_of(a)
  -- The stored gait's own cycle and speed.
  local c0 = gait.cycle(a, "gallop", { threads = o.threads })
  if not c0.found then
    line("%s: no cycle of the stored gallop (%s)", a.name, tostring(c0.reason))
  else
    local b0 = a:copy()
    b0.gallop.state = c0.run_state
    record_and_tune(a, b0, K0, { found = true, max_multiplier = c0.max_multiplier, valid = c0.valid, target_factor = 1,
      failing = {} }, "stored", c0.speed)
    local up, down = {}, {}
    for _, K in ipairs(grid) do
      if math.abs(K - K0) > 1e-6 * K0 then
        if K > K0 then up[#up + 1] = K else down[#down + 1] = K end
      end
    end
    table.sort(up)
    table.sort(down, function(x, y) return x > y end)
    chain(a, down, c0.speed)
    chain(a, up, c0.speed)
  end
end
table.sort(rows, function(x, y)
  if x.animal ~= y.animal then return x.mass < y.mass end
  if x.K ~= y.K then return x.K > y.K end
  return (x.how == "tuned" and 1 or 0) < (y.how == "tuned" and 1 or 0)
end)

local columns = { "animal", "mass", "K", "back_stiffness", "stored_K", "how", "reached", "passes", "failing", "speed",
                  "stride_frequency", "line", "hind_excursion", "excursion_line", "fore_duty_factor", "hind_duty_factor", "flight",
                  "flight_min", "force_per_weight", "cot", "max_multiplier", "judged_mu", "back_rom", "back_rom_max",
                  "valid_strict", "family_valid", "failing_cycle", "target_factor", "f_min", "f_min_kind", "f_strict",
                  "f_strict_excursion", "f_strict_flight", "f_strict_duty", "f_strict_mu", "f_geom", "contact_need",
                  "leg_need", "tune", "saved", "run" }
files.write_atomic(dir .. "/spine.csv", files.csv_text(columns, rows), WHO)

-- The table, sorted: one row per animal and value.
local function c(v, f) return v ~= nil and (type(v) == "number" and format(f, v) or tostring(v)) or "-" end
line("")
line("| animal | K | how | f_s /min | line | exc deg | data | fore DF | hind DF | flight | min flight | F/Mg | COT | max|mu| | back ROM deg | f_geom /min | leg need L0 | f_min /min | its end | f_strict /min | verdict |")
line("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for _, r in ipairs(rows) do
  line("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |", r.animal, c(r.K, "%.3g"),
    r.how, c(r.stride_frequency, "%.0f"), c(r.line, "%.0f"), c(r.hind_excursion, "%.1f"), c(r.excursion_line, "%.0f"),
    c(r.fore_duty_factor, "%.3f"), c(r.hind_duty_factor, "%.3f"), c(r.flight, "%.3f"), c(r.flight_min, "%.3f"), c(r.force_per_weight, "%.2f"),
    c(r.cot, "%.2f"), c(r.max_multiplier, "%.3f"), c(r.back_rom, "%.1f"), c(r.f_geom, "%.0f"), c(r.leg_need, "%.2f"), c(r.f_min, "%.0f"), c(r.f_min_kind), c(r.f_strict, "%.0f"),
    r.passes and "passes" or ("fails: " .. tostring(r.failing)))
end

if o.figures then
  -- Per animal: the family's points (and the stored gait's) joined, the
  -- tuned gaits as points of their own.
  local function series(key, norm, dashed)
    local out = {}
    for _, a in ipairs(animals) do
      for _, tuned in ipairs{ false, true } do
        local xs, ys = {}, {}
        for _, r in ipairs(rows) do
          local v = r.animal == a.name and (r.how == "tuned") == tuned and r[key]
          if v and finite(v) then
            xs[#xs + 1] = r.K
            ys[#ys + 1] = norm and v / r[norm] or v
          end
        end
        if #xs > 0 then
          out[#out + 1] = { x = xs, y = ys, title = a.name:gsub("_", " ") .. (tuned and " a:tune" or "") ..
                              (dashed and (" " .. dashed) or ""),
                            with = tuned and "points pt 6 ps 1.5" or dashed and "linespoints dt 2" or "linespoints" }
        end
      end
    end
    return out
  end
  local function with_one(s, title, y)
    s[#s + 1] = { fn = function() return y or 1 end, range = { math.min(o.low, o.high) / 1.5, math.max(o.high, o.low) * 1.5 },
                  title = title }
    return s
  end
  local fs = series("stride_frequency", "line")
  for _, s in ipairs(series("f_min", "line", "lowest stable (clock family)")) do
    if not s.title:find("a:tune", 1, true) then fs[#fs + 1] = s end
  end
  local xl = "back stiffness K (M g L0 / rad)"
  local panels = {
    { series = with_one(fs, "data 269 M^{-0.14} /min"), logx = true, xlabel = xl,
      ylabel = "stride frequency / 269 M^{-0.14} /min", title = "A: stride frequency (solid: stored clock)",
      key = "outside below", yrange = { 0.9, 2 } },
    { series = with_one(series("hind_excursion", "excursion_line"), "data 66 M^{-0.07} deg"), logx = true, xlabel = xl,
      ylabel = "hind excursion / 66 M^{-0.07} deg", title = "B: hind-limb excursion", key = "outside below" },
    { series = series("flight"), logx = true, xlabel = xl, ylabel = "flight (aerial fraction)", title = "C: flight", key = "outside below" },
    { series = with_one(series("max_multiplier"), "acceptance bound 0.95", 0.95), logx = true, xlabel = xl, ylabel = "max |multiplier|",
      title = "D: stability of the cycle (acceptance bound 0.95)", key = "outside below" },
  }
  local why
  for _, ext in ipairs{ "png", "svg" } do
    local ok, path, msg = pcall(gait.plot, { panels = panels, layout = { 2, 2 }, size = { 1200, 1100 }, enhanced = true,
      title = "Gallop against back stiffness (stored clock; chained gait.family)", output = format("%s/spine.%s", dir, ext) })
    if not ok then why = tostring(path) elseif not path then why = msg end
  end
  if why then line("figures: not drawn: %s", why) else line("figures: %s/spine.png, %s/spine.svg", dir, dir) end
end

line("%d points in %d s (wall)", #rows, os.time() - t_start)
files.write_atomic(dir .. "/table.txt", table.concat(lines, "\n") .. "\n", WHO)
