-- horse_large: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 1.53 m, M = 676 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.39492 s, speed unit sqrt(g L0) = 3.8742 m/s, gain unit M sqrt(g L0) = 2618.9 N s,
-- frequency unit sqrt(g/L0) = 2.5321 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 58.9 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 18:02 UTC by gait.animal:save from ./animals/horse_large.lua: search trot: seed 1, 12 generations x 20, cost 0.006644, 67 s; speed 3.999 m/s, periodic true, k_leg 57.0 kN/m
-- saved 2026-12-13 18:15 UTC by gait.animal:save from ./animals/horse_large.lua: search trot with stability from horse_large_d5.lua: seed 6, 12 x 24, w_k_leg 1, cost 0.1109; speed 4.046 m/s, k_leg 47.0 kN/m, max |multiplier| 0.695
-- saved 2026-12-13 18:18 UTC by gait.animal:save from ./animals/horse_large.lua: search trot with stability from horse_large.lua: seed 8, 10 x 24, w_k_leg 6, cost 0.2304; speed 4.060 m/s, k_leg 47.6 kN/m, max |multiplier| 0.713
-- saved 2026-12-13 18:24 UTC by gait.animal:save from ./animals/horse_large.lua: search trot with stability from horse_large.lua: seed 12, 12 x 24, w_k_leg 25, cost 0.5312; speed 4.087 m/s, k_leg 49.0 kN/m, max |multiplier| 0.840
-- saved 2026-12-13 18:51 UTC by gait.animal:save from ./animals/horse_large.lua: search gallop in two stages (seed 61, 30 generations x 80 on 8 strides; seed 62, 15 x 30 on 30 strides; gait validity with the H1 H2 F1 F2 order): cost 0.02261; speed 5.524 m/s
-- saved 2026-12-13 20:21 UTC by gait.animal:save from ./animals/horse_large.lua: trot lengthen_at 1 (legs lengthen at retraction): the stored 0.686 let the forelegs sink 4.3 % of L0 through the ground before they could land; now valid with the clearance check: speed 4.084 m/s, k_leg 49.3 kN/m, max |multiplier| 0.659
-- saved 2026-12-13 20:27 UTC by gait.animal:save from ./animals/horse_large.lua: gallop lengthen_at 1 and lengthen_at_fore 1: legs lengthen at retraction (the stored 0.73/0.996 let the second hind leg sink 2 % of L0 through the ground)
-- saved 2026-12-13 20:27 UTC by gait.animal:save from /tmp/hl_g1.lua: gallop continued from /tmp/hl_g1.lua: stance targets x 1.0300 (cycle speed 5.6299 m/s, max |multiplier| 0.8827)
-- saved 2026-12-13 21:33 UTC by gait.animal:save from ./animals/horse_large.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 81, 20 generations x 40, w_k_leg 3, cost 0.09863, 332 s on one thread; speed 4.071 m/s, k_leg 49.61 kN/m, max |multiplier| 0.371
-- saved 2026-12-24 07:01 UTC by gait.animal:save from ./animals/horse_large.lua:
-- scripts/search_all.lua
-- trot: from gait.starting (set D5), seed 1, attempt 1, 26 s: passes
-- saved 2026-12-24 07:08 UTC by gait.animal:save from ./animals/horse_large.lua:
-- scripts/search_all.lua
-- gallop: from gait.starting (set G3), seed 1, attempt 2, 260 s: passes
-- saved 2026-12-24 14:49 UTC by gait.animal:save from ./animals/horse_large.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from gait.starting (set D5), seed 1, attempt 1, 16 s: passes; rule: |k_leg / Farley's - 1| 0.002596 at k_leg x 1.01859 (start 0.01268)
-- gallop: from gait.starting (set G3), seed 1, attempt 1, 327 s: passes; rule: max |multiplier| 0.793 at stride_frequency x 0.9875 (start 0.8271)
-- saved 2026-12-24 18:44 UTC by gait.animal:save from ./animals/horse_large.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set D5), seed 4, attempt 3, 164 s: passes; rule: the best 3 points fail the acceptance; the start is kept
--   gallop: from gait.starting (set G3), seed 4, attempt 3, 472 s: passes; rule: the best 1 points fail the acceptance; the start is kept
return {
  name = "horse_large",
  description = "Large horse (Table 1 'Horse 2', leg length measured for the paper), 676 kg",
  mass = 676,  -- kg, Table 1 (Horse 2)
  leg_length = 1.53,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 0.85,  -- [E] morphology.md (horses)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.45,  -- [E] morphology.md
    head = 0.4,  -- [E] morphology.md
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.46,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.21,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.18,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.15,  -- [E] ours: hip to tail base
    chest = 0.15,  -- [E] ours
    neck_angle = 0.7,  -- [E] ours: 40 deg
    head_angle = -0.9,  -- [E] ours: 52 deg nose down
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = { head_neck = 0.12, front_trunk = 0.48, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.46 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 36767.21615638034 },  -- stiffness was 37000; N/m, Table 1
  hind = { stiffness = 21999.565878673944 },  -- stiffness was 22000; N/m, Table 1
  ground = { stiffness = 5.26e5, damping = 940, friction = false },  -- per foot; control-notes second experiment (both horses)
  dt = 0.0004,  -- s, RK4 step: the paper's 0.4 ms
  trot = {  -- control-notes.md, second experiment, set D5
    speed = 3.9,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 11000,  -- N m/rad, Table 1 (trot)
    back_stiffness = 8000,
    fore_target = 3.201107524935561,  -- was 3.2; m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    hind_target = 4.369962745058571,  -- was 4.6
    gain = 1232.2151462912982,  -- was 1232; N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.7044841748912904,  -- was 0.717; rad, aerial targets relative to the trunk (D5)
    shoulder_target = 0.5829019321501957,  -- was 0.48704604470939883; was 0.589
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.786982991395419,  -- was 0.75; fraction of L0 during swing (D5)
    lengthen_at = 0.6045704556851339,  -- was 0.695; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "swing",  -- was absent
    retract_speed = 0.5776662651018198,  -- was 0.6; aerial retraction foot speed, fraction of the stance target
    delay = 0.010343272396662589,  -- was 0.00802; s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 44.641738646828756, shoulder = 55.17546710802034, back = 34.057367260342986, neck = 34.057367260342986, leg = 103.56157761405703 },  -- hip was 44.6; shoulder was 55.2; back was 34.1; neck was 34.1; leg was 102; rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 4.4320662500463595, vy = -0.23245102710033355, height = 0.06273000000000001 },  -- speed was 4.43; vy was -0.232; height was 0.0627; m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3
    speed = 5.8,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 9000,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 17000,
    fore_target = 5.933066208241066,  -- was 5.08; m/s, 1.09 x Table 1 (4.8): Table 1 x 1.059 (G3, found with L0 x omega, foot_speed = "rest"), then x 1.03 by continuation
    hind_target = 6.330483801435252,  -- was 7.1; 1.09 x Table 1 (6.7)
    gain = 1913.0379367619416,  -- was 1493; N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.552732560661434,  -- was 0.504; rad, aerial targets relative to the trunk (G3)
    shoulder_target = 0.8786633570937764,  -- was 0.505
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.8109168690223385,  -- was 0.736; fraction of L0 during swing (G3)
    lengthen_at = 0.8386943819007443,  -- was 0.731; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.5915407740866216,  -- was 0.66; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 27.8147079799356, shoulder = 60.80328284290854, back = 41.02076948829415, neck = 41.02076948829415, leg = 1034.1191948301966 },  -- hip was 29.6; shoulder was 58; back was 41; neck was 41; leg was 139; rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    period = 0.6176299592150621,  -- was 0.404; s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.10110772120234013,  -- was 0.101; s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.6771367812611402,  -- was 0.996; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 5.8, vy = 0.4294795767343188, height = 0.036063724026009845 },  -- vy was -0.232; height was 0.0627; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
