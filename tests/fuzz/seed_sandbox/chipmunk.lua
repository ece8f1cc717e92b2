-- chipmunk: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (shared/data/table1.csv), shared/data/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), shared/data/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.048 m, M = 0.115 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.06995 s, speed unit sqrt(g L0) = 0.68621 m/s, gain unit M sqrt(g L0) = 0.078914 N s,
-- frequency unit sqrt(g/L0) = 14.296 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 57.3 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
return {
  name = "chipmunk",
  description = "Chipmunk (Tamias), 0.115 kg: the smallest virtual animal; crouched trot (control-notes third experiment)",
  mass = 0.115,            -- kg, Table 1 (Chipmunk)
  leg_length = 0.048,      -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {            -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 1.4,  -- [E] control-notes third experiment (morphology.md: 1.4)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.2,  -- [E] morphology.md, control-notes third experiment
    head = 0.7,  -- [E] morphology.md, control-notes third experiment
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.9,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.6,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.4,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.1,  -- [E] ours: hip to tail base
    chest = 0.1,  -- [E] ours: shoulder to front of chest
    neck_angle = 0.3,  -- [E] ours: 17 deg, a low-carried head
    head_angle = -0.15,  -- [E] ours: head nearly level
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = {    -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
    head_neck = 0.12,  -- [E] control-notes third experiment (morphology.md proposes 14 %)
    front_trunk = 0.48,  -- [E] control-notes third experiment (morphology.md proposes 46 %)
    rear_trunk = 0.34,  -- [E] morphology.md, control-notes third experiment
    fore_leg = 0.014,  -- [E] morphology.md: 1.4 % each forelimb
    hind_leg = 0.016,  -- [E] morphology.md: 1.6 % each hindlimb
    upper_leg = 0.65,  -- [V] morphology.md: proximal 65 % (Buchner et al. 1997, horse)
    head = 0.6,  -- [E] ours: a big head on a short neck
  },
  com = {              -- front_trunk: L0 ahead of the back pin
    front_trunk = 0.78,  -- [E] control-notes third experiment: 0.78 L0 ahead of the back pin, 57 % on the forelimbs
  },
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 97 },  -- N/m, Table 1
  hind = { stiffness = 77 },  -- N/m, Table 1
  ground = { stiffness = 7051, damping = 3.19, friction = false },  -- per foot; control-notes third experiment (C1)
  dt = 0.0001,  -- s, RK4 step: control-notes third experiment: C1 needs 0.1 ms; 0.15 and 0.2 ms diverge
  trot = {  -- control-notes.md, third experiment, set C1
    speed = 1.2,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 0.9, hind_target = 1.1,  -- m/s, Table 1 targets with r x omega (third experiment)
    neck_stiffness = 1, back_stiffness = 2,  -- N m/rad, Table 1 (trot)
    gain = 0.03946,  -- N s: 0.5 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.8895, shoulder_target = 0.977,  -- rad, aerial targets relative to the trunk (C1)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.534,  -- fraction of L0 during swing (C1)
    lengthen_at = 0.979,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.929,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0.0136,  -- s: retraction start after the aerial phase begins, 0.1945 x sqrt(L0/g)
    pd = { hip = 102, shoulder = 127, back = 126, neck = 126, leg = 734 },  -- rad/s, critically damped: 7.16, 8.865, 8.789, 8.789, 51.36 x sqrt(g/L0)
    start = { speed = 1.18, vy = -0.0615, height = 0.00011 },  -- m/s, m/s, m: 1.72, -0.0896 x sqrt(g L0), 0.0023 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the chipmunk: not tried)
    speed = 1.8,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 1.59, hind_target = 2.01,  -- m/s, Table 1 x 1.059: G3 was found with L0 x omega (foot_speed = "rest")
    neck_stiffness = 1, back_stiffness = 2,  -- N m/rad, Table 1 (gallop)
    gain = 0.04498,  -- N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.504, shoulder_target = 0.505,  -- rad, aerial targets relative to the trunk (G3)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.736,  -- fraction of L0 during swing (G3)
    lengthen_at = 0.731,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.66,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 167, shoulder = 327, back = 232, neck = 232, leg = 782 },  -- rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    start = { speed = 1.8, vy = -0.0412, height = 0.00197 },  -- [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
    period = 0.0716,  -- s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.018,  -- s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.996,  -- forelegs lengthen at this fraction (1: only at retraction)
  },
}
