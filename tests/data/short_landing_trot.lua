-- dog_large's trot as stored on 2026-12-20 (animals/dog_large.lua), frozen: a
-- foreleg lands 2 % short while lengthening at 1.6 sqrt(g L0), onto the
-- ground damper (tests/measures.lua, body support).  Not a gait to keep.
return {
  back_stiffness = 10,
  back_target = 0,
  delay = 0.0058621123839790431,
  foot_speed = "current",
  fore_target = 2.3793588936777175,
  gain = 17.534729009110581,
  hind_target = 3.1927614040301773,
  hip_target = 0.70369626733301849,
  lengthen = "aerial",
  lengthen_at = 0.69710243727545385,
  neck_stiffness = 150,
  neck_target = 0,
  pd = {
    back = 59.600000000000001,
    hip = 78.099999999999994,
    leg = 443.58570682645194,
    neck = 59.600000000000001,
    shoulder = 96.5,
  },
  retract_speed = 0.76575641144221374,
  shoulder_target = 0.68641514429910133,
  speed = 2.8999999999999999,
  start = {
    height = 0.020500000000000001,
    speed = 2.5299999999999998,
    vy = -0.13300000000000001,
  },
  swing_length = 0.72877189541637588,
}
