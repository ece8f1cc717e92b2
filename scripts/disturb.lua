-- scripts/disturb.lua: the paper's disturbance experiment.  Herr, Huang &
-- McMahon (2002) showed the small horse recovering from a sudden 20 %
-- reduction in ground stiffness; this runs it for every animal and gait,
-- and checks the recovery against the Floquet multipliers.
--
--   gait scripts/disturb.lua [--out DIR] [--strides N] [--at N] [--factor F]
--                            [--tol F] [--start cycle|stored]
--                            [--animals a,b,...] [--gaits trot,gallop]
--
-- Each run: gait.run(a, gait, {settle = 0, strides = N (default 60),
-- state = the limit cycle's state, disturb = {at_stride = 10,
-- ground_stiffness = 0.8}}): the ground's stiffness is multiplied by 0.8
-- from stride 10 on (strides counted from the first, src/quadruped/run.c).
-- The run starts on the gait's limit cycle (gait.cycle), so the strides
-- before the disturbance are the cycle itself and what follows it is the
-- response to the drop alone.  --start stored starts from the animal's
-- stored initial state instead: the first strides are then the settling
-- from it (the dogs' gallops settle only at strides 20-23), and the
-- "before" values (mean of the 5 strides before the disturbance) are only
-- indicative.
--
-- Per run it reports:
--   new steady values: mean height, speed and pitch of the last 5 strides;
--   recovered at: the first stride from the disturbance on after which every
--     stride is within the band of the new steady values: --tol (1 %) of
--     each, and for pitch, which is near zero, at least 0.001 rad (0.057 deg);
--     "strides to recover" counts from the disturbed stride;
--   periodic: gait.periodic (no significant trend, P < 0.05) over the last
--     20 strides;
--   returns: yes when the run stayed up, the band held for at least the last
--     10 strides and the last 20 are periodic;
--   control: the same run without the disturbance, judged by the same band
--     from its first stride on (a gait whose strides vary by more than the
--     band never "recovers"; one started off its cycle enters it late);
--   mu: the largest |multiplier| of the disturbed gait's own cycle (the
--     ground at x F throughout, gait.cycle from the base cycle's state);
--   rate: how fast the run closes on that cycle, per stride: the distance
--     of each stride's height, speed and pitch from the disturbed cycle's
--     (height by L0, speed by sqrt(g L0), pitch in rad) fitted as C rate^k
--     (gait.fit) from the second stride after the disturbance to the last
--     above 1e-8 (a hundred times the cycles' Newton tolerance).  Near a
--     fixed point a deviation shrinks by the largest |multiplier| each
--     stride, so rate and mu are two measurements of one number: the
--     time-domain run against the linearised return map.
-- Writes DIR (default out/disturb/): disturb.txt (the table), disturb.csv
-- (one row per run), strides.csv (every stride), and per gait
-- disturb_GAIT.png/.svg: height, speed and pitch per stride across the
-- disturbance, as deviations from each run's new steady values, and the
-- distance from the disturbed cycle on log axes beside mu^k.
local gait = gait or require "gait"
local files = require "gait.files"
local shq, csv_field, csv_text = files.shq, files.csv_field, files.csv_text
local function write_atomic(path, text) return files.write_atomic(path, text, "disturb.lua") end
local function mkdir_p(dir) return files.mkdir_p(dir, "disturb.lua") end
local plot = require "gait.plot"

local format = string.format

local ANIMALS = gait.paper_animals
local GAITS = { "trot", "gallop" }
local PITCH_FLOOR = 0.001  -- rad: the band's half-width for pitch at least
local TAIL = 5             -- strides whose mean is the new steady state
local HOLD = 10            -- strides the band must hold at the end
local WINDOW = 20          -- strides of the periodicity test

local usage = [==[
usage: gait scripts/disturb.lua [--out DIR] [--strides N] [--at N] [--factor F]
                                [--tol F] [--start cycle|stored]
                                [--animals a,b,...] [--gaits trot,gallop]]==]

local function die(msg)
  io.stderr:write("disturb.lua: ", msg, "\n")
  os.exit(2)
end

local function parse_args(argv)
  local o = { out = "out/disturb", strides = 60, at = 10, factor = 0.8, tol = 0.01,
              start = "cycle", animals = ANIMALS, gaits = GAITS }
  local i = 1
  local function value(name)
    local v = argv[i + 1]
    if v == nil then die(name .. ": expected a value\n" .. usage) end
    i = i + 1
    return v
  end
  local function number(name, lo, hi, integer)
    local s = value(name)
    local n = tonumber(s)
    if integer then n = math.tointeger(n) end
    if not n or n < lo or n > hi then
      die(format("%s: expected %s from %s to %s, got %q", name, integer and "a whole number" or "a number",
        lo, hi, s))
    end
    return n
  end
  while argv[i] do
    local a = argv[i]
    if a == "--out" then o.out = value(a)
    elseif a == "--strides" then o.strides = number(a, 3, 100000, true)
    elseif a == "--at" then o.at = number(a, 1, 100000, true)
    elseif a == "--factor" then o.factor = number(a, 1e-6, 1e6)
    elseif a == "--tol" then o.tol = number(a, 1e-9, 1)
    elseif a == "--start" then
      o.start = value(a)
      if o.start ~= "cycle" and o.start ~= "stored" then
        die(format("--start: expected cycle or stored, got %q", o.start))
      end
    elseif a == "--animals" or a == "--gaits" then
      local list = {}
      for w in value(a):gmatch("[^,]+") do list[#list + 1] = w end
      if #list == 0 then die(a .. ": expected a comma-separated list") end
      if a == "--gaits" then
        for _, g in ipairs(list) do
          if g ~= "trot" and g ~= "gallop" then die(format("--gaits: unknown gait %q (trot, gallop)", g)) end
        end
        o.gaits = list
      else
        o.animals = list
      end
    elseif a == "-h" or a == "--help" then print(usage); os.exit(0)
    else die(format("unknown argument %q\n%s", a, usage)) end
    i = i + 1
  end
  if o.out == "" then die("--out: expected a directory name, got an empty string") end
  if o.strides < o.at + WINDOW then
    die(format("--strides %d: expected at least --at + %d = %d, so that %d strides follow the disturbance",
      o.strides, WINDOW, o.at + WINDOW, WINDOW))
  end
  return o
end

---------------------------------------------------------------------------
-- The analysis of one run
---------------------------------------------------------------------------

local SERIES = { "height", "speed", "pitch" }

local function mean(xs, i, j)
  local s = 0
  for k = i, j do s = s + xs[k] end
  return s / (j - i + 1)
end

-- Recovery of the per-stride series after the disturbance (see the top),
-- or, for the control, from stride `from` on.
local function analyse(o, r, from)
  local res = { status = r.status, reason = r.reason, strides = #r.strides }
  local n = #r.strides
  local at = from or o.at
  local series = {}
  for _, k in ipairs(SERIES) do
    series[k] = {}
    for i, s in ipairs(r.strides) do series[k][i] = s[k] end
  end
  res.series = series
  if n < at then
    res.note = format("fell before the disturbance (%d strides done, disturbance at stride %d)", n, at)
    return res
  end
  if n >= at - 1 and at > 1 then
    local lo = math.max(1, at - TAIL)
    res.before = {}
    for _, k in ipairs(SERIES) do res.before[k] = mean(series[k], lo, at - 1) end
  end
  if n < at + TAIL then
    res.note = format("fell %d strides after the disturbance", n - at + 1)
    return res
  end
  res.steady, res.tol = {}, {}
  for _, k in ipairs(SERIES) do
    local m = mean(series[k], n - TAIL + 1, n)
    res.steady[k] = m
    res.tol[k] = o.tol * math.abs(m)
    if k == "pitch" then res.tol[k] = math.max(res.tol[k], PITCH_FLOOR) end
  end
  -- The last stride outside the band; recovery is the stride after it.
  local last_out = at - 1
  for i = at, n do
    for _, k in ipairs(SERIES) do
      if math.abs(series[k][i] - res.steady[k]) > res.tol[k] then last_out = i end
    end
  end
  res.held = n - last_out
  if last_out < n then
    res.recovered_at = last_out + 1
    res.to_recover = res.recovered_at - at
  else
    res.note = "never within the band (the last stride is outside it: not a fixed point)"
  end
  if n - at + 1 >= WINDOW then
    local w = {}
    for _, k in ipairs(SERIES) do
      w[k] = {}
      for i = n - WINDOW + 1, n do w[k][#w[k] + 1] = series[k][i] end
    end
    local ok, per = pcall(gait.periodic, w)
    res.periodic = ok and per or false
  end
  res.returns = r.status == "ok" and res.held >= HOLD and res.periodic == true
  return res
end

---------------------------------------------------------------------------
-- The recovery against the multipliers
---------------------------------------------------------------------------

local DECAY_FLOOR = 1e-8  -- a hundred times gait.cycle's Newton tolerance
local DECAY_SKIP = 5      -- strides after the disturbance left to the faster modes
local DECAY_SPAN = 300    -- strides fitted at most (e^k stays finite)

-- The dimensionless distance of a stride from the cycle's stride x.
local function distance(s, x, L0, g)
  return math.sqrt(((s.height - x.height) / L0) ^ 2 + (s.speed - x.speed) ^ 2 / (g * L0) +
                   (s.pitch - x.pitch) ^ 2)
end

-- The distance of every stride of r from the cycle stride x, and its decay
-- rate per stride after the disturbance (the top of the file), with the
-- rate's 95 % interval.  gait.fit fits a power law on log-log axes; given
-- e^k as the abscissa its exponent is the slope of log distance against k.
local function decay(o, r, x, L0, g)
  local dist, ks, ds = {}, {}, {}
  for i, s in ipairs(r.strides) do
    dist[i] = distance(s, x, L0, g)
    local k = i - o.at
    if k >= DECAY_SKIP and k <= DECAY_SPAN and #ks == k - DECAY_SKIP then
      if dist[i] > DECAY_FLOOR then ks[#ks + 1], ds[#ds + 1] = math.exp(k), dist[i] end
    end
  end
  local out = { distance = dist, fitted = #ks }
  if #ks >= 4 then
    local f = gait.fit(ks, ds)
    out.rate, out.rate_lo, out.rate_hi = math.exp(f.b), math.exp(f.ci_b[1]), math.exp(f.ci_b[2])
  end
  return out
end

-- The animal with its ground's stiffness times factor, as the disturbance
-- leaves it (the acceptance's stiffness variant).
local function on_soft_ground(name, factor)
  local a = gait.animal(name)
  a.ground.stiffness = a.ground.stiffness * factor
  if a.ground.stiffness_x then a.ground.stiffness_x = a.ground.stiffness_x * factor end
  return a
end

-- One animal and gait: the disturbed run, the control, and the disturbed
-- cycle they are measured against.
local function experiment(o, animal, g)
  local a = gait.animal(animal)
  if type(a[g]) ~= "table" then error(format("the animal %s has no %s parameters", animal, g), 0) end
  local state, start_note
  if o.start == "cycle" then
    local c = gait.cycle(a, g)
    if c.found then state = c.run_state
    else start_note = "no cycle found (" .. tostring(c.reason) .. "): from the stored start" end
  end
  local opts = { settle = 0, strides = o.strides, max_time = 600, state = state }
  opts.disturb = { at_stride = o.at, ground_stiffness = o.factor }
  local r = gait.run(a, g, opts)
  local res = analyse(o, r)
  res.start = state and "cycle" or "stored"
  res.start_note = start_note
  -- The same run undisturbed: a gait that does not settle into the
  -- band by itself (a limit cycle of period > 1, a slow drift) says
  -- so here, and its "never" is not the disturbance's doing.
  opts.disturb = nil
  local c = gait.run(a, g, opts)
  local cres = analyse(o, c, 1)
  res.control = { status = c.status, recovered_at = cres.recovered_at, returns = cres.returns }
  -- The cycle on the softer ground, from the base cycle's state.
  local soft = on_soft_ground(animal, o.factor)
  local cs = gait.cycle(soft, g, { state = state })
  if cs.found and r.status == "ok" then
    res.mu = cs.max_multiplier
    local ref = gait.run(soft, g, { settle = 0, strides = 3, state = cs.run_state })
    if #ref.strides >= 2 then
      local d = decay(o, r, ref.strides[2], a.leg_length, gait.defaults.gravity)
      res.distance, res.fitted = d.distance, d.fitted
      res.rate, res.rate_lo, res.rate_hi = d.rate, d.rate_lo, d.rate_hi
    end
  elseif not cs.found then
    res.mu_note = "no cycle on the softer ground (" .. tostring(cs.reason) .. ")"
  end
  return res
end

---------------------------------------------------------------------------
-- Main
---------------------------------------------------------------------------

local function cell(v, d)
  if type(v) ~= "number" or v ~= v then return "-" end
  return format("%." .. (d or 3) .. "g", v)
end

local function pct(new, old)
  if type(new) ~= "number" or type(old) ~= "number" or old == 0 then return "-" end
  return format("%+.2g%%", 100 * (new - old) / math.abs(old))
end

local function main(argv)
  local o = parse_args(argv)
  math.randomseed(os.time())
  mkdir_p(o.out)
  local lines = {}
  local function line(fmt_, ...)
    local s = select("#", ...) > 0 and format(fmt_, ...) or fmt_
    lines[#lines + 1] = s
    print(s)
  end
  line("Disturbance: ground stiffness x %g from stride %d, %d strides, settle 0, from the %s; band: %g %% of",
    o.factor, o.at, o.strides, o.start == "cycle" and "limit cycle" or "stored start", 100 * o.tol)
  line("the new steady values (pitch at least %g rad); returns: upright, band held >= %d strides, last %d",
    PITCH_FLOOR, HOLD, WINDOW)
  line("periodic")
  line("")
  local head = format("%-12s %-6s %-8s %7s %9s %9s %9s %8s %8s %8s %8s %8s %7s %-21s %s", "animal", "gait",
    "status", "strides", "recovered", "to_recov", "periodic", "returns", "dh", "du", "dpitch", "control", "mu",
    "rate (95 % CI)", "note")
  line(head)
  local rows, srows, runs = {}, {}, {}
  for _, g in ipairs(o.gaits) do
    for _, animal in ipairs(o.animals) do
      local res
      local ok, err = pcall(function() res = experiment(o, animal, g) end)
      if not ok then res = { status = "error", reason = tostring(err):gsub("\n.*", ""), strides = 0, series = {} } end
      res.animal, res.gait = animal, g
      runs[#runs + 1] = res
      local b, s = res.before or {}, res.steady or {}
      local notes = {}
      for _, n in ipairs { res.note or false, res.status ~= "ok" and res.reason or false, res.start_note or false,
                           res.mu_note or false } do
        if n then notes[#notes + 1] = n end
      end
      local note = table.concat(notes, "; ")
      local rate = res.rate and format("%.4f (%.4f-%.4f)", res.rate, res.rate_lo, res.rate_hi) or "-"
      local ctl = res.control
      local control = not ctl and "-" or (ctl.status ~= "ok" and ctl.status)
        or (ctl.recovered_at and ("in@" .. ctl.recovered_at) or "never")
      line("%-12s %-6s %-8s %7d %9s %9s %9s %8s %8s %8s %8s %8s %7s %-21s %s", animal, g, res.status, res.strides,
        res.recovered_at and tostring(res.recovered_at) or "-", res.to_recover and tostring(res.to_recover) or "-",
        res.periodic == nil and "-" or (res.periodic and "yes" or "no"), res.returns and "yes" or "no",
        pct(s.height, b.height), pct(s.speed, b.speed),
        (s.pitch and b.pitch) and format("%+.2g", (s.pitch - b.pitch) * 180 / math.pi) or "-", control,
        res.mu and format("%.4f", res.mu) or "-", rate, note)
      rows[#rows + 1] = { animal = animal, gait = g, status = res.status, reason = res.reason,
        strides = res.strides, disturbed_at = o.at, factor = o.factor, recovered_at = res.recovered_at,
        strides_to_recover = res.to_recover, periodic_after = res.periodic, returns = res.returns or false,
        before_height_m = b.height, before_speed_m_s = b.speed, before_pitch_rad = b.pitch,
        steady_height_m = s.height, steady_speed_m_s = s.speed, steady_pitch_rad = s.pitch, note = res.note,
        control_status = res.control and res.control.status,
        control_in_band_from = res.control and res.control.recovered_at,
        control_returns = res.control and res.control.returns, start = res.start,
        max_multiplier_disturbed = res.mu, decay_rate = res.rate, decay_rate_lo = res.rate_lo,
        decay_rate_hi = res.rate_hi, decay_strides_fitted = res.fitted }
      for i = 1, res.strides do
        srows[#srows + 1] = { animal = animal, gait = g, stride = i, disturbed = i >= o.at,
          height_m = res.series.height[i], speed_m_s = res.series.speed[i], pitch_rad = res.series.pitch[i],
          distance = res.distance and res.distance[i] }
      end
    end
  end
  line("")
  line("dh, du: change of the new steady height and speed from the 5 strides before the disturbance;")
  line("dpitch: the same for pitch, in degrees; control: the same run undisturbed, the stride from which")
  line("it stays in its own band (in@k), or never; mu: the largest |multiplier| of the cycle on the")
  line("disturbed ground; rate: the measured shrinking per stride of the distance from that cycle")

  write_atomic(o.out .. "/disturb.csv", csv_text({ "animal", "gait", "status", "reason", "strides",
    "disturbed_at", "factor", "recovered_at", "strides_to_recover", "periodic_after", "returns",
    "before_height_m", "before_speed_m_s", "before_pitch_rad", "steady_height_m", "steady_speed_m_s",
    "steady_pitch_rad", "control_status", "control_in_band_from", "control_returns", "start",
    "max_multiplier_disturbed", "decay_rate", "decay_rate_lo", "decay_rate_hi", "decay_strides_fitted", "note" }, rows))
  write_atomic(o.out .. "/strides.csv", csv_text({ "animal", "gait", "stride", "disturbed", "height_m",
    "speed_m_s", "pitch_rad", "distance" }, srows))

  -- Figures: deviation from each run's new steady value, stride by stride.
  local written = { "disturb.txt", "disturb.csv", "strides.csv" }
  for _, g in ipairs(o.gaits) do
    local panels = {}
    for _, k in ipairs(SERIES) do
      local series = {}
      for _, res in ipairs(runs) do
        if res.gait == g and res.steady then
          local x, y = {}, {}
          for i, v in ipairs(res.series[k]) do
            x[i] = i
            y[i] = k == "pitch" and (v - res.steady[k]) * 180 / math.pi
                   or 100 * (v - res.steady[k]) / math.abs(res.steady[k])
          end
          series[#series + 1] = { x = x, y = y, with = "linespoints pt 7 ps 0.6", title = res.animal }
        end
      end
      -- With no run to show, a flat line keeps gnuplot's ranges valid.
      if #series == 0 then
        series[1] = { x = { 1, o.strides }, y = { 0, 0 }, with = "lines", title = "no run lasted past the disturbance" }
      end
      local band = k == "pitch" and PITCH_FLOOR * 180 / math.pi or 100 * o.tol
      panels[#panels + 1] = { series = series, xlabel = "stride",
        ylabel = k == "pitch" and "pitch - steady (deg)" or (k .. " - steady (% of steady)"),
        title = format("%s per stride (ground stiffness x %g from stride %d)", k, o.factor, o.at),
        key = "outside right",
        -- gait.plot resets logscale, labels and ranges per panel, not
        -- arrows: each panel removes the previous one's first.
        commands = { "unset arrow",
                     format("set arrow from %d, graph 0 to %d, graph 1 nohead dt 2 lc rgb '#888888'", o.at, o.at),
                     format("set arrow from graph 0, first %g to graph 1, first %g nohead dt 3 lc rgb '#bbbbbb'", band, band),
                     format("set arrow from graph 0, first %g to graph 1, first %g nohead dt 3 lc rgb '#bbbbbb'", -band, -band) } }
    end
    -- The distance from the disturbed cycle against mu^k from the
    -- disturbance on: the two measurements of the rate side by side.
    local series, predicted = {}, {}
    for _, res in ipairs(runs) do
      if res.gait == g and res.distance and res.mu then
        local x, y, px, py = {}, {}, {}, {}
        for i, v in ipairs(res.distance) do
          if v > 0 then x[#x + 1], y[#y + 1] = i, v end
        end
        local d0 = res.distance[o.at + DECAY_SKIP]
        if d0 and d0 > 0 then
          for i = o.at + DECAY_SKIP, #res.distance do
            px[#px + 1], py[#py + 1] = i, d0 * res.mu ^ (i - o.at - DECAY_SKIP)
          end
        end
        series[#series + 1] = { x = x, y = y, with = "linespoints pt 7 ps 0.6", title = res.animal }
        if #px > 1 then predicted[#predicted + 1] = { x = px, y = py, with = "lines dt 2 lc rgb '#777777'", title = "" } end
      end
    end
    -- After the runs, so each animal keeps its colour of the panels above.
    for _, p in ipairs(predicted) do series[#series + 1] = p end
    if #series == 0 then
      series[1] = { x = { 1, o.strides }, y = { 1, 1 }, with = "lines", title = "no disturbed cycle to measure against" }
    end
    panels[#panels + 1] = { series = series, xlabel = "stride", ylabel = "distance from the disturbed cycle",
      logy = true, key = "outside right", commands = { "unset arrow" },
      title = format("distance per stride, and mu^k of the disturbed cycle (dashed)") }
    for _, ext in ipairs { "png", "svg" } do
      local path = format("%s/disturb_%s.%s", o.out, g, ext)
      local ok, p, msg = pcall(plot.plot, { panels = panels, layout = { 4, 1 }, size = { 1000, 1450 },
                               output = path, title = format("Disturbance experiment: %s", g) })
      if not ok then line("figures: %s not drawn: %s", path, tostring(p)); break end
      if not p then line("figures: not drawn: %s", msg); break end
      written[#written + 1] = path:match("[^/]*$")
    end
  end
  line("wrote %s/: %s", o.out, table.concat(written, ", "))
  write_atomic(o.out .. "/disturb.txt", table.concat(lines, "\n") .. "\n")
end

main(arg)
