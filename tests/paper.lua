-- scripts/paper.lua: the paper's experiments write the table, the CSV files
-- and the seven figure panels, and the CSV says what the table printed.
--
-- The suite runs the script with --quick (5 strides: the pipeline, not the
-- paper's numbers); with GAIT_FULL=1 it also runs the full 20-stride
-- reproduction, as `make paper` does, and checks its outputs the same way.
local T = require "gait.test"
local gait = require "gait"

local have_gnuplot = os.execute("gnuplot --version >/dev/null 2>&1") == true
local full = os.getenv("GAIT_FULL") == "1"


local shq, tmpdir, cleanup, slurp = T.shq, T.tmpdir, T.remove_tree, T.read

-- Runs the script; returns stdout, stderr, exit code.
local function run_paper(args, env) return T.run_script("scripts/paper.lua", args, env) end

-- RFC 4180 CSV into a list of rows keyed by the header.
local function parse_csv(text)
  local rows, header = {}, nil
  local pos = 1
  while pos <= #text do
    local fields = {}
    while true do
      local c = text:sub(pos, pos)
      local value
      if c == '"' then
        local buf = {}
        pos = pos + 1
        while true do
          local q = text:find('"', pos, true)
          assert(q, "CSV: unterminated quoted field")
          buf[#buf + 1] = text:sub(pos, q - 1)
          if text:sub(q + 1, q + 1) == '"' then
            buf[#buf + 1] = '"'
            pos = q + 2
          else
            pos = q + 1
            break
          end
        end
        value = table.concat(buf)
      else
        local e = text:find("[,\n]", pos) or (#text + 1)
        value = text:sub(pos, e - 1)
        pos = e
      end
      fields[#fields + 1] = value
      local sep = text:sub(pos, pos)
      pos = pos + 1
      if sep ~= "," then break end
    end
    if not header then
      header = fields
    else
      local row = {}
      for i, h in ipairs(header) do row[h] = fields[i] end
      T.equal(#fields, #header, "CSV row width")
      rows[#rows + 1] = row
    end
  end
  return rows, header
end

local function num(s)
  if s == nil or s == "" then return nil end
  if s == "nan" then return 0 / 0 end
  return tonumber(s)
end

-- The table prints numbers as %.3g; "-" where there is none.
local function cell(s)
  local v = num(s)
  if v == nil or v ~= v then return "-" end
  return string.format("%.3g", v)
end

-- The lines of the block that starts after `title` within section `section`.
local function block(out, section, title)
  local lines, in_section, in_block = {}, false, false
  for line in (out .. "\n"):gmatch("(.-)\n") do
    if line:find(section, 1, true) == 1 then in_section = true
    elseif in_section and line:match("^%d%. ") then break
    elseif in_section and line == title then in_block = true
    elseif in_block then
      if line == "" then break end
      lines[#lines + 1] = line
    end
  end
  return lines
end

local function words(line)
  local w = {}
  for x in line:gmatch("%S+") do w[#w + 1] = x end
  return w
end

local ANIMALS = gait.paper_animals
local PANELS = { "2A", "2B", "2C", "2D", "3A", "3B", "3C", "3D" }
local PNG = "\137PNG\r\n\26\n"

-- Columns of the measures table after animal, status, strides, periodic, p.
local COLUMNS = {
  trot = { "speed_m_s", "k_leg_kN_m", "k_vert_kN_m", "touchdown_angle_deg", "peak_force_N", "cot_J_kg_m" },
  gallop = { "speed_m_s", "stride_frequency_per_min", "hind_excursion_deg", "fore_duty_factor_percent",
             "force_per_weight", "cot_J_kg_m" },
}
-- The regression table's row labels (the printed interface).
local LABELS = {
  ["k_vert/trot"] = "vertical stiffness k_vert", ["touchdown_angle/trot"] = "touchdown angle",
  ["peak_force/trot"] = "peak vertical force", ["cot/trot"] = "cost of transport (trot)",
  ["stride_frequency/gallop"] = "stride frequency", ["hind_excursion_angle/gallop"] = "hindlimb excursion",
  ["fore_duty_factor/gallop"] = "forelimb duty factor", ["force_per_weight/gallop"] = "peak force / weight",
  ["cot/gallop"] = "cost of transport (gallop)",
}

-- Everything one complete run of the script must leave in dir.
local function check_outputs(dir, out, strides)
  -- The table file is what was printed.
  T.equal(slurp(dir .. "/table.txt"), out, "table.txt is the printed table")
  for _, f in ipairs { "params.csv", "measures.csv", "strides.csv", "fits.csv" } do
    T.truthy(slurp(dir .. "/" .. f), f .. " written")
  end
  local leftovers = io.popen("ls -A " .. shq(dir) .. " | grep -c '\\.tmp' "):read("l")
  T.equal(leftovers, "0", "no temporary files left")

  -- measures.csv: one row per animal and gait, and the printed numbers.
  local measures = parse_csv(slurp(dir .. "/measures.csv"))
  T.equal(#measures, 12, "measures.csv rows")

  -- The costs: both models and Taylor's line at the run's own speed, for
  -- every animal and gait, the printed numbers those of measures.csv.
  local costs = {}
  local at = out:find("7. Cost of transport", 1, true)
  T.truthy(at, "the cost section is printed")
  for l in out:sub(at):gmatch("[^\n]+") do
    local w = words(l)
    if #w == 9 and (w[2] == "trot" or w[2] == "gallop") then costs[w[1] .. "/" .. w[2]] = w end
  end
  for _, row in ipairs(measures) do
    local w = costs[row.animal .. "/" .. row.gait]
    T.truthy(w, row.animal .. " " .. row.gait .. ": a cost row")
    local cw, u, M = tonumber(row.cot_work_J_kg_m), tonumber(row.speed_m_s), tonumber(row.mass_kg)
    T.truthy(cw and cw > 0, "cot_work in measures.csv")
    T.rel(tonumber(w[6]), cw, 0.01, "printed cot_work")
    local taylor = 10.7 * M ^ -0.316 + 6.03 * M ^ -0.303 / u
    T.rel(tonumber(w[7]), taylor, 0.01, "printed Taylor line at the run's speed")
  end
  for _, g in ipairs { "trot", "gallop" } do
    local lines = {}
    for _, l in ipairs(block(out, "2. Runs", g == "trot" and "Trotting" or "Galloping")) do
      -- Rows start with the animal; the notes under them are indented.
      if l:match("^%S") then lines[#lines + 1] = l end
    end
    T.equal(#lines, 7, g .. ": header and six animals printed")
    for _, row in ipairs(measures) do
      if row.gait == g then
        local line
        for _, l in ipairs(lines) do if words(l)[1] == row.animal then line = l end end
        T.truthy(line, row.animal .. " " .. g .. " printed")
        local w = words(line)
        T.equal(w[2], row.status, row.animal .. " " .. g .. " status")
        T.equal(w[3], row.strides_completed, row.animal .. " " .. g .. " strides")
        T.equal(w[4], row.periodic == "true" and "yes" or "no", row.animal .. " " .. g .. " periodic")
        local mu = tonumber(row.max_multiplier)
        T.equal(w[5], mu and string.format("%.3f", mu) or w[5] == "none" and "none" or "-", row.animal .. " " .. g .. " max|mu|")
        T.equal(w[6], row.stable == "true" and "yes" or row.stable == "false" and "no" or "-", row.animal .. " " .. g .. " stable")
        for i, col in ipairs(COLUMNS[g]) do
          T.equal(w[7 + i], cell(row[col]), string.format("%s %s %s", row.animal, g, col))
        end
        if row.status == "ok" then
          T.equal(row.measured, tostring(strides), row.animal .. " " .. g .. " measured strides")
        end
      end
    end
  end

  -- strides.csv holds every stride the runs completed.
  local strides_rows = parse_csv(slurp(dir .. "/strides.csv"))
  local count = {}
  for _, s in ipairs(strides_rows) do
    local k = s.animal .. "/" .. s.gait
    count[k] = (count[k] or 0) + 1
  end
  for _, row in ipairs(measures) do
    T.equal(tostring(count[row.animal .. "/" .. row.gait] or 0), row.strides_completed,
      row.animal .. " " .. row.gait .. " rows in strides.csv")
  end

  -- fits.csv: the printed fits, and a fit of the CSV's own measures gives
  -- the CSV's a and b again.
  local fits = parse_csv(slurp(dir .. "/fits.csv"))
  T.equal(#fits, 10, "nine quantities and k_leg")
  local function fitline(label)
    for line in out:gmatch("[^\n]+") do
      if line:sub(1, #label + 1) == label .. " " and line:find("%d") then return line end
    end
  end
  local field = { k_vert = "k_vert_kN_m", touchdown_angle = "touchdown_angle_deg", peak_force = "peak_force_N",
                  cot = "cot_J_kg_m", stride_frequency = "stride_frequency_per_min",
                  hind_excursion_angle = "hind_excursion_deg", fore_duty_factor = "fore_duty_factor_percent",
                  force_per_weight = "force_per_weight", k_leg = "k_leg_kN_m" }
  for _, f in ipairs(fits) do
    local key = f.quantity .. "/" .. f.gait
    local masses, values = {}, {}
    for _, row in ipairs(measures) do
      local v = num(row[field[f.quantity]])
      if row.gait == f.gait and row.used_in_fits == "true" and v and v == v and v > 0 then
        masses[#masses + 1], values[#values + 1] = num(row.mass_kg), v
      end
    end
    T.equal(f.n, tostring(#masses), key .. ": n is the number of usable runs")
    if #masses >= 3 then
      local g = gait.fit(masses, values)
      T.rel(num(f.a), g.a, 1e-9, key .. ": a")
      T.near(num(f.b), g.b, 1e-9, key .. ": b")
    else
      T.equal(f.a, "", key .. ": no fit below 3 points")
    end
    local label = LABELS[key]
    if label then
      local line = fitline(label)
      T.truthy(line, key .. ": printed")
      if #masses >= 3 then
        T.truthy(line:find(string.format("%.3g ± %.2g", num(f.b), num(f.se_b)), 1, true), key .. ": b ± se printed")
        T.truthy(line:find(string.format("%.3g", num(f.a)), 1, true), key .. ": a printed")
        local d = num(f.dev_in_data_se)
        T.equal(f.within_1se, tostring(d <= 1), key .. ": within 1 se")
        T.equal(f.within_2se, tostring(d <= 2), key .. ": within 2 se")
      else
        T.truthy(line:find(string.format("n/a (n = %d)", #masses), 1, true), key .. ": n/a printed")
      end
    end
  end

  -- Fig. 1: each animal standing (SVG, no gnuplot needed).
  for _, animal in ipairs(ANIMALS) do
    local svg = slurp(dir .. "/fig1_" .. animal .. ".svg")
    T.truthy(svg and svg:find("<svg", 1, true), "fig1_" .. animal .. ".svg is SVG")
  end
  -- The figures: eight panels and the two composite figures, PNG and SVG.
  if have_gnuplot then
    for _, name in ipairs { "2A", "2B", "2C", "2D", "3A", "3B", "3C", "3D", "2", "3" } do
      local png = slurp(dir .. "/fig" .. name .. ".png")
      T.truthy(png, "fig" .. name .. ".png written")
      T.equal(png:sub(1, 8), PNG, "fig" .. name .. ".png signature")
      local svg = slurp(dir .. "/fig" .. name .. ".svg")
      T.truthy(svg and svg:find("<svg", 1, true), "fig" .. name .. ".svg is SVG")
    end
  end
end

T.test("paper.lua --quick writes the table, CSV files and figures that agree", function()
  local dir = tmpdir()
  local out, err, code = run_paper("--quick --out " .. shq(dir .. "/out"))
  T.equal(code, 0, "exit status (stderr: " .. err .. ")")
  check_outputs(dir .. "/out", out, 5)
  T.truthy(out:find("--quick: not the paper's 20 strides", 1, true), "quick runs say so")
  cleanup(dir)
end)

T.test("paper.lua: the full 20-stride reproduction (GAIT_FULL=1)", function()
  if not full then T.skip("set GAIT_FULL=1 to run the full reproduction") end
  local dir = tmpdir()
  local out, err, code = run_paper("--out " .. shq(dir .. "/out"))
  T.equal(code, 0, "exit status (stderr: " .. err .. ")")
  check_outputs(dir .. "/out", out, 20)
  T.truthy(out:find("20 strides measured after 10 settling", 1, true), "the paper's protocol")
  local secs = tonumber(out:match("wall time ([%d.]+) s"))
  T.truthy(secs, "wall time printed")
  T.less(secs, 300, "under five minutes")
  cleanup(dir)
end)

T.test("paper.lua: a missing animal is reported as a failed run, the rest goes on", function()
  local dir = tmpdir()
  local out, err, code = run_paper("--quick --no-figures --animals chipmunk,no_such_animal --out " .. shq(dir))
  T.equal(code, 0, "exit status (stderr: " .. err .. ")")
  local rows = parse_csv(slurp(dir .. "/measures.csv"))
  T.equal(#rows, 4, "two animals, two gaits")
  local bad = 0
  for _, r in ipairs(rows) do
    if r.animal == "no_such_animal" then
      bad = bad + 1
      T.equal(r.status, "error")
      T.truthy(r.reason:find("no_such_animal", 1, true), "the reason names the animal: " .. r.reason)
      T.equal(r.used_in_fits, "false")
    end
  end
  T.equal(bad, 2)
  T.truthy(out:find("no_such_animal (error:", 1, true), "left out, with the reason")
  T.truthy(out:find("n/a (n = ", 1, true), "fewer than 3 points: n/a")
  cleanup(dir)
end)

T.test("paper.lua: without gnuplot the numbers still come, with what to install", function()
  local dir = tmpdir()
  -- A PATH with the tools the script uses but no gnuplot.
  local bin = dir .. "/bin"
  os.execute("mkdir " .. shq(bin))
  for _, tool in ipairs { "sh", "mkdir", "date", "rm", "ls", "cat" } do
    local p = io.popen("command -v " .. tool):read("l")
    if p then os.execute(string.format("ln -s %s %s", shq(p), shq(bin .. "/" .. tool))) end
  end
  local out, err, code = run_paper("--quick --animals chipmunk,dog_large,horse_small --out " .. shq(dir .. "/out"),
    "PATH=" .. shq(bin) .. " ")
  T.equal(code, 0, "exit status (stderr: " .. err .. ")")
  T.truthy(out:find("figures: not drawn: gnuplot not found: apt-get install gnuplot-nox", 1, true),
    "one line saying what to install")
  T.truthy(slurp(dir .. "/out/fits.csv"), "fits.csv written")
  T.equal(slurp(dir .. "/out/fig2A.png"), nil, "no figure")
  cleanup(dir)
end)

T.test("paper.lua --seeds: each quantity fitted per seed, the median and range beside ours", function()
  -- Two "seeds": the stored animals as they are, and the stored animals
  -- with three of 2026-12-20's files in their place.  The first seed's
  -- runs are the main runs, so its exponents are ours to the bit.
  local dir = tmpdir()
  local s1, s2 = dir .. "/seed_1", dir .. "/seed_2"
  os.execute("mkdir -p " .. shq(s1) .. " " .. shq(s2))
  for _, n in ipairs(gait.paper_animals) do
    local text = slurp(gait.find_animal(n))
    T.write(s1 .. "/" .. n .. ".lua", text)
    T.write(s2 .. "/" .. n .. ".lua", slurp("tests/data/stored_1220/" .. n .. ".lua") or text)
  end
  -- The second seed's chipmunk as a search writes it, its gallop failed.
  gait.animal("chipmunk"):save(s2 .. "/chipmunk.lua", "scripts/search_all.lua (seed 2, defaults; code class x)\n" ..
    "trot: from gait.starting (set C1), seed 2, attempt 1, 9 s: passes\n" ..
    "gallop: from gait.starting (set G1), seed 2, attempt 3, 99 s: does not pass")
  local out, err, code = run_paper("--no-figures --out " .. shq(dir .. "/out") .. " --seeds " .. shq(s1 .. "," .. s2))
  T.equal(code, 0, err)
  T.truthy(out:find("seeds b: median [range] (n)", 1, true), out)
  local rows = parse_csv(slurp(dir .. "/out/fits.csv"))
  local function fits_of(path)
    local t = {}
    for _, r in ipairs(parse_csv(slurp(path))) do t[r.gait .. " " .. r.quantity] = r end
    return t
  end
  local checked = 0
  for _, r in ipairs(rows) do
    T.equal(num(r.seeds_n), 2, r.quantity)
    local b, lo, hi, med = num(r.b), num(r.seeds_min_b), num(r.seeds_max_b), num(r.seeds_median_b)
    if num(r.seeds_fitted) == 2 and b then
      T.truthy(b == lo or b == hi, r.quantity .. ": ours is one end of the two seeds' range")
      T.near(med, 0.5 * (lo + hi), 1e-12 * math.max(1, math.abs(med)), r.quantity .. ": the median of two")
      checked = checked + 1
    end
  end
  T.less(4, checked, "most quantities fitted in both seeds")
  -- Each seed's runs are kept, from that seed's files.
  local run = slurp(dir .. "/out/seeds/seed_2/runs/goat-trot.lua")
  T.truthy(run and run:find("seed_2/goat.lua", 1, true), "the second seed's goat came from its file")
  -- Its file's verdict: the chipmunk's gallop is left out of seed 2's fits.
  local function result(path) return load(slurp(path), "=" .. path, "t", {})() end
  local cg = result(dir .. "/out/seeds/seed_2/runs/chipmunk-gallop.lua")
  local ct = result(dir .. "/out/seeds/seed_2/runs/chipmunk-trot.lua")
  T.equal(cg.recipe_passes, false)
  T.equal(ct.recipe_passes, true)
  local main = result(dir .. "/out/runs/chipmunk-gallop.lua")
  T.equal(main.recipe_passes, nil, "the main runs read no verdict")
  cleanup(dir)
end)

T.test("paper.lua: bad options are named", function()
  local _, err, code = run_paper("--jobs zero --out /nonexistent")
  T.equal(code, 2)
  T.truthy(err:find("--jobs: expected a whole number from 1 to 64, got \"zero\"", 1, true), err)
  _, err, code = run_paper("--frobnicate")
  T.equal(code, 2)
  T.truthy(err:find("unknown argument \"--frobnicate\"", 1, true), err)
  _, err, code = run_paper("--seeds /nonexistent_dir")
  T.equal(code, 2)
  T.truthy(err:find("--seeds: /nonexistent_dir holds none of the animal files", 1, true), err)
  _, err, code = run_paper("--gaits trot,canter")
  T.equal(code, 2)
  T.truthy(err:find("unknown gait \"canter\"", 1, true), err)
  _, err, code = run_paper("--out")
  T.equal(code, 2)
  T.truthy(err:find("--out: expected a value", 1, true), err)
end)

T.test("gait.figures: panels are the paper's, and unknown ones are named", function()
  local F = require "gait.figures"
  local fits = {}
  for _, l in ipairs(F.layout) do
    local q = l.quantity
    fits[#fits + 1] = { quantity = q, gait = l.gait, label = q, masses = { 1, 10, 100 },
                        values = { 1, 2, 4 }, fit = gait.fit({ 1, 10, 100 }, { 1, 2, 4 }),
                        ref = gait.reference(q, l.gait) }
  end
  local ids = {}
  for _, l in ipairs(F.layout) do ids[#ids + 1] = l.id end
  T.same(ids, PANELS)
  for _, id in ipairs(PANELS) do
    local p = F.panel(id, fits)
    T.truthy(p.logx and p.logy, id .. " log-log")
    -- Our points, our fit, the experimental line and the paper's model
    -- line, each on the panel's one y axis.
    T.equal(#p.series, 4, id .. " series")
    T.truthy(p.series[3].with:find("dt 2") and p.series[4].with:find("dt 4"), id .. ": the two reference lines dashed")
    T.truthy(p.series[4].title:find("paper's model", 1, true), p.series[4].title)
    for _, s in ipairs(p.series) do T.equal(s.axes, nil, id .. ": no second y axis") end
    -- The y range holds every value drawn.
    for _, s in ipairs(p.series) do
      for k = 0, 10 do
        local y = s.fn and s.fn(s.range[1] * (s.range[2] / s.range[1]) ^ (k / 10)) or s.y[k + 1]
        if y then T.truthy(y >= p.yrange[1] and y <= p.yrange[2], ("%s: %g in [%g, %g]"):format(id, y, p.yrange[1], p.yrange[2])) end
      end
    end
    T.truthy(not p.ylabel:find("%^%-"), id .. ": exponents typeset: " .. p.ylabel)
  end
  T.truthy(F.panel("2A", fits).ylabel:find("k_{vert}", 1, true), "k_vert's subscript typeset")
  -- Narrow log axes are labelled between the decades, wide ones not.
  local ticks = F.log_ticks(24, 47)
  T.truthy(#ticks >= 3, "ticks in [24, 47]: " .. table.concat(ticks, " "))
  for _, v in ipairs(ticks) do T.truthy(v >= 24 and v <= 47, v .. " in range") end
  T.same({ F.log_ticks(0.7, 2.4) }, { { 0.8, 1, 1.5, 2 }, '("0.8" 0.8, "1" 1, "1.5" 1.5, "2" 2)' })
  T.equal(F.log_ticks(0.1, 1000), nil, "four decades: the decades")
  T.errors(function() F.panel("2E", fits) end, "unknown panel \"2E\"")
  T.errors(function() F.panel("2A", {}) end, "needs the fit of k_vert")
  T.errors(function() F.paper(nil, fits) end, "dir: expected a directory name")
  if have_gnuplot then
    local dir = tmpdir()
    local files = F.paper(dir, fits)
    T.equal(#files, 20, "8 panels and 2 figures, PNG and SVG")
    cleanup(dir)
  end
end)
