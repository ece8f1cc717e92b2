-- gait.trend and gait.periodic: the paper's periodicity test (no significant
-- change of a per-stride measure over 20 strides, t-test on the slope).
--
-- The expected slope, standard error and t come from the closed-form
-- regression on the index; the expected p-value from integrating Student's
-- t density numerically here (checked first against a table quantile), so
-- nothing depends on GSL.
local T = require "gait.test"
local gait = require "gait"

local function lcg(seed)
  local s = seed
  return function()
    s = (1103515245 * s + 12345) % 2147483648
    return s / 2147483648
  end
end

-- y_i = y0 + slope * i + uniform noise in [-noise/2, noise/2), i = 0 .. n-1.
local function series(n, y0, slope, noise, seed)
  local u = lcg(seed)
  local y = {}
  for i = 0, n - 1 do y[i + 1] = y0 + slope * i + noise * (u() - 0.5) end
  return y
end

-- Two-sided p of Student t with nu degrees of freedom.  With x = sqrt(nu)
-- tan(theta) the density becomes proportional to cos(theta)^(nu - 1) on
-- [0, pi/2), a smooth integrand for Simpson's rule.
local function t_two_sided_p(t, nu)
  local function integral(lo, hi)
    local m = 4000
    local h = (hi - lo) / m
    local s = 0
    for k = 0, m do
      local w = (k == 0 or k == m) and 1 or (k % 2 == 1 and 4 or 2)
      s = s + w * math.cos(lo + k * h) ^ (nu - 1)
    end
    return s * h / 3
  end
  local theta = math.atan(math.abs(t) / math.sqrt(nu))
  return integral(theta, math.pi / 2) / integral(0, math.pi / 2)
end

local function closed_form(y)
  local n = #y
  local xbar, ybar = (n - 1) / 2, 0
  for i = 1, n do ybar = ybar + y[i] / n end
  local sxx, sxy = 0, 0
  for i = 1, n do
    local x = i - 1
    sxx = sxx + (x - xbar) ^ 2
    sxy = sxy + (x - xbar) * (y[i] - ybar)
  end
  local slope = sxy / sxx
  local ssres = 0
  for i = 1, n do ssres = ssres + (y[i] - (ybar + slope * (i - 1 - xbar))) ^ 2 end
  local se = math.sqrt(ssres / (n - 2) / sxx)
  return { slope = slope, se = se, t = slope / se, mean = ybar,
           p = t_two_sided_p(slope / se, n - 2) }
end

T.test("the test's own t integral reproduces table quantiles", function()
  -- t_{0.975,18} = 2.100922 and t_{0.995,4} = 4.604095: two-sided p 0.05, 0.01.
  T.near(t_two_sided_p(2.100922, 18), 0.05, 1e-6)
  T.near(t_two_sided_p(4.604095, 4), 0.01, 1e-6)
end)

T.test("slope, se, t and p of a noisy trend match an independent computation", function()
  -- A weak trend in noise (p near 0.1) and a strong one (p far below 0.05).
  for _, c in ipairs { { 0.02, 1 }, { 0.1, 1 }, { -0.05, 0.5 } } do
    local y = series(20, 5, c[1], c[2], 99)
    local tr = gait.trend(y)
    local e = closed_form(y)
    T.equal(tr.n, 20)
    T.rel(tr.slope, e.slope, 1e-10, "slope")
    T.rel(tr.se, e.se, 1e-10, "se")
    T.rel(tr.t, e.t, 1e-10, "t")
    T.rel(tr.p, e.p, 1e-7, "p")
    T.rel(tr.change, e.slope * 19, 1e-10, "change over the window")
    T.rel(tr.rel_change, e.slope * 19 / math.abs(e.mean), 1e-10, "relative change")
  end
end)

T.test("relative change divides by |mean|, so its sign is the trend's", function()
  local tr = gait.trend(series(20, -5, 0.1, 0.2, 3))
  T.less(0, tr.rel_change)
  T.rel(tr.rel_change, tr.change / math.abs(tr.mean), 1e-15)
end)

T.test("a constant series has p = 1 and is periodic", function()
  for _, v in ipairs { 0.1, 0, -3.7, 1e6 } do
    local y = {}
    for i = 1, 20 do y[i] = v end
    local tr = gait.trend(y)
    T.equal(tr.p, 1, "p for constant " .. v)
    T.equal(tr.t, 0)
    T.equal(tr.slope, 0)
    T.equal(tr.rel_change, 0)
    T.truthy(gait.periodic { height = y, speed = y })
  end
end)

