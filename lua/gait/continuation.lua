-- gait.continue: follow a stable limit cycle as parameters change.
--
--   path = gait.continue(a, "trot" | "gallop", opts)
--
-- Scales the named parameters together (opts.params, names as in
-- gait.search: "fore_target", "pd.leg", "fore.stiffness", ...) by factors
-- 1 + k step, and after each step finds the cycle again by Newton from the
-- last one (gait.cycle with its run_state and settle = 0), so the orbit is
-- followed continuously instead of being searched for anew.  A step whose
-- cycle is not found, not valid or not stable is halved, down to min_step;
-- the walk ends there, at opts.factor, or once the cycle's speed reaches
-- opts.speed.  The animal is left with the last stable parameters and that
-- cycle applied (c:apply).
--
-- opts: params (required), factor (the last factor to try, default 1.1;
-- below 1 walks down), step (0.01), min_step (0.001), speed (stop at this
-- cycle speed, m/s), and gait.cycle's options for the first cycle.
-- Returns the path: { { factor =, speed =, max_multiplier =, period = }, ... }
-- (the first entry is the start), path.cycle (the last stable cycle) and
-- path.reason (why it stopped).
local cycle = require "gait.cycle"
local problem = require "gait.problem"

local M = {}

local known = { params = true, factor = true, step = true, min_step = true, speed = true }

function M.continue(a, g, opts)
  if type(a) ~= "table" or a.leg_length == nil then
    error("gait.continue: expected an animal (gait.animal), got " .. type(a), 2)
  end
  if g ~= "trot" and g ~= "gallop" then error('gait.continue: gait: expected "trot" or "gallop", got ' .. tostring(g), 2) end
  opts = opts or {}
  if type(opts.params) ~= "table" or #opts.params == 0 then
    error("gait.continue: params: expected a list of parameter names, got " .. tostring(opts.params), 2)
  end
  local slots, base = {}, {}
  for i, name in ipairs(opts.params) do
    local t, k = problem.slot(a, g, name)
    if type(t) ~= "table" or type(t[k]) ~= "number" then
      error(string.format("gait.continue: params[%d]: expected the name of a number of the %s, got %q", i, g, tostring(name)), 2)
    end
    slots[i], base[i] = { t, k }, t[k]
  end
  local last = opts.factor or 1.1
  local step = opts.step or 0.01
  local min_step = opts.min_step or 0.001
  if not (type(last) == "number" and last > 0) then error("gait.continue: factor: expected a positive number, got " .. tostring(last), 2) end
  if not (type(step) == "number" and step > 0) then error("gait.continue: step: expected a positive number, got " .. tostring(step), 2) end
  local copts = {}
  for k, v in pairs(opts) do if not known[k] then copts[k] = v end end
  local function set(f) for i, s in ipairs(slots) do s[1][s[2]] = base[i] * f end end

  local c = cycle.cycle(a, g, copts)
  local path = {}
  if not (c.found and c.valid and c.stable) then
    path.reason = "no stable valid cycle at the start: " .. tostring(c.reason or (c.found and string.format("max |multiplier| %.4g, valid %s", c.max_multiplier, tostring(c.valid))))
    return path
  end
  c:apply(a)
  local f, dir = 1, last >= 1 and 1 or -1
  path[1] = { factor = 1, speed = c.speed, max_multiplier = c.max_multiplier, period = c.period }
  while true do
    if opts.speed and (c.speed - opts.speed) * dir >= 0 then path.reason = "reached the speed"; break end
    if (f - last) * dir >= -1e-12 then path.reason = "reached the last factor"; break end
    local fn = f + dir * step
    if (fn - last) * dir > 0 then fn = last end
    set(fn)
    local cn = cycle.cycle(a, g, { state = c.run_state, settle = 0 })
    if cn.found and cn.valid and cn.stable then
      c, f = cn, fn
      c:apply(a)
      path[#path + 1] = { factor = f, speed = c.speed, max_multiplier = c.max_multiplier, period = c.period }
    else
      set(f)
      step = step / 2
      if step < min_step then
        path.reason = string.format("at factor %.6g the cycle is %s", fn, cn.found and
          string.format("%s (max |multiplier| %.4g)", cn.valid and "unstable" or "not a valid gait", cn.max_multiplier) or
          "lost (" .. tostring(cn.reason) .. ")")
        break
      end
    end
  end
  path.cycle = c
  return path
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  -- Its own options, and the cycle's it passes on.
  local all = {}
  for k in pairs(known) do all[k] = true end
  for k in pairs(cycle.known_opts) do all[k] = true end
  pcall(help.options, "gait.continue", all)
  pcall(help.register, "gait.continue", "path = gait.continue(animal, \"trot\"|\"gallop\", opts)",
    "follows the gait's stable limit cycle while scaling parameters together (Newton from the last cycle)",
    "opts: params = {names}, factor (1.1), step (0.01), min_step (0.001), speed (stop there).\n" ..
    "path[i] = {factor, speed, max_multiplier, period}; path.reason; the animal keeps the last stable set.")
end

return M
