-- gait.controller: controllers written in Lua (doc/controllers.md).
--
--   gait.controller{ name = "mine", params = { k = { unit = "", domain = "nonneg",
--                    default = 0, dimension = "none", range = { "shift", -1, 1 } } },
--                    state = { "phase", ... }, init = fn, event = fn, step = fn?,
--                    budget = instructions per call (default 1e7) }
--   a.trot.controller = "mine"            -- gait.run(a, "trot") runs it
--   a.trot.controller = "scripts/controllers/trot.lua"   -- a file returning the table
--
-- The C side (src/lua/lgait_control.c) calls init(view) at the start and
-- event(view, ev) at each touchdown, lift-off, scheduled time and angle
-- crossing; each returns the decisions held until the next event.  step(view),
-- if given, runs before every step and returns torques for that step.
local core = require "gait.core"

local M = {}

local Controller = { __name = "gait.controller" }
Controller.__index = Controller

-- name -> controller, registered in this Lua state; path -> controller
-- loaded from that file.
local registry, by_path = {}, {}

local DOMAINS = { positive = true, nonneg = true, fraction1 = true, angle = true }
local DIMENSIONS = { none = true, speed = true, time = true, rate = true, gain = true, angle = true, fraction = true }
local RANGES = { none = true, scale = true, shift = true, upto = true }

local function fail(fmt, ...) error("gait.controller: " .. string.format(fmt, ...), 3) end

