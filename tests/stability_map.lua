-- The stability map's summary and script (lua/gait/stability.lua,
-- scripts/stability_map.lua, make map).
local T = require "gait.test"
local S = require "gait.stability"

-- A family result as S.job returns it, built by hand: the stored point at
-- value 1 and the given grid points, with boundaries.
local function result(kind, points, from_b, to_b)
  return { animal = "goat", kind = kind, mass = 25.2, base = 1, points = points,
           boundary_from = from_b, boundary_to = to_b,
           stable_from = points[1].value, stable_to = points[#points].value,
           farley_k_leg = gait.farley_k_leg(25.2) }
end

local function pt(value, ratio, stable, valid)
  return { value = value, found = true, stable = stable, valid = valid, max_multiplier = stable and 0.5 or 1.5,
           k_leg_ratio = ratio, stride_frequency_ratio = ratio, failing = valid and "" or "clearance" }
end

T.test("summary: a lower end on the family's `to` side is the located value", function()
  -- trot.delay: the stride frequency falls as the delay grows, so the
  -- lower end in stride frequency is the `to` boundary, with no `from` one.
  local r = result("delay", { pt(0, 1.2, true, true), pt(1, 1.1, true, true), pt(2, 1.0, true, false) }, nil,
    { value = 1.5, kind = "invalid", side = "to", good = 1.4, bad = 1.6, stride_frequency_ratio = 1.04,
      ends = { stride_frequency_ratio = "lower" } })
  r.stable_from, r.stable_to = 0, 1
  local rows = S.summary({ r })
  T.equal(rows[1].td_low, 1.04)
  T.equal(rows[1].td_low_how, "boundary")
  T.equal(rows[1].td_low_kind, "invalid")
  -- No upper boundary: the highest stable point, as a bound.
  T.equal(rows[1].td_high, 1.2)
  T.equal(rows[1].td_high_how, "at least")
end)

T.test("summary: k_leg's lowest stable, highest stable and softest |mu| < 1", function()
  local r = result("k_leg", { pt(0.5, 0.5, true, false), pt(1, 1.1, true, true), pt(1.5, 1.6, false, true) },
    { value = 0.9, kind = "invalid", side = "from", good = 0.95, bad = 0.85, k_leg_ratio = 1.0,
      ends = { k_leg_ratio = "lower" } },
    { value = 1.3, kind = "unstable", side = "to", good = 1.25, bad = 1.35, k_leg_ratio = 1.4,
      ends = { k_leg_ratio = "upper" } })
  r.stable_from, r.stable_to = 1, 1
  local row = S.summary({ r })[1]
  T.equal(row.k_low, 1.0)
  T.equal(row.k_low_kind, "invalid")
  T.equal(row.k_high, 1.4)
  T.equal(row.k_high_kind, "unstable")
  T.equal(row.k_dyn, 0.5, "the softest cycle with |mu| < 1 is the invalid one")
  T.equal(row.k_base_ratio, 1.1)
end)

T.test("summary: the softest |mu| < 1 counts the bisection's cycles", function()
  -- The grid's softest stable cycle is the base; the bisection toward a
  -- lost cycle found a stable, valid one softer, which is also the located
  -- lower end: the softest |mu| < 1 cannot lie above it.
  local good = pt(0.96, 0.97, true, true)
  local r = result("k_leg", { pt(0.9, 0.9, false, false), pt(1, 1.03, true, true) },
    { value = 0.95, kind = "invalid", side = "from", good = 0.96, bad = 0.94, k_leg_ratio = 0.97,
      ends = { k_leg_ratio = "lower" }, cycles = { good } }, nil)
  r.points[1].found = false
  r.stable_from, r.stable_to = 1, 1
  local row = S.summary({ r })[1]
  T.equal(row.k_low, 0.97)
  T.equal(row.k_dyn, 0.97)
  T.truthy(row.k_dyn <= row.k_low)
end)

T.test("figures: every cost point lies inside its panel's range", function()
  -- A family whose actuators cost 400 times the Taylor line (the large
  -- horse's gallop does) must still show on the cost figure.
  local pts = {}
  for i, v in ipairs{ 0.9, 1, 1.1 } do
    pts[i] = { value = v, found = true, stable = true, valid = true, max_multiplier = 0.5, failing = "",
               k_leg_ratio = v, stride_frequency_ratio = v, speed = 4, cot = 1.5, cot_work = 600, cot_taylor = 1.5 }
  end
  local results = {}
  for _, kind in ipairs{ "k_leg", "gallop" } do
    local r = result(kind, pts); r.animal = "horse_large"; r.mass = 676
    results[#results + 1] = r
  end
  local n = 0
  for _, fig in ipairs(S.figure_specs(results)) do
    for _, pnl in ipairs(fig.panels or { fig.spec }) do
      if pnl.logy then
        for _, se in ipairs(pnl.series) do
          for _, y in ipairs(se.y) do
            n = n + 1
            if pnl.yrange then
              T.truthy(y >= pnl.yrange[1] and y <= pnl.yrange[2],
                string.format("%s: %g outside %g..%g", pnl.title, y, pnl.yrange[1], pnl.yrange[2]))
            end
          end
        end
      end
    end
  end
  T.truthy(n > 0, "the cost panels plot the points")
end)

T.test("fits: lowest stable values on an exact power law give it back", function()
  local rows = {}
  for i, m in ipairs{ 0.1, 5, 25, 130, 700 } do
    local farley = gait.farley_k_leg(m)
    -- 0.6 M^0.7 kN/m, as a ratio to Farley's.
    rows[i] = { animal = "a" .. i, mass = m, farley = farley, k_low = 600 * m ^ 0.7 / farley, k_low_how = "boundary",
                line = gait.stride_frequency_line(m) }
  end
  rows[6] = { animal = "censored", mass = 50, farley = gait.farley_k_leg(50), k_low = 1, k_low_how = "at most",
              line = gait.stride_frequency_line(50) }
  local f = S.fits(rows)
  T.rel(f.k_leg.fit.a, 0.6, 1e-9)
  T.rel(f.k_leg.fit.b, 0.7, 1e-9)
  T.equal(f.k_leg.n, 5)
  T.same(f.k_leg.left_out, { "censored" })
  T.equal(f.gallop_frequency.fit, nil, "no gallop rows: no fit")
end)

T.test("the script runs one family and writes its table and CSV", function()
  local exe = rawget(_G, "GAIT_EXECUTABLE")
  if not exe then T.skip("needs the gait executable") end
  local dir = T.tmpdir()
  local cmd = string.format("%s scripts/stability_map.lua --out %s --points 2 --animals goat --families k_leg " ..
    "--tolerance 0.05 --no-figures --jobs 1 2>&1", T.shq(exe), T.shq(dir))
  local p = io.popen(cmd)
  local out = p:read("a")
  local ok = p:close()
  T.truthy(ok, out)
  local md = T.read(dir .. "/map.md") or ""
  T.truthy(md:find("| goat | 25.2 |", 1, true), md)
  local csv = T.read(dir .. "/map_points.csv") or ""
  local n = 0
  for line in csv:gmatch("[^\n]+") do if line:find("^goat,k_leg,") then n = n + 1 end end
  T.equal(n, 3, "the two grid points and the stored gait's")
  T.remove_tree(dir)
  local p2 = io.popen(string.format("%s scripts/stability_map.lua --families nosuch 2>&1", T.shq(exe)))
  local msg = p2:read("a")
  T.equal(p2:close(), nil, msg)
  T.truthy(msg:find("--families", 1, true), msg)
end)
