-- gait.run: a controlled run of an animal, and the run result object.
--
--   r = gait.run(a, "trot" | "gallop", opts)     -- also a:trot(opts), a:gallop(opts)
--
-- opts: strides (measured, default 20), settle (strides run first, default 10),
-- dt (default the animal's), integrator ("rk4" | "adaptive"), tolerance,
-- speed (overrides the start speed), trace (true: every step; or an interval
-- in s), disturb = { at_stride = 10 | at_time = s, ground_stiffness = 0.8 },
-- quiet (no progress line: one shows on a terminal once a run has taken
-- gait.progress_after s, default 2, false for never),
-- max_time (s; at most 1e9 steps), pitch_limit (rad), trace_bytes (the
-- trace's cap, default 256 MB), energy_tolerance (the energy balance's
-- bound relative to the run's peak energy; 0: unchecked; gait.h
-- GAIT_ENERGY_TOLERANCE), efficiency (cot_work's muscle efficiency, in
-- (0, 1], default 0.25: GAIT_DEFAULT_EFFICIENCY).
--
-- The gait table may name its controller: controller = a name registered
-- with gait.controller or a .lua file's path (doc/controllers.md).
--
-- The result: status ("ok" | "fell" | "diverged" | "interrupted" | "error":
-- a Lua controller failed, the message with its traceback in r.error),
-- controller (its name), reason,
-- strides (per-stride records), the measures in SI (speed, k_leg, k_vert,
-- touchdown_angle, peak_force, contact_time, cot, cot_work (doc/measures.md), stride_frequency,
-- hind_excursion, fore_duty_factor, force_per_weight, duty_factor[leg], ...;
-- forces from the legs' body support, *_ground from the ground force:
-- doc/measures.md), valid and valid_strict,
-- periodic and p_values, validity; r:trace(), r:csv(path), r:plot(what).
local core = require "gait.core"
local files = require "gait.files"
local quadruped = require "gait.quadruped"
local draw = require "gait.draw"
local help = require "gait.help"
local controller = require "gait.controller"

local M = {}

local Run = { __name = "gait.run" }
Run.__index = Run

local known_opts = {
  strides = true, settle = true, dt = true, integrator = true, tolerance = true, speed = true,
  trace = true, trace_bytes = true, disturb = true, max_time = true, pitch_limit = true,
  energy_tolerance = true,
  efficiency = true,  -- cot_work's muscle efficiency (gait.defaults.efficiency)
  state = true,  -- a full starting state: a limit cycle's run_state (gait.cycle)
  quiet = true,  -- no progress line
}

-- The progress line's delay (gait.progress_after, s of wall clock), or
-- nil for none: only on a terminal, and not for a quiet run.
local function progress_after(opts)
  if opts.quiet or not core._isatty(1) then return nil end
  local after = rawget(help.namespace(), "progress_after")
  if after == nil then return M.progress_after end
  if after == false then return nil end
  if type(after) ~= "number" or not (after >= 0) then
    error("gait.progress_after: expected a time >= 0 s (or false), got " .. tostring(after), 3)
  end
  return after
end
M.progress_after = 2

-- The checks gait.run and gait.runs make of an animal, a gait and the
-- options (level: the caller's caller); returns the gait's parameters.
local function check_run(who, a, g, opts, allowed, level)
  if getmetatable(a) == nil or type(a) ~= "table" or a.leg_length == nil then
    error(who .. ": expected an animal (gait.animal), got " .. type(a), level)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("%s: gait: expected \"trot\" or \"gallop\", got %s", who, tostring(g)), level)
  end
  if type(opts) ~= "table" then error(who .. ": opts: expected a table, got " .. type(opts), level) end
  for k in pairs(opts) do
    if not allowed[k] then error(who .. ": opts: unknown option '" .. tostring(k) .. "'", level) end
  end
  local params = a[g]
  if type(params) ~= "table" then
    error(string.format("%s: %s: the animal %s has no %s parameters", who, g, tostring(a.name), g), level)
  end
  return params
end

-- The result table of core._run or core._runs made a run object.
local function finish_run(r, a, g, opts, m, layout)
  r.animal = a.name
  r.mass = a.mass
  r.leg_length = a.leg_length
  r.target_speed = opts.speed or a[g].speed
  r.strides_asked = opts.strides or math.tointeger(core.defaults.strides)
  r.model = m
  r.layout = layout   -- the bodies' and coordinates' roles (legs, trunk, ...)
  -- The animal as it ran (a copy): what r:draw draws, and with the
  -- options what r:csv runs again when it needs a trace.
  r.subject = type(a.copy) == "function" and a:copy() or a
  r.opts = {}
  for k, v in pairs(opts) do r.opts[k] = v end
  return setmetatable(r, Run)
end

function M.run(a, g, opts)
  opts = opts or {}
  local params = check_run("gait.run", a, g, opts, known_opts, 3)
  local m, layout = quadruped.build(a, { gait = g })
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  o.dt = o.dt or a.dt
  o.start_speed, o.speed = opts.speed, nil
  o.quiet, o.progress = nil, progress_after(opts)
  -- A starting state the animal holds for this gait (c:apply(a) of
  -- gait.cycle puts its fixed point there): part of the animal's data.
  if o.state == nil then o.state = params.state end
  -- A controller written in Lua, named by the gait table (doc/controllers.md).
  if params.controller ~= nil then o.controller = controller.find(params.controller) end
  return finish_run(core._run(m, g, params, o), a, g, opts, m, layout)
end

local runs_opts = { threads = true }
for k in pairs(known_opts) do runs_opts[k] = k ~= "trace" and k ~= "trace_bytes" or nil end

-- gait.runs(animals, g, opts): rs[i] is gait.run(animals[i], g, opts), to
-- the last bit, but the runs of animals with one body and step (the same
-- model but for the limb springs: a sweep over the gait's parameters, its
-- start, its controller's numbers or the springs) go together in the
-- lanes of a batch, and opts.threads (default 1) share them out.  No
-- trace; a gait whose controller is written in Lua runs alone (gait.run).
function M.runs(animals, g, opts)
  opts = opts or {}
  if type(animals) ~= "table" or #animals == 0 then
    error("gait.runs: expected a list of animals, got " .. (type(animals) == "table" and "an empty table" or type(animals)), 2)
  end
  local groups, out, each = {}, {}, {}
  -- a run's own options, as gait.run took them (r.opts: what r:csv runs again)
  for k, v in pairs(opts) do if k ~= "threads" then each[k] = v end end
  for i, a in ipairs(animals) do
    local params = check_run(string.format("gait.runs: %d", i), a, g, opts, runs_opts, 3)
    if params.controller ~= nil then
      local o = {}
      for k, v in pairs(each) do o[k] = v end
      o.quiet = true
      out[i] = M.run(a, g, o)
    else
      local m, layout = quadruped.build(a, { gait = g })
      local dt = opts.dt or a.dt
      local group
      for _, gr in ipairs(groups) do
        if gr.dt == dt and core._same_model(gr.m, m, false) then group = gr; break end
      end
      if not group then group = { m = m, dt = dt, at = {}, params = {}, layouts = {}, models = {} }; groups[#groups + 1] = group end
      local p = {}
      for k, v in pairs(params) do p[k] = v end
      if opts.state ~= nil then p.state = opts.state end
      local n = #group.at + 1
      group.at[n], group.params[n], group.layouts[n], group.models[n] = i, p, layout, m
    end
  end
  for _, gr in ipairs(groups) do
    local o = {}
    for k, v in pairs(opts) do o[k] = v end
    o.dt, o.start_speed, o.speed, o.state, o.quiet = gr.dt, opts.speed, nil, nil, nil
    local rs = core._runs(gr.models, g, gr.params, o)
    for n, i in ipairs(gr.at) do
      out[i] = finish_run(rs[n], animals[i], g, each, gr.models[n], gr.layouts[n])
    end
  end
  return out
end

-- The sampled time series of the run (ask for it with trace = true).
function Run:trace()
  if not self._trace then
    error("r:trace(): this run kept no trace; run it with trace = true (or an interval in s), " ..
      "or r:csv(path), which runs it again with one", 2)
  end
  return self._trace
end

-- The run again, from the same animal and options, with a trace at every
-- step; its trace becomes this run's.  The trace's sampler reads the state
-- and changes nothing, so the second run is the first step for step: that
-- is checked (status, strides, end time, final state), not assumed.
local function retrace(self, who)
  if type(self.subject) ~= "table" or type(self.opts) ~= "table" then
    error(who .. ": this run kept no trace and no animal to run again; run it with trace = true", 3)
  end
  local o = {}
  for k, v in pairs(self.opts) do o[k] = v end
  o.trace = true
  local r = M.run(self.subject, self.gait, o)
  local same = r.status == self.status and #r.strides == #self.strides and r.time == self.time
  for i = 1, #(self.state and self.state.q or {}) do
    if r.state.q[i] ~= self.state.q[i] then same = false end
  end
  if not same then
    error(string.format("%s: the run again with a trace differs from this one (%s at %.6g s, not %s at %.6g s); " ..
      "run it with trace = true", who, r.status, r.time, self.status, self.time), 3)
  end
  self._trace = r._trace
  return self._trace
end

-- Units of a trace column by its coordinate's kind (the last part of the
-- name): positions and slides in m, angles in rad.
local function coordinate_unit(name)
  if name:match("%.angle$") then return "rad" end
  return "m"
end

-- The legs' names (hind_left, ...) by foot index, as the layout has them.
local function foot_names(self, n)
  local out = {}
  for _, leg in ipairs(self.layout and self.layout.legs or {}) do
    if leg.foot then out[leg.foot] = leg.name end
  end
  for f = 1, n do out[f] = out[f] or ("foot_" .. f) end
  return out
end

local function write_csv(who, path, header, cols, n)
  local lines = {}
  local head = {}
  for i, h in ipairs(header) do head[i] = files.csv_field(h) end
  lines[1] = table.concat(head, ",")
  local row = {}
  for i = 1, n do
    for c = 1, #cols do
      local v = cols[c][i]
      -- Missing values (a leg that did not lift off) are empty fields.
      row[c] = (v == nil or v ~= v) and "" or files.csv_field(v)
    end
    lines[#lines + 1] = table.concat(row, ",")
  end
  local ok, err = pcall(files.write_atomic, path, table.concat(lines, "\n") .. "\n", who)
  if not ok then error(err, 3) end
  return path
end

-- Writes the trace as CSV, atomically (a temporary file, then a rename):
-- one row per sample, each header "name [unit]".  A run without a trace
-- is run again with one first (see retrace).
function Run:csv(path)
  if type(path) ~= "string" then error("r:csv: path: expected a file name, got " .. type(path), 2) end
  local tr = self._trace or retrace(self, "r:csv")
  local cols, names = { tr.t, tr.com_x, tr.com_y }, { "t [s]", "com_x [m]", "com_y [m]" }
  for i, n in ipairs(tr.names) do cols[#cols + 1] = tr.q[i]; names[#names + 1] = n .. " [" .. coordinate_unit(n) .. "]" end
  for i, n in ipairs(tr.names) do
    cols[#cols + 1] = tr.qd[i]; names[#names + 1] = n .. "_rate [" .. coordinate_unit(n) .. "/s]"
  end
  local feet = foot_names(self, #tr.force_x)
  for f = 1, #tr.force_x do
    cols[#cols + 1] = tr.force_x[f]; names[#names + 1] = feet[f] .. ".force_x [N]"
    cols[#cols + 1] = tr.force_y[f]; names[#names + 1] = feet[f] .. ".force_y [N]"
  end
  return write_csv("r:csv", path, names, cols, tr.n)
end

-- A stride's own columns, then each leg's, with units.
local STRIDE_COLUMNS = {
  { "t0", "s" }, { "t1", "s" }, { "x0", "m" }, { "x1", "m" }, { "speed", "m/s" }, { "height", "m" },
  { "pitch", "rad" }, { "peak_force", "N" }, { "peak_force_ground", "N" }, { "aerial_time", "s" },
  { "aerial_fraction", "1" }, { "positive_work", "J" }, { "slide_rate", "m/s" },
}
local LEG_COLUMNS = {
  { "landed", "1" }, { "touchdown", "s" }, { "liftoff", "s" }, { "contact_time", "s" }, { "peak_force", "N" },
  { "peak_force_ground", "N" }, { "dy", "m" }, { "angle_touchdown", "rad" }, { "excursion", "rad" },
  { "length_touchdown", "m" }, { "length_rate_touchdown", "m/s" }, { "swing_depth", "m" },
  { "touchdown_depth", "m" }, { "retracting", "1" },
}

-- Writes the run's strides as CSV, atomically: one row per stride,
-- settling included (column measured: 1 for the strides the measures come
-- from, as the run policy picks them), each leg's record under its name.
function Run:strides_csv(path)
  if type(path) ~= "string" then error("r:strides_csv: path: expected a file name, got " .. type(path), 2) end
  local strides = self.strides or {}
  local n = #strides
  local first = n > (self.settle or 0) and (self.settle or 0) or 0
  local header, cols = { "stride [1]", "measured [1]" }, { {}, {} }
  for i = 1, n do cols[1][i] = i; cols[2][i] = i > first and 1 or 0 end
  for _, c in ipairs(STRIDE_COLUMNS) do
    local col = {}
    for i, s in ipairs(strides) do col[i] = s[c[1]] end
    header[#header + 1] = c[1] .. " [" .. c[2] .. "]"; cols[#cols + 1] = col
  end
  local legs = foot_names(self, 4)
  for l = 1, 4 do
    for _, c in ipairs(LEG_COLUMNS) do
      local col = {}
      for i, s in ipairs(strides) do
        local v = s.legs and s.legs[l] and s.legs[l][c[1]]
        if type(v) == "boolean" then v = v and 1 or 0 end
        col[i] = v
      end
      header[#header + 1] = legs[l] .. "." .. c[1] .. " [" .. c[2] .. "]"; cols[#cols + 1] = col
    end
  end
  return write_csv("r:strides_csv", path, header, cols, n)
end

local function fmt(v, scale, digits)
  if v == nil or v ~= v then return "-" end
  return string.format("%." .. (digits or 3) .. "g", v * (scale or 1))
end

local function plural(n, what) return string.format("%d %s%s", n, what, n == 1 and "" or "s") end

-- What a run that stopped short did: where it stopped among the strides
-- asked for, and which strides the measures below come from (the policy,
-- src/quadruped/policy.c, measures the strides after settling, or every
-- complete stride when it stopped during the settling).
function M.progress_text(r)
  local done, settle, asked = #(r.strides or {}), r.settle or 0, r.strides_asked
  local measured = r.measured or 0
  local where
  if done < settle then
    where = string.format("in stride %d of the %d settling strides%s", done + 1, settle,
      asked and string.format(" (%d to measure after them)", asked) or "")
  else
    where = string.format("in measured stride %d%s, after %d settling", done - settle + 1,
      asked and (" of " .. asked) or "", settle)
  end
  local what
  if measured == 0 then
    what = "no stride complete, nothing measured"
  elseif done <= settle then
    what = string.format("measures below from the %s it completed, all settling", plural(measured, "stride"))
  else
    what = string.format("measures below from %s after %d settling", plural(measured, "stride"), settle)
  end
  return string.format("%s %s\n%.3g s simulated (dt %.3g ms): %s",
    r.status == "fell" and "fell" or ("stopped (" .. tostring(r.status) .. ")"), where,
    r.time or 0, (r.dt or 0) * 1e3, what)
end

-- One screen, in the paper's units.
function Run:__tostring()
  local lines = {}
  local head = string.format("gait.run: %s %s, %s", tostring(self.animal), self.gait, self.status)
  if self.controller and self.controller ~= self.gait then
    head = string.format("gait.run: %s %s (controller %s), %s", tostring(self.animal), self.gait, self.controller,
      self.status)
  end
  if self.status ~= "ok" and self.time and not (self.reason or ""):find("t = ", 1, true) then
    head = head .. string.format(" at t = %.4g s", self.time)
  end
  if self.reason then head = head .. " (" .. self.reason .. ")" end
  lines[1] = head
  if self.status == "ok" then
    lines[#lines + 1] = string.format("  %d strides measured after %d settling, %.3g s simulated, dt %.3g ms",
      self.measured or 0, self.settle or 0, self.time or 0, (self.dt or 0) * 1e3)
  else
    lines[#lines + 1] = "  " .. M.progress_text(self):gsub("\n", "\n  ")
  end
  if self.speed then
    lines[#lines + 1] = string.format("  speed %s m/s (target %s), stride %s Hz, contact %s s, cot %s J/(kg m)",
      fmt(self.speed), fmt(self.target_speed), fmt(self.stride_frequency), fmt(self.contact_time), fmt(self.cot))
    if self.gait == "trot" then
      lines[#lines + 1] = string.format("  k_leg %s kN/m, k_vert %s kN/m, touchdown angle %s deg, peak force %s N (%s Mg)",
        fmt(self.k_leg, 1e-3), fmt(self.k_vert, 1e-3), fmt(self.touchdown_angle, 180 / math.pi),
        fmt(self.peak_force), fmt(self.peak_force and self.peak_force / (self.mass * core.defaults.gravity)))
      lines[#lines + 1] = string.format("  from the ground-force peak %s N: k_leg %s kN/m, k_vert %s kN/m",
        fmt(self.peak_force_ground), fmt(self.k_leg_ground, 1e-3), fmt(self.k_vert_ground, 1e-3))
    else
      lines[#lines + 1] = string.format("  hind excursion %s deg, fore duty factor %s %%, force/weight %s (ground %s)",
        fmt(self.hind_excursion, 180 / math.pi), fmt(self.fore_duty_factor, 100), fmt(self.force_per_weight),
        fmt(self.force_per_weight_ground))
    end
  end
  local pv = self.p_values or {}
  lines[#lines + 1] = string.format("  periodic %s (p: height %s, speed %s, pitch %s), valid gait %s",
    tostring(self.periodic), fmt(pv.height), fmt(pv.speed), fmt(pv.pitch), tostring(self.valid))
  return table.concat(lines, "\n")
end

-- Per-stride series as arrays: r:series("height") etc.
function Run:series(what)
  local out = {}
  for i, s in ipairs(self.strides) do
    local v = s[what]
    if v == nil then error("r:series: unknown per-stride field '" .. tostring(what) .. "'", 2) end
    out[i] = v
  end
  return out
end

-- Pictures of a run (lua/gait/draw.lua).
Run.draw, Run.animate, Run.plot = draw.run_draw, draw.run_animate, draw.run_plot

M.Run = Run
M.known_opts = known_opts

-- Farley et al.'s (1993) leg stiffness, 0.715 M^0.67 kN/m, in N/m.
function M.farley_k_leg(mass) return 715 * mass ^ 0.67 end

-- The loose acceptance of one run (tests/gaits.lua's first test): a
-- 20-stride run r of a[g] that is ok, periodic and valid, at the judged
-- speed within 5 %, and in the trot with k_leg within 15 % of Farley's.
-- Its k_leg is the body-support one (r.k_leg), the measure the search
-- aims at; gait.acceptance (lua/gait/acceptance.lua) is the strict
-- judgement, with margins and the four variants, that the recipe
-- (scripts/search_all.lua) requires before it calls a gait found.
-- Returns passes, the relative speed error, the relative k_leg error.
function M.accepts(a, g, r)
  local du = r.speed and (r.speed - a[g].speed) / a[g].speed
  local dk = g == "trot" and r.k_leg and
    (r.k_leg - M.farley_k_leg(a.mass)) / M.farley_k_leg(a.mass)
  local passes = r.status == "ok" and r.periodic and r.valid and du ~= nil and math.abs(du) <= 0.05 and
    (g == "gallop" or (dk ~= nil and math.abs(dk) <= 0.15))
  return passes and true or false, du, dk or nil
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.run", "r = gait.run(animal, \"trot\"|\"gallop\", opts)",
    "runs an animal under the paper's controller; returns a result with status, strides and the paper's measures",
    "opts: strides, settle, dt, integrator, tolerance, speed, trace, disturb = {at_stride=, ground_stiffness=}, max_time (at most 1e9 steps), pitch_limit, trace_bytes (default 256 MB), energy_tolerance, efficiency (cot_work's, default 0.25)")
  pcall(help.register, "gait.runs", "rs = gait.runs(animals, \"trot\"|\"gallop\", opts)",
    "the runs gait.run makes of each animal, to the last bit, the animals of one body in the lanes of a batch: opts as gait.run's (no trace) and threads (default 1)")
  pcall(help.register, "gait.progress_after", "gait.progress_after = 2",
    "seconds of wall clock after which a run shows its progress line on a terminal (strides, simulated time, time left); false: never; a run's quiet = true: not for it")
  pcall(help.register, "gait.accepts", "passes, du, dk = gait.accepts(animal, gait, r)",
    "the loose acceptance of a 20-stride run r: ok, periodic, valid, speed within 5 %, trot body-support k_leg within 15 % of Farley's (gait.acceptance is the strict one)")
  pcall(help.register, "gait.farley_k_leg", "k = gait.farley_k_leg(mass)",
    "Farley et al.'s (1993) leg stiffness 0.715 M^0.67 kN/m, in N/m")
  pcall(help.register, "gait.measure", "m = gait.measure(strides, {gait=, leg_length=, mass=, gravity=, efficiency=})",
    "the paper's measures (k_leg, k_vert, cot, cot_work, duty factors, ...) of stride records")
  pcall(help.register, "gait.cot_taylor", "c = gait.cot_taylor(mass, speed)",
    "the measured metabolic cost of transport of Taylor, Heglund & Maloiy (1982), 10.7 M^-0.316 + 6.03 M^-0.303 / u J/(kg m)")
  pcall(help.register, "gait.classify_gallop", "c = gait.classify_gallop(strides, {duty_max=, flight_min=, gap_min=, lag_min=})",
    "whether stride records gallop (doc/measures.md): c.gallop, each condition and the worst stride's duty_max, flight_min, gap_min, lag_min",
    "rule defaults: duty_max 0.5, flight_min 0.05, gap_min 0.05, lag_min 0.01 (fractions of a stride)")
  pcall(help.options, "gait.run", known_opts, { disturb = { "at_stride", "at_time", "ground_stiffness" } })
  pcall(help.methods, "r", Run)
  pcall(help.register, "r:trace", "tr = r:trace()",
    "the run's sampled time series (t, com_x, com_y, q, qd, feet forces); the run needs trace = true")
  pcall(help.register, "r:csv", "path = r:csv(path)",
    "writes the run's trace as CSV (one row per sample, headers \"name [unit]\", feet by leg name), atomically; a run without a trace is run again with one",
    "columns: t [s], com_x/com_y [m], each coordinate [m or rad] and its _rate, each leg's ground force (hind_left.force_x [N], ...); doc/files.md")
  pcall(help.register, "r:strides_csv", "path = r:strides_csv(path)",
    "writes the run's strides as CSV (one row per stride, settling included, measured = 1 for the measured ones; each leg's record by name), atomically")
  pcall(help.register, "r:series", "values = r:series(field)",
    "one per-stride field (\"height\", \"speed\", ...) of every stride, as an array")
end

return M
