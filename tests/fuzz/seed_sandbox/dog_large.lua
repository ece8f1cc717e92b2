-- dog_large: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (shared/data/table1.csv), shared/data/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), shared/data/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.5 m, M = 23.9 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.22576 s, speed unit sqrt(g L0) = 2.2147 m/s, gain unit M sqrt(g L0) = 52.932 N s,
-- frequency unit sqrt(g/L0) = 4.4294 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 57.6 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
return {
  name = "dog_large",
  description = "Large dog (Table 1 'Dog 2'), 23.9 kg",
  mass = 23.9,            -- kg, Table 1 (Dog 2)
  leg_length = 0.5,      -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {            -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 1.0,  -- [E] morphology.md (dogs)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.4,  -- [E] morphology.md
    head = 0.45,  -- [E] morphology.md
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.45,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.22,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.2,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.12,  -- [E] ours: hip to tail base
    chest = 0.15,  -- [E] ours
    neck_angle = 0.6,  -- [E] ours: 34 deg
    head_angle = -0.3,  -- [E] ours: 17 deg nose down
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = {    -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
    head_neck = 0.13,  -- [E] morphology.md
    front_trunk = 0.47,  -- [E] morphology.md
    rear_trunk = 0.34,  -- [E] morphology.md
    fore_leg = 0.014,  -- [E] morphology.md
    hind_leg = 0.016,  -- [E] morphology.md
    upper_leg = 0.65,  -- [V] morphology.md (Buchner et al. 1997)
    head = 0.5,  -- [E] ours
  },
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 2900 },  -- N/m, Table 1
  hind = { stiffness = 1900 },  -- N/m, Table 1
  ground = { stiffness = 1.41e5, damping = 205, friction = false },  -- per foot; [D] scaled from the small horse as the chipmunk's was: k = 300 M g / L0 = 1.407e+05 N/m, c = 940 sqrt(k/5.26e5 M/134) = 205.3 N s/m
  dt = 0.0003,  -- s, RK4 step: [D] ground-on-lower-leg frequency 1097 rad/s; omega dt below 0.36 as for the small horse (4e-4) and chipmunk (1e-4) gives 0.00033 s
  trot = {  -- control-notes.md, second experiment, set D5 (a guess for the dog_large: not tried)
    speed = 2.9,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 2.4, hind_target = 3.2,  -- m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    neck_stiffness = 150, back_stiffness = 10,  -- N m/rad, Table 1 (trot)
    gain = 24.9,  -- N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.717, shoulder_target = 0.589,  -- rad, aerial targets relative to the trunk (D5)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.75,  -- fraction of L0 during swing (D5)
    lengthen_at = 0.695,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.6,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0.00458,  -- s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 78.1, shoulder = 96.5, back = 59.6, neck = 59.6, leg = 178 },  -- rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 2.53, vy = -0.133, height = 0.0205 },  -- m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the dog_large: not tried)
    speed = 4.0,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 3.71, hind_target = 4.77,  -- m/s, Table 1 x 1.059: G3 was found with L0 x omega (foot_speed = "rest")
    neck_stiffness = 200, back_stiffness = 100,  -- N m/rad, Table 1 (gallop)
    gain = 30.17,  -- N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.504, shoulder_target = 0.505,  -- rad, aerial targets relative to the trunk (G3)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.736,  -- fraction of L0 during swing (G3)
    lengthen_at = 0.731,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.66,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 51.8, shoulder = 101, back = 71.8, neck = 71.8, leg = 242 },  -- rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    start = { speed = 4.0, vy = -0.133, height = 0.0205 },  -- [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
    period = 0.231,  -- s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.058,  -- s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.996,  -- forelegs lengthen at this fraction (1: only at retraction)
  },
}
