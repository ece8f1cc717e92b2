-- scripts/disturb.lua (doc/paper.md, "The ground-stiffness drop"): the
-- paper's 20 % drop in ground stiffness, run from the limit cycle and
-- measured against the multipliers of the cycle on the softer ground.
local T = require "gait.test"
local files = require "gait.files"

T.test("files.csv_rows reads back what files.csv_text writes", function()
  local rows = { { a = 1, b = 'x,"y"\nz', c = 2.5 }, { a = "", b = "q", c = true }, { a = 0.1 } }
  local back, header = files.csv_rows(files.csv_text({ "a", "b", "c" }, rows))
  T.same(header, { "a", "b", "c" })
  T.equal(#back, 3)
  T.equal(back[1].b, 'x,"y"\nz')
  T.equal(tonumber(back[3].a), 0.1, "a number's digits all written")
  T.equal(back[2].a, "")
  T.equal(back[2].c, "true")
  T.equal(back[3].c, "")
end)

-- Two independent measurements of one number: the largest |multiplier|
-- of the disturbed cycle (Newton on the return map, its Jacobian by
-- finite differences) and the rate at which the nonlinear run closes on
-- that cycle stride by stride.  They agree to 0.008 on the twelve stored
-- gaits over 60 strides (2026-12-24); 0.02 leaves room for the fit over
-- an oscillating envelope and fails on a multiplier or a run that is off.
T.test("scripts/disturb.lua: from the cycle, no drift before the drop; after it the run decays at the multiplier", function()
  local dir = T.tmpdir()
  local out, err, code = T.run_script("scripts/disturb.lua",
    "--out " .. T.shq(dir) .. " --animals dog_small,horse_small --gaits trot,gallop")
  T.equal(code, 0, err .. out)
  local rows = files.csv_rows(T.read(dir .. "/disturb.csv") or "")
  T.equal(#rows, 4, out)
  for _, r in ipairs(rows) do
    local what = r.animal .. " " .. r.gait
    T.equal(r.status, "ok", what)
    T.equal(r.start, "cycle", what)
    -- A run from the fixed point repeats its first stride: the control
    -- is in its band from stride 1.
    T.equal(r.control_in_band_from, "1", what .. ": the undisturbed run from the cycle")
    T.equal(r.returns, "true", what)
    local mu, rate = tonumber(r.max_multiplier_disturbed), tonumber(r.decay_rate)
    T.truthy(mu and rate, what .. ": mu and rate measured")
    -- A fast cycle leaves few strides above the floor (the small horse's
    -- trot, mu 0.32: 6); the script fits from 4, and 5 is the least this
    -- asks the comparison to rest on.
    T.less(4, tonumber(r.decay_strides_fitted), what .. ": strides fitted")
    T.near(rate, mu, 0.02, what .. ": decay rate against max |multiplier|")
  end
  -- Before the drop every stride is the cycle's.
  local strides = files.csv_rows(T.read(dir .. "/strides.csv") or "")
  local first = {}
  for _, s in ipairs(strides) do
    local key = s.animal .. s.gait
    if s.disturbed == "false" then
      first[key] = first[key] or s
      T.rel(tonumber(s.height_m), tonumber(first[key].height_m), 1e-7, key .. " height before the drop")
      T.rel(tonumber(s.speed_m_s), tonumber(first[key].speed_m_s), 1e-7, key .. " speed before the drop")
    end
  end
  T.truthy(T.read(dir .. "/disturb_trot.svg"), "the trot's figure")
end)

T.test("scripts/disturb.lua: a bad --start is refused naming it", function()
  local _, err, code = T.run_script("scripts/disturb.lua", "--start somewhere --out " .. T.shq(T.tmpdir()))
  T.truthy(code ~= 0, "exit code")
  T.truthy(err:find('--start: expected cycle or stored, got "somewhere"', 1, true), err)
end)
