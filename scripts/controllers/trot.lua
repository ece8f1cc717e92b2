-- The paper's trot controller (Herr, Huang & McMahon 2002) written in Lua:
-- the same decisions as the built-in one of src/quadruped/control.c, made
-- at the same events, so that a run under it is the built-in run (to
-- rounding: tests/controllers.lua).  a.trot.controller = this file's path.
--
-- Legs 1..4: hind left, hind right, fore left, fore right; diagonal pairs
-- 1 (legs 1, 4) and 2 (legs 2, 3).  Timer slot p: pair p's retraction;
-- crossing slot l: leg l's lengthening point.
local function pair_of(l) return (l == 1 or l == 4) and 1 or 2 end
local function is_fore(l) return l >= 3 end

local function target_speed(p, l) return is_fore(l) and p.fore_target or p.hind_target end
local function swing_target(p, l) return is_fore(l) and p.shoulder_target or p.hip_target end
local function pd_of(p, l) return is_fore(l) and p.pd.shoulder or p.pd.hip end

-- The decisions after an event: every joint's action from the legs'
-- phases and lengthening flags, every lengthening watch, the state.
local function decide(v, ph, len, aired, shared, out)
  local p = v.params
  out = out or {}
  out.hip, out.length, out.cross, out.state = {}, {}, {}, {}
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
    -- The lengthening point is watched while the leg may lengthen: with
    -- lengthen = "aerial", once the aerial phase after its lift-off began
    -- and its pair retracts next.
    local may = true
    if p.lengthen == "aerial" then
      may = pair_of(l) == shared.next_pair and aired[l] == 1
    end
    if ph[l] == "swing" and len[l] == 0 and p.lengthen_at < 1 and may then
      out.cross[l] = { joint = "hip", leg = l, above = p.lengthen_at * swing_target(p, l) }
    else
      out.cross[l] = false
    end
    out.state[l] = { lengthening = len[l], next_pair = shared.next_pair, aired = aired[l] }
  end
  -- Back and neck: passive springs on the ground, positioned in the air.
  out.back = not any and { pd = { angle = p.back_target, omega_n = p.pd.back } } or false
  out.neck = not any and { pd = { angle = p.neck_target, omega_n = p.pd.neck } } or false
  return out
end

local function current(v)
  local ph, len, aired = {}, {}, {}
  for l = 1, 4 do
    ph[l] = v.legs[l].phase
    len[l] = v.legs[l].state.lengthening
    aired[l] = v.legs[l].state.aired
  end
  return ph, len, aired, { next_pair = v.legs[1].state.next_pair }
end

-- A clock that fires while the leg still stands is missed, as in the C one.
local function retract(ph, len, phase, l)
  if ph[l] ~= "swing" then return end
  ph[l], len[l] = "retract", 1
  phase[l] = "retract"
end

local function retract_pair(ph, len, phase, pair)
  for l = 1, 4 do
    if pair_of(l) == pair then retract(ph, len, phase, l) end
  end
end

return {
  name = "trot_lua",
  doc = "the paper's trot, in Lua",
  -- Per leg: lengthening triggered; the pair to retract next (the same in
  -- every leg); 1 once an aerial phase began after the leg's lift-off.
  -- No times: a cycle's section state shifts scheduled times, not these.
  state = { "lengthening", "next_pair", "aired" },
  init = function(v)
    local p = v.params
    local ph, len, aired = {}, {}, {}
    local phase = {}
    for l = 1, 4 do
      ph[l] = "swing"
      len[l] = pair_of(l) == 1 and 1 or 0
      aired[l] = 0   -- the run starts in the air at t = 0, no lift-off before it
    end
    local shared = { next_pair = 1 }
    local out = {}
    if p.delay > 0 then out.at = { [1] = v.t + p.delay } else retract_pair(ph, len, phase, 1) end
    decide(v, ph, len, aired, shared, out)
    out.phase = phase
    return out
  end,
  event = function(v, ev)
    local p = v.params
    local ph, len, aired, shared = current(v)
    local phase, out = {}, {}
    if ev.kind == "cross" then
      len[ev.slot] = 1
    elseif ev.kind == "timer" then
      retract_pair(ph, len, phase, ev.slot)
    elseif ev.kind == "touchdown" then
      local l = ev.leg
      if ph[l] == "retract" then ph[l] = "stance"; phase[l] = "stance" end
    elseif ev.kind == "liftoff" then
      local l = ev.leg
      -- A foot that leaves the ground ahead of the perpendicular bounced:
      -- the stance goes on.
      if ph[l] == "stance" and v.legs[l].hip <= 0 then
        ph[l], len[l], aired[l] = "swing", 0, 0
        phase[l] = "swing"
        local any = false
        for f = 1, 4 do any = any or v.legs[f].contact end
        if not any then
          -- The aerial phase begins: the other pair retracts after the delay.
          local q = 3 - pair_of(l)
          shared.next_pair = q
          -- The built-in one compares this aerial phase's start with each
          -- leg's last lift-off; the leg lifting now lifted at this instant.
          for k = 1, 4 do
            if k ~= l and v.t > v.legs[k].liftoff_time then aired[k] = 1 end
          end
          if p.lengthen == "aerial" then
            for k = 1, 4 do
              if ph[k] == "swing" and len[k] == 0 and p.lengthen_at < 1 and pair_of(k) == q and
                 v.legs[k].hip - p.lengthen_at * swing_target(p, k) >= 0 then
                len[k] = 1
              end
            end
          end
          if p.delay > 0 then out.at = { [q] = v.t + p.delay } else retract_pair(ph, len, phase, q) end
        end
      end
    end
    decide(v, ph, len, aired, shared, out)
    out.phase = phase
    return out
  end,
}
