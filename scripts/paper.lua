-- scripts/paper.lua: reproduces the experiments of Herr, Huang & McMahon (2002)
-- (`make paper`).
--
--   gait scripts/paper.lua [--out DIR] [--jobs N] [--strides N] [--settle N]
--                          [--quick] [--animals a,b,...] [--no-figures]
--                          [--seeds DIR,DIR,...]
--
-- Runs the trot and the gallop of the six animals (each in a worker process
-- of its own, N at a time, default 2, through gait.jobs: under mpirun
-- spread over the ranks), then prints
--   1. the parameters used, in the layout of the paper's Table 1;
--   2. each run's status, periodicity and measures in the paper's units;
--   3. the regressions on body mass of the nine quantities of Figs. 2 and 3
--      (ours by gait.fit, the paper's model fit, the experimental fit) with
--      a check of our exponent against the experimental one, and k_leg
--      against Farley et al.'s 0.715 M^0.67 kN/m;
--   5. each force measure from the body support beside the ground-force peak;
--   6. which gallops gallop at flight thresholds of 2, 5 and 10 %, and the
--      gallop exponents over them;
-- and writes into DIR (default out/), each file atomically (temp + rename):
--   table.txt       what was printed
--   params.csv      the parameters of each run
--   measures.csv    one row per animal and gait, the paper's units
--   strides.csv     the per-stride height, speed and pitch of every run
--   fits.csv        one row per quantity: our fit, the paper's and the data's
--   fig2.png/.svg, fig3.png/.svg and fig2A ... fig3C (.png, .svg): the figures
--   fig1_ANIMAL.svg  each animal standing, as a stick figure (the paper's Fig. 1)
--   runs/ANIMAL-GAIT.lua  each worker's raw result (a Lua table)
--
-- --seeds DIR,...: each DIR holds the six animal files one search wrote
-- (scripts/search_all.lua --seeds writes DIR/seed_N); the runs are done
-- again from each DIR's files (into OUT/seeds/NAME/), each quantity fitted
-- per seed, and the regression table gives, beside our exponent, the
-- median and range of the exponents over the seeds that could be fitted:
-- how much of the answer is the basin the search found.
--
-- --quick runs 5 strides after 2 settling ones: a smoke test of the pipeline
-- (tests/paper.lua), not the paper's 20-stride periodicity test.
--
-- A worker is this script again: `gait scripts/paper.lua --worker ANIMAL GAIT
-- --out DIR [--strides N --settle N]` runs one animal and gait and writes
-- DIR/runs/ANIMAL-GAIT.lua; it never raises: a broken animal file or a failed
-- run is recorded as a result with status "error" and the message.

local gait = gait or require "gait"
local files = require "gait.files"
local shq, csv_field, csv_text = files.shq, files.csv_field, files.csv_text
local function write_atomic(path, text) return files.write_atomic(path, text, "paper.lua") end
local function mkdir_p(dir) return files.mkdir_p(dir, "paper.lua") end
local reference = require "gait.reference"

local format = string.format

local ANIMALS = gait.paper_animals
local GAITS = { "trot", "gallop" }

-- The quantities of Figs. 2 and 3 (and the gallop's cost of transport, given
-- in the text), in the order of the paper: the regression table's rows.
-- field: the run result's SI measure; reference.quantities converts it.
local QUANTITIES = {
  { key = "k_vert", gait = "trot", field = "k_vert", label = "vertical stiffness k_vert" },
  { key = "touchdown_angle", gait = "trot", field = "touchdown_angle", label = "touchdown angle" },
  { key = "peak_force", gait = "trot", field = "peak_force", label = "peak vertical force" },
  { key = "cot", gait = "trot", field = "cot", label = "cost of transport (trot)" },
  { key = "stride_frequency", gait = "gallop", field = "stride_frequency", label = "stride frequency" },
  { key = "hind_excursion_angle", gait = "gallop", field = "hind_excursion", label = "hindlimb excursion" },
  { key = "fore_duty_factor", gait = "gallop", field = "fore_duty_factor", label = "forelimb duty factor" },
  { key = "force_per_weight", gait = "gallop", field = "force_per_weight", label = "peak force / weight" },
  { key = "cot", gait = "gallop", field = "cot", label = "cost of transport (gallop)" },
}

local usage = [==[
usage: gait scripts/paper.lua [--out DIR] [--jobs N] [--strides N] [--settle N]
                              [--quick] [--animals a,b,...] [--no-figures]
                              [--seeds DIR,DIR,...]
       gait scripts/paper.lua --worker ANIMAL GAIT --out DIR [--from DIR] [--strides N] [--settle N]]==]

---------------------------------------------------------------------------
-- Command line
---------------------------------------------------------------------------

local function die(msg)
  io.stderr:write("paper.lua: ", msg, "\n")
  os.exit(2)
end

local function parse_args(argv)
  local o = { out = "out", jobs = 2, strides = 20, settle = 10, figures = true,
              animals = ANIMALS, gaits = GAITS }
  local i = 1
  local function value(name)
    local v = argv[i + 1]
    if v == nil or v:sub(1, 2) == "--" then die(name .. ": expected a value\n" .. usage) end
    i = i + 1
    return v
  end
  local function whole(name, lo, hi)
    local s = value(name)
    local n = math.tointeger(tonumber(s))
    if not n or n < lo or n > hi then
      die(format("%s: expected a whole number from %d to %d, got %q", name, lo, hi, s))
    end
    return n
  end
  while argv[i] do
    local a = argv[i]
    if a == "--out" then o.out = value(a)
    elseif a == "--jobs" then o.jobs = whole(a, 1, 64)
    elseif a == "--strides" then o.strides = whole(a, 3, 100000)
    elseif a == "--settle" then o.settle = whole(a, 0, 100000)
    elseif a == "--quick" then o.strides, o.settle, o.quick = 5, 2, true
    elseif a == "--no-figures" then o.figures = false
    elseif a == "--animals" then
      o.animals = {}
      for name in value(a):gmatch("[^,]+") do o.animals[#o.animals + 1] = name end
      if #o.animals == 0 then die("--animals: expected a comma-separated list of animals") end
    elseif a == "--gaits" then
      o.gaits = {}
      for g in value(a):gmatch("[^,]+") do
        if g ~= "trot" and g ~= "gallop" then die(format("--gaits: unknown gait %q (trot, gallop)", g)) end
        o.gaits[#o.gaits + 1] = g
      end
    elseif a == "--seeds" then
      o.seeds = {}
      for dir in value(a):gmatch("[^,]+") do
        local ok = false
        for _, n in ipairs(o.animals) do
          local f = io.open(dir .. "/" .. n .. ".lua", "rb")
          if f then f:close(); ok = true end
        end
        if not ok then die(format("--seeds: %s holds none of the animal files (%s.lua, ...)", dir, o.animals[1])) end
        o.seeds[#o.seeds + 1] = dir
      end
      if #o.seeds == 0 then die("--seeds: expected a comma-separated list of directories") end
    elseif a == "--from" then o.from = value(a)
    elseif a == "--worker" then
      o.worker = { animal = argv[i + 1], gait = argv[i + 2] }
      if not o.worker.animal or not o.worker.gait then die("--worker: expected ANIMAL GAIT") end
      i = i + 2
    elseif a == "-h" or a == "--help" then
      print(usage); os.exit(0)
    else
      die(format("unknown argument %q\n%s", a, usage))
    end
    i = i + 1
  end
  if o.out == "" then die("--out: expected a directory name, got an empty string") end
  return o
end

---------------------------------------------------------------------------
-- Files: every output is written to a temporary name and renamed, so a
-- reader (or a second run) never sees half a file.
---------------------------------------------------------------------------

local slurp = files.read

-- Lua literals for the workers' results: numbers keep every bit; NaN and
-- the infinities, which have no literal, are written as expressions.
local function serialize(v, indent)
  indent = indent or ""
  local t = type(v)
  if t == "number" then
    if v ~= v then return "0/0" end
    if v == math.huge then return "1/0" end
    if v == -math.huge then return "-1/0" end
    if math.type(v) == "integer" then return tostring(v) end
    return format("%.17g", v)
  elseif t == "string" then
    return format("%q", v)
  elseif t == "boolean" then
    return tostring(v)
  elseif t == "table" then
    local parts, inner = {}, indent .. "  "
    local n = #v
    for i = 1, n do parts[#parts + 1] = inner .. serialize(v[i], inner) end
    local keys = {}
    for k in pairs(v) do
      if not (math.type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
    end
    table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
    for _, k in ipairs(keys) do
      local ks = (type(k) == "string" and k:match("^[%a_][%w_]*$")) and k or ("[" .. serialize(k) .. "]")
      parts[#parts + 1] = inner .. ks .. " = " .. serialize(v[k], inner)
    end
    if #parts == 0 then return "{}" end
    return "{\n" .. table.concat(parts, ",\n") .. "\n" .. indent .. "}"
  end
  return "nil"
end



---------------------------------------------------------------------------
-- The worker: one animal, one gait
---------------------------------------------------------------------------

local function result_path(dir, animal, g)
  return format("%s/runs/%s-%s.lua", dir, animal, g)
end

-- What the last save of an animal file says of gait g: true ("g: ...:
-- passes"), false ("does not pass") or nil (no such note).
local function recipe_verdict(text, g)
  local block
  for line in text:gmatch("[^\n]+") do
    if line:match("^%-%- saved ") then block = {} elseif block and line:match("^%-%-") then block[#block + 1] = line end
  end
  for _, line in ipairs(block or {}) do
    if line:match("^%-%-%s+" .. g .. ": ") then
      if line:match(": does not pass") then return false end
      if line:match(": passes") then return true end
    end
  end
  return nil
end

-- The Table 1 parameters of an animal and gait, SI.
local function table1_params(a, g)
  local p = a[g] or {}
  return {
    mass = a.mass, leg_length = a.leg_length,
    fore_stiffness = a.fore and a.fore.stiffness, hind_stiffness = a.hind and a.hind.stiffness,
    speed = p.speed, fore_target = p.fore_target, hind_target = p.hind_target,
    neck_stiffness = p.neck_stiffness, back_stiffness = p.back_stiffness,
    foot_speed = p.foot_speed, dt = a.dt,
  }
end

-- SI measures a run result may carry (lua/gait/run.lua, src/lua/lgait_run.c).
local MEASURES = {
  "speed", "stride_time", "stride_frequency", "contact_time", "peak_force", "cot", "cot_work",
  "positive_work", "aerial_fraction", "k_leg", "k_vert", "touchdown_angle", "dy", "dl",
  "hind_excursion", "fore_duty_factor", "force_per_weight",
  "peak_force_ground", "k_leg_ground", "k_vert_ground", "force_per_weight_ground",
}

-- The flight thresholds the gallop is classified at (doc/measures.md: 5 %
-- is the definition; 2 % and 10 % show how much it matters).
local FLIGHT_THRESHOLDS = { 0.02, 0.05, 0.10 }

local function run_worker(o)
  local animal, g = o.worker.animal, o.worker.gait
  local res = { animal = animal, gait = g, strides_asked = o.strides, settle = o.settle }
  local t0 = os.time()
  local clock0 = os.clock()
  local ok, err = pcall(function()
    if g ~= "trot" and g ~= "gallop" then error(format("gait: expected \"trot\" or \"gallop\", got %q", g), 0) end
    local file = o.from and (o.from .. "/" .. animal .. ".lua") or gait.find_animal(animal)
    local a = gait.animal(file)
    res.file = file
    -- A seed's file says whether its search's gait passed the acceptance
    -- (search_all's note in the last save: "trot: ... : passes"); a gait
    -- that did not is left out of that seed's fits.
    if o.from then res.recipe_passes = recipe_verdict(files.read(file) or "", g) end
    res.mass, res.leg_length = a.mass, a.leg_length
    res.params = table1_params(a, g)
    if type(a[g]) ~= "table" then error(format("the animal %s has no %s parameters", animal, g), 0) end
    -- A generous bound on simulated time: a run that neither falls nor
    -- completes its strides (a stalled gait) stops with a status.
    local r = gait.run(a, g, { strides = o.strides, settle = o.settle, max_time = 600 })
    res.status, res.reason = r.status, r.reason
    res.periodic, res.valid = r.periodic, r.valid
    res.measured, res.settle, res.time, res.steps, res.dt = r.measured, r.settle, r.time, r.steps, r.dt
    res.target_speed = r.target_speed
    res.p_values, res.changes = r.p_values, r.changes
    res.measures = {}
    for _, k in ipairs(MEASURES) do res.measures[k] = r[k] end
    res.valid_strict = r.valid_strict
    if g == "gallop" and r.measured and r.measured >= 1 then
      local measured = {}
      for i = r.settle + 1, #r.strides do measured[#measured + 1] = r.strides[i] end
      res.gallop_class = {}
      for k, th in ipairs(FLIGHT_THRESHOLDS) do
        local c = gait.classify_gallop(measured, { flight_min = th })
        res.gallop_class[k] = { threshold = th, gallop = c.gallop, flight_min = c.flight_min }
      end
    end
    -- The stronger test than periodicity: the limit cycle's Floquet
    -- multipliers (gait.cycle), for runs that are valid gaits.
    if r.status == "ok" and r.valid then
      local c = gait.cycle(a, g)
      res.cycle_found, res.max_multiplier, res.stable = c.found, c.max_multiplier, c.stable
      if not c.found then res.cycle_reason = c.reason end
    end
    res.strides = {}
    for i, s in ipairs(r.strides) do
      res.strides[i] = { t0 = s.t0, t1 = s.t1, height = s.height, speed = s.speed, pitch = s.pitch,
                         peak_force = s.peak_force }
    end
  end)
  if not ok then
    res.status = "error"
    res.reason = tostring(err):gsub("\n.*", "")
  end
  res.cpu_seconds = os.clock() - clock0
  res.wall_seconds = os.time() - t0
  mkdir_p(o.out .. "/runs")
  write_atomic(result_path(o.out, animal, g), "return " .. serialize(res) .. "\n")
end

---------------------------------------------------------------------------
-- Running the workers in parallel
---------------------------------------------------------------------------

-- The gait executable: the one running this script (GAIT_EXECUTABLE, set by
-- ./gait), else the interpreter in arg[-1] (stock lua5.4 with gait.so).
local function executable()
  if type(GAIT_EXECUTABLE) == "string" and GAIT_EXECUTABLE ~= "" then return GAIT_EXECUTABLE end
  local i, exe = -1, nil
  while arg[i] do exe = arg[i]; i = i - 1 end
  if not exe then error("paper.lua: cannot tell which interpreter runs this script (arg[-1] is empty)", 0) end
  return exe
end

-- Each run is a worker process of its own, `jobs` of them at a time, as
-- gait.jobs jobs (threads; ranks under mpirun); a worker records even its
-- own errors in its result file, which run_all reads.
local function run_queues(o, jobs)
  local exe, script = executable(), arg[0]
  local list = {}
  for i, job in ipairs(jobs) do
    local log = format("%s/runs/%s-%s.log", o.out, job.animal, job.gait)
    list[i] = { command = format("%s %s --worker %s %s --out %s%s --strides %d --settle %d >%s 2>&1 </dev/null",
      shq(exe), shq(script), shq(job.animal), shq(job.gait), shq(o.out), o.from and " --from " .. shq(o.from) or "",
      o.strides, o.settle, shq(log)) }
  end
  gait.jobs(list, "gait.jobs.shell", { threads = o.jobs, quiet = true })
end

local function run_all(o, jobs)
  -- Results of an earlier run in the same directory must not pass for
  -- this run's.  Under mpirun rank 0 removes them, before gait.jobs hands
  -- out the runs: another rank doing it could remove a fresh result.
  if gait.mpi.rank == 0 then
    for _, job in ipairs(jobs) do os.remove(result_path(o.out, job.animal, job.gait)) end
  end
  run_queues(o, jobs)
  -- A worker that wrote nothing did not run at all (its executable was
  -- being rebuilt, say: every run records even its own errors): try those
  -- twice more, a second apart, before calling them failed.
  for _ = 1, 2 do
    local missing = {}
    for _, job in ipairs(jobs) do
      local f = io.open(result_path(o.out, job.animal, job.gait), "rb")
      if f then f:close() else missing[#missing + 1] = job end
    end
    if #missing == 0 then break end
    io.stderr:write(format("paper.lua: %d worker%s wrote no result; trying again\n", #missing,
      #missing > 1 and "s" or ""))
    os.execute("sleep 1")
    run_queues(o, missing)
  end
  local results = {}
  for _, job in ipairs(jobs) do
    local path = result_path(o.out, job.animal, job.gait)
    local text = slurp(path)
    local res
    if text then
      local chunk = load(text, "=" .. path, "t", { })
      local ok, v = pcall(chunk or error, "unreadable")
      if ok and type(v) == "table" then res = v end
    end
    local logpath = format("%s/runs/%s-%s.log", o.out, job.animal, job.gait)
    local logtext = slurp(logpath)
    -- A worker that said nothing leaves no log behind.
    if logtext == "" then os.remove(logpath) end
    if not res then
      local log = slurp(format("%s/runs/%s-%s.log", o.out, job.animal, job.gait)) or ""
      log = log:gsub("%s+$", ""):match("[^\n]*$") or ""
      res = { animal = job.animal, gait = job.gait, status = "error",
              reason = "the worker wrote no result" .. (log ~= "" and (": " .. log) or "") }
    end
    results[#results + 1] = res
  end
  return results
end

---------------------------------------------------------------------------
-- Numbers in the paper's units
---------------------------------------------------------------------------

local function finite(v) return type(v) == "number" and v == v and v ~= math.huge and v ~= -math.huge end

-- The value of a quantity in the paper's units, or nil.
local function paper_value(res, q)
  local si = res.measures and res.measures[q.field]
  if not finite(si) then return nil end
  return si / reference.quantities[q.key].to_si
end

local function cell(v, digits)
  if not finite(v) then return "-" end
  return format("%." .. (digits or 3) .. "g", v)
end

-- Why a run is not used in the fits (nil: it is used).
-- A run enters the fits if it stayed upright and is the gait it claims to
-- be (src/quadruped/metrics.c: touchdowns while retracting, full legs, the pairs' or
-- the four footfalls' phases, no period-2 alternation).
local function left_out_reason(res)
  if res.status ~= "ok" then
    return res.status .. (res.reason and (": " .. res.reason) or "")
  end
  if res.valid == false then return "not a valid gait (see validity in measures.csv)" end
  if res.recipe_passes == false then return "its search did not pass the acceptance (its file says so)" end
  return nil
end

---------------------------------------------------------------------------
-- The report
---------------------------------------------------------------------------

local Out = {}
Out.__index = Out
local function new_out() return setmetatable({ lines = {} }, Out) end
function Out:line(fmt_, ...)
  local s = select("#", ...) > 0 and format(fmt_, ...) or (fmt_ or "")
  self.lines[#self.lines + 1] = s
  io.stdout:write(s, "\n")
  io.stdout:flush()
end
function Out:text() return table.concat(self.lines, "\n") .. "\n" end

local function pad(s, w) s = tostring(s); return s .. string.rep(" ", w - #s) end
local function lpad(s, w) s = tostring(s); return string.rep(" ", w - #s) .. s end

-- Prints rows (arrays of strings) as columns; cols: {title, width, align}.
local function print_table(out, cols, rows)
  local head = {}
  for i, c in ipairs(cols) do head[i] = (c[3] == "l" and pad or lpad)(c[1], c[2]) end
  out:line(table.concat(head, " "))
  for _, row in ipairs(rows) do
    local cells = {}
    for i, c in ipairs(cols) do cells[i] = (c[3] == "l" and pad or lpad)(row[i] or "", c[2]) end
    out:line((table.concat(cells, " "):gsub("%s+$", "")))
  end
end

local function find(results, animal, g)
  for _, r in ipairs(results) do if r.animal == animal and r.gait == g then return r end end
end

local function print_params(out, o, results)
  out:line("1. Parameters used (Table 1 layout; limb stiffnesses serve both gaits)")
  out:line("")
  for _, g in ipairs(o.gaits) do
    out:line("%s", g == "trot" and "Trotting" or "Galloping")
    local cols = { { "animal", 12, "l" }, { "M (kg)", 7 }, { "L0 (m)", 7 }, { "k_fore kN/m", 11 },
                   { "k_hind kN/m", 11 }, { "u m/s", 6 }, { "fore m/s", 8 }, { "hind m/s", 8 },
                   { "neck kNm/rad", 12 }, { "back kNm/rad", 12 }, { "foot speed", 10, "l" } }
    local rows = {}
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, g)
      local p = r and r.params
      if p then
        rows[#rows + 1] = { animal, cell(p.mass), cell(p.leg_length), cell(p.fore_stiffness and p.fore_stiffness / 1e3),
          cell(p.hind_stiffness and p.hind_stiffness / 1e3), cell(p.speed), cell(p.fore_target),
          cell(p.hind_target), cell(p.neck_stiffness and p.neck_stiffness / 1e3),
          cell(p.back_stiffness and p.back_stiffness / 1e3), p.foot_speed and (p.foot_speed == "current" and "r x omega" or "L0 x omega") or "-" }
      else
        rows[#rows + 1] = { animal, "(not loaded: " .. tostring(r and r.reason) .. ")" }
      end
    end
    print_table(out, cols, rows)
    out:line("")
  end
end

local function yesno(v) if v == nil then return "-" end return v and "yes" or "no" end

local function print_measures(out, o, results)
  out:line("2. Runs: %d strides measured after %d settling; measures in the paper's units", o.strides, o.settle)
  out:line("   (periodic: no significant trend, P < 0.05, or a change under 0.1 % of the mean, in height, speed")
  out:line("    and pitch over the measured strides;")
  out:line("    max|mu|: the largest Floquet multiplier of the limit cycle (gait.cycle), for valid gaits;")
  out:line("    p: the trend tests' p-values; a fallen run's measures cover the strides it completed)")
  out:line("")
  for _, g in ipairs(o.gaits) do
    out:line("%s", g == "trot" and "Trotting" or "Galloping")
    local cols = { { "animal", 12, "l" }, { "status", 8, "l" }, { "strides", 7 }, { "periodic", 8 },
                   { "max|mu|", 7 }, { "stable", 6 }, { "p(h,u,pitch)", 20, "l" }, { "u m/s", 6 } }
    local qs = {}
    if g == "trot" then
      qs = { { "k_leg", "kN/m", 1e-3, "k_leg" }, { "k_vert", "kN/m", 1e-3, "k_vert" },
             { "theta", "deg", 180 / math.pi, "touchdown_angle" }, { "F", "N", 1, "peak_force" },
             { "COT", "J/(kg m)", 1, "cot" } }
    else
      qs = { { "f_s", "1/min", 60, "stride_frequency" }, { "alpha", "deg", 180 / math.pi, "hind_excursion" },
             { "DF", "%", 100, "fore_duty_factor" }, { "F/Mg", "1", 1, "force_per_weight" },
             { "COT", "J/(kg m)", 1, "cot" } }
    end
    for _, q in ipairs(qs) do cols[#cols + 1] = { q[1] .. " " .. q[2], math.max(#q[1] + #q[2] + 1, 7) } end
    local rows, notes = {}, {}
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, g)
      local pv = r.p_values or {}
      local mu = r.max_multiplier and format("%.3f", r.max_multiplier) or (r.cycle_found == false and "none" or "-")
      local row = { animal, r.status, tostring(r.strides and #r.strides or 0), yesno(r.periodic), mu, yesno(r.stable),
                    r.p_values and format("%s,%s,%s", cell(pv.height, 2), cell(pv.speed, 2), cell(pv.pitch, 2)) or "-",
                    cell(r.measures and r.measures.speed) }
      for _, q in ipairs(qs) do
        local v = r.measures and r.measures[q[4]]
        row[#row + 1] = cell(finite(v) and v * q[3] or nil)
      end
      rows[#rows + 1] = row
      if r.reason then notes[#notes + 1] = format("   %s %s: %s", animal, g, r.reason) end
    end
    print_table(out, cols, rows)
    for _, n in ipairs(notes) do out:line("%s", n) end
    out:line("")
  end
end

-- Our fit of one quantity over the usable runs, with the references.
local function fit_quantity(o, results, q)
  local ref = gait.reference(q.key, q.gait)
  local f = { quantity = q.key, gait = q.gait, label = q.label, units = ref.units,
              masses = {}, values = {}, animals = {}, left_out = {}, ref = ref }
  for _, animal in ipairs(o.animals) do
    local r = find(results, animal, q.gait)
    local why = left_out_reason(r)
    local v = paper_value(r, q)
    if not why and v == nil then why = "no value" end
    if not why and v <= 0 then why = format("value %s <= 0 cannot be fitted on log axes", cell(v)) end
    if why then
      f.left_out[#f.left_out + 1] = { animal = animal, why = why }
    else
      f.masses[#f.masses + 1], f.values[#f.values + 1] = r.mass, v
      f.animals[#f.animals + 1] = animal
    end
  end
  f.n = #f.masses
  if f.n >= 3 then
    local ok, fit = pcall(gait.fit, f.masses, f.values, { name = q.key, units = ref.units })
    if ok then f.fit = fit else f.error = tostring(fit) end
  end
  -- The experimental exponent's standard error: given, or from a 95 %
  -- confidence half-width (gallop COT) through the normal quantile.
  local d = ref.data
  f.data_se = d and (d.se_b or (d.ci95_b and d.ci95_b / 1.96))
  if f.fit and d and f.data_se then
    f.dev = math.abs(f.fit.b - d.b) / f.data_se
    f.within1, f.within2 = f.dev <= 1, f.dev <= 2
  end
  return f
end

local function b_with_se(b, se)
  if not finite(b) then return "-" end
  if not finite(se) then return format("%.3g", b) end
  return format("%.3g ± %.2g", b, se)
end

-- The spread of an exponent over the seeds: { median, min, max, n } of
-- the b of the seeds whose runs could be fitted (nil when none).
local function spread_of(bs)
  if #bs == 0 then return nil end
  local t = {}
  for i, b in ipairs(bs) do t[i] = b end
  table.sort(t)
  local n = #t
  local median = n % 2 == 1 and t[(n + 1) // 2] or 0.5 * (t[n // 2] + t[n // 2 + 1])
  return { median = median, min = t[1], max = t[n], n = n }
end

local function spread_text(sp, seeds)
  if not sp then return format("- (0 of %d)", seeds) end
  return format("%.3g [%.3g, %.3g] (%d of %d)", sp.median, sp.min, sp.max, sp.n, seeds)
end

local function print_fits(out, o, fits, results)
  out:line("3. Regressions y = a M^b (M in kg, units as plotted in the paper)")
  out:line("   ours: gait.fit over the runs with status ok and a valid gait; model: the paper's fit on its six animals;")
  out:line("   data: the experimental fit; dev: |b - b_data| / se_data (se_data: the data's standard error")
  out:line("   of the exponent; for the gallop COT, its 95 % half-width / 1.96)")
  out:line("")
  local cols = { { "quantity", 26, "l" }, { "units", 8, "l" }, { "n", 2 }, { "a", 7 }, { "b ± se", 16 },
                 { "r2", 5 }, { "model a", 7 }, { "model b", 7 }, { "data a", 7 }, { "data b ± se", 16 },
                 { "dev", 6 }, { "1se", 3 }, { "2se", 3 } }
  local rows = {}
  for _, f in ipairs(fits) do
    local m, d = f.ref.model, f.ref.data
    local row = { f.label, f.units }
    if f.fit then
      row[3], row[4], row[5], row[6] = tostring(f.n), cell(f.fit.a), b_with_se(f.fit.b, f.fit.se_b), format("%.2f", f.fit.r2)
    else
      row[3], row[4], row[5], row[6] = tostring(f.n), format("n/a (n = %d)", f.n), "", ""
      if f.error then row[5] = "fit failed" end
    end
    row[7], row[8] = cell(m and m.a), cell(m and m.b)
    row[9], row[10] = cell(d and d.a), b_with_se(d and d.b, f.data_se)
    row[11], row[12], row[13] = cell(f.dev, 2), yesno(f.within1), yesno(f.within2)
    rows[#rows + 1] = row
  end
  if o.seeds then
    cols[#cols + 1] = { "seeds b: median [range] (n)", 30, "l" }
    for i, f in ipairs(fits) do rows[i][#rows[i] + 1] = spread_text(f.seeds, #o.seeds) end
  end
  print_table(out, cols, rows)
  out:line("")
  if o.seeds then
    out:line("   seeds: each quantity fitted again over the runs of each of %d searches' animal files (%s),", #o.seeds,
      table.concat(o.seeds, ", "))
    out:line("   the same runs and the same rule for leaving one out; n counts the seeds with at least 3 runs to fit")
    out:line("")
  end
  -- Which runs were left out, once per gait (and per quantity where the
  -- reason is the value, not the run).
  for _, g in ipairs(o.gaits) do
    local listed = {}
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, g)
      local why = left_out_reason(r)
      if why then listed[#listed + 1] = format("%s (%s)", animal, why) end
    end
    if #listed > 0 then
      out:line("   left out of the %s fits: %s", g, table.concat(listed, "; "))
    else
      out:line("   left out of the %s fits: none", g)
    end
  end
  for _, f in ipairs(fits) do
    for _, l in ipairs(f.left_out) do
      local r = find(results, l.animal, f.gait)
      if not left_out_reason(r) then
        out:line("   %s: %s left out: %s", f.label, l.animal, l.why)
      end
    end
    if f.error then out:line("   %s: the fit failed: %s", f.label, f.error) end
  end
  out:line("")
end

local function print_kleg(out, o, results, kfit)
  out:line("4. Leg stiffness against Farley et al. (1993), k_leg = 0.715 M^0.67 kN/m (a constraint on the model)")
  out:line("")
  local cols = { { "animal", 12, "l" }, { "status", 8, "l" }, { "M (kg)", 7 }, { "k_leg kN/m", 10 },
                 { "Farley kN/m", 11 }, { "ratio", 6 } }
  local rows = {}
  local farley = gait.reference("k_leg", "trot").data
  for _, animal in ipairs(o.animals) do
    local r = find(results, animal, "trot")
    if r then
      local k = r.measures and finite(r.measures.k_leg) and r.measures.k_leg / 1e3 or nil
      local kf = r.mass and farley.a * r.mass ^ farley.b or nil
      rows[#rows + 1] = { animal, r.status, cell(r.mass), cell(k), cell(kf), cell(k and kf and k / kf) }
    end
  end
  print_table(out, cols, rows)
  if kfit.fit then
    out:line("   fit over the usable runs: k_leg = %s M^(%s) kN/m (r2 = %.2f, n = %d); Farley: 0.715 M^0.67",
      cell(kfit.fit.a), b_with_se(kfit.fit.b, kfit.fit.se_b), kfit.fit.r2, kfit.n)
  else
    out:line("   fit over the usable runs: n/a (n = %d)", kfit.n)
  end
  if o.seeds then out:line("   over the seeds, the exponent: %s", spread_text(kfit.seeds, #o.seeds)) end
  out:line("")
end

-- Each force measure from the legs' body support (the paper's F, as
-- doc/measures.md argues) beside the raw ground-force peak, flagged where
-- the two differ by more than 5 %: a touchdown transient.
local function print_forces(out, o, results)
  out:line("5. Forces: body support (the legs' axial force, vertical) against the ground-force peak")
  out:line("   (* where they differ by more than 5 %: the ground damper's touchdown transient; doc/measures.md)")
  out:line("")
  local cols = { { "animal", 12, "l" }, { "gait", 6, "l" }, { "quantity", 10, "l" }, { "body", 8 },
                 { "ground", 8 }, { "ratio", 6 }, { "", 1, "l" } }
  local rows = {}
  for _, g in ipairs(o.gaits) do
    local qs = g == "trot" and { { "F N", "peak_force", 1 }, { "k_leg kN/m", "k_leg", 1e-3 }, { "k_vert kN/m", "k_vert", 1e-3 } }
      or { { "F/Mg", "force_per_weight", 1 } }
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, g)
      local me = r and r.measures or {}
      for _, q in ipairs(qs) do
        local b, gr = me[q[2]], me[q[2] .. "_ground"]
        local ratio = finite(b) and finite(gr) and gr ~= 0 and b / gr or nil
        rows[#rows + 1] = { animal, g, q[1], cell(finite(b) and b * q[3] or nil), cell(finite(gr) and gr * q[3] or nil),
                            cell(ratio), ratio and math.abs(ratio - 1) > 0.05 and "*" or "" }
      end
    end
  end
  print_table(out, cols, rows)
  out:line("")
end

-- The cost of transport by two models beside the measured one: the
-- paper's Kram-Taylor rule (cot), the actuators' positive work over a
-- muscle efficiency (cot_work, doc/measures.md), and Taylor, Heglund &
-- Maloiy's (1982) line at the run's own speed.
local function print_costs(out, o, results)
  out:line("7. Cost of transport, J/(kg m): the Kram-Taylor rule C0/(u t_c) (cot), the actuators' positive work")
  out:line("   / (%g M d) (cot_work), and Taylor, Heglund & Maloiy (1982), 10.7 M^-0.316 + 6.03 M^-0.303 / u,",
           gait.defaults.efficiency)
  out:line("   at the run's speed u (taylor); the ratios are model / taylor")
  out:line("")
  local cols = { { "animal", 12, "l" }, { "gait", 6, "l" }, { "M kg", 7 }, { "u m/s", 6 }, { "cot", 7 },
                 { "cot_work", 8 }, { "taylor", 7 }, { "cot/T", 6 }, { "work/T", 6 } }
  local rows = {}
  for _, g in ipairs(o.gaits) do
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, g)
      local me = r and r.measures or {}
      local u, M = me.speed, r and r.mass
      local taylor = finite(u) and u > 0 and finite(M) and M > 0 and gait.cot_taylor(M, u) or nil
      local function ratio(v) return taylor and finite(v) and v / taylor or nil end
      rows[#rows + 1] = { animal, g, cell(M), cell(u), cell(finite(me.cot) and me.cot or nil),
                          cell(finite(me.cot_work) and me.cot_work or nil), cell(taylor),
                          cell(ratio(me.cot)), cell(ratio(me.cot_work)) }
    end
  end
  print_table(out, cols, rows)
  out:line("")
end

-- The gallop exponents over the runs that gallop by the definition, at
-- each flight threshold.
local GALLOP_QUANTITIES = {}
for _, q in ipairs(QUANTITIES) do
  if q.gait == "gallop" and q.field ~= "cot" then GALLOP_QUANTITIES[#GALLOP_QUANTITIES + 1] = q end
end

local function print_gallop_definition(out, o, results)
  local has = false
  for _, g in ipairs(o.gaits) do has = has or g == "gallop" end
  if not has then return end
  out:line("6. What counts as a gallop: the runs that gallop (gait.classify_gallop: duty factors below 50 %,")
  out:line("   footfall gaps >= 5 %, pair lags >= 1 %, flight >= the threshold in every stride), and the")
  out:line("   gallop exponents b fitted over them alone (n/a: fewer than 3)")
  out:line("")
  local cols = { { "flight >=", 9, "l" }, { "gallops", 40, "l" } }
  for _, q in ipairs(GALLOP_QUANTITIES) do cols[#cols + 1] = { q.key, math.max(#q.key, 9) } end
  local rows, too_few = {}, {}
  for k, th in ipairs(FLIGHT_THRESHOLDS) do
    local names, masses, values = {}, {}, {}
    for qi = 1, #GALLOP_QUANTITIES do masses[qi], values[qi] = {}, {} end
    for _, animal in ipairs(o.animals) do
      local r = find(results, animal, "gallop")
      local c = r and r.gallop_class and r.gallop_class[k]
      if c and c.gallop and not left_out_reason(r) then
        names[#names + 1] = animal
        for qi, q in ipairs(GALLOP_QUANTITIES) do
          local v = paper_value(r, q)
          if v and v > 0 then
            masses[qi][#masses[qi] + 1], values[qi][#values[qi] + 1] = r.mass, v
          end
        end
      end
    end
    local row = { format("%g %%", 100 * th), #names > 0 and table.concat(names, ", ") or "none" }
    for qi, q in ipairs(GALLOP_QUANTITIES) do
      local b = "n/a"
      if #masses[qi] >= 3 then
        local ok, fit = pcall(gait.fit, masses[qi], values[qi], { name = q.key })
        b = ok and b_with_se(fit.b, fit.se_b) or "fit failed"
      end
      row[#row + 1] = b
    end
    rows[#rows + 1] = row
    if #names < 3 then
      too_few[#too_few + 1] = format("at %g %% %s", 100 * th,
        #names == 0 and "no run gallops" or format("only %d run%s gallop%s (%s)", #names, #names == 1 and "" or "s",
          #names == 1 and "s" or "", table.concat(names, ", ")))
    end
  end
  print_table(out, cols, rows)
  if #too_few > 0 then
    out:line("   Too few gallops for a fit (3 needed): %s; those exponents are not the model's answer.",
      table.concat(too_few, "; "))
  end
  local flights = {}
  for _, animal in ipairs(o.animals) do
    local r = find(results, animal, "gallop")
    local c = r and r.gallop_class and r.gallop_class[1]
    if c then flights[#flights + 1] = format("%s %s", animal, cell(finite(c.flight_min) and 100 * c.flight_min or nil, 2)) end
  end
  if #flights > 0 then out:line("   shortest flight of a stride, %% of it: %s", table.concat(flights, ", ")) end
  out:line("")
end

---------------------------------------------------------------------------
-- CSV files
---------------------------------------------------------------------------

local MEASURE_COLUMNS = {
  -- column, SI field, factor to the paper's units
  { "speed_m_s", "speed", 1 },
  { "contact_time_s", "contact_time", 1 },
  { "k_leg_kN_m", "k_leg", 1e-3 },
  { "k_vert_kN_m", "k_vert", 1e-3 },
  { "touchdown_angle_deg", "touchdown_angle", 180 / math.pi },
  { "peak_force_N", "peak_force", 1 },
  { "cot_J_kg_m", "cot", 1 },
  { "cot_work_J_kg_m", "cot_work", 1 },
  { "stride_frequency_per_min", "stride_frequency", 60 },
  { "hind_excursion_deg", "hind_excursion", 180 / math.pi },
  { "fore_duty_factor_percent", "fore_duty_factor", 100 },
  { "force_per_weight", "force_per_weight", 1 },
  { "peak_force_ground_N", "peak_force_ground", 1 },
  { "k_leg_ground_kN_m", "k_leg_ground", 1e-3 },
  { "k_vert_ground_kN_m", "k_vert_ground", 1e-3 },
  { "force_per_weight_ground", "force_per_weight_ground", 1 },
}

local function write_csvs(o, results, fits, kfit)
  local dir = o.out
  -- Parameters.
  local ph = { "animal", "gait", "mass_kg", "leg_length_m", "fore_stiffness_N_m", "hind_stiffness_N_m",
               "speed_m_s", "fore_target_m_s", "hind_target_m_s", "neck_stiffness_Nm_rad",
               "back_stiffness_Nm_rad", "foot_speed", "dt_s" }
  local prow = {}
  for _, r in ipairs(results) do
    local p = r.params or {}
    prow[#prow + 1] = { animal = r.animal, gait = r.gait, mass_kg = p.mass, leg_length_m = p.leg_length,
      fore_stiffness_N_m = p.fore_stiffness, hind_stiffness_N_m = p.hind_stiffness, speed_m_s = p.speed,
      fore_target_m_s = p.fore_target, hind_target_m_s = p.hind_target,
      neck_stiffness_Nm_rad = p.neck_stiffness, back_stiffness_Nm_rad = p.back_stiffness,
      foot_speed = p.foot_speed, dt_s = p.dt }
  end
  write_atomic(dir .. "/params.csv", csv_text(ph, prow))

  -- Measures.
  local mh = { "animal", "gait", "mass_kg", "status", "reason", "strides_completed", "settle", "measured",
               "periodic", "valid", "max_multiplier", "stable", "p_height", "p_speed", "p_pitch",
               "change_height", "change_speed", "change_pitch", "used_in_fits" }
  for _, c in ipairs(MEASURE_COLUMNS) do mh[#mh + 1] = c[1] end
  local mrow = {}
  for _, r in ipairs(results) do
    local pv, ch = r.p_values or {}, r.changes or {}
    local row = { animal = r.animal, gait = r.gait, mass_kg = r.mass, status = r.status, reason = r.reason,
      strides_completed = r.strides and #r.strides or 0, settle = r.settle, measured = r.measured,
      periodic = r.periodic, valid = r.valid, max_multiplier = r.max_multiplier, stable = r.stable,
      p_height = pv.height, p_speed = pv.speed, p_pitch = pv.pitch,
      change_height = ch.height, change_speed = ch.speed, change_pitch = ch.pitch,
      used_in_fits = left_out_reason(r) == nil }
    for _, c in ipairs(MEASURE_COLUMNS) do
      local v = r.measures and r.measures[c[2]]
      row[c[1]] = finite(v) and v * c[3] or nil
    end
    mrow[#mrow + 1] = row
  end
  write_atomic(dir .. "/measures.csv", csv_text(mh, mrow))

  -- Strides.
  local sh = { "animal", "gait", "stride", "t0_s", "t1_s", "height_m", "speed_m_s", "pitch_rad", "peak_force_N" }
  local srow = {}
  for _, r in ipairs(results) do
    for i, s in ipairs(r.strides or {}) do
      srow[#srow + 1] = { animal = r.animal, gait = r.gait, stride = i, t0_s = s.t0, t1_s = s.t1,
        height_m = s.height, speed_m_s = s.speed, pitch_rad = s.pitch, peak_force_N = s.peak_force }
    end
  end
  write_atomic(dir .. "/strides.csv", csv_text(sh, srow))

  -- Fits.
  local fh = { "quantity", "gait", "units", "n", "a", "b", "se_b", "ci_b_lo", "ci_b_hi", "r2",
               "model_a", "model_b", "model_r2", "data_a", "data_b", "data_se_b", "dev_in_data_se",
               "within_1se", "within_2se", "animals", "left_out",
               "seeds_n", "seeds_fitted", "seeds_median_b", "seeds_min_b", "seeds_max_b" }
  local frow = {}
  for _, f in ipairs(fits) do
    local m, d = f.ref.model or {}, f.ref.data or {}
    local lo = {}
    for _, l in ipairs(f.left_out) do lo[#lo + 1] = l.animal .. ": " .. l.why end
    local fit = f.fit or {}
    frow[#frow + 1] = { quantity = f.quantity, gait = f.gait, units = f.units, n = f.n, a = fit.a, b = fit.b,
      se_b = fit.se_b, ci_b_lo = fit.ci_b and fit.ci_b[1], ci_b_hi = fit.ci_b and fit.ci_b[2], r2 = fit.r2,
      model_a = m.a, model_b = m.b, model_r2 = m.r2, data_a = d.a, data_b = d.b, data_se_b = f.data_se,
      dev_in_data_se = f.dev, within_1se = f.within1, within_2se = f.within2,
      animals = table.concat(f.animals, " "), left_out = table.concat(lo, "; "),
      seeds_n = o.seeds and #o.seeds or nil, seeds_fitted = f.seeds and f.seeds.n or (o.seeds and 0 or nil),
      seeds_median_b = f.seeds and f.seeds.median, seeds_min_b = f.seeds and f.seeds.min,
      seeds_max_b = f.seeds and f.seeds.max }
  end
  local kf = kfit.fit or {}
  local farley = gait.reference("k_leg", "trot").data
  local ks = kfit.seeds
  frow[#frow + 1] = { quantity = "k_leg", gait = "trot", units = "kN/m", n = kfit.n, a = kf.a, b = kf.b,
    se_b = kf.se_b, ci_b_lo = kf.ci_b and kf.ci_b[1], ci_b_hi = kf.ci_b and kf.ci_b[2], r2 = kf.r2,
    data_a = farley.a, data_b = farley.b, animals = table.concat(kfit.animals, " "),
    seeds_n = o.seeds and #o.seeds or nil, seeds_fitted = ks and ks.n or (o.seeds and 0 or nil),
    seeds_median_b = ks and ks.median, seeds_min_b = ks and ks.min, seeds_max_b = ks and ks.max }
  write_atomic(dir .. "/fits.csv", csv_text(fh, frow))
end

---------------------------------------------------------------------------
-- Main
---------------------------------------------------------------------------

local function main(argv)
  local o = parse_args(argv)
  math.randomseed(os.time() ~ math.floor(os.clock() * 1e6))
  if o.worker then return run_worker(o) end

  local wall0 = os.time()
  local clock_wall = io.popen("date +%s.%N"):read("l")
  mkdir_p(o.out .. "/runs")
  local jobs = {}
  -- Gallops and trots interleaved so the two queues get similar work.
  for _, animal in ipairs(o.animals) do
    for _, g in ipairs(o.gaits) do jobs[#jobs + 1] = { animal = animal, gait = g } end
  end
  io.stderr:write(format("paper.lua: %d runs (%d strides after %d settling) on %d worker%s...\n",
    #jobs, o.strides, o.settle, math.min(o.jobs, #jobs), o.jobs > 1 and "s" or ""))
  local results = run_all(o, jobs)

  local out = new_out()
  out:line("Herr, Huang & McMahon (2002) reproduced by gait %s: %d animals x %d gaits%s",
    tostring(gait.version), #o.animals, #o.gaits, o.quick and " (--quick: not the paper's 20 strides)" or "")
  out:line("")
  print_params(out, o, results)
  print_measures(out, o, results)
  local fits, fitted_q = {}, {}
  for _, q in ipairs(QUANTITIES) do
    local has = false
    for _, g in ipairs(o.gaits) do if g == q.gait then has = true end end
    if has then
      fits[#fits + 1] = fit_quantity(o, results, q)
      fitted_q[#fitted_q + 1] = q
    end
  end
  local kfit = { n = 0, animals = {} }
  for _, g in ipairs(o.gaits) do
    if g == "trot" then kfit = fit_quantity(o, results, { key = "k_leg", gait = "trot", field = "k_leg", label = "leg stiffness k_leg" }) end
  end
  if o.seeds then
    -- The same runs from each seed's files, each quantity fitted per seed.
    local bs = {}
    local all = {}
    for k, f in ipairs(fits) do all[k] = f end
    if kfit.ref then
      all[#all + 1] = kfit
      fitted_q[#all] = { key = "k_leg", gait = "trot", field = "k_leg", label = "leg stiffness k_leg" }
    end
    for k in ipairs(all) do bs[k] = {} end
    for _, dir in ipairs(o.seeds) do
      local os_ = {}
      for key, v in pairs(o) do os_[key] = v end
      os_.from = dir
      os_.out = format("%s/seeds/%s", o.out, (dir:gsub("/+$", ""):match("[^/]+$") or "seed"))
      mkdir_p(os_.out .. "/runs")
      io.stderr:write(format("paper.lua: the runs again from %s ...\n", dir))
      local rs = run_all(os_, jobs)
      for k, q in ipairs(fitted_q) do
        local f = fit_quantity(os_, rs, q)
        if f.fit then bs[k][#bs[k] + 1] = f.fit.b end
      end
    end
    for k, f in ipairs(all) do f.seeds = spread_of(bs[k]) end
  end
  print_fits(out, o, fits, results)
  if #kfit.animals > 0 or kfit.ref then print_kleg(out, o, results, kfit) end
  print_forces(out, o, results)
  print_gallop_definition(out, o, results)
  print_costs(out, o, results)

  write_csvs(o, results, fits, kfit)
  local written = { "table.txt", "params.csv", "measures.csv", "strides.csv", "fits.csv" }
  if o.figures then
    -- The numbers are written already; a figure that fails is reported,
    -- not allowed to take the rest down.
    local F = require "gait.figures"
    local ok, files, msg = pcall(F.paper, o.out, fits)
    if not ok then files, msg = nil, tostring(files) end
    if files then
      for _, f in ipairs(files) do written[#written + 1] = f:match("[^/]*$") end
    else
      out:line("figures: not drawn: %s", msg)
    end
  end
  -- Fig. 1, the model structure: each animal standing, as stick figures
  -- (SVG needs no gnuplot).  An animal file that no longer loads was
  -- reported with its runs already.
  for _, animal in ipairs(o.animals) do
    local ok = pcall(function()
      local a = gait.animal(animal)
      local m = gait.quadruped(a)
      gait.draw(m, m:state(), format("%s/fig1_%s.svg", o.out, animal), { animal = a, label = animal })
    end)
    if ok then written[#written + 1] = format("fig1_%s.svg", animal) end
  end
  local now = tonumber(io.popen("date +%s.%N"):read("l"))
  local wall = now and tonumber(clock_wall) and (now - tonumber(clock_wall)) or (os.time() - wall0)
  out:line("wrote %s/: %s", o.out, table.concat(written, ", "))
  out:line("wall time %.1f s", wall)
  write_atomic(o.out .. "/table.txt", out:text())
end

main(arg)
