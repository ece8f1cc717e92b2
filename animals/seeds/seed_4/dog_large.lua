-- dog_large: a virtual animal of gait (Herr, Huang & McMahon 2002 re-implementation).
-- Sources: Table 1 (doc/design/table1.csv), doc/design/morphology.md ([V] read in a published source,
-- [D] derived, [E] estimate), doc/design/control-notes.md (parameter sets D5, C1, G1, G3).
-- Units: SI.  Scales of this animal: L0 = 0.5 m, M = 23.9 kg, g = 9.81 m/s^2,
-- time unit sqrt(L0/g) = 0.22576 s, speed unit sqrt(g L0) = 2.2147 m/s, gain unit M sqrt(g L0) = 52.932 N s,
-- frequency unit sqrt(g/L0) = 4.4294 rad/s.
-- Controller values are starting points converted from the dimensionless sets; they are to be
-- tuned by simulation (a guess where marked so).
-- Standing on vertical legs the forelimbs carry 57.6 % of the weight (gait.quadruped's
-- layout.static_fore_share; morphology.md asks 57-60 %).
-- saved 2026-12-13 18:00 UTC by gait.animal:save from ./animals/dog_large.lua: search trot: seed 1, 12 generations x 20, cost 0.001718, 42 s; speed 2.886 m/s, periodic true, k_leg 6.2 kN/m
-- saved 2026-12-13 18:26 UTC by gait.animal:save from ./animals/dog_large.lua: search trot with stability from dog_large_d5.lua: seed 14, 12 x 24, w_k_leg 3, cost 0.08372; speed 3.064 m/s, k_leg 6.0 kN/m, max |multiplier| 0.517
-- saved 2026-12-13 18:28 UTC by gait.animal:save from ./animals/dog_large.lua: search trot with stability from dog_large.lua: seed 16, 10 x 24, w_k_leg 3, cost 0.2226; speed 3.057 m/s, k_leg 6.0 kN/m, max |multiplier| 0.461
-- saved 2026-12-13 18:30 UTC by gait.animal:save from ./animals/dog_large.lua: search trot with stability from dog_large.lua: seed 17, 10 x 24, w_k_leg 3, cost 0.06613; speed 3.033 m/s, k_leg 6.0 kN/m, max |multiplier| 0.448
-- saved 2026-12-13 19:57 UTC by gait.animal:save from ./animals/dog_large.lua: gallop controller moved from dog_small by the animals' units
-- saved 2026-12-13 20:06 UTC by gait.animal:save from /tmp/dog_large_from_dog_small.lua: gallop search stage 1, seed 301 (30 generations x 80 on 8 strides): cost 4.544
-- saved 2026-12-13 20:07 UTC by gait.animal:save from /tmp/dog_large_s1_301.lua: gallop continued from /tmp/dog_large_s1_301.lua: stance targets x 1.0400 (cycle speed 3.7761 m/s, max |multiplier| 0.9625)
-- saved 2026-12-13 20:10 UTC by gait.animal:save from /tmp/dog_large_cont.lua: gallop from /tmp/dog_large_cont.lua by a pattern search on its limit cycle (max |multiplier| + 5 x speed shortfall below 3.86 m/s): cycle speed 3.7781 m/s, max |multiplier| 0.6912
-- saved 2026-12-13 20:11 UTC by gait.animal:save from /tmp/dog_large_ps.lua: search gallop with stability from /tmp/dog_large_ps.lua (seed 501, 12 generations x 24, w_speed 30): cost 0.1146; speed 3.854 m/s
-- saved 2026-12-13 20:13 UTC by gait.animal:save from /tmp/dog_large_stab_501.lua: search gallop with stability from /tmp/dog_large_stab_501.lua (seed 511, 12 generations x 24, w_speed 30): cost 0.1084; speed 3.863 m/s
-- saved 2026-12-13 20:30 UTC by gait.animal:save from ./animals/dog_large.lua: trot lengthen = "aerial", pd.leg x 2: a start for a search
-- saved 2026-12-13 20:36 UTC by gait.animal:save from /tmp/dog_large_trot_aerial0.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 51, 20 generations x 40, w_k_leg 3, cost 0.4039, 201 s on one thread; speed 2.998 m/s, k_leg 4.04 kN/m, max |multiplier| 0.749
-- saved 2026-12-13 20:42 UTC by gait.animal:save from ./animals/dog_large.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 61, 20 generations x 40, w_k_leg 10, cost 0.4721, 212 s on one thread; speed 2.995 m/s, k_leg 4.82 kN/m, max |multiplier| 0.771
-- saved 2026-12-13 20:46 UTC by gait.animal:save from /tmp/dog_large_trot_rs_61.lua: search trot with stability and the swing-clearance check (lengthen_at up to 1, pd.leg up to 3 x): seed 71, 20 generations x 40, w_k_leg 20, cost 0.067, 186 s on one thread; speed 2.975 m/s, k_leg 5.82 kN/m, max |multiplier| 0.432
-- saved 2026-12-13 21:17 UTC by gait.animal:save from ./animals/dog_large.lua: gallop two-stage search with the clearance check (seed 971, 30 x 80 on 18 strides, wide ranges; seed 972, 15 x 30 on 30 strides with stability): cost 4.095
-- saved 2026-12-13 21:17 UTC by gait.animal:save from /tmp/dog_large_gs6raw_971.lua: gallop: coordinate search on the run's validity (clearance, periodicity) from /tmp/dog_large_gs6raw_971.lua: speed 4.071 m/s, max |multiplier| 0.790
-- saved 2026-12-24 09:46 UTC by gait.animal:save from ./animals/dog_large.lua:
-- scripts/search_all.lua
-- trot: from dog_large's stored trot, seed 1, attempt 1, 99 s: passes
-- gallop: from gait.starting (set G1), seed 1, attempt 2, 104 s: does not pass
-- saved 2026-12-24 09:50 UTC by gait.animal:save from ./animals/dog_large.lua:
-- scripts/search_all.lua
-- gallop: from gait.starting (set G3), seed 1, attempt 3, 136 s: passes
-- saved 2026-12-24 14:58 UTC by gait.animal:save from ./animals/dog_large.lua:
-- scripts/search_all.lua (seed 1, defaults; code class x86-64-v3)
-- trot: from goat's trot (gait.transfer), seed 1, attempt 1, 9 s: passes; rule: |k_leg / Farley's - 1| 8.046e-05 at k_leg x 1.0125 (start 0.01325)
-- gallop: from gait.starting (set G1), seed 1, attempt 3, 217 s: passes; rule: max |multiplier| 0.7141 at stride_frequency x 0.987187 (start 0.8151)
-- saved 2026-12-24 20:44 UTC by gait.animal:save from ./animals/dog_large.lua:
--   scripts/search_all.lua (seed 4, defaults; code class x86-64-v3)
--   trot: from gait.starting (set D5), seed 4, attempt 2, 6254 s: does not pass
--   gallop: from gait.starting (set G1), seed 4, attempt 3, 126 s: passes; rule: the start is the family's best (max |multiplier| 0.722)
return {
  name = "dog_large",
  description = "Large dog (Table 1 'Dog 2'), 23.9 kg",
  mass = 23.9,  -- kg, Table 1 (Dog 2)
  leg_length = 0.5,  -- m, L0, morphology.md [V] (Farley et al. 1993 protocol)
  shape = {  -- units of L0; angles in rad relative to the trunk line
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
  mass_fraction = { head_neck = 0.13, front_trunk = 0.47, rear_trunk = 0.34, fore_leg = 0.014, hind_leg = 0.016, upper_leg = 0.65, head = 0.5 },  -- of body mass; fore_leg, hind_leg: each leg; upper_leg: of a leg; head: of head + neck
  density = { trunk = 900, limb = 1000, head = 1000 },  -- kg/m^3, [E] morphology.md
  fore = { stiffness = 3405.49211519362 },  -- stiffness was 2900; N/m, Table 1
  hind = { stiffness = 1976.2062377714617 },  -- stiffness was 1.9e3; N/m, Table 1
  ground = { stiffness = 1.41e5, damping = 205, friction = false },  -- per foot; [D] scaled from the small horse as the chipmunk's was: k = 300 M g / L0 = 1.407e+05 N/m, c = 940 sqrt(k/5.26e5 M/134) = 205.3 N s/m
  dt = 0.0003,  -- s, RK4 step: [D] ground-on-lower-leg frequency 1097 rad/s; omega dt below 0.36 as for the small horse (4e-4) and chipmunk (1e-4) gives 0.00033 s
  trot = {  -- control-notes.md, second experiment, set D5 (a guess for the dog_large: not tried)
    speed = 2.9,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 150,  -- N m/rad, Table 1 (trot)
    back_stiffness = 10,
    fore_target = 2.5164038047210284,  -- was 2.4; m/s, Table 1 targets with r x omega (third experiment: D5 with r x omega runs the horses within 6 % of Table 1 speeds at Table 1 targets)
    hind_target = 3.1291659792506916,  -- was 3.2
    gain = 34.21743369486925,  -- was 24.9; N s: 0.4705 x M sqrt(g L0)
    foot_speed = "current",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.5419028366753471,  -- was 0.717; rad, aerial targets relative to the trunk (D5)
    shoulder_target = 0.5760703040346206,  -- was 0.589
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.7715953782127357,  -- was 0.75; fraction of L0 during swing (D5)
    lengthen_at = 0.9429505114481624,  -- was 0.695; lengthen once the hip has covered this fraction of the way to its target, then hold
    lengthen = "aerial",  -- was absent
    retract_speed = 1.3152277788598061,  -- was 0.6; aerial retraction foot speed, fraction of the stance target
    delay = 0.019210510333633486,  -- was 0.00458; s: retraction start after the aerial phase begins, 0.0203 x sqrt(L0/g)
    pd = { hip = 82.6563649214765, shoulder = 106.78610553426259, back = 59.57606104804177, neck = 59.57606104804177, leg = 611.232713242649 },  -- hip was 78.1; shoulder was 96.5; back was 59.6; neck was 59.6; leg was 178; rad/s, critically damped: 17.63, 21.79, 13.45, 13.45, 40.15 x sqrt(g/L0)
    start = { speed = 2.5336436371360516, vy = -0.1328834075421006, height = 0.0205 },  -- speed was 2.53; vy was -0.133; m/s, m/s, m: 1.144, -0.06 x sqrt(g L0), 0.041 L0
  },
  gallop = {  -- control-notes.md, fourth experiment, set G3 (a guess for the dog_large: not tried)
    speed = 4.0,  -- m/s, Table 1: the speed the run is judged at
    neck_stiffness = 200,  -- N m/rad, Table 1 (gallop)
    back_stiffness = 100,
    fore_target = 4.227445591084806,  -- was 3.71; m/s, from the searches: 1.11 x Table 1 (3.5); L0 x omega (foot_speed = "rest")
    hind_target = 4.420312894137302,  -- was 4.77; 1.15 x Table 1 (4.5)
    gain = 43.56191162348027,  -- was 30.17; N s: 0.57 x M sqrt(g L0)
    foot_speed = "rest",  -- leg length in the measured foot speed: "current" r or "rest" L0
    hip_target = 0.6627124059296797,  -- was 0.504; rad, aerial targets relative to the trunk (G3)
    shoulder_target = 0.9689501691915295,  -- was 0.505
    back_target = 0,  -- rad
    neck_target = 0,
    swing_length = 0.5759569724975551,  -- was 0.736; fraction of L0 during swing (G3)
    lengthen_at = 0.8665478131673152,  -- was 0.731; lengthen once the hip has covered this fraction of the way to its target, then hold
    retract_speed = 0.5072877140571861,  -- was 0.66; aerial retraction foot speed, fraction of the stance target
    delay = 0,  -- s: not used by the gallop's pure clock (fourth experiment)
    pd = { hip = 63.54802901252605, shoulder = 94.73491075360594, back = 76.62943168261135, neck = 76.62943168261135, leg = 1736.776103619201 },  -- hip was 51.8; shoulder was 101; back was 71.8; neck was 71.8; leg was 242; rad/s, critically damped: 11.7, 22.9, 16.2, 16.2, 54.7 x sqrt(g/L0)
    period = 0.3351212673704372,  -- was 0.231; s: clock period, 1.023 x sqrt(L0/g)
    fore_delay = 0.06762769242867996,  -- was 0.058; s: first fore after first hind retraction, 0.257 x sqrt(L0/g)
    lengthen_at_fore = 0.693128912623381,  -- was 0.996; forelegs lengthen at this fraction (1: only at retraction)
    start = { speed = 4.0, vy = 0.1685916029632017, height = 0.0011749061854489443 },  -- vy was -0.133; height was 0.0205; [E] Table 1 gallop speed, -0.06 sqrt(g L0), 0.041 L0 (D5's start); the notes start gallops from the fixed point
  },
}
