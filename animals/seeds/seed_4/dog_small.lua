-- dog_small: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.2 m, M = 5.09 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.14278 s, speed unit sqrt(g L0) = 1.4007 m/s, gain unit M sqrt(g L0) = 7.1296 N s,
-- frequency unit sqrt(g/L0) = 7.0036 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 57.6 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 18:03 UTC by gait.animal:save from ./animals/dog_small.lua: search trot: seed 1, 12 generations x 20, cost 0.2395, 52 s; speed 1.722 m/s, periodic true, k_leg 3.0 kN/m
-- saved 2026-12-13 18:06 UTC by gait.animal:save from ./animals/dog_small.lua: search trot: seed 2, 12 generations x 20, cost 0.06057, 65 s; speed 1.758 m/s, periodic true, k_leg 2.3 kN/m
-- saved 2026-12-13 18:19 UTC by gait.animal:save from ./animals/dog_small.lua: search trot with stability from dog_small.lua: seed 10, 10 x 24, w_k_leg 1, cost 0.09852; speed 1.761 m/s, k_leg 2.3 kN/m, max |multiplier| 0.401
-- saved 2026-12-13 18:25 UTC by gait.animal:save from ./animals/dog_small.lua: search trot with stability from dog_small.lua: seed 13, 12 x 24, w_k_leg 1, cost 0.05972; speed 1.931 m/s, k_leg 1.9 kN/m, max |multiplier| 0.472
-- saved 2026-12-13 19:27 UTC by gait.animal:save from ./animals/dog_small.lua: search gallop in two stages (seed 171, 30 generations x 80 on 8 strides; seed 172, 15 x 30 on 30 strides; gait validity with the H1 H2 F1 F2 order): cost 0.02298; speed 2.666 m/s
-- saved 2026-12-13 20:30 UTC by gait.animal:save from ./animals/dog_small.lua: trot lengthen = "aerial" (swing legs stay short through the other pair's stance) and pd.leg x 2 (the stored set let the swing feet sink 4.4 % of L0 through the ground): speed 1.935 m/s, k_leg 1.92 kN/m, max |multiplier| 0.879
-- saved 2026-12-13 21:08 UTC by gait.animal:save from ./animals/dog_small.lua: gallop two-stage search with the clearance check (seed 911, 30 x 80 on 18 strides, wide ranges; seed 912, 15 x 30 on 30 strides with stability): cost 4.502
-- saved 2026-12-13 21:09 UTC by gait.animal:save from /tmp/dog_small_gs6raw_911.lua: gallop from /tmp/dog_small_gs6raw_911.lua by a pattern search on its limit cycle (max |multiplier| + 5 x speed shortfall below 2.7 m/s): cycle speed 2.8253 m/s, max |multiplier| 0.7745
-- saved 2026-12-24 07:02 UTC by gait.animal:save from ./animals/dog_small.lua:
-- scripts/search_all.lua
-- gallop: from dog_small's stored gallop, seed 1, attempt 1, 36 s: passes
-- saved 2026-12-24 10:04 UTC by gait.animal:save from ./animals/dog_small.lua:
-- scripts/search_all.lua
-- trot: from dog_small's stored trot, seed 1, attempt 1, 201 s: passes
-- gallop: from dog_small's stored gallop, seed 1, attempt 1, 13 s: passes
-- saved 2026-12-24 15:00 UTC by gait.animal:save from ./animals/dog_small.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from gait.starting (set C1), seed 1, attempt 2, 32 s: passes; rule: |k_leg / Farley's - 1| 0.0007353 at k_leg x 1.01859 (start 0.01831)
-- gallop: from gait.starting (set G3), seed 1, attempt 2, 56 s: passes; rule: the best 3 points fail the acceptance; the start is kept
-- saved 2026-12-24 20:45 UTC by gait.animal:save from ./animals/dog_small.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set D5), seed 4, attempt 3, 53 s: passes; rule: |k_leg / Farley's - 1| 0.005309 at k_leg x 0.975 (start 0.02285)
--   gallop: from gait.starting (set G1), seed 4, attempt 1, 41 s: passes; rule: max |multiplier| 0.7846 at stride_frequency x 0.999375 (start 0.7903)
return {
  name = "dog_small",
  description = "Small dog (Table 1 'Dog 1'), 5.09 kg",
  mass = 5.09,  -- kg, Table 1 (Dog 1)
  leg_length = 0.2,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 1.0,  -- [E] morphology.md (dogs)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.4,  -- [E] morphology.md
    head = 0.45,  -- [E] morphology.md
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.8,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.4,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.35,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.12,  -- [E] ours: hip to tail base
    chest = 0.15,  -- [E] ours
    neck_angle = 0.6,  -- [E] ours: 34 deg
    head_angle = -0.3,  -- [E] ours: 17 deg nose down
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = { head_neck = 0.13, front_trunk = 0.47, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.5 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 1252.4246903063101 },  -- stiffness was 1900; N/m, Table 1
  hind = { stiffness = 946.2273890771384 },  -- stiffness was 1200; N/m, Table 1
  ground = { stiffness = 7.49e4, damping = 69.1, friction = false },  -- per foot; [D] scaled from the small horse as the chipmunk's was: k = 300 M g / L0 = 7.492e+04 N/m, c = 940 sqrt(k/5.26e5 M/134) = 69.14 N s/m
  dt = 0.0002,  -- s, RK4 step: [D] ground-on-lower-leg frequency 1733 rad/s; omega dt below 0.36 as for the small horse (4e-4) and chipmunk (1e-4) gives 0.00021 s
  trot = {  -- control-notes.md, second experiment, set D5 (a guess for the dog_small: not tried)
    speed = 1.9,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 30,  -- N m/rad, Table 1 (trot)
    back_stiffness = 13,
    fore_target = 1.8095447775501003,  -- was 1.5; m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    hind_target = 1.6009826939470249,  -- was 1.8
    gain = 5.87518514634269,  -- was 3.354; N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.6919002539039135,  -- was 0.717; rad, aerial targets relative to the trunk (D5)
    shoulder_target = 0.7073977717731085,  -- was 0.5210699805158465; was 0.589
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.5525013916541857,  -- was 0.75; fraction of L0 during swing (D5)
    lengthen_at = 0.8843621092408567,  -- was 0.695; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "aerial",  -- was absent
    retract_speed = 0.53249031109357,  -- was 0.6; aerial retraction foot speed, fraction of the stance target
    delay = 0.001893582686033783,  -- was 0.0029; s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 123.47294823158633, shoulder = 152.6078015862885, back = 94.19802346652503, neck = 94.19802346652503, leg = 813.4847409890747 },  -- hip was 123; shoulder was 153; back was 94.2; neck was 94.2; leg was 281; rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 1.602416934508619, vy = -0.08404284621548702, height = 0.0082 },  -- speed was 1.6; vy was -0.084; height was 0.0082; m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the dog_small: not tried)
    speed = 2.8,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 5,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 25,
    fore_target = 2.9038927366345932,  -- was 2.65; m/s, Table 1 x 1.059: G3 was found with L0 x omega (foot_speed = "rest")
    hind_target = 3.374780508439927,  -- was 3.28
    gain = 8.119773433187714,  -- was 4.064; N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.6822769082846339,  -- was 0.504; rad, aerial targets relative to the trunk (G3)
    shoulder_target = 0.9406930408119052,  -- was 0.505
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.6877413994187477,  -- was 0.736; fraction of L0 during swing (G3)
    lengthen_at = 0.9015066982217494,  -- was 0.731; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.9075656442637398,  -- was 0.66; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 85.44356031907846, shoulder = 143.57319561812366, back = 121.16176996066045, neck = 121.16176996066045, leg = 1581.0905728783669 },  -- hip was 81.9; shoulder was 160; back was 113; neck was 113; leg was 383; rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    period = 0.2495794841756001,  -- was 0.146; s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.04232347747924046,  -- was 0.0367; s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.6287707758074265,  -- was 0.996; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 2.8, vy = -0.16168110829682888, height = 0.0018237582632825078 },  -- vy was -0.084; height was 0.0082; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
