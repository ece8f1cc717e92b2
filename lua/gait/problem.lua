-- gait.problem: what gait.search and gait.refine share: the parameters'
-- places in an animal, the problem built from the arguments (names,
-- ranges, start, model, the objective's options), the best run and the
-- listing of a result, and writing the best values back.
local core = require "gait.core"
local controller = require "gait.controller"
local quadruped = require "gait.quadruped"
local run = require "gait.run"
local schema = require "gait.schema"

local P = {}

-- The animal's field that a parameter name stands for: the table and key
-- ("fore.stiffness" is a.fore.stiffness, "pd.leg" a[g].pd.leg, "gain"
-- a[g].gain, "controller_params.k" a[g].controller_params.k: a parameter
-- the gait's controller declares; nil if the gait has no such table yet).
-- Searches and continuations share the names.
function P.slot(a, g, name)
  local top, rest = name:match("^([%a_]+)%.(.+)$")
  if top == "fore" or top == "hind" then return a[top], rest end
  local t = a[g]
  if top == "pd" or top == "start" or top == "controller_params" then return t[top], rest end
  return t, name
end
local locate = P.slot

-- The controller a gait table names, if any, and its declared parameters
-- by name.
function P.controller_of(a, g)
  local name = a[g].controller
  if name == nil then return nil, {} end
  local c = controller.find(name)
  local by = {}
  for _, d in ipairs(c.params) do by[d.name] = d end
  return c, by
end

-- Switches: controller choices a real-coded gene drives by threshold (on
-- from 0.5, as src/quadruped/params.c sets them); searched over the range {0, 1}.
-- From the core's list: every parameter with two words.
local switches = {}
for _, q in ipairs(core.parameters) do
  if q.off then switches[q.name] = { off = q.off, on = q.on } end
end

local function gene_of(name, v)
  local sw = switches[name]
  if not sw then return v end
  if v == nil or v == sw.off then return 0.25 end
  if v == sw.on then return 0.75 end
  return nil
end

-- The problem that gait.search and gait.refine share, from their
-- arguments: checks the animal, the gait and the options (`known`, by the
-- name of the calling function, fname), and returns the sorted parameter
-- names, their ranges (opts.params, else defaults(a, g)) and present values
-- (start: nil when one is absent), the model, and the objective's part of
-- the options of gait._search and gait._refine.
function P.problem(fname, a, g, opts, known, defaults)
  if type(a) ~= "table" or a.leg_length == nil then
    error(fname .. ": expected an animal (gait.animal), got " .. type(a), 3)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("%s: gait: expected \"trot\" or \"gallop\", got %s", fname, tostring(g)), 3)
  end
  if type(a[g]) ~= "table" then error(fname .. ": the animal has no " .. g .. " parameters", 3) end
  if opts ~= nil and type(opts) ~= "table" then error(fname .. ": opts: expected a table, got " .. type(opts), 3) end
  opts = opts or {}
  for k in pairs(opts) do
    if not known[k] then
      local names = {}
      for name in pairs(known) do names[#names + 1] = { name = name } end
      table.sort(names, function(x, y) return x.name < y.name end)
      error(string.format("%s: opts: unknown option '%s'%s", fname, tostring(k),
        type(k) == "string" and schema.suggestion(k, names) or ""), 3)
    end
  end
  local ranges = opts.params or defaults(a, g)
  local names = {}
  for name in pairs(ranges) do names[#names + 1] = name end
  table.sort(names)
  if #names == 0 then error(fname .. ": params: expected at least one parameter, got none", 3) end
  local ctl, declared = P.controller_of(a, g)
  local lo, hi, start = {}, {}, {}
  for i, name in ipairs(names) do
    local r = ranges[name]
    if type(r) ~= "table" or type(r[1]) ~= "number" or type(r[2]) ~= "number" then
      error(string.format("%s: params[%q]: expected a range {lo, hi}, got %s", fname, name, type(r)), 3)
    end
    if not (r[1] < r[2]) then
      error(string.format("%s: params[%q]: expected lo < hi, got {%g, %g}", fname, name, r[1], r[2]), 3)
    end
    lo[i], hi[i] = r[1], r[2]
    local t, k = locate(a, g, name)
    local v = gene_of(name, t and t[k])
    -- A declared parameter the gait table leaves out runs at its default.
    if v == nil and name:match("^controller_params%.") and declared[k] then v = declared[k].default end
    if type(v) == "number" then start[i] = math.min(math.max(v, r[1]), r[2]) end
  end
  if #start ~= #names then start = nil end
  local m = quadruped.build(a, { gait = g })
  local k_leg = opts.k_leg
  if k_leg == nil and g == "trot" then k_leg = run.farley_k_leg(a.mass) end
  local objective = {
    strides = opts.strides, settle = opts.settle, dt = a.dt,
    fore_stiffness = a.fore.stiffness, hind_stiffness = a.hind.stiffness,
    target_speed = opts.speed or a[g].speed, target_k_leg = k_leg or 0,
    w_speed = opts.w_speed, w_k_leg = opts.w_k_leg, stability = opts.stability, strict = opts.strict,
    -- A controller written in Lua: each search thread loads its file in a
    -- Lua state of its own (src/lua/lgait_workers.c).
    controller = ctl,
    controller_path = type(a[g].controller) == "string" and a[g].controller:match("%.lua$") and a[g].controller or nil,
  }
  return { names = names, ranges = ranges, lo = lo, hi = hi, start = start, model = m, objective = objective,
           opts = opts }
end

-- The best parameters' run, into the result s (of gait.search or
-- gait.refine) for animal a, when there are best parameters.
function P.run_best(s, a, best, cost, opts)
  for i, name in ipairs(s.names) do s.params[name] = best[i] end
  if best[1] == best[1] and cost < math.huge then
    local b = s:apply(a:copy())
    s.run = run.run(b, s.gait, { strides = opts.strides, settle = opts.settle })
  end
  return s
end

-- Writes the best parameters into the animal (in place); returns it.
function P.apply(self, a)
  for name, v in pairs(self.params) do
    local t, k = locate(a, self.gait, name)
    local sw = switches[name]
    if sw then v = v >= 0.5 and sw.on or sw.off end
    if t == nil and name:match("^controller_params%.") then
      t = {}
      a[self.gait].controller_params = t
    end
    t[k] = v
  end
  return a
end

-- The listing of a result (of gait.search or gait.refine) under its first
-- line: the best values in their ranges, then the best run.
function P.listing(self, first)
  local lines = { first }
  for _, name in ipairs(self.names) do
    local r = self.ranges[name]
    lines[#lines + 1] = string.format("  %-16s %.6g   in [%.4g, %.4g]", name, self.params[name], r[1], r[2])
  end
  if self.run then lines[#lines + 1] = (tostring(self.run):gsub("\n", "\n  ")) end
  return table.concat(lines, "\n")
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.parameter_slot", "t, k = gait.parameter_slot(animal, gait, name)",
    "the table and key a parameter name stands for: \"fore.stiffness\" is a.fore, \"stiffness\"; \"gain\" a[gait], \"gain\"; \"controller_params.k\" a[gait].controller_params, \"k\" (a parameter the gait's controller declares; the table is nil until set)")
end

return P
