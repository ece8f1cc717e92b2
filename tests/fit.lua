-- gait.fit (power laws on log-log axes) and gait.reference.
--
-- Expected values come from a least-squares computation written out here in
-- closed form, independently of GSL, and from Student t quantiles read from
-- standard statistical tables.
local T = require "gait.test"
local gait = require "gait"

-- The six virtual animals' masses (kg), from the chipmunk to the large horse.
local MASSES = { 0.115, 5.2, 10, 25, 134, 676 }

-- A small linear congruential generator (glibc's constants), so the "noisy"
-- data are the same on every machine.
local function lcg(seed)
  local s = seed
  return function()
    s = (1103515245 * s + 12345) % 2147483648
    return s / 2147483648
  end
end

-- y = a M^b times lognormal-ish noise of relative size `noise`.
local function noisy(masses, a, b, noise, seed)
  local u = lcg(seed)
  local y = {}
  for i, m in ipairs(masses) do y[i] = a * m ^ b * math.exp(noise * (u() - 0.5)) end
  return y
end

-- Ordinary least squares of ln y on ln M, from the textbook formulas.
local function closed_form(masses, values)
  local n = #masses
  local lx, ly, xbar, ybar = {}, {}, 0, 0
  for i = 1, n do
    lx[i], ly[i] = math.log(masses[i]), math.log(values[i])
    xbar, ybar = xbar + lx[i] / n, ybar + ly[i] / n
  end
  local sxx, sxy, syy = 0, 0, 0
  for i = 1, n do
    sxx = sxx + (lx[i] - xbar) ^ 2
    sxy = sxy + (lx[i] - xbar) * (ly[i] - ybar)
    syy = syy + (ly[i] - ybar) ^ 2
  end
  local b = sxy / sxx
  local lna = ybar - b * xbar
  local ssres, res = 0, {}
  for i = 1, n do
    res[i] = ly[i] - (lna + b * lx[i])
    ssres = ssres + res[i] ^ 2
  end
  local s2 = ssres / (n - 2)
  return { a = math.exp(lna), b = b, log_a = lna, r2 = 1 - ssres / syy,
           se_b = math.sqrt(s2 / sxx), se_log_a = math.sqrt(s2 * (1 / n + xbar ^ 2 / sxx)),
           residuals = res }
end

T.test("an exact power law gives a and b to 1e-12 and r2 = 1", function()
  for _, law in ipairs { { 3.2, 0.61 }, { 38, -0.081 }, { 0.715, 0.67 }, { 282, -0.13 } } do
    local a, b = law[1], law[2]
    local y = {}
    for i, m in ipairs(MASSES) do y[i] = a * m ^ b end
    local f = gait.fit(MASSES, y)
    T.rel(f.a, a, 1e-12, "a")
    T.near(f.b, b, 1e-12, "b")
    T.near(f.r2, 1, 1e-12, "r2")
    T.near(f.se_b, 0, 1e-12, "se_b")
    T.equal(f.n, 6)
    T.equal(#f.residuals, 6)
    for i = 1, 6 do T.near(f.residuals[i], 0, 1e-12, "residual " .. i) end
  end
end)

T.test("noisy data (n = 6) match the closed-form least squares and t table", function()
  local y = noisy(MASSES, 3.2, 0.61, 0.4, 12345)
  local f = gait.fit(MASSES, y, { name = "k_vert", units = "kN/m" })
  local e = closed_form(MASSES, y)
  T.truthy(e.r2 < 0.999, "the noise is large enough to matter")
  T.rel(f.a, e.a, 1e-10, "a")
  T.rel(f.b, e.b, 1e-10, "b")
  T.rel(f.log_a, e.log_a, 1e-10, "log_a")
  T.rel(f.r2, e.r2, 1e-10, "r2")
  T.rel(f.se_b, e.se_b, 1e-10, "se_b")
  T.rel(f.se_log_a, e.se_log_a, 1e-10, "se of ln a")
  for i = 1, 6 do T.near(f.residuals[i], e.residuals[i], 1e-12, "residual " .. i) end
  -- t_{0.975, 4} = 2.776445 (tables give 7 digits: compare to that precision).
  T.equal(f.level, 0.95)
  T.near(f.ci_b[1], e.b - 2.776445 * e.se_b, 1e-6 * e.se_b, "ci_b lo")
  T.near(f.ci_b[2], e.b + 2.776445 * e.se_b, 1e-6 * e.se_b, "ci_b hi")
  T.equal(f.name, "k_vert")
  T.equal(f.units, "kN/m")
end)

T.test("noisy data (n = 12) at levels 0.95, 0.90 and 0.99 use t with 10 dof", function()
  local masses = {}
  for i = 1, 12 do masses[i] = 0.1 * 2 ^ (i - 1) end
  local y = noisy(masses, 24, 0.96, 0.3, 2024)
  local e = closed_form(masses, y)
  -- t_{0.975,10} = 2.228139, t_{0.95,10} = 1.812461, t_{0.995,10} = 3.169273.
  for _, c in ipairs { { 0.95, 2.228139 }, { 0.90, 1.812461 }, { 0.99, 3.169273 } } do
    local f = gait.fit(masses, y, { level = c[1] })
    T.rel(f.b, e.b, 1e-10, "b")
    T.rel(f.se_b, e.se_b, 1e-10, "se_b")
    T.near(f.ci_b[1], e.b - c[2] * e.se_b, 1e-6 * e.se_b, "ci_b lo at " .. c[1])
    T.near(f.ci_b[2], e.b + c[2] * e.se_b, 1e-6 * e.se_b, "ci_b hi at " .. c[1])
  end
end)

T.test("predict evaluates a M^b for a number and an array", function()
  local y = noisy(MASSES, 12, -0.33, 0.2, 7)
  local f = gait.fit(MASSES, y)
  T.rel(f:predict(50), f.a * 50 ^ f.b, 1e-15)
  local p = f:predict { 1, 10, 100 }
  T.equal(#p, 3)
  for i, m in ipairs { 1, 10, 100 } do T.rel(p[i], f.a * m ^ f.b, 1e-15) end
  T.errors(function() f:predict("heavy") end, "tests/fit%.lua:%d+: gait%.fit:predict: expected a mass")
end)

T.test("a fit prints as the paper writes it, with ± se on b", function()
  local y = {}
  for i, m in ipairs(MASSES) do y[i] = 3.2 * m ^ 0.61 end
  local f = gait.fit(MASSES, y, { name = "k_vert", units = "kN/m" })
  T.equal(getmetatable(f).__name, "gait.fit")
  T.equal(tostring(f), "k_vert = 3.2 M^(0.61 ± 0) kN/m (r2 = 1.00, n = 6)")
  -- With noise: b shown to the decimals of se_b's two significant digits.
  local g = gait.fit(MASSES, noisy(MASSES, 3.2, 0.61, 0.4, 12345))
  local decimals = 1 - math.floor(math.log(g.se_b, 10))
  local b = string.format("%." .. decimals .. "f ± %." .. decimals .. "f", g.b, g.se_b)
  local s = tostring(g)
  T.truthy(s:find("^y = [%d.]+ M%^%(") ~= nil, s)
  T.truthy(s:find(b, 1, true) ~= nil, s .. " should contain " .. b)
  T.truthy(s:find(string.format("r2 = %.2f", g.r2), 1, true) ~= nil, s)
end)

T.test("bad arguments raise messages that name the argument, index and value", function()
  local y = { 1, 2, 3, 4, 5, 6 }
  T.errors(function() gait.fit("masses", y) end, "^.-gait%.fit: masses: expected an array")
  T.errors(function() gait.fit(MASSES, nil) end, "gait%.fit: values: expected an array")
  T.errors(function() gait.fit(MASSES, { 1, 2, 3, 4, 5 }) end,
           "gait%.fit: #masses = 6, #values = 5")
  T.errors(function() gait.fit({ 1, 2 }, { 1, 2 }) end, "gait%.fit: n = 2: .*at least 3")
  T.errors(function() gait.fit(MASSES, { 1, 2, -2, 4, 5, 6 }) end,
           "gait%.fit: values%[3%]: expected a positive finite number, got %-2$")
  T.errors(function() gait.fit({ 1, 0, 3, 4, 5, 6 }, y) end,
           "gait%.fit: masses%[2%]: expected a positive finite number, got 0$")
  T.errors(function() gait.fit(MASSES, { 1, 2, 3, 0 / 0, 5, 6 }) end,
           "values%[4%]: expected a positive finite number, got %-?nan")
  T.errors(function() gait.fit(MASSES, { 1, 2, 3, 4, math.huge, 6 }) end,
           "values%[5%]: expected a positive finite number, got inf")
  T.errors(function() gait.fit(MASSES, { 1, "2", 3, 4, 5, 6 }) end,
           "values%[2%]: expected a positive finite number, got string")
  T.errors(function() gait.fit({ 5, 5, 5 }, { 1, 2, 3 }) end, "masses: all equal")
  for _, level in ipairs { 0, 1, 1.5, -0.1, 0 / 0 } do
    T.errors(function() gait.fit(MASSES, y, { level = level }) end,
             "gait%.fit: level: expected a confidence level in %(0, 1%)")
  end
  T.errors(function() gait.fit(MASSES, y, { level = "95%" }) end, "options%.level")
  T.errors(function() gait.fit(MASSES, y, { levle = 0.9 }) end, "options%.levle: unknown option")
  -- The message points at the caller's line, not inside gait.
  local msg = T.errors(function() gait.fit(MASSES, { 1 }) end, "gait%.fit")
  T.truthy(msg:find("tests/fit%.lua:%d+:") ~= nil, msg)
end)

-- The paper's regressions, as gait.reference returns them.
T.test("gait.reference gives the paper's model and data regressions", function()
  local r = gait.reference("k_vert", "trot")
  T.equal(r.units, "kN/m")
  T.equal(r.model.a, 3.2); T.equal(r.model.b, 0.61); T.equal(r.model.r2, 0.98)
  T.equal(r.data.a, 2.64); T.equal(r.data.b, 0.61); T.equal(r.data.se_b, 0.10)
  T.truthy(r.data.reference:find("Farley") ~= nil)
  T.rel(r.data:predict(100), 2.64 * 100 ^ 0.61, 1e-15)
  local k = gait.reference("k_leg")
  T.equal(k.data.a, 0.715); T.equal(k.data.b, 0.67); T.equal(k.units, "kN/m")
  T.equal(k.to_si, 1000)
  T.equal(gait.reference("cot", "gallop").model.a, 14)
  T.equal(gait.reference("cot", "trot").data.b, -0.36)
  T.equal(gait.reference("stride_frequency").units, "1/min")
  T.equal(gait.reference("fore_duty_factor").units, "percent")
end)

T.test("gait.reference agrees with doc/design/regressions.csv row by row", function()
  local path
  for _, p in ipairs { "doc/design/regressions.csv" } do
    local f = io.open(p)
    if f then f:close(); path = p; break end
  end
  if not path then T.skip("doc/design/regressions.csv not found") end
  local rows = 0
  for line in io.lines(path) do
    if not line:find("^#") and not line:find("^quantity,") and line:find(",") then
      -- quantity,gait,units,source,a,b,se_b,r2,reference (reference may hold commas)
      local q, g, units, source, a, b, se_b, r2 =
        line:match("^([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),([^,]*),")
      local r = gait.reference(q, g)
      local law = r[source]
      T.truthy(law, q .. " " .. g .. " " .. source)
      T.equal(r.units, units, q .. " units")
      T.equal(law.a, tonumber(a), q .. " a")
      T.equal(law.b, tonumber(b), q .. " b")
      T.equal(law.r2, tonumber(r2), q .. " r2")
      if q == "cot" and g == "gallop" and source == "data" then
        T.equal(law.ci95_b, 0.1, "the 95 % half-width the CSV's header gives")
      else
        T.equal(law.se_b, tonumber(se_b), q .. " se_b")
      end
      rows = rows + 1
    end
  end
  T.equal(rows, 19)
end)

T.test("gait.reference lists what it knows when asked for something else", function()
  T.errors(function() gait.reference("kvert") end,
           "unknown quantity \"kvert\" %(known: cot, .*k_leg, k_vert")
  T.errors(function() gait.reference("cot") end, "cot: give the gait %(known for cot: gallop, trot%)")
  T.errors(function() gait.reference("k_vert", "gallop") end, "known for k_vert: trot")
  T.errors(function() gait.reference() end, "expected a quantity name")
end)
