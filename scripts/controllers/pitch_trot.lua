-- The paper's trot with pitch feedback in the aerial PD: a hypothesis the
-- paper's controller, which senses no pitch, leaves open (doc/controllers.md).
--
-- A swinging leg's hip (or shoulder) target is the paper's, relative to the
-- trunk, less k_pitch times the trunk's pitch: k_pitch = 1 holds the leg's
-- angle in the world whatever the trunk does, 0 is the paper's controller.
-- The pitch is sensed every pitch_dt s (a scheduled time in slot 3) and at
-- every event, and the target held in between.
local dir = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local base = dofile(dir .. "trot.lua")

local SENSE = 3   -- the time slot of the pitch sampling (the trot uses 1 and 2)

local function adjust(v, out)
  local k = v.params.k_pitch
  for l = 1, 4 do
    local h = out.hip[l]
    if h and h.pd then h.pd.angle = h.pd.angle - k * v.pitch end
  end
  out.at = out.at or {}
  if out.at[SENSE] == nil then out.at[SENSE] = v.t + v.params.pitch_dt end
  return out
end

return {
  name = "pitch_trot",
  doc = "the paper's trot, its aerial hip targets corrected by the trunk's pitch",
  state = base.state,
  params = {
    k_pitch = { unit = "rad/rad", domain = "nonneg", dimension = "none", default = 0.5, range = { "shift", -0.5, 0.5 } },
    pitch_dt = { unit = "s", domain = "positive", dimension = "time", default = 0.01 },
  },
  init = function(v) return adjust(v, base.init(v)) end,
  event = function(v, ev)
    -- The sampling time is no event of the trot's: its slot 3 retracts no pair.
    local out = base.event(v, ev)
    if ev.kind == "timer" and ev.slot == SENSE then out.at = out.at or {}; out.at[SENSE] = v.t + v.params.pitch_dt end
    return adjust(v, out)
  end,
}
