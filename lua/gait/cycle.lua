-- gait.cycle: the limit cycle of a gait and its Floquet multipliers.
--
--   c = gait.cycle(a, "trot" | "gallop", opts)
--   c.found, c.residual, c.iterations, c.period, c.stable, c.max_multiplier
--   c.multipliers[i] = { re =, im =, modulus = }     -- largest modulus first
--   c.state.section, c.state.q, c.state.qd            -- the periodic initial conditions
--   c.run_state                                       -- gait.run(a, g, { state = c.run_state })
--   c:apply(a)                                        -- a:trot{} now starts on the cycle
--
-- The section: by default, for both gaits, the touchdown of the reference leg
-- (hind left) while it retracts ("touchdown", the stride boundary of
-- gait.run); trot, also the lift-off that starts the aerial phase after the
-- reference pair's stance ("aerial"); gallop, also the first hind leg's
-- retraction start ("clock", a tick of the internal clock).  One return is a
-- full stride, so a period-2 gait shows as a multiplier near -1 (or, asked
-- for with returns = 2, as the fixed point of two strides).  The section
-- state includes the time left on the controller's pending timers, so the
-- multipliers do not depend on the section.
--
-- opts: settle (strides from the start before Newton, default 10; 0 from a
-- given state), state (a run_state to start from; default the state c:apply
-- gave the animal, if any), section, returns (1; 2 for a period-2 cycle),
-- fd_step (central-difference step in natural units, default 1e-5),
-- tolerance (relative residual, default 1e-10), max_iter (30), threads (2),
-- dt (the animal's), check_strides (strides run from the fixed point for the
-- validity checks, default 4), speed (start speed), pitch_limit,
-- multipliers (how DP is taken at the fixed point: "central", the default
-- and the certificate, 2n maps; "one-sided", n maps, what a search's
-- stability check uses), batch (false: the Jacobian's maps one by one
-- rather than in the lanes of a batch per thread; the same multipliers to
-- the last bit, only slower).
local core = require "gait.core"
local controller = require "gait.controller"
local quadruped = require "gait.quadruped"

local M = {}

local Cycle = { __name = "gait.cycle" }
Cycle.__index = Cycle

local known_opts = {
  settle = true, state = true, section = true, returns = true, fd_step = true, tolerance = true,
  max_iter = true, threads = true, dt = true, check_strides = true, speed = true, pitch_limit = true,
  multipliers = true,
  batch = true,   -- false: the Jacobian's maps one by one, not in a batch's lanes (the same multipliers)
}

M.known_opts = known_opts

function M.cycle(a, g, opts)
  if type(a) ~= "table" or a.leg_length == nil then
    error("gait.cycle: expected an animal (gait.animal), got " .. type(a), 2)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("gait.cycle: gait: expected \"trot\" or \"gallop\", got %s", tostring(g)), 2)
  end
  opts = opts or {}
  if type(opts) ~= "table" then error("gait.cycle: opts: expected a table, got " .. type(opts), 2) end
  for k in pairs(opts) do
    if not known_opts[k] then error("gait.cycle: opts: unknown option '" .. tostring(k) .. "'", 2) end
  end
  local params = a[g]
  if type(params) ~= "table" then
    error(string.format("gait.cycle: %s: the animal %s has no %s parameters", g, tostring(a.name), g), 2)
  end
  if type(a.check) == "function" then a:check() end
  local m = quadruped.build(a, { gait = g })
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  o.dt = o.dt or a.dt
  o.start_speed, o.speed = opts.speed, nil
  if o.state == nil then o.state = params.state end
  -- A controller written in Lua runs in this state's Lua: one thread.
  -- Its held actions carry the parameters they were decided with, and a
  -- given state may come from other parameters (gait.family's last
  -- point): one return under these decides them all again.
  if params.controller ~= nil then
    o.controller = controller.find(params.controller)
    o.threads = 1
    if o.state ~= nil and (o.settle == nil or o.settle < 1) then o.settle = 1 end
  end
  local c = core._cycle(m, g, params, o)
  c.animal = a.name
  c.mass = a.mass
  c.leg_length = a.leg_length
  c.started_from = opts.state and "state" or (o.state and "applied state") or "start"
  -- The orbit's validity: the checks of a run over the strides run from it.
  if c.validity then
    c.valid = c.validity.valid
  else
    c.valid = false
  end
  return setmetatable(c, Cycle)
end

-- Makes the periodic orbit the animal's starting state for this gait: the
-- fixed point becomes the gait table's `state` (a[g].state, data of the
-- animal: copied with it and saved with it), from which gait.run and
-- gait.cycle then start.  c:apply(a, false) removes it.
function Cycle:apply(a, on)
  if type(a) ~= "table" or a.leg_length == nil then
    error("c:apply: expected an animal (gait.animal), got " .. type(a), 2)
  end
  if a.name ~= self.animal then
    error(string.format("c:apply: this cycle is %s's, not %s's", tostring(self.animal), tostring(a.name)), 2)
  end
  local params = a[self.gait]
  if type(params) ~= "table" then
    error(string.format("c:apply: the animal has no %s parameters", tostring(self.gait)), 2)
  end
  if on == false then
    params.state = nil
    return a
  end
  if not self.found or not self.run_state then
    error("c:apply: no fixed point to apply (" .. tostring(self.reason) .. ")", 2)
  end
  params.state = self.run_state
  return a
