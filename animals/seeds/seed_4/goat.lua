-- goat: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.48 m, M = 25.2 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.2212 s, speed unit sqrt(g L0) = 2.17 m/s, gain unit M sqrt(g L0) = 54.683 N s,
-- frequency unit sqrt(g/L0) = 4.5208 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 58.1 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 18:01 UTC by gait.animal:save from ./animals/goat.lua: search trot: seed 1, 12 generations x 20, cost 0.0298, 27 s; speed 2.752 m/s, periodic true, k_leg 7.2 kN/m
-- saved 2026-12-13 18:27 UTC by gait.animal:save from ./animals/goat.lua: search trot with stability from goat.lua: seed 15, 12 x 24, w_k_leg 3, cost 0.1151; speed 2.748 m/s, k_leg 7.0 kN/m, max |multiplier| 0.674
-- saved 2026-12-13 19:05 UTC by gait.animal:save from ./animals/goat.lua: search gallop in two stages (seed 91, 30 generations x 80 on 8 strides; seed 92, 15 x 30 on 30 strides; gait validity with the H1 H2 F1 F2 order): cost 0.003538; speed 3.140 m/s
-- saved 2026-12-13 20:30 UTC by gait.animal:save from ./animals/goat.lua: trot lengthen = "aerial", pd.leg x 2: a start for a search
-- saved 2026-12-13 20:42 UTC by gait.animal:save from /tmp/goat_trot_aerial0.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 61, 20 generations x 40, w_k_leg 3, cost 0.1585, 183 s on one thread; speed 2.765 m/s, k_leg 7.14 kN/m, max |multiplier| 0.908
-- saved 2026-12-24 07:32 UTC by gait.animal:save from ./animals/goat.lua:
-- scripts/search_all.lua
-- trot: from gait.starting (set D5), seed 1, attempt 2, 501 s: passes
-- gallop: from gait.starting (set G3), seed 1, attempt 2, 155 s: passes
-- saved 2026-12-24 14:54 UTC by gait.animal:save from ./animals/goat.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from gait.starting (set D5), seed 1, attempt 1, 134 s: passes; rule: |k_leg / Farley's - 1| 0.00206 at k_leg x 0.925 (start 0.06246)
-- gallop: from gait.starting (set G3), seed 1, attempt 3, 136 s: passes; rule: max |multiplier| 0.7607 at stride_frequency x 0.99375 (start 0.7814)
-- saved 2026-12-24 18:57 UTC by gait.animal:save from ./animals/goat.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set D5), seed 4, attempt 1, 227 s: passes; rule: the start is the family's best (|k_leg / Farley's - 1| 0.003024)
--   gallop: from gait.starting (set G3), seed 4, attempt 1, 32 s: passes; rule: max |multiplier| 0.7272 at stride_frequency x 0.987187 (start 0.7493)
return {
  name = "goat",
  description = "Goat, 25.2 kg",
  mass = 25.2,  -- kg, Table 1 (Goat)
  leg_length = 0.48,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
    shoulder_hip = 0.9,  -- [E] morphology.md (goat)
    back_pin = 0.3,  -- [E] morphology.md
    neck = 0.4,  -- [E] morphology.md
    head = 0.35,  -- [E] morphology.md
    upper_leg = 0.35,  -- [E] morphology.md
    trunk_depth = 0.5,  -- [E] ours: lateral width from mass comes out about 0.9 x this depth
    neck_depth = 0.26,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    head_depth = 0.22,  -- [E] ours: lateral width from mass comes out about 0.8 x this depth
    rump = 0.12,  -- [E] ours: hip to tail base
    chest = 0.12,  -- [E] ours
    neck_angle = 0.8,  -- [E] ours: 46 deg
    head_angle = -0.6,  -- [E] ours: 34 deg nose down
    kind = { trunk = "cylinder", neck = "cylinder", head = "box", leg = "cylinder" },  -- [E] shapes for inertia
  },
  mass_fraction = { head_neck = 0.14, front_trunk = 0.46, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.45 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 4438.222246152934 },  -- stiffness was 4900; N/m, Table 1
  hind = { stiffness = 2344.9654604755356 },  -- stiffness was 2700; N/m, Table 1
  ground = { stiffness = 1.55e5, damping = 221, friction = false },  -- per foot; [D] scaled from the small horse as the chipmunk's was: k = 300 M g / L0 = 1.546e+05 N/m, c = 940 sqrt(k/5.26e5 M/134) = 221 N s/m
  dt = 0.0003,  -- s, RK4 step: [D] ground-on-lower-leg frequency 1120 rad/s; omega dt below 0.36 as for the small horse (4e-4) and chipmunk (1e-4) gives 0.00032 s
  trot = {  -- control-notes.md, second experiment, set D5 (a guess for the goat: not tried)
    speed = 2.8,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 190,  -- N m/rad, Table 1 (trot)
    back_stiffness = 15,
    fore_target = 2.3576141251787095,  -- was 2.3; m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    hind_target = 3.1204108596750606,  -- was 3.1
    gain = 27.681179783548373,  -- was 25.73; N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.6765112482173194,  -- was 0.717; rad, aerial targets relative to the trunk (D5)
    shoulder_target = 0.560715477065969,  -- was 0.589
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.7318520054155744,  -- was 0.75; fraction of L0 during swing (D5)
    lengthen_at = 0.7157623666530265,  -- was 0.695; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "swing",  -- was absent
    retract_speed = 0.48787379248317797,  -- was 0.6; aerial retraction foot speed, fraction of the stance target
    delay = 0.0011954045586398232,  -- was 0.00449; s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 79.70144536801075, shoulder = 98.50791234083688, back = 60.80456268858449, neck = 60.80456268858449, leg = 239.97989979630165 },  -- hip was 79.7; shoulder was 98.5; back was 60.8; neck was 60.8; leg was 182; rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 2.482453640413049, vy = -0.13019861750418088, height = 0.01968 },  -- speed was 2.48; vy was -0.13; height was 0.0197; m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the goat: not tried)
    speed = 3.2,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 200,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 100,
    fore_target = 2.85639931870864,  -- was 2.97; m/s, Table 1 x 1.059: G3 was found with L0 x omega (foot_speed = "rest")
    hind_target = 4.319611740048686,  -- was 3.81
    gain = 45.878958338643166,  -- was 31.17; N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.5869089339260056,  -- was 0.504; rad, aerial targets relative to the trunk (G3)
    shoulder_target = 0.9624882142369038,  -- was 0.505
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.8181754660134701,  -- was 0.736; fraction of L0 during swing (G3)
    lengthen_at = 0.5099300733314347,  -- was 0.731; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.903850525707133,  -- was 0.66; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 52.8931883610735, shoulder = 103.52598405714384, back = 73.23672234610176, neck = 73.23672234610176, leg = 442.02848815282175 },  -- hip was 52.9; shoulder was 104; back was 73.2; neck was 73.2; leg was 247; rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    period = 0.364058885385821,  -- was 0.226; s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.07390595792798131,  -- was 0.0568; s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.5915602715630957,  -- was 0.996; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 3.2, vy = 0.3559854914418623, height = 6.363282502974777e-5 },  -- vy was -0.13; height was 0.0197; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
