-- gait.acceptance: whether a stored gait passes with margins, and survives
-- the model's nuisance parameters.
--
--   v = gait.acceptance(a, "trot" | "gallop", opts)   -- runs and certifies
--   v = gait.acceptance_judge(case)                  -- judges given results
--
-- A gait passes when its base run is at its Table 1 speed within 3 %; in the
-- trot, its (body-support) k_leg within 10 % of Farley et al.'s (1993)
-- 0.715 M^0.67 kN/m; and the base and each of four variants (dt / 2, ground
-- damping x 0.5 and x 2, ground stiffness x 0.8 for the whole run, the
-- paper's disturbance certified as a cycle of its own) are ok, periodic,
-- valid by the strict judgement (r.valid_strict: legs land at full length
-- and still, a gallop gallops) and stable (max |multiplier| <= 0.95), with
-- each measure of the gait within 5 % of the base run's: trot F, k_leg,
-- k_vert, stride frequency; gallop F/Mg, stride frequency, hind-limb
-- excursion, fore-limb duty factor.
--
-- A case (what gait.acceptance_judge takes) is { gait =, mass =, speed =
-- (Table 1), base = outcome, variants = { name = outcome } } with an
-- outcome { status =, periodic =, valid =, max_multiplier =, speed =,
-- <measures> } (valid: the strict verdict).  The verdict: { passes =,
-- checks = { { name =, pass =, value =, bound =, margin = }, ... } } with
-- margin = bound - |value| (>= 0 passes), in the check's own units.
local run = require "gait.run"
local cycle = require "gait.cycle"

local A = {}

A.bounds = { speed = 0.03, k_leg = 0.10, multiplier = 0.95, variant = 0.05 }

A.measures = {
  trot = { "peak_force", "k_leg", "k_vert", "stride_frequency" },
  gallop = { "force_per_weight", "stride_frequency", "hind_excursion", "fore_duty_factor" },
}

-- The variants, in the order of the report: how each changes the animal
-- (a copy) and the options of its run and cycle.
A.variants = {
  { name = "dt/2", apply = function(_, o) o.dt = o.dt / 2 end },
  { name = "damping x0.5", apply = function(a) a.ground.damping = a.ground.damping * 0.5
      if a.ground.damping_x then a.ground.damping_x = a.ground.damping_x * 0.5 end end },
  { name = "damping x2", apply = function(a) a.ground.damping = a.ground.damping * 2
      if a.ground.damping_x then a.ground.damping_x = a.ground.damping_x * 2 end end },
  { name = "stiffness x0.8", apply = function(a) a.ground.stiffness = a.ground.stiffness * 0.8
      if a.ground.stiffness_x then a.ground.stiffness_x = a.ground.stiffness_x * 0.8 end end },
}

local function finite(x) return type(x) == "number" and x == x and x > -math.huge and x < math.huge end

local function rel(x, ref)
  if not (finite(x) and finite(ref)) or ref == 0 then return math.huge end
  return (x - ref) / ref
end

-- The checks every outcome must pass, named after the outcome.
local function outcome_checks(checks, label, o)
  local function add(name, pass, value, bound, margin)
    checks[#checks + 1] = { name = label .. ": " .. name, pass = pass and true or false, value = value,
                            bound = bound, margin = margin }
  end
  add("ok", o.status == "ok", o.status)
  add("periodic", o.periodic == true, o.periodic)
  add("valid", o.valid == true, o.valid)
  local mu = o.max_multiplier
  add("max|multiplier|", finite(mu) and mu <= A.bounds.multiplier, mu, A.bounds.multiplier,
      finite(mu) and A.bounds.multiplier - mu or -math.huge)
end

function A.judge(case)
  if type(case) ~= "table" then error("gait.acceptance_judge: expected a case table, got " .. type(case), 2) end
  local g = case.gait
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("gait.acceptance_judge: gait: expected \"trot\" or \"gallop\", got %s", tostring(g)), 2)
  end
  if type(case.base) ~= "table" then error("gait.acceptance_judge: base: expected an outcome table", 2) end
  local checks, base = {}, case.base
  local du = rel(base.speed, case.speed)
  checks[#checks + 1] = { name = "base: speed against Table 1", pass = math.abs(du) <= A.bounds.speed,
                          value = du, bound = A.bounds.speed, margin = A.bounds.speed - math.abs(du) }
  if g == "trot" then
    local dk = rel(base.k_leg, run.farley_k_leg(case.mass))
    checks[#checks + 1] = { name = "base: k_leg against Farley et al. 1993", pass = math.abs(dk) <= A.bounds.k_leg,
                            value = dk, bound = A.bounds.k_leg, margin = A.bounds.k_leg - math.abs(dk) }
  end
  outcome_checks(checks, "base", base)
  for _, v in ipairs(A.variants) do
    local o = case.variants and case.variants[v.name]
    if type(o) ~= "table" then
      checks[#checks + 1] = { name = v.name .. ": run", pass = false, value = "missing" }
    else
      outcome_checks(checks, v.name, o)
      for _, k in ipairs(A.measures[g]) do
        local d = rel(o[k], base[k])
        checks[#checks + 1] = { name = v.name .. ": " .. k .. " against the base", pass = math.abs(d) <= A.bounds.variant,
                                value = d, bound = A.bounds.variant, margin = A.bounds.variant - math.abs(d) }
      end
    end
  end
  local passes = true
  for _, c in ipairs(checks) do passes = passes and c.pass end
  return { passes = passes, checks = checks }
end

-- One outcome: the 20-stride run and the cycle certificate of animal a.
local function outcome(a, g, o)
  local r = run.run(a, g, { strides = 20, dt = o.dt })
  local out = { status = r.status, reason = r.reason, periodic = r.periodic, valid = r.valid_strict,
                valid_old = r.valid, speed = r.speed, validity = r.validity }
  for _, k in ipairs(A.measures[g]) do out[k] = r[k] end
  if o.cycle ~= false and r.status == "ok" then
    local ok, c = pcall(cycle.cycle, a, g, { dt = o.dt, threads = o.threads })
    if ok and c.found then out.max_multiplier = c.max_multiplier
    else out.cycle_reason = ok and c.reason or tostring(c) end
  end
  return out
end

-- opts: cycle (false: no certificates, every max|multiplier| check then
-- fails), threads (of the cycles' maps).
function A.acceptance(a, g, opts)
  if type(a) ~= "table" or a.leg_length == nil then
    error("gait.acceptance: expected an animal (gait.animal), got " .. type(a), 2)
  end
  if g ~= "trot" and g ~= "gallop" then
    error(string.format("gait.acceptance: gait: expected \"trot\" or \"gallop\", got %s", tostring(g)), 2)
  end
  opts = opts or {}
  local case = { gait = g, mass = a.mass, speed = a[g].speed, variants = {} }
  case.base = outcome(a, g, { dt = a.dt, cycle = opts.cycle, threads = opts.threads })
  for _, v in ipairs(A.variants) do
    local b = a:copy()
    local o = { dt = a.dt, cycle = opts.cycle, threads = opts.threads }
    v.apply(b, o)
    case.variants[v.name] = outcome(b, g, o)
  end
  local verdict = A.judge(case)
  verdict.case = case
  return verdict
end

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.acceptance", "v = gait.acceptance(animal, gait, opts)",
    "a stored gait's strict acceptance: speed within 3 %, trot k_leg within 10 % of Farley's, valid, periodic and stable in dt/2, ground damping x0.5 and x2, stiffness x0.8, measures within 5 % of the base",
    "opts: cycle (false: no certificates), threads; v.passes, v.checks[i] = {name, pass, value, bound, margin}")
  pcall(help.register, "gait.acceptance_judge", "v = gait.acceptance_judge(case)",
    "judges a case {gait, mass, speed, base, variants} of given outcomes by gait.acceptance's rules")
end

return A