T.test("a series constant to rounding is periodic, not NaN", function()
  local y = {}
  for i = 1, 20 do y[i] = 1.3 + ((i % 3 == 0) and 2 ^ -52 or 0) end
  local tr = gait.trend(y)
  T.equal(tr.p, 1)
  T.truthy(gait.periodic({ y }, { rel_tol = 0 }), "periodic even with no tolerance")
end)

T.test("an exact ramp has p = 0: zero residuals, nonzero slope", function()
  local y = {}
  for i = 1, 20 do y[i] = 2 + 0.25 * i end
  local tr = gait.trend(y)
  T.equal(tr.p, 0)
  T.equal(tr.t, math.huge)
  T.near(tr.slope, 0.25, 1e-14)
  T.truthy(not gait.periodic { y })
end)

T.test("a tiny trend (1e-9 relative) with no noise is periodic under rel_tol 1e-3", function()
  local y = {}
  for i = 0, 19 do y[i + 1] = 1.7 * (1 + 1e-9 * i / 19) end
  local tr = gait.trend(y)
  T.less(tr.p, 0.05, "the trend is significant")
  T.near(tr.rel_change, 1e-9, 1e-12)
  local ok, details = gait.periodic({ speed = y }, { rel_tol = 1e-3 })
  T.truthy(ok, "negligible change")
  T.truthy(details.speed.periodic)
  T.truthy(not gait.periodic({ speed = y }, { rel_tol = 1e-12 }), "not below a stricter tolerance")
end)

T.test("a real trend fails periodicity, and details say which series", function()
  local flat = series(20, 1.0, 0, 0.01, 5)
  local drift = series(20, 4.0, 0.01, 0.01, 6)      -- 5 % over the window
  local ok, d = gait.periodic { height = flat, speed = drift }
  T.equal(ok, false)
  T.equal(d.periodic, false)
  T.equal(d.height.periodic, true)
  T.equal(d.speed.periodic, false)
  T.less(d.speed.p, 0.05)
  T.equal(#d, 2)
  T.equal(d[1].name, "height")                      -- named series sorted
  T.equal(d.alpha, 0.05); T.equal(d.rel_tol, 1e-3)
  -- A list works too, and a higher alpha-free check passes the flat one alone.
  T.truthy(gait.periodic { flat })
end)

T.test("the rule: p >= alpha or |relative change| < rel_tol, NaN is a change", function()
  local rule = gait._stats.periodic
  T.equal(rule({ { p = 0.05, rel_change = 1 } }, 0.05, 1e-3), true, "p = alpha passes")
  T.equal(rule({ { p = 0.049, rel_change = 1 } }, 0.05, 1e-3), false)
  T.equal(rule({ { p = 0.001, rel_change = -9e-4 } }, 0.05, 1e-3), true, "|rel| below tol")
  T.equal(rule({ { p = 0 / 0, rel_change = 0 / 0 } }, 0.05, 1e-3), false)
  T.equal(rule({}, 0.05, 1e-3), true)
end)

T.test("bad input to gait.trend and gait.periodic gives messages", function()
  T.errors(function() gait.trend("abc") end, "gait%.trend: values: expected an array")
  T.errors(function() gait.trend { 1, 2 } end, "gait%.trend: n = 2: .*at least 3")
  T.errors(function() gait.trend { 1, 0 / 0, 3 } end,
           "gait%.trend: values%[2%]: expected a finite number, got %-?nan")
  T.errors(function() gait.trend { 1, 2, -math.huge } end, "values%[3%]: .*got %-inf")
  T.errors(function() gait.trend { 1, 2, "3" } end, "values%[3%]: expected a finite number, got string")
  T.errors(function() gait.periodic(5) end, "gait%.periodic: series: expected")
  T.errors(function() gait.periodic({ pitch = { 1, 2 } }) end, "gait%.periodic: series%.pitch: n = 2")
  T.errors(function() gait.periodic({ pitch = 7 }) end, "series%.pitch: expected an array")
  T.errors(function() gait.periodic({ { 1, 2, 3 } }, { alpha = 1.5 }) end, "options%.alpha")
  T.errors(function() gait.periodic({ { 1, 2, 3 } }, { rel_tol = -1 }) end, "options%.rel_tol")
  T.errors(function() gait.periodic({ { 1, 2, 3 } }, { alfa = 0.1 }) end, "options%.alfa: unknown")
end)
