-- horse_small: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.75 m, M = 134 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.2765 s, speed unit sqrt(g L0) = 2.7125 m/s, gain unit M sqrt(g L0) = 363.47 N s,
-- frequency unit sqrt(g/L0) = 3.6166 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 58.9 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 17:57 UTC by gait.animal:save from ./animals/horse_small.lua: search trot: seed 1, 12 generations x 20, cost 0.005372, 38 s; speed 2.756 m/s, periodic true, k_leg 19.7 kN/m
-- saved 2026-12-13 18:03 UTC by gait.animal:save from ./animals/horse_small.lua: search gallop (two stages: seed 1, 10 x 30 on 6 strides; seed 2, 10 x 24 on 30): cost 5.024; speed 4.946 m/s, periodic true
-- saved 2026-12-13 18:11 UTC by gait.animal:save from ./animals/horse_small.lua: search trot from D5 with stability: seed 4, 12 x 24, cost 0.1326; speed 2.805 m/s, k_leg 22.9 kN/m
-- saved 2026-12-13 18:13 UTC by gait.animal:save from ./animals/horse_small.lua: search trot with stability from horse_small.lua: seed 5, 10 x 24, w_k_leg 6, cost 0.05816; speed 2.792 m/s, k_leg 18.4 kN/m, max |multiplier| 0.395
-- saved 2026-12-13 19:31 UTC by gait.animal:save from ./animals/horse_small.lua: search gallop in two stages (seed 181, 30 generations x 80 on 8 strides; seed 182, 15 x 30 on 30 strides; gait validity with the H1 H2 F1 F2 order): cost 0.002957; speed 5.111 m/s
-- saved 2026-12-13 20:24 UTC by gait.animal:save from ./animals/horse_small.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 31, 12 generations x 24, w_k_leg 3, cost 0.1018, 72 s on one thread; speed 2.833 m/s, k_leg 20.44 kN/m, max |multiplier| 0.613
-- saved 2026-12-13 20:35 UTC by gait.animal:save from ./animals/horse_small.lua: search gallop in two stages with the swing-clearance check (seed 611, 30 generations x 100 on 8 strides, wide ranges; seed 612, 15 x 30 on 30 strides with stability, w_speed 30; 104 s on one thread): cost 0.08155; speed 5.242 m/s, max |multiplier| 0.796
-- saved 2026-12-13 21:27 UTC by gait.animal:save from animals/horse_small.lua: trot: coordinate search on the run's validity with a margin (swing feet within 0.1 % of L0 of the ground) from animals/horse_small.lua: speed 2.808 m/s, max |multiplier| 0.741
-- saved 2026-12-24 06:52 UTC by gait.animal:save from ./animals/horse_small.lua:
-- scripts/search_all.lua
-- trot: from horse_small's stored trot, seed 1, attempt 1, 27 s: passes
-- saved 2026-12-24 07:20 UTC by gait.animal:save from ./animals/horse_small.lua:
-- scripts/search_all.lua
-- gallop: from gait.starting (set G3), seed 2, attempt 2, 323 s: passes
-- saved 2026-12-24 14:50 UTC by gait.animal:save from ./animals/horse_small.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from gait.starting (set D5), seed 1, attempt 1, 7 s: passes; rule: |k_leg / Farley's - 1| 0.001682 at k_leg x 0.930781 (start 0.0683)
-- gallop: from gait.starting (set G3), seed 1, attempt 2, 55 s: passes; rule: max |multiplier| 0.5862 at stride_frequency x 1.01219 (start 0.7005)
-- saved 2026-12-24 18:53 UTC by gait.animal:save from ./animals/horse_small.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set D5), seed 4, attempt 1, 36 s: passes; rule: |k_leg / Farley's - 1| 0.002596 at k_leg x 0.975 (start 0.02131)
--   gallop: from gait.starting (set G1), seed 4, attempt 1, 464 s: passes; rule: the best 3 points fail the acceptance; the start is kept
return {
  name = "horse_small",
  description = "Small horse (Table 1 'Horse 1'), 134 kg",
  mass = 134,  -- kg, Table 1 (Horse 1)
  leg_length = 0.75,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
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
  mass_fraction = { head_neck = 0.12, front_trunk = 0.48, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.46 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 11331.531580315248 },  -- stiffness was 18000; N/m, Table 1
  hind = { stiffness = 8624.237964599884 },  -- stiffness was 9100; N/m, Table 1
  ground = { stiffness = 5.26e5, damping = 940, friction = false },  -- per foot; control-notes second experiment (both horses)
  dt = 0.0004,  -- s, RK4 step: the paper's 0.4 ms
  trot = {  -- control-notes.md, second experiment, set D5
    speed = 2.7,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 1000,  -- N m/rad, Table 1 (trot)
    back_stiffness = 1700,
    fore_target = 2.5001838407703096,  -- was 2.3; m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    hind_target = 2.485858776172422,  -- was 3
    gain = 166.71136456267416,  -- was 171; N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.5845297537408978,  -- was 0.717; rad, aerial targets relative to the trunk (D5)
    shoulder_target = 0.6134018707291371,  -- was 0.5702608064786576; was 0.589
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.7262224710087061,  -- was 0.75; fraction of L0 during swing (D5)
    lengthen_at = 0.6390360175830846,  -- was 0.695; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "aerial",  -- was absent
    retract_speed = 0.39326311674153924,  -- was 0.6; aerial retraction foot speed, fraction of the stance target
    delay = 0.01965766835462703,  -- was 0.00561; s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 63.761156294408586, shoulder = 78.8063298726695, back = 48.64365015086758, neck = 48.64365015086758, leg = 175.5275101698647 },  -- hip was 63.8; shoulder was 78.8; back was 48.6; neck was 48.6; leg was 145; rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 3.1030670505163114, vy = -0.16274827188022611, height = 0.03075 },  -- speed was 3.1; vy was -0.163; height was 0.0307; m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G1
    speed = 5.2,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 1000,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 1700,
    fore_target = 4.682176112270564,  -- was 4.67; m/s, Table 1 x 1.086: G1 was found with L0 x omega (foot_speed = "rest")
    hind_target = 6.57643881946272,  -- was 6.62
    gain = 138.46233861603065,  -- was 231.2; N s: 0.636 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.5507345368227455,  -- was 0.558; rad, aerial targets relative to the trunk (G1)
    shoulder_target = 0.8267450571097286,  -- was 0.492
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.6614090315227862,  -- was 0.689; fraction of L0 during swing (G1)
    lengthen_at = 0.9579897590654185,  -- was 0.775; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.8077388564580165,  -- was 0.68; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 48.52085466863343, shoulder = 71.211632012678, back = 62.567668967286934, neck = 62.567668967286934, leg = 499.897287434689 },  -- hip was 44.1; shoulder was 74.1; back was 62.6; neck was 62.6; leg was 211; rad/s, critically damped: 12.2, 20.5, 17.3, 17.3, 58.4 x sqrt(g/L0)
    period = 0.39543258938121184,  -- was 0.268; s: clock period, 0.969 x sqrt(L0/g)
    fore_delay = 0.05263731908689176,  -- was 0.0774; s: first fore after first hind retraction, 0.28 x sqrt(L0/g)
    lengthen_at_fore = 0.767184340694992,  -- was 1.0; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 5.2, vy = -0.015096903964025743, height = 0.028092347046355423 },  -- vy was 0.5373088308818018; height was 0.0307; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
