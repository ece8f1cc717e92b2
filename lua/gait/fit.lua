-- Power-law fits, trend tests and the paper's reference regressions.
--
--   f = gait.fit(masses, values [, {level = 0.95, name = "k_vert", units = "kN/m"}])
--   t = gait.trend(values)
--   ok, details = gait.periodic({height = h, speed = u, pitch = p} [, {alpha =, rel_tol =}])
--   r = gait.reference("k_vert" [, "trot"])
--
-- The numerics are in the C core (src/engine/stats.c, through gait._stats); this
-- file checks arguments, names errors after the public function, and makes
-- the results printable.
local core = require "gait.core"
local S = core._stats
local reference = require "gait.reference"
local plot = require "gait.plot"

local M = {}

local format = string.format

-- Raises "who: msg" at the caller of the public function.
local function fail(who, msg, level)
  error(who .. ": " .. msg, (level or 2) + 1)
end

local function describe(v)
  if type(v) == "number" or type(v) == "string" then
    return format(type(v) == "string" and "%q" or "%s", v)
  end
  return type(v)
end

---------------------------------------------------------------------------
-- Number formatting
---------------------------------------------------------------------------

-- Prefactors and r2 carry three significant digits, like the paper's.
local function sig(x, digits)
  return format("%." .. (digits or 3) .. "g", x)
end

-- b with as many decimals as its standard error shows in two significant
-- digits, so that "0.61 ± 0.10" neither hides nor invents precision.
local function with_error(b, se)
  if not (se > 1e-9 * math.max(1, math.abs(b))) then
    return sig(b, 6) .. " ± 0"
  end
  local decimals = math.max(0, 1 - math.floor(math.log(se, 10)))
  decimals = math.min(decimals, 9)
  return format("%." .. decimals .. "f ± %." .. decimals .. "f", b, se)
end

---------------------------------------------------------------------------
-- Power laws (fits and references share predict and printing)
---------------------------------------------------------------------------

local function predict_one(a, b, m, who)
  if type(m) ~= "number" then
    fail(who, "expected a mass (kg) or an array of masses, got " .. describe(m), 3)
  end
  return a * m ^ b
end

local function predict(self, m)
  local who = (getmetatable(self) or {}).__name or "predict"
  who = who .. ":predict"
  if type(m) == "table" then
    local out = {}
    for i = 1, #m do out[i] = predict_one(self.a, self.b, m[i], who) end
    return out
  end
  local y = predict_one(self.a, self.b, m, who)  -- not a tail call: error levels
  return y
end