local function param_list(params)
  local names = {}
  for k in pairs(params) do
    if type(k) ~= "string" or not k:match("^[%a_][%w_]*$") then
      fail("params: expected names (letters, digits, _) as keys, got %s", tostring(k))
    end
    names[#names + 1] = k
  end
  -- A stable order: the descriptors' slots do not depend on pairs().
  table.sort(names)
  local list = {}
  for _, k in ipairs(names) do
    local d = params[k]
    if type(d) ~= "table" then fail("params.%s: expected a table {unit =, domain =, default =, ...}", k) end
    local domain = d.domain or "nonneg"
    if not DOMAINS[domain] then
      fail("params.%s.domain: expected \"positive\", \"nonneg\", \"fraction1\" or \"angle\", got %s", k, tostring(domain))
    end
    local dim = d.dimension or "none"
    if not DIMENSIONS[dim] then fail("params.%s.dimension: unknown dimension %s", k, tostring(dim)) end
    local range
    if d.range ~= nil then
      if type(d.range) ~= "table" or not RANGES[d.range[1] or d.range.kind] then
        fail("params.%s.range: expected {\"scale\" | \"shift\" | \"upto\", a, b}", k)
      end
      range = { kind = d.range[1] or d.range.kind, a = d.range[2] or d.range.a, b = d.range[3] or d.range.b }
    end
    if d.default ~= nil and type(d.default) ~= "number" then fail("params.%s.default: expected a number", k) end
    list[#list + 1] = { name = k, unit = d.unit or "", domain = domain, dimension = dim, default = d.default,
                        range = range, searched = range ~= nil and range.kind ~= "none" }
  end
  return list
end

-- Registers a controller in this Lua state and returns it.
function M.controller(spec)
  if type(spec) ~= "table" then fail("expected a table {name =, init =, event =, ...}, got %s", type(spec)) end
  local known = { name = true, params = true, state = true, init = true, event = true, step = true, budget = true,
                  doc = true }
  for k in pairs(spec) do
    if not known[k] then fail("unknown field '%s' (expected name, params, state, init, event, step, budget, doc)", tostring(k)) end
  end
  if type(spec.name) ~= "string" or not spec.name:match("^[%a_][%w_%-]*$") then
    fail("name: expected a name (letters, digits, _ or -), got %s", tostring(spec.name))
  end
  if spec.name == "trot" or spec.name == "gallop" then fail("name: '%s' is a built-in controller", spec.name) end
  if type(spec.init) ~= "function" then fail("init: expected a function(view), got %s", type(spec.init)) end
  if type(spec.event) ~= "function" then fail("event: expected a function(view, ev), got %s", type(spec.event)) end
  if spec.step ~= nil and type(spec.step) ~= "function" then
    fail("step: expected a function(view) or nothing, got %s", type(spec.step))
  end
  local state = spec.state or {}
  if type(state) ~= "table" then fail("state: expected a list of names") end
  for i, n in ipairs(state) do
    if type(n) ~= "string" then fail("state[%d]: expected a name, got %s", i, type(n)) end
  end
  local params = param_list(spec.params or {})
  local impl = core._controller_impl{ name = spec.name, params = params, state = state }
  local c = setmetatable({ name = spec.name, impl = impl, params = params, state = state, init = spec.init,
                           event = spec.event, step = spec.step, budget = spec.budget, doc = spec.doc }, Controller)
  registry[spec.name] = c
  return c
end

-- The controller a gait table names: a registered name, or a path to a Lua
-- file (ending in .lua) that returns a controller's table; the file is
-- loaded once per Lua state (each gait.jobs worker loads its own).
function M.find(name)
  if getmetatable(name) == Controller then return name end
  if type(name) ~= "string" then
    error("controller: expected a controller's name or a path to a .lua file, got " .. type(name), 3)
  end
  if registry[name] and not name:match("%.lua$") then return registry[name] end
  if name:match("%.lua$") then
    if by_path[name] then return by_path[name] end
    local chunk, err = loadfile(name, "t")
    if not chunk then error("controller: " .. tostring(err), 3) end
    local ok, spec = pcall(chunk)
    if not ok then error("controller: " .. name .. ": " .. tostring(spec), 3) end
    local c = getmetatable(spec) == Controller and spec or M.controller(spec)
    by_path[name] = c
    return c
  end
  local names = {}
  for k in pairs(registry) do names[#names + 1] = k end
  table.sort(names)
  error(string.format("controller: no controller named '%s' (registered: %s; or give a path to a .lua file)",
    name, #names > 0 and table.concat(names, ", ") or "none"), 3)
end

-- gait.parameters' rows and then those a controller declares (a
-- registered name, a path or a controller), in gait.parameters' shape and
-- named as searches name them, "controller_params.<name>".
function M.parameters(c)
  local rows = {}
  for i, q in ipairs(core.parameters) do rows[i] = q end
  if c == nil then return rows end
  for _, q in ipairs(core._controller_params(M.find(c).impl)) do rows[#rows + 1] = q end
  return rows
end

-- The names of the controllers registered in this state.
function M.controllers()
  local names = {}
  for k in pairs(registry) do names[#names + 1] = k end
  table.sort(names)
  return names
end

function Controller:__tostring()
  local p = {}
  for _, d in ipairs(self.params) do p[#p + 1] = d.name end
  return string.format("gait.controller %s (params: %s; per-leg state: %s%s)", self.name,
    #p > 0 and table.concat(p, ", ") or "none", #self.state > 0 and table.concat(self.state, ", ") or "none",
    self.step and "; a step callback" or "")
end

M.Controller = Controller

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.controller",
    "c = gait.controller{ name =, params = {...}, state = {...}, init = fn, event = fn, step = fn?, budget = n }",
    "registers a controller written in Lua; a.trot.controller = name runs it (doc/controllers.md)",
    "init(view) at the start and event(view, ev) at each touchdown, lift-off, scheduled time and angle\n" ..
    "crossing return decisions held until the next event: hip = {[leg] = action}, length = {...},\n" ..
    "back = action, neck = action, phase = {[leg] = \"stance\"|\"swing\"|\"retract\"}, state = {[leg] = {...}},\n" ..
    "at = {[slot] = time | false}, cross = {[slot] = {joint =, leg =, above = | below =} | false}.\n" ..
    "Actions: {torque = x}, {pd = {angle =, omega_n =}}, {spring = {k =, rest =}},\n" ..
    "{speed = {target =, gain = | omega_n =, radius = \"current\"|\"rest\"}}, or false (passive).\n" ..
    "step(view), if given, runs before every step and returns torques {hip = {...}, length = {...}, back =, neck =}.\n" ..
    "An error, a NaN, a wrong shape or a loop past the budget ends the run with status \"error\" (r.error).")
  pcall(help.register, "gait.controllers", "gait.controllers() -> names",
    "the names of the controllers registered in this Lua state")
  pcall(help.register, "gait.find_controller", "gait.find_controller(name | path) -> controller",
    "the registered controller of a name, or the one a .lua file returns (loaded once per Lua state)")
  pcall(help.register, "gait.parameters_of", "rows = gait.parameters_of(controller)",
    "gait.parameters' rows, then those of the parameters the controller (name, path or gait.controller) declares, " ..
    "named \"controller_params.<name>\" as searches name them")
end

return M
