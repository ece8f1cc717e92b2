-- chipmunk: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.048 m, M = 0.115 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.06995 s, speed unit sqrt(g L0) = 0.68621 m/s, gain unit M sqrt(g L0) = 0.078914 N s,
-- frequency unit sqrt(g/L0) = 14.296 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 57.3 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 17:59 UTC by gait.animal:save from ./animals/chipmunk.lua: search trot: seed 1, 12 generations x 20, cost 0.01215, 50 s; speed 1.158 m/s, periodic true, k_leg 0.2 kN/m
-- saved 2026-12-13 19:57 UTC by gait.animal:save from ./animals/chipmunk.lua: gallop controller moved from dog_small by the animals' units
-- saved 2026-12-13 20:06 UTC by gait.animal:save from /tmp/chipmunk_from_dog_small.lua: search gallop in two stages (seed 401, 40 generations x 120 on 8 strides, hip and shoulder targets +-0.3 rad, period 0.6-1.6 x; seed 402, 15 x 30 on 30 strides; stance targets free in [0.8, 1.3] x the present): cost 1.385e-10; speed 1.800 m/s
-- saved 2026-12-13 20:22 UTC by gait.animal:save from ./animals/chipmunk.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 31, 12 generations x 24, w_k_leg 3, cost 0.05455, 59 s on one thread; speed 1.153 m/s, k_leg 0.16 kN/m, max |multiplier| 0.377
-- saved 2026-12-13 21:06 UTC by gait.animal:save from ./animals/chipmunk.lua: gallop two-stage search with the clearance check (seed 911, 30 x 80 on 18 strides, wide ranges; seed 912, 15 x 30 on 30 strides with stability): cost 4.117
-- saved 2026-12-13 21:07 UTC by gait.animal:save from /tmp/chipmunk_gs6raw_911.lua: gallop: coordinate search on the run's validity (clearance, periodicity) from /tmp/chipmunk_gs6raw_911.lua: speed 1.720 m/s, max |multiplier| 0.912
-- saved 2026-12-13 21:25 UTC by gait.animal:save from animals/chipmunk.lua: gallop: coordinate search on the run's validity with a margin (swing feet within 0.1 % of L0 of the ground) from animals/chipmunk.lua: speed 1.728 m/s, max |multiplier| 0.811
-- saved 2026-12-24 06:53 UTC by gait.animal:save from ./animals/chipmunk.lua:
-- scripts/search_all.lua
-- trot: from chipmunk's stored trot, seed 1, attempt 1, 79 s: passes
-- saved 2026-12-24 14:31 UTC by gait.animal:save from ./animals/chipmunk.lua:
-- scripts/search_all.lua (seed 1, only chipmunk:gallop; code class x86-64-v3)
-- gallop: from gait.starting (set G1), seed 1, attempt 3, 588 s: passes; rule: max |multiplier| 0.803 at stride_frequency x 1.00625 (start 0.8175)
-- saved 2026-12-24 15:03 UTC by gait.animal:save from ./animals/chipmunk.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from gait.starting (set C1), seed 1, attempt 3, 52 s: passes; rule: |k_leg / Farley's - 1| 0.008857 at k_leg x 0.981094 (start 0.03094)
-- gallop: from gait.starting (set G1), seed 1, attempt 3, 151 s: passes; rule: max |multiplier| 0.7741 at stride_frequency x 1.025 (start 0.8242)
-- saved 2026-12-24 20:49 UTC by gait.animal:save from ./animals/chipmunk.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set C1), seed 4, attempt 3, 80 s: passes; rule: |k_leg / Farley's - 1| 0.001585 at k_leg x 1.05 (start 0.04463)
--   gallop: from gait.starting (set G3), seed 4, attempt 2, 145 s: passes; rule: the best 3 points fail the acceptance; the start is kept
return {
  name = "chipmunk",
  description = "Chipmunk (Tamias), 0.115 kg: the smallest virtual animal; crouched trot (control-notes third experiment)",
  mass = 0.115,  -- kg, Table 1 (Chipmunk)
  leg_length = 0.048,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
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
  mass_fraction = { head_neck = 0.12, front_trunk = 0.48, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.6 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  com = { front_trunk = 0.78 },  -- front_trunk: L0 ahead of the back pin
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 88.56249870289713 },  -- stiffness was 97; N/m, Table 1
  hind = { stiffness = 83.15268131908608 },  -- stiffness was 77; N/m, Table 1
  ground = { stiffness = 7051, damping = 3.19, friction = false },  -- per foot; control-notes third experiment (C1)
  dt = 0.0001,  -- s, RK4 step: control-notes third experiment: C1 needs 0.1 ms; 0.15 and 0.2 ms diverge
  trot = {  -- control-notes.md, third experiment, set C1
    speed = 1.2,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 1,  -- N m/rad, Table 1 (trot)
    back_stiffness = 2,
    fore_target = 0.8252070524499548,  -- was 0.9; m/s, Table 1 targets with r x omega (third experiment)
    hind_target = 1.2302947578201648,  -- was 1.1
    gain = 0.029822258712447734,  -- was 0.03946; N s: 0.5 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.7939907518861299,  -- was 0.8895; rad, aerial targets relative to the trunk (C1)
    shoulder_target = 0.9098512042961765,  -- was 0.977
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.6136840118379482,  -- was 0.534; fraction of L0 during swing (C1)
    lengthen_at = 0.9676488499325564,  -- was 0.979; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "swing",  -- was absent
    retract_speed = 0.7471346089113339,  -- was 0.929; aerial retraction foot speed, fraction of the stance target
    delay = 0.010212579395467004,  -- was 0.0136; s: retraction start after the aerial phase begins, 0.1945 x sqrt(L0/g)
    pd = { hip = 102.35920574134991, shoulder = 126.73384900797025, back = 125.64735464535256, neck = 125.64735464535256, leg = 917.2188877960612 },  -- hip was 102; shoulder was 127; back was 126; neck was 126; leg was 734.0; rad/s, critically damped: 7.16, 8.865, 8.789, 8.789, 51.36 x sqrt(g/L0)
    start = { speed = 1.180275981285733, vy = -0.06148414414139632, height = 0.0001104 },  -- speed was 1.18; vy was -0.0615; height was 0.00011; m/s, m/s, m: 1.72, -0.0896 x sqrt(g L0), 0.0023 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the chipmunk: not tried)
    speed = 1.8,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 1,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 2,
    fore_target = 2.2041209933456183,  -- was 1.59; m/s, from the search: 1.53 x Table 1 (1.5); L0 x omega (foot_speed = "rest")
    hind_target = 1.8840177137624567,  -- was 2.01; 0.99 x Table 1 (1.9)
    gain = 0.09242286216429037,  -- was 0.04498; N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.73955896397617,  -- was 0.504; rad, aerial targets relative to the trunk (G3)
    shoulder_target = 0.9403029501738989,  -- was 0.505
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.5969385590527586,  -- was 0.736; fraction of L0 during swing (G3)
    lengthen_at = 0.9029223343265337,  -- was 0.731; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 1.069031855951567,  -- was 0.66; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 156.4087691200953, shoulder = 442.3816014322022, back = 231.59485097903192, neck = 231.59485097903192, leg = 5879.192046212332 },  -- hip was 167; shoulder was 327; back was 232; neck was 232; leg was 782; rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    period = 0.08085003765974749,  -- was 0.0716; s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.021214553464678893,  -- was 0.018; s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.8314233523427044,  -- was 0.996; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 1.8, vy = -0.017233383012016185, height = 0.002840463119492007 },  -- vy was -0.0412; height was 0.00197; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