-- "k_vert = 3.2 M^(0.61 ± 0.10) kN/m (r2 = 0.98, n = 6)"
local function law_string(p)
  local b
  if p.se_b then
    b = "(" .. with_error(p.b, p.se_b) .. ")"
  elseif p.ci95_b then
    b = "(" .. sig(p.b) .. " ± " .. sig(p.ci95_b) .. " 95 % CI)"
  else
    b = sig(p.b)
  end
  local s = format("%s = %s M^%s", p.name or "y", sig(p.a), b)
  if p.units and p.units ~= "" and p.units ~= "1" then s = s .. " " .. p.units end
  local extra = {}
  if p.r2 then extra[#extra + 1] = "r2 = " .. format("%.2f", p.r2) end
  if p.n then extra[#extra + 1] = "n = " .. p.n end
  if p.reference then extra[#extra + 1] = p.reference end
  if #extra > 0 then s = s .. " (" .. table.concat(extra, ", ") .. ")" end
  return s
end

local Fit = { __name = "gait.fit" }
Fit.__index = {
  predict = predict,
  -- The fitted line over the data on log-log axes (lua/gait/plot.lua).
  plot = function(self, opts)
    local result, msg = plot.fit(self, opts)
    return result, msg
  end,
}
Fit.__tostring = law_string

local Law = { __name = "gait.powerlaw" }
Law.__index = { predict = predict }
Law.__tostring = law_string

---------------------------------------------------------------------------
-- gait.fit
---------------------------------------------------------------------------

local function check_array(who, name, t)
  if type(t) ~= "table" then
    fail(who, name .. ": expected an array of numbers, got " .. describe(t), 3)
  end
end

local function check_opts(who, opts, known)
  if opts == nil then return {} end
  if type(opts) ~= "table" then
    fail(who, "options: expected a table, got " .. describe(opts), 3)
  end
  for k in pairs(opts) do
    if not known[k] then
      local names = {}
      for n in pairs(known) do names[#names + 1] = n end
      table.sort(names)
      fail(who, format("options.%s: unknown option (known: %s)", tostring(k),
                       table.concat(names, ", ")), 3)
    end
  end
  return opts
end

local function copy(t)
  local c = {}
  for i = 1, #t do c[i] = t[i] end
  return c
end

function M.fit(masses, values, opts)
  local who = "gait.fit"
  check_array(who, "masses", masses)
  check_array(who, "values", values)
  opts = check_opts(who, opts, { level = true, name = true, units = true })
  local level = opts.level or 0.95
  if type(level) ~= "number" then
    fail(who, "options.level: expected a number in (0, 1), got " .. describe(level))
  end
  for _, k in ipairs { "name", "units" } do
    if opts[k] ~= nil and type(opts[k]) ~= "string" then
      fail(who, "options." .. k .. ": expected a string, got " .. describe(opts[k]))
    end
  end
  local f, msg = S.fit_power(masses, values, level)
  if not f then fail(who, msg) end
  f.name = opts.name
  f.units = opts.units
  -- Keep the data so the fit can be plotted and re-examined later.
  f.masses = copy(masses)
  f.values = copy(values)
  return setmetatable(f, Fit)
end

---------------------------------------------------------------------------
-- gait.trend and gait.periodic
---------------------------------------------------------------------------

function M.trend(values)
  check_array("gait.trend", "values", values)
  local t, msg = S.trend(values)
  if not t then fail("gait.trend", msg) end
  return t
end

-- Series in a stable order: the array part first, then named ones sorted.
local function series_list(series)
  local list = {}
  for i = 1, #series do list[#list + 1] = { name = tostring(i), values = series[i] } end
  local names = {}
  for k in pairs(series) do
    if type(k) ~= "number" or k < 1 or k > #series or k % 1 ~= 0 then
      names[#names + 1] = k
    end
  end
  table.sort(names, function(x, y) return tostring(x) < tostring(y) end)
  for _, k in ipairs(names) do list[#list + 1] = { name = tostring(k), values = series[k] } end
  return list
end

function M.periodic(series, opts)
  local who = "gait.periodic"
  if type(series) ~= "table" then
    fail(who, "series: expected a list or table of series (arrays), got " .. describe(series))
  end
  opts = check_opts(who, opts, { alpha = true, rel_tol = true })
  local alpha = opts.alpha or 0.05
  local rel_tol = opts.rel_tol or 1e-3
  if type(alpha) ~= "number" or not (alpha > 0 and alpha < 1) then
    fail(who, "options.alpha: expected a significance level in (0, 1), got " .. describe(alpha))
  end
  if type(rel_tol) ~= "number" or not (rel_tol >= 0) then
    fail(who, "options.rel_tol: expected a number >= 0, got " .. describe(rel_tol))
  end
  local details = { alpha = alpha, rel_tol = rel_tol }
  local trends = {}
  for _, s in ipairs(series_list(series)) do
    if type(s.values) ~= "table" then
      fail(who, "series." .. s.name .. ": expected an array, got " .. describe(s.values))
    end
    local t, msg = S.trend(s.values)
    if not t then fail(who, "series." .. s.name .. ": " .. msg) end
    t.name = s.name
    -- The verdict per series uses the core's rule on that series alone.
    t.periodic = S.periodic({ t }, alpha, rel_tol)
    trends[#trends + 1] = t
    details[#details + 1] = t
    details[s.name] = t
  end
  local ok = S.periodic(trends, alpha, rel_tol)
  details.periodic = ok
  return ok, details
end

---------------------------------------------------------------------------
-- gait.reference
---------------------------------------------------------------------------

local function known_quantities()
  local names = {}
  for k in pairs(reference.quantities) do names[#names + 1] = k end
  table.sort(names)
  return table.concat(names, ", ")
end

local function known_gaits(quantity)
  local gaits, seen = {}, {}
  for _, r in ipairs(reference.rows) do
    if r[1] == quantity and not seen[r[2]] then
      seen[r[2]] = true
      gaits[#gaits + 1] = r[2]
    end
  end
  table.sort(gaits)
  return gaits
end

function M.reference(quantity, which_gait)
  local who = "gait.reference"
  if type(quantity) ~= "string" then
    fail(who, "expected a quantity name, got " .. describe(quantity)
              .. " (known: " .. known_quantities() .. ")")
  end
  local q = reference.quantities[quantity]
  if not q then
    fail(who, format("unknown quantity %q (known: %s)", quantity, known_quantities()))
  end
  local gaits = known_gaits(quantity)
  if which_gait == nil then
    if #gaits > 1 then
      fail(who, format("%s: give the gait (known for %s: %s)", quantity, quantity,
                       table.concat(gaits, ", ")))
    end
    which_gait = gaits[1]
  end
  local out = { quantity = quantity, gait = which_gait, label = q.label, units = q.units,
                to_si = q.to_si, si_units = q.si_units, figure = q.figure, note = q.note }
  for _, r in ipairs(reference.rows) do
    if r[1] == quantity and r[2] == which_gait then
      local law = { name = quantity, units = q.units }
      for k, v in pairs(r) do
        if type(k) == "string" then law[k] = v end
      end
      out[r[3]] = setmetatable(law, Law)
    end
  end
  if not out.data and not out.model then
    fail(who, format("%s: no reference for gait %s (known for %s: %s)", quantity,
                     describe(which_gait), quantity, table.concat(gaits, ", ")))
  end
  return out
end

---------------------------------------------------------------------------
-- Help
---------------------------------------------------------------------------

local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  help.register("gait.fit", "f = gait.fit(masses, values [, {level = 0.95, name =, units =}])",
    "Fits y = a M^b by least squares on log-log axes: f.a, f.b, f.r2, f.se_b, f.ci_b, "
    .. "f.n, f.residuals (ln y - ln fit); f:predict(M); print(f) shows the power law.")
  help.register("gait.trend", "t = gait.trend(values)",
    "Least-squares slope of a series against its index: t.slope, t.se, t.t, t.p "
    .. "(two-sided), t.change (over the window), t.rel_change (/ |mean|), t.n.")
  help.register("gait.periodic",
    "ok, details = gait.periodic({height = h, speed = u, ...} [, {alpha = 0.05, rel_tol = 1e-3}])",
    "Periodic when no series changes: for each, p >= alpha or |relative change over the "
    .. "window| < rel_tol. details[name] holds each series' trend and verdict.")
  help.register("gait.reference", "r = gait.reference(quantity [, gait])",
    "The paper's regressions for a quantity (k_vert, cot, ...): r.model, r.data "
    .. "(a, b, se_b or r2, reference), in the paper's units r.units; r.to_si converts a.")
  help.methods("f", Fit.__index, Fit)
  help.register("f:predict", "y = f:predict(M)", "the fitted (or the paper's) power law a M^b at mass M")
  help.register("f:plot", "f:plot([path | opts])", "the fitted line over the data on log-log axes")
  -- A reference law (gait.reference(q).model) shares the fit's predict.
  help.methods("f", Law.__index, Law)
end

-- Where mass M sits among rows sorted by their field `mass`: the indices
-- i <= j of the rows about it and the weight of j in log mass (i = j, w = 0
-- outside the rows: the end row).  The interpolation gait.allometric and
-- gait.starting share; not part of `gait`.
function M.log_bracket(rows, mass)
  local i, j, w = 1, 1, 0
  if mass >= rows[#rows].mass then
    i, j = #rows, #rows
  elseif mass > rows[1].mass then
    j = 2
    while rows[j].mass < mass do j = j + 1 end
    i = j - 1
    w = (math.log(mass) - math.log(rows[i].mass)) / (math.log(rows[j].mass) - math.log(rows[i].mass))
  end
  return i, j, w
end

return M
