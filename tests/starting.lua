-- gait.starting: the controller before any search, from Table 1 and the
-- dimensionless sets of doc/design/control-notes.md.  The expected values
-- are the notes' own converted figures (their tables list each set in the
-- horses' or the chipmunk's units), so the scaling is checked against an
-- independent conversion, to the notes' rounding.
local T = require "gait.test"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"

local function near(x, want, what) T.rel(x, want, 0.006, what) end

T.test("starting: set D5 in the two horses' units, as control-notes' second experiment lists it", function()
  local cases = {
    horse_small = { gain = 171, delay = 5.6e-3, hip = 63.8, shoulder = 78.8 },
    horse_large = { gain = 1232, delay = 8.0e-3, hip = 44.6, shoulder = 55.2 },
  }
  for name, want in pairs(cases) do
    local b, set = gait.starting(gait.animal(name), "trot")
    T.equal(set, "D5", name)
    near(b.trot.gain, want.gain, name .. " stance gain (N s)")
    T.rel(b.trot.delay, want.delay, 0.01, name .. " retraction delay (s; the notes give 2 digits)")
    near(b.trot.pd.hip, want.hip, name .. " hip PD frequency (rad/s)")
    near(b.trot.pd.shoulder, want.shoulder, name .. " shoulder PD frequency (rad/s)")
    T.equal(b.trot.hip_target, 0.717)
    T.equal(b.trot.swing_length, 0.75)
    T.equal(b.trot.lengthen, nil, "D5 lengthens in swing")
  end
end)

T.test("starting: the chipmunk trot takes set C1 (nearest in Froude speed), in its units as the notes list them", function()
  local b, set = gait.starting(gait.animal "chipmunk", "trot")
  T.equal(set, "C1")
  near(b.trot.gain, 0.0395, "stance gain (N s)")
  near(b.trot.delay, 13.6e-3, "retraction delay (s)")
  near(b.trot.pd.hip, 102, "hip PD")
  near(b.trot.pd.shoulder, 127, "shoulder PD")
  near(b.trot.pd.back, 126, "back PD")
  near(b.trot.pd.leg, 734, "leg-length PD")
  T.equal(b.trot.swing_length, 0.534)
  T.near(b.trot.hip_target, 51 * math.pi / 180, 0.01, "hip target 51 deg")
end)

T.test("starting: gallop sets G1 and G3 in the horses' units, as the fourth experiment lists them", function()
  local s, set_s = gait.starting(gait.animal "horse_small", "gallop")
  T.equal(set_s, "G1")
  near(s.gallop.gain, 231, "G1 stance gain (N s)")
  near(s.gallop.period, 0.268, "G1 clock period (s)")
  T.rel(s.gallop.fore_delay, 0.077, 0.01, "G1 F1 delay (s)")
  near(s.gallop.fore_target, 4.3 * 1.086, "G1 fore target: Table 1 x 1.086")
  local l, set_l = gait.starting(gait.animal "horse_large", "gallop")
  T.equal(set_l, "G3")
  near(l.gallop.gain, 1493, "G3 stance gain (N s)")
  near(l.gallop.period, 0.404, "G3 clock period (s)")
  near(l.gallop.fore_delay, 0.102, "G3 F1 delay (s)")
  near(l.gallop.hind_target, 6.7 * 1.059, "G3 hind target: Table 1 x 1.059")
  T.equal(l.gallop.foot_speed, "rest", "the gallop sets were found with L0 x omega")
end)

T.test("starting: Table 1's springs, targets and trunk stiffnesses; the animal itself is left as it was", function()
  local a = gait.animal "goat"
  local k_fore, gain = a.fore.stiffness, a.trot.gain
  local b = gait.starting(a, "trot")
  T.equal(b.fore.stiffness, 4900)
  T.equal(b.hind.stiffness, 2700)
  T.equal(b.trot.fore_target, 2.3)
  T.equal(b.trot.hind_target, 3.1)
  T.equal(b.trot.neck_stiffness, 190)
  T.equal(b.trot.back_stiffness, 15)
  T.equal(b.trot.speed, 2.8)
  T.equal(a.fore.stiffness, k_fore, "the stored animal keeps its spring")
  T.equal(a.trot.gain, gain, "and its gain")
  T.equal(b.mass, a.mass)
  T.equal(b.shape.upper_leg, a.shape.upper_leg, "the body is the animal's own")
  b:check()  -- a valid animal: it runs and saves like any other
  local dir = T.tmpdir()
  local path = dir .. "/goat_start.lua"
  b:save(path, "a test")
  local c = gait.animal(path)
  T.equal(c.trot.gain, b.trot.gain)
  T.remove_tree(dir)
end)

