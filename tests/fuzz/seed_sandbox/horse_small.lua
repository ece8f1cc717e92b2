-- horse_small: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (shared/data/table1.csv), shared/data/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), shared/data/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.75 m, M = 134 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.2765 s, speed unit sqrt(g L0) = 2.7125 m/s, gain unit M sqrt(g L0) = 363.47 N s,
-- frequency unit sqrt(g/L0) = 3.6166 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 58.9 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
return {
  name = "horse_small",
  description = "Small horse (Table 1 'Horse 1'), 134 kg",
  mass = 134,            -- kg, Table 1 (Horse 1)
  leg_length = 0.75,      -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {            -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 0.85,  -- [E] morphology.md (horses)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.45,  -- [E] morphology.md
    head = 0.4,  -- [E] morphology.md
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.6,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.27,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.24,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.15,  -- [E] ours: hip to tail base
    chest = 0.15,  -- [E] ours
    neck_angle = 0.7,  -- [E] ours: 40 deg
    head_angle = -0.9,  -- [E] ours: 52 deg nose down
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = {    -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
    head_neck = 0.12,  -- [E] morphology.md (Buchner et al. 1997 [V]: head 4.3 + neck 5.0 %)
    front_trunk = 0.48,  -- [E] morphology.md
    rear_trunk = 0.34,  -- [E] morphology.md
    fore_leg = 0.014,  -- [E] morphology.md
    hind_leg = 0.016,  -- [E] morphology.md
    upper_leg = 0.65,  -- [V] morphology.md (Buchner et al. 1997)
    head = 0.46,  -- [D] Buchner et al. 1997 via morphology.md: 4.3 / (4.3 + 5.0)
  },
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 18000 },  -- N/m, Table 1
  hind = { stiffness = 9100 },  -- N/m, Table 1
  ground = { stiffness = 5.26e5, damping = 940, friction = false },  -- per foot; control-notes second experiment (both horses)
  dt = 0.0004,  -- s, RK4 step: the paper's 0.4 ms
  trot = {  -- control-notes.md, second experiment, set D5
    speed = 2.7,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 2.3, hind_target = 3,  -- m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    neck_stiffness = 1000, back_stiffness = 1700,  -- N m/rad, Table 1 (trot)
    gain = 171,  -- N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.717, shoulder_target = 0.589,  -- rad, aerial targets relative to the trunk (D5)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.75,  -- fraction of L0 during swing (D5)
    lengthen_at = 0.695,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.6,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0.00561,  -- s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 63.8, shoulder = 78.8, back = 48.6, neck = 48.6, leg = 145 },  -- rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 3.1, vy = -0.163, height = 0.0307 },  -- m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G1
    speed = 5.2,            -- m/s, Table 1: the speed the run is judged at
    fore_target = 4.67, hind_target = 6.62,  -- m/s, Table 1 x 1.086: G1 was found with L0 x omega (foot_speed = "rest")
    neck_stiffness = 1000, back_stiffness = 1700,  -- N m/rad, Table 1 (gallop)
    gain = 231.2,  -- N s: 0.636 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.558, shoulder_target = 0.492,  -- rad, aerial targets relative to the trunk (G1)
    back_target = 0, neck_target = 0,  -- rad
    swing_length = 0.689,  -- fraction of L0 during swing (G1)
    lengthen_at = 0.775,  -- lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.68,  -- aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 44.1, shoulder = 74.1, back = 62.6, neck = 62.6, leg = 211 },  -- rad/s, critically damped: 12.2, 20.5, 17.3, 17.3, 58.4 x sqrt(g/L0)
    start = { speed = 5.2, vy = -0.163, height = 0.0307 },  -- [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
    period = 0.268,  -- s: clock period, 0.969 x sqrt(L0/g)
    fore_delay = 0.0774,  -- s: first fore after first hind retraction, 0.28 x sqrt(L0/g)
    lengthen_at_fore = 1.0,  -- forelegs lengthen at this fraction (1: only at retraction)
  },
}
