-- scripts/allometry.lua: animals of sizes nobody tuned (make allometry).
--
--   gait scripts/allometry.lua [--out DIR] [--masses N | --masses m1,m2,...]
--                              [--gaits trot,gallop] [--budget S] [--total S]
--                              [--no-tune] [--no-figures] [--no-stored]
--
-- Generates animals at N (10) masses spaced evenly in log mass from 0.05
-- to 1000 kg (Table 1's six left out) with gait.allometric, from the
-- stored animals alone, and runs both gaits of each; the six stored
-- animals are run the same way beside them (not with --no-stored).  Each run is judged as the
-- stored gaits are: a 20-stride run (ok, valid, periodic), the base
-- acceptance (gait.accepts), the limit cycle's multipliers (gait.cycle)
-- and the project's strict acceptance (gait.acceptance).
--
-- Tuning: when the animal has a method a:tune (or gait.tune exists) each
-- generated gait is tuned first, with a budget of --budget seconds (120)
-- but never more than its share of what is left of --total (720 s), so
-- that the whole run stays within 15 minutes on 2 cores (twenty gaits at
-- 120 s each would be 40).  Without a tuner the gaits run as generated,
-- and the table says so.
--
-- Writes into DIR/allometry (DIR default out/), each file atomically:
--   table.txt        what is printed: the runs, the pass counts, the fits
--   runs.csv         one row per animal and gait
--   fig2.png/.svg, fig3.png/.svg: the paper's Figs. 2 and 3 with the
--                    generated animals beside the six (gait.figures.panel)
local gait = require "gait"
local files = require "gait.files"
local reference = require "gait.reference"
local F = require "gait.figures"

local format = string.format
local WHO = "allometry.lua"
local usage = [==[usage: gait scripts/allometry.lua [--out DIR] [--masses N | --masses m1,m2,...]
       [--gaits trot,gallop] [--budget S] [--total S] [--no-tune] [--no-figures] [--no-stored]]==]

local function die(msg)
  io.stderr:write(WHO, ": ", msg, "\n", usage, "\n")
  os.exit(2)
end

local o = { out = "out", n = 10, gaits = { "trot", "gallop" }, budget = 120, total = 720, tune = true, figures = true,
            stored = true }
do
  local i = 1
  local function value(name)
    local v = arg[i + 1]
    if v == nil or v:sub(1, 2) == "--" then die(name .. ": expected a value") end
    i = i + 1
    return v
  end
  local function seconds(name)
    local v = tonumber(value(name))
    if not v or v ~= v or v < 0 or v == math.huge then die(name .. ": expected seconds >= 0") end
    return v
  end
  while arg[i] do
    local a = arg[i]
    if a == "--out" then o.out = value(a)
    elseif a == "--masses" then
      local v = value(a)
      if v:find(",") or tonumber(v) and not math.tointeger(tonumber(v)) then
        o.masses = {}
        for x in v:gmatch("[^,]+") do
          local m = tonumber(x)
          if not m or m ~= m or m <= 0 then die(format("--masses: expected body masses in kg, got %q", x)) end
          o.masses[#o.masses + 1] = m
        end
      else
        o.n = math.tointeger(tonumber(v))
        if not o.n or o.n < 2 or o.n > 100 then die(format("--masses: expected 2 to 100 or a list of masses, got %q", v)) end
      end
    elseif a == "--gaits" then
      o.gaits = {}
      for g in value(a):gmatch("[^,]+") do
        if g ~= "trot" and g ~= "gallop" then die(format("--gaits: unknown gait %q (trot, gallop)", g)) end
        o.gaits[#o.gaits + 1] = g
      end
    elseif a == "--budget" then o.budget = seconds(a)
    elseif a == "--total" then o.total = seconds(a)
    elseif a == "--no-tune" then o.tune = false
    elseif a == "--no-figures" then o.figures = false
    elseif a == "--no-stored" then o.stored = false
    elseif a == "-h" or a == "--help" then print(usage); os.exit(0)
    else die(format("unknown argument %q", a)) end
    i = i + 1
  end
  if o.out == "" then die("--out: expected a directory name") end
end

if not o.masses then
  o.masses = {}
  local lo, hi = math.log(0.05), math.log(1000)
  for k = 0, o.n - 1 do o.masses[#o.masses + 1] = math.exp(lo + (hi - lo) * k / (o.n - 1)) end
end

-- The tuner, where one exists at run time: a:tune(g, opts) (the animal's
-- method) or gait.tune(a, g, opts).  nil: the gaits run as generated.
local function tuner(a)
  if not o.tune then return nil end
  if type(a.tune) == "function" then return function(g, opts) return a:tune(g, opts) end end
  if type(gait.tune) == "function" then return function(g, opts) return gait.tune(a, g, opts) end end
  return nil
end

local t_start = os.time()
local tuning_left = o.total

-- The quantities of Figs. 2 and 3: the run's SI measure and the figure's key.
local QUANTITIES = {
  { key = "k_vert", gait = "trot", field = "k_vert" },
  { key = "touchdown_angle", gait = "trot", field = "touchdown_angle" },
  { key = "peak_force", gait = "trot", field = "peak_force" },
  { key = "cot", gait = "trot", field = "cot" },
  { key = "stride_frequency", gait = "gallop", field = "stride_frequency" },
  { key = "hind_excursion_angle", gait = "gallop", field = "hind_excursion" },
  { key = "fore_duty_factor", gait = "gallop", field = "fore_duty_factor" },
  { key = "force_per_weight", gait = "gallop", field = "force_per_weight" },
  { key = "k_leg", gait = "trot", field = "k_leg" },
}

local function finite(v) return type(v) == "number" and v == v and v > -math.huge and v < math.huge end

-- One animal and gait, judged.  remaining: gaits still to tune after this.
local function judge(a, g, generated, remaining)
  local row = { name = a.name, mass = a.mass, leg_length = a.leg_length, gait = g, generated = generated,
                target = a[g].speed, tuned = "-" }
  local tune = generated and tuner(a)
  if tune then
    local budget = math.min(o.budget, tuning_left / math.max(1, remaining))
    local t0 = os.time()
    local ok, rep = pcall(tune, g, { budget = budget, threads = 2, seed = 1 })
    tuning_left = math.max(0, tuning_left - (os.time() - t0))
    row.tuned = ok and type(rep) == "table" and (rep.passed and "passed" or "failed") or ("error: " .. tostring(rep))
  elseif generated then
    row.tuned = "no"
  end
  local r = gait.run(a, g, { strides = 20, settle = 10, max_time = 600 })
  row.status, row.reason, row.valid, row.periodic = r.status, r.reason, r.valid, r.periodic
  row.measures = {}
  for _, q in ipairs(QUANTITIES) do row.measures[q.field] = r[q.field] end
  row.speed, row.stride_frequency, row.duty = r.speed, r.stride_frequency, r.duty_factor and r.duty_factor[1]
  if r.status == "ok" then
    row.accepts = gait.accepts(a, g, r)
    if r.valid then
      local c = gait.cycle(a, g)
      row.max_mu, row.stable = c.max_multiplier, c.stable
    end
    local ok, v = pcall(gait.acceptance, a, g)
    if ok then
      row.strict = v.passes
      local failing, seen = {}, {}
      for _, c in ipairs(v.checks) do
        local what = c.name:match(":%s*(.*)$") or c.name
        if not c.pass and not seen[what] then seen[what] = true; failing[#failing + 1] = what end
      end
      row.failing = table.concat(failing, "; ")
    else
      row.failing = "acceptance: " .. tostring(v):gsub("\n.*", "")
    end
  end
  return row
end

local rows = {}
local generated = {}
for _, m in ipairs(o.masses) do
  local ok, a = pcall(gait.allometric, { mass = m, name = format("m%s", (format("%.4g", m):gsub("%.", "_"))) })
  if not ok then die(tostring(a)) end
  generated[#generated + 1] = a
end
local remaining = #generated * #o.gaits
for _, a in ipairs(generated) do
  for _, g in ipairs(o.gaits) do
    remaining = remaining - 1
    rows[#rows + 1] = judge(a, g, true, remaining + 1)
  end
end
for _, name in ipairs(o.stored and gait.paper_animals or {}) do
  local a = gait.animal(name)
  for _, g in ipairs(o.gaits) do rows[#rows + 1] = judge(a, g, false, 0) end
end

---------------------------------------------------------------------------
-- The report

local lines = {}
local function line(fmt_, ...)
  local s = select("#", ...) > 0 and format(fmt_, ...) or fmt_
  lines[#lines + 1] = s
  io.stdout:write(s, "\n")
  io.stdout:flush()
end
local function cell(v, f)
  if v == nil then return "-" end
  if type(v) == "boolean" then return v and "yes" or "no" end
  if type(v) == "number" then return finite(v) and format(f or "%.3g", v) or "-" end
  return tostring(v)
end

line("Animals from body mass (gait.allometric), %s; the six stored animals below the line.", o.tune and
  "tuned where a tuner exists" or "untuned (--no-tune)")
line("speed: measured, and its error against the judged speed; k_leg/F: k_leg over Farley's 0.715 M^0.67 kN/m;")
line("f: stride frequency; DF: fore duty factor; base: gait.accepts; |mu|: largest Floquet multiplier;")
line("strict: gait.acceptance (valid, periodic, stable at dt/2, ground x0.5, x2, stiffness x0.8, speed 3 %, k_leg 10 %).")
line("")
local head = { "animal", "M kg", "L0 m", "gait", "tuned", "status", "valid", "periodic", "speed", "err %", "k_leg/F", "f Hz",
               "DF", "base", "|mu|", "strict", "failing" }
local widths = { 11, 7, 6, 6, 6, 7, 5, 8, 6, 6, 7, 5, 5, 4, 5, 6, 0 }
local function out_row(cells)
  local parts = {}
  for i, c in ipairs(cells) do parts[i] = widths[i] > 0 and format("%-" .. widths[i] .. "s", c) or c end
  line("%s", (table.concat(parts, " "):gsub("%s+$", "")))
end
out_row(head)
local divided = false
for _, r in ipairs(rows) do
  if not r.generated and not divided then line("%s", string.rep("-", 100)); divided = true end
  local err = finite(r.speed) and finite(r.target) and 100 * (r.speed / r.target - 1) or nil
  local kf = r.gait == "trot" and finite(r.measures.k_leg) and r.measures.k_leg / gait.farley_k_leg(r.mass) or nil
  out_row{ r.name, cell(r.mass, "%.4g"), cell(r.leg_length, "%.3f"), r.gait, r.generated and r.tuned or "stored",
           r.status, cell(r.valid), cell(r.periodic), cell(r.speed, "%.2f"), cell(err, "%+.1f"), cell(kf, "%.2f"),
           cell(r.stride_frequency, "%.2f"), cell(r.duty, "%.2f"), cell(r.accepts), cell(r.max_mu, "%.2f"),
           cell(r.strict), r.status ~= "ok" and tostring(r.reason) or (r.failing or "") }
end
line("")

-- Pass counts over the generated masses, per gait.
for _, g in ipairs(o.gaits) do
  local n, ok, valid, periodic, stable, base, strict = 0, 0, 0, 0, 0, 0, 0
  for _, r in ipairs(rows) do
    if r.generated and r.gait == g then
      n = n + 1
      if r.status == "ok" then ok = ok + 1 end
      if r.valid then valid = valid + 1 end
      if r.periodic then periodic = periodic + 1 end
      if r.stable then stable = stable + 1 end
      if r.accepts then base = base + 1 end
      if r.strict then strict = strict + 1 end
    end
  end
  line("%-6s of %d generated: %d ok, %d valid, %d periodic, %d stable, %d base acceptance, %d strict acceptance",
    g, n, ok, valid, periodic, stable, base, strict)
end
line("")

-- The fits: over the six, and over every valid run (up to sixteen).
local fits = {}
line("Power laws a M^b over the valid runs (paper's units): the six, all, and the data's exponent")
line("%-22s %-6s %18s %18s %14s", "quantity", "gait", "six: b (n)", "all: b ± se (n)", "data b ± se")
for _, q in ipairs(QUANTITIES) do
  if (function() for _, g in ipairs(o.gaits) do if g == q.gait then return true end end end)() then
    local ref = gait.reference(q.key, q.gait)
    local to = reference.quantities[q.key].to_si
    local six, all = { m = {}, v = {} }, { m = {}, v = {} }
    local gen = { m = {}, v = {} }
    for _, r in ipairs(rows) do
      local v = r.measures[q.field]
      if r.gait == q.gait and r.status == "ok" and r.valid and finite(v) and v > 0 then
        local s = r.generated and gen or six
        s.m[#s.m + 1], s.v[#s.v + 1] = r.mass, v / to
        all.m[#all.m + 1], all.v[#all.v + 1] = r.mass, v / to
      end
    end
    local function fitted(s) if #s.m >= 3 then local ok, f = pcall(gait.fit, s.m, s.v); if ok then return f end end end
    local f6, fa = fitted(six), fitted(all)
    local d = ref.data
    line("%-22s %-6s %18s %18s %14s", q.key, q.gait, f6 and format("%.3f (%d)", f6.b, #six.m) or format("- (%d)", #six.m),
      fa and format("%.3f ± %.3f (%d)", fa.b, fa.se_b or 0, #all.m) or format("- (%d)", #all.m),
      d and format("%.3g%s", d.b, d.se_b and format(" ± %.2g", d.se_b) or "") or "-")
    fits[#fits + 1] = { quantity = q.key, gait = q.gait, masses = six.m, values = six.v, fit = fa, ref = ref,
                        generated = gen, all = all }
  end
end
line("")

---------------------------------------------------------------------------
-- Files

local dir = o.out .. "/allometry"
files.mkdir_p(dir, WHO)
local csv = { "name,generated,mass_kg,leg_length_m,gait,tuned,status,valid,periodic,target_speed,speed,k_leg,"
  .. "stride_frequency,fore_duty_factor,accepts,max_multiplier,strict,failing" }
local function c(v) if v == nil then return "" end; v = tostring(v); return v:find("[,\"]") and ('"' .. v:gsub('"', '""') .. '"') or v end
for _, r in ipairs(rows) do
  csv[#csv + 1] = table.concat({ c(r.name), c(r.generated), c(r.mass), c(r.leg_length), r.gait, c(r.tuned), c(r.status),
    c(r.valid), c(r.periodic), c(r.target), c(r.speed), c(r.measures.k_leg), c(r.stride_frequency), c(r.duty),
    c(r.accepts), c(r.max_mu), c(r.strict), c(r.status ~= "ok" and r.reason or r.failing) }, ",")
end
files.write_atomic(dir .. "/runs.csv", table.concat(csv, "\n") .. "\n", WHO)

-- Figs. 2 and 3 by the figures' own panels (gait.figures.panel): its
-- points are the six, its fit line the fit over all valid runs, drawn
-- over their masses; the generated animals are a series added beside.
if o.figures then
  local written, why = {}, nil
  for _, fig in ipairs(F.figures) do
    local panels, present = {}, true
    for k, id in ipairs(fig.panels) do
      local L
      for _, l in ipairs(F.layout) do if l.id == id then L = l end end
      local f
      for _, x in ipairs(fits) do if x.quantity == L.quantity and x.gait == L.gait then f = x end end
      if not f then present = false break end
      local p = F.panel(id, fits)
      p.series[1].title = format("Table 1's six (n = %d)", #f.masses)
      if f.fit then
        local lo, hi = math.huge, -math.huge
        for _, m in ipairs(f.all.m) do lo, hi = math.min(lo, m), math.max(hi, m) end
        for _, s in ipairs(p.series) do
          if s.fn and s.range and s.title and s.title:match("^ours") then
            s.range = { lo, hi }
            s.title = format("all %d: %.3g M^{%.3g}, r^2 = %.2f", #f.all.m, f.fit.a, f.fit.b, f.fit.r2)
          end
        end
      end
      if #f.generated.m > 0 then
        table.insert(p.series, 2, { x = f.generated.m, y = f.generated.v, with = "points pt 6 ps 1.6 lc rgb '#c0392b'",
                                    title = format("generated (n = %d)", #f.generated.m) })
        if p.yrange then
          local lo, hi = p.yrange[1], p.yrange[2]
          for _, v in ipairs(f.generated.v) do lo, hi = math.min(lo, v / 1.12), math.max(hi, v * 1.12) end
          p.yrange = { lo, hi }
          local _, tics = F.log_ticks(lo, hi)
          p.commands = tics and { "set ytics " .. tics } or nil
          if not tics then p.yrange = { 10 ^ math.floor(math.log(lo, 10)), 10 ^ math.ceil(math.log(hi, 10)) } end
        end
      end
      panels[k] = p
    end
    if present then
      for _, ext in ipairs{ "png", "svg" } do
        local path, msg = gait.plot { panels = panels, layout = fig.layout, size = fig.size, enhanced = true,
          title = fig.title .. ", with animals from body mass", output = format("%s/%s.%s", dir, fig.name, ext) }
        if path then written[#written + 1] = path else why = msg end
      end
    end
  end
  if why then line("figures: not drawn: %s", why) elseif #written > 0 then line("figures: %s", table.concat(written, ", ")) end
end

line("%d runs in %d s (wall)", #rows, os.time() - t_start)
files.write_atomic(dir .. "/table.txt", table.concat(lines, "\n") .. "\n", WHO)