end

local function fmt(v, digits)
  if v == nil or v ~= v then return "-" end
  return string.format("%." .. (digits or 4) .. "g", v)
end

-- A short table of the multipliers (the REPL prints results with this).
function Cycle:__tostring()
  local lines = {}
  local head = string.format("gait.cycle: %s %s, section %s: %s", tostring(self.animal), tostring(self.gait),
    tostring(self.section), self.found and "fixed point found" or ("not found (" .. tostring(self.reason) .. ")"))
  lines[1] = head
  lines[#lines + 1] = string.format("  residual %s after %d iterations (%d Jacobians, %d maps, %.3g s, %d threads)",
    fmt(self.residual, 3), self.iterations or 0, self.jacobians or 0, self.evaluations or 0,
    self.wall_time or 0, self.threads or 1)
  if self.period then
    local extra = ""
    if self.speed then extra = string.format(", speed %s m/s", fmt(self.speed)) end
    lines[#lines + 1] = string.format("  period %s s%s, %d-number section state", fmt(self.period), extra, self.n or 0)
  end
  if self.multipliers then
    lines[#lines + 1] = string.format("  max |multiplier| %s: %s", fmt(self.max_multiplier),
      self.stable and "stable" or "NOT stable")
    lines[#lines + 1] = "     #        re        im   modulus"
    local shown = math.min(#self.multipliers, 8)
    for i = 1, shown do
      local mu = self.multipliers[i]
      lines[#lines + 1] = string.format("  %4d %9.4f %9.4f %9.4f", i, mu.re, mu.im, mu.modulus)
    end
    if #self.multipliers > shown then
      lines[#lines + 1] = string.format("  (%d more, all of modulus <= %s)", #self.multipliers - shown,
        fmt(self.multipliers[shown + 1].modulus, 3))
    end
  end
  if self.validity then
    local v = self.validity
    local parts = { "touchdowns while retracting " .. tostring(v.touchdowns_retracting),
                    "full length " .. tostring(v.full_length), "clearance " .. tostring(v.clearance) }
    if v.pair_phase then parts[#parts + 1] = "pair phase " .. fmt(v.pair_phase, 3) end
    if v.distinct_footfalls ~= nil then parts[#parts + 1] = "distinct footfalls " .. tostring(v.distinct_footfalls) end
    if v.period2 ~= nil then parts[#parts + 1] = "period-2 " .. tostring(v.period2) end
    lines[#lines + 1] = "  valid gait " .. tostring(v.valid) .. " (" .. table.concat(parts, ", ") .. ")"
  end
  return table.concat(lines, "\n")
end

-- The reference system with a closed-form return map (see README,
-- Stability): a mass bouncing with restitution e and a lift c per bounce,
-- less a lift gain k on the height fallen: apex map h' = (e^2 - k) h + c,
-- multiplier e^2 - k (through -1 at k = 1 + e^2).  opts: restitution,
-- lift, lift_gain (0), height (start), gravity, dt, and the shooting options.
function M.cycle_hopper(opts)
  if type(opts) ~= "table" then error("gait.cycle_hopper: expected a table of options", 2) end
  local c = core._cycle_hopper(opts)
  c.animal = "hopper"
  return setmetatable(c, Cycle)
end

M.Cycle = Cycle

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.cycle", "c = gait.cycle(animal, \"trot\"|\"gallop\", opts)",
    "finds the gait's limit cycle (Newton on the stride return map) and its Floquet multipliers",
    "opts: settle, state, section, returns, fd_step, tolerance, max_iter, threads, dt, check_strides, multipliers, batch.\n" ..
    "c.found, c.residual, c.period, c.multipliers, c.max_multiplier, c.stable, c.valid;\n" ..
    "c:apply(animal) starts later runs on the cycle; gait.run(a, g, {state = c.run_state}).\n" ..
    "Under a Lua controller: one thread, the touchdown section, c.run_state.held its held actions; from a given state one return settles first.")
  pcall(help.register, "gait.cycle_hopper", "c = gait.cycle_hopper{ restitution =, lift =, lift_gain =, height =, gravity =, dt = }",
    "the limit cycle of a bouncing mass with a closed-form apex map h' = (e^2 - k) h + c (a check of the shooting)")
  pcall(help.options, "gait.cycle", known_opts)
  pcall(help.methods, "c", Cycle)
  pcall(help.register, "c:apply", "a = c:apply(animal [, false])",
    "makes the cycle's fixed point the animal's starting state for this gait (a[g].state); false removes it")
end

return M
