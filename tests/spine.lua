-- scripts/spine.lua (make spine, doc/spine.md): the chipmunk's gallop
-- followed along its back stiffness, on a small case: one animal, its
-- stored back and one softer value, the quick families.
local T = require "gait.test"

local read_csv = require("gait.files").csv_rows

T.test("scripts/spine.lua: the chipmunk at two backs, its table and CSV agree, every point judged", function()
  local exe = rawget(_G, "GAIT_EXECUTABLE")
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  local p = io.popen(string.format("%s scripts/spine.lua --out %s --animals chipmunk --values 2 --low 20 --quick " ..
    "--no-figures --threads 1 2>&1", T.shq(exe), T.shq(dir)))
  local out = p:read("a")
  T.truthy(p:close(), out)
  local text = T.read(dir .. "/spine/table.txt") or ""
  local csv = read_csv(T.read(dir .. "/spine/spine.csv") or "")
  local a = gait.animal("chipmunk")
  local W = a.mass * gait.defaults.gravity * a.leg_length
  -- The grid's two values (the stored back, about 37 M g L0 / rad, and
  -- 20): the first is the animal's own, so it is the stored row alone.
  T.equal(#csv, 2, text)
  local by = {}
  for _, r in ipairs(csv) do by[r.how] = r end
  T.truthy(by.stored and by.family, text)
  T.rel(tonumber(by.stored.back_stiffness), a.gallop.back_stiffness, 1e-12)
  T.rel(tonumber(by.stored.K), a.gallop.back_stiffness / W, 1e-12)
  T.rel(tonumber(by.family.back_stiffness), 20 * W, 1e-9)
  for _, r in ipairs(csv) do
    -- Judged: a verdict, and when it fails the acceptance's failed checks
    -- by name (a reached point) or why the cycle was lost.
    T.truthy(r.passes == "true" or r.passes == "false", r.passes)
    if r.passes == "false" then
      T.truthy(r.failing ~= "", "a failing point names its checks")
      if r.reached == "true" then
        -- Each failed check is named by its case: the base or a variant.
        for item in r.failing:gmatch("[^;]+") do
          local case = item:match("^%s*(.-): ")
          local known = case == "base"
          for _, name in ipairs{ "dt/2", "damping x0.5", "damping x2", "stiffness x0.8" } do known = known or case == name end
          T.truthy(known, "a failed check named by its case: " .. item)
        end
      end
    end
    -- The table's row says the same.
    local verdict = r.passes == "true" and "passes" or ("fails: " .. r.failing)
    local row = string.format("| chipmunk | %.3g | %s | %.0f | %.0f |", tonumber(r.K), r.how,
      tonumber(r.stride_frequency), tonumber(r.line))
    local at = text:find(row, 1, true)
    T.truthy(at, row .. "\n" .. text)
    local eol = text:find("\n", at, true) or #text + 1
    T.truthy(text:sub(at, eol - 1):find("| " .. verdict .. " |", 1, true), text:sub(at, eol - 1))
  end
  -- The gallop controller's clock sets the stride: with the clock held,
  -- the stride frequency is 1 / period at either back, and the speed is
  -- the one the family held.
  local f_clock = 60 / a.gallop.period
  for _, r in ipairs(csv) do T.rel(tonumber(r.stride_frequency), f_clock, 0.005, r.how) end
  T.rel(tonumber(by.family.speed), tonumber(by.stored.speed), 0.005)
  -- A softer back, under about the same loads, bends further each stride.
  T.truthy(tonumber(by.family.back_rom) > tonumber(by.stored.back_rom),
    string.format("back ROM %s deg at K 20 against %s at the stored back", by.family.back_rom, by.stored.back_rom))
  -- The clock's family starts at the stored clock: its lowest stable
  -- frequency is at most the clock's.
  for _, r in ipairs(csv) do
    if r.f_min ~= "" then T.truthy(tonumber(r.f_min) <= f_clock * 1.001, r.f_min) end
  end
  T.remove_tree(dir)
  local p2 = io.popen(string.format("%s scripts/spine.lua --values 1 2>&1", T.shq(exe)))
  local msg = p2:read("a")
  T.equal(p2:close(), nil, msg)
  T.truthy(msg:find("--values: expected a whole number from 2 to 50", 1, true), msg)
end)