T.test("starting: bad input is an error naming what was expected", function()
  T.errors(function() gait.starting(42, "trot") end, "expected an animal")
  T.errors(function() gait.starting(gait.animal "goat", "walk") end, 'gait: expected "trot" or "gallop", got walk')
  T.errors(function() gait.starting({ mass = 0 / 0, leg_length = 1 }, "trot") end,
    "gait.starting: animal: expected an animal")
  T.errors(function() gait.starting({ mass = 10, leg_length = 0.3 }, "trot") end, "animal: expected an animal object")
end)

-- Table 1 (doc/design/table1.csv) as name -> row of numbers, read here.
local function table1()
  local rows, names = {}, nil
  for line in io.lines("doc/design/table1.csv") do
    if not line:match("^#") then
      local f = {}
      for x in line:gmatch("[^,]+") do f[#f + 1] = x end
      if not names then names = f else
        local r = {}
        for i = 2, #f do r[names[i]] = tonumber(f[i]) end
        rows[f[1]] = r
      end
    end
  end
  return rows
end

local function farley(M) return 715 * M ^ 0.67 end

T.test("starting: a renamed Table 1 animal keeps its row; an animal of another size gets Table 1's row at its size", function()
  local t1 = table1()
  local a = gait.animal "goat"
  a.name = "zebra"
  T.equal(gait.starting(a, "trot").fore.stiffness, 4900, "the goat's size: the goat's row")
  -- 60 kg, between the goat and the small horse: each value in its own
  -- units, interpolated in log mass.
  local b = gait.starting(gait.allometric{ mass = 60, leg_length = 0.6 }, "trot")
  local g, h = t1.goat, t1.horse_small
  local w = math.log(60 / g.mass_kg) / math.log(h.mass_kg / g.mass_kg)
  local function mix(x, y) return x + w * (y - x) end
  T.rel(b.fore.stiffness, farley(60) * mix(g.fore_stiffness_N_per_m / farley(g.mass_kg),
    h.fore_stiffness_N_per_m / farley(h.mass_kg)), 1e-12, "fore spring over Farley's k_leg")
  local U = function(M, L) return math.sqrt(gait.defaults.gravity * L) end
  T.rel(b.trot.speed / U(60, 0.6), mix(g.trot_speed_m_s / U(0, g.leg_length_m), h.trot_speed_m_s / U(0, h.leg_length_m)),
    1e-12, "judged speed in Froude units")
  local W = function(M, L) return M * L end
  T.rel(b.trot.neck_stiffness / W(60, 0.6), mix(g.trot_neck_stiffness_Nm_per_rad / W(g.mass_kg, g.leg_length_m),
    h.trot_neck_stiffness_Nm_per_rad / W(h.mass_kg, h.leg_length_m)), 1e-12, "neck stiffness over M g L0")
  -- Outside Table 1's masses: the same judged speed as gait.allometric's.
  for _, M in ipairs{ 0.05, 1000 } do
    local x = gait.allometric{ mass = M }
    for _, gg in ipairs{ "trot", "gallop" } do
      T.rel(gait.starting(x, gg)[gg].speed, x[gg].speed, 1e-12, M .. " kg " .. gg .. " speed")
    end
  end
end)

T.test("transfer: between animals not in Table 1, by their units; there and back is the identity", function()
  -- The goat of 2026-12-20: its trot, moved to a 60 kg sheep by the
  -- sheep's Table 1 row, runs; today's stored goat trot (searched under
  -- the strict acceptance) falls at 1.9 s so moved, which says something
  -- of that gait's basin, not of transfer.
  local goat = gait.animal(here .. "/data/stored_1220/goat.lua")
  local sheep = gait.scale(goat, { mass = 60, leg_length = 0.6, name = "sheep" })
  local b = gait.transfer(goat, sheep, "trot", "size")
  -- sheep is the goat by similarity: the gait's units move exactly as
  -- gait.scale moves them.
  for _, k in ipairs{ "gain", "delay" } do T.rel(b.trot[k], sheep.trot[k], 1e-12, k) end
  for k, v in pairs(sheep.trot.pd) do T.rel(b.trot.pd[k], v, 1e-12, "pd." .. k) end
  T.rel(b.fore.stiffness, sheep.fore.stiffness, 1e-12, "spring by size")
  local r = b:trot{ strides = 10, settle = 5 }
  T.equal(r.status, "ok", tostring(r.reason))
  local x, y = gait.allometric{ mass = 3 }, gait.allometric{ mass = 300 }
  local back = gait.transfer(gait.transfer(x, y, "gallop", "table1"), x, "gallop", "table1")
  for _, k in ipairs{ "period", "fore_delay", "gain", "fore_target", "hind_target" } do
    T.rel(back.gallop[k], x.gallop[k], 1e-12, k .. " there and back")
  end
  T.rel(back.fore.stiffness, x.fore.stiffness, 1e-12)
  T.errors(function() gait.transfer(goat, {}, "trot") end, "gait.transfer: to: expected an animal")
  T.errors(function() gait.transfer(nil, goat, "trot") end, "gait.transfer: from: expected an animal")
  T.errors(function() gait.transfer(goat, { mass = 1, leg_length = 1 }, "trot") end, "to: expected an animal object")
  local bare = goat:copy()
  bare.gallop = nil
  T.errors(function() gait.transfer(bare, sheep, "gallop") end, "from: the animal goat has no gallop")
end)

T.test("starting: a set by name or by rank in Froude distance; an unknown one is an error naming them", function()
  local a = gait.animal "horse_small"
  local _, nearest = gait.starting(a, "gallop")
  local _, second = gait.starting(a, "gallop", 2)
  T.truthy(nearest ~= second, "the second nearest is the other set")
  local b, named = gait.starting(a, "gallop", second)
  T.equal(named, second)
  local c = gait.starting(a, "gallop", 2)
  T.equal(b.gallop.period, c.gallop.period)
  T.equal(select(2, gait.starting(a, "trot", "C1")), "C1")
  T.errors(function() gait.starting(a, "trot", "G1") end, "D5, C1")
  T.errors(function() gait.starting(a, "trot", 3) end, "1 to 2")
end)

T.test("transfer: a gait moved by the animals' units, and back, is the gait again", function()
  local hs, hl = gait.animal "horse_small", gait.animal "horse_large"
  local b = gait.transfer(hs, hl, "gallop", true)
  local time = math.sqrt(hl.leg_length / hs.leg_length)
  T.rel(b.gallop.period, hs.gallop.period * time, 1e-12, "period by sqrt(L0/g)")
  T.rel(b.gallop.gain, hs.gallop.gain * (hl.mass / hs.mass) * time, 1e-12, "gain by M sqrt(g L0)")
  T.rel(b.gallop.pd.leg, hs.gallop.pd.leg / time, 1e-12, "PD by sqrt(g/L0)")
  T.rel(b.gallop.fore_target, hs.gallop.fore_target * 4.8 / 4.3, 1e-12, "stance target by Table 1's")
  T.rel(b.fore.stiffness, hs.fore.stiffness * 37000 / 18000, 1e-12, "springs by Table 1's")
  T.equal(b.gallop.speed, 5.8)
  T.equal(b.gallop.hip_target, hs.gallop.hip_target)
  T.equal(b.mass, hl.mass)
  local back = gait.transfer(b, hs, "gallop", true)
  for _, k in ipairs{ "period", "fore_delay", "gain", "fore_target", "hind_target" } do
    T.rel(back.gallop[k], hs.gallop[k], 1e-12, k .. " there and back")
  end
  T.rel(back.gallop.start.height, hs.gallop.start.height, 1e-12)
  T.rel(back.fore.stiffness, hs.fore.stiffness, 1e-12)
  T.equal(gait.transfer(hs, hl, "trot").fore.stiffness, hl.fore.stiffness, "springs kept unless asked")
  T.equal(gait.transfer(hs, hl, "trot", "table1").hind.stiffness, hs.hind.stiffness * 22000 / 9100)
  -- By size: the dimensionless stiffness k L0 / (M g) is the donor's, both
  -- ways, for both legs.
  local bs = gait.transfer(hs, hl, "trot", "size")
  for _, leg in ipairs{ "fore", "hind" } do
    T.rel(bs[leg].stiffness * hl.leg_length / hl.mass, hs[leg].stiffness * hs.leg_length / hs.mass, 1e-12,
      leg .. " spring by size")
    T.rel(gait.transfer(bs, hs, "trot", "size")[leg].stiffness, hs[leg].stiffness, 1e-12, leg .. " there and back")
  end
  T.errors(function() gait.transfer(hs, hl, "trot", "farley") end, "springs: expected")
  T.errors(function() gait.transfer(hs, hl, "walk") end, "gait")
end)
