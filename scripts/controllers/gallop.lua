-- The paper's gallop controller written in Lua: the same decisions as the
-- built-in one of src/quadruped/control.c at the same events.
-- a.gallop.controller = this file's path.
--
-- Legs 1..4: first hind (hind left), second hind, first fore, second fore.
-- An internal clock (time slot 1, every `period` s from `delay`) retracts
-- the first hind leg and, `fore_delay` later (slot 2), the first fore leg;
-- the second leg of each pair retracts when the first crosses the
-- perpendicular to the trunk (crossing slots 5 and 6: its hip falling
-- through 0).  Crossing slot l: leg l's lengthening point.
local H1, H2, F1, F2 = 1, 2, 3, 4
local CLOCK, FORE = 1, 2
local ARM = { [H2] = 5, [F2] = 6 }

local function is_fore(l) return l >= 3 end
local function target_speed(p, l) return is_fore(l) and p.fore_target or p.hind_target end
local function swing_target(p, l) return is_fore(l) and p.shoulder_target or p.hip_target end
local function pd_of(p, l) return is_fore(l) and p.pd.shoulder or p.pd.hip end
local function threshold(p, l) return is_fore(l) and p.lengthen_at_fore or p.lengthen_at end

-- Every joint's action and the lengthening watches from phases and flags.
local function decide(v, ph, len, out)
  local p = v.params
  out.hip, out.length, out.state = {}, {}, {}
  out.cross = out.cross or {}
  local any = false
  for l = 1, 4 do
    any = any or v.legs[l].contact
    if ph[l] == "stance" then
      out.hip[l] = { speed = { target = target_speed(p, l), gain = p.gain, radius = p.foot_speed } }
      out.length[l] = false
    elseif ph[l] == "swing" then
      out.hip[l] = { pd = { angle = swing_target(p, l), omega_n = pd_of(p, l) } }
      out.length[l] = { pd = { angle = len[l] == 1 and 0 or (p.swing_length - 1) * v.L0, omega_n = p.pd.leg } }
    else
      out.hip[l] = { speed = { target = p.retract_speed * target_speed(p, l), omega_n = pd_of(p, l),
                               radius = p.foot_speed } }
      out.length[l] = { pd = { angle = 0, omega_n = p.pd.leg } }
    end
    if ph[l] == "swing" and len[l] == 0 and threshold(p, l) < 1 then
      out.cross[l] = { joint = "hip", leg = l, above = threshold(p, l) * swing_target(p, l) }
    else
      out.cross[l] = false
    end
    out.state[l] = { lengthening = len[l] }
  end
  out.back = not any and { pd = { angle = p.back_target, omega_n = p.pd.back } } or false
  out.neck = not any and { pd = { angle = p.neck_target, omega_n = p.pd.neck } } or false
  return out
end

-- Retraction of a swinging leg; the first of a pair arms the second, which
-- goes at once if the first is already behind the perpendicular.
local function retract(v, ph, len, out, l)
  if ph[l] ~= "swing" then return end
  ph[l], len[l] = "retract", 1
  out.phase[l] = "retract"
  local second = l == H1 and H2 or l == F1 and F2 or nil
  if second then
    if v.legs[l].hip <= 0 then
      out.cross[ARM[second]] = false
      retract(v, ph, len, out, second)
    else
      out.cross[ARM[second]] = { joint = "hip", leg = l, below = 0 }
    end
  end
end

-- The clock's tick: the first hind leg, and the first fore leg now or later.
local function tick(v, ph, len, out, scheduled)
  local p = v.params
  out.at[CLOCK] = scheduled + p.period
  if p.fore_delay > 0 then out.at[FORE] = v.t + p.fore_delay end
  retract(v, ph, len, out, H1)
  if p.fore_delay <= 0 then retract(v, ph, len, out, F1) end
end

local function current(v)
  local ph, len = {}, {}
  for l = 1, 4 do ph[l], len[l] = v.legs[l].phase, v.legs[l].state.lengthening end
  return ph, len
end

return {
  name = "gallop_lua",
  doc = "the paper's gallop, in Lua",
  state = { "lengthening" },
  init = function(v)
    local p = v.params
    local ph, len = {}, {}
    for l = 1, 4 do ph[l], len[l] = "swing", 1 end
    local out = { phase = {}, cross = {}, at = {} }
    -- A clock due at once fires here, as a time cannot be crossed at t = 0.
    if p.delay > 0 then out.at[CLOCK] = v.t + p.delay else tick(v, ph, len, out, p.delay) end
    return decide(v, ph, len, out)
  end,
  event = function(v, ev)
    local ph, len = current(v)
    local out = { phase = {}, cross = {}, at = {} }
    if ev.kind == "timer" and ev.slot == CLOCK then
      tick(v, ph, len, out, ev.at)
    elseif ev.kind == "timer" and ev.slot == FORE then
      retract(v, ph, len, out, F1)
    elseif ev.kind == "cross" and ev.slot == ARM[H2] then
      retract(v, ph, len, out, H2)
    elseif ev.kind == "cross" and ev.slot == ARM[F2] then
      retract(v, ph, len, out, F2)
    elseif ev.kind == "cross" then
      len[ev.slot] = 1
    elseif ev.kind == "touchdown" then
      if ph[ev.leg] == "retract" then ph[ev.leg] = "stance"; out.phase[ev.leg] = "stance" end
    elseif ev.kind == "liftoff" then
      local l = ev.leg
      -- A foot leaving the ground ahead of the perpendicular bounced.
      if ph[l] == "stance" and v.legs[l].hip <= 0 then
        ph[l], len[l] = "swing", 0
        out.phase[l] = "swing"
      end
    end
    return decide(v, ph, len, out)
  end,
}
