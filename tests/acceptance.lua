-- The strict acceptance (gait.acceptance_judge) on constructed outcomes
-- whose margins are worked out here.  The stored gaits are reported by
-- scripts/acceptance.lua; they await a search under these rules.
local T = require "gait.test"

local mass = 10
local farley = 715 * mass ^ 0.67

local function trot_outcome(over)
  local o = { status = "ok", periodic = true, valid = true, max_multiplier = 0.6, speed = 2.0,
              peak_force = 500, k_leg = farley, k_vert = 3 * farley, stride_frequency = 2.5 }
  for k, v in pairs(over or {}) do o[k] = v end
  return o
end

local function trot_case(base, variant_over)
  local variants = {}
  for _, v in ipairs(gait.acceptance_rules.variants) do
    variants[v.name] = trot_outcome(variant_over and variant_over[v.name])
  end
  return { gait = "trot", mass = mass, speed = 2.0, base = base or trot_outcome(), variants = variants }
end

local function check(v, name)
  for _, c in ipairs(v.checks) do if c.name == name then return c end end
  error("no check named " .. name)
end

T.test("acceptance: an outcome inside every bound passes, each margin as worked out", function()
  local base = trot_outcome{ speed = 2.0 * 1.02 }
  local v = gait.acceptance_judge(trot_case(base, { ["damping x2"] = { stride_frequency = 2.5 * 1.04 } }))
  T.equal(v.passes, true)
  T.near(check(v, "base: speed against Table 1").margin, 0.01, 1e-12)
  T.near(check(v, "base: k_leg against Farley et al. 1993").margin, 0.10, 1e-12)
  T.near(check(v, "base: max|multiplier|").margin, 0.35, 1e-12)
  T.near(check(v, "damping x2: stride_frequency against the base").margin, 0.01, 1e-12)
end)

T.test("acceptance: 4 % off the Table 1 speed, 11 % off Farley's k_leg fail", function()
  local v = gait.acceptance_judge(trot_case(trot_outcome{ speed = 2.08 }))
  T.equal(v.passes, false)
  T.equal(check(v, "base: speed against Table 1").pass, false)
  T.near(check(v, "base: speed against Table 1").margin, -0.01, 1e-12)
  v = gait.acceptance_judge(trot_case(trot_outcome{ k_leg = farley * 1.11 }))
  T.equal(check(v, "base: k_leg against Farley et al. 1993").pass, false)
  T.equal(v.passes, false)
end)

T.test("acceptance: a variant 6 % off the base, unstable, invalid or diverged fails", function()
  local cases = {
    { { ["stiffness x0.8"] = { k_vert = 3 * farley * 1.06 } }, "stiffness x0.8: k_vert against the base" },
    { { ["dt/2"] = { max_multiplier = 0.96 } }, "dt/2: max|multiplier|" },
    { { ["damping x0.5"] = { valid = false } }, "damping x0.5: valid" },
    { { ["damping x2"] = { status = "diverged" } }, "damping x2: ok" },
    { { ["damping x2"] = { periodic = false } }, "damping x2: periodic" },
  }
  for _, c in ipairs(cases) do
    local v = gait.acceptance_judge(trot_case(nil, c[1]))
    T.equal(v.passes, false, c[2])
    T.equal(check(v, c[2]).pass, false, c[2])
  end
  local v = gait.acceptance_judge(trot_case(nil, { ["stiffness x0.8"] = { k_vert = 3 * farley * 1.04 } }))
  T.equal(v.passes, true, "4 % off the base is inside")
end)

T.test("acceptance: the gallop is judged by F/Mg, frequency, hind excursion, fore duty factor; no k_leg", function()
  local function o(over)
    local t = { status = "ok", periodic = true, valid = true, max_multiplier = 0.8, speed = 4.0,
                force_per_weight = 1.0, stride_frequency = 2.0, hind_excursion = 0.8, fore_duty_factor = 0.3 }
    for k, x in pairs(over or {}) do t[k] = x end
    return t
  end
  local variants = {}
  for _, v in ipairs(gait.acceptance_rules.variants) do variants[v.name] = o() end
  variants["dt/2"] = o{ fore_duty_factor = 0.3 * 0.94 }
  local v = gait.acceptance_judge{ gait = "gallop", mass = mass, speed = 4.0, base = o(), variants = variants }
  T.equal(v.passes, false)
  T.equal(check(v, "dt/2: fore_duty_factor against the base").pass, false)
  for _, c in ipairs(v.checks) do T.truthy(not c.name:find("k_leg"), c.name) end
  variants["dt/2"] = o()
  T.equal(gait.acceptance_judge{ gait = "gallop", mass = mass, speed = 4.0, base = o(), variants = variants }.passes, true)
end)

T.test("acceptance: a missing variant and a missing multiplier fail", function()
  local case = trot_case()
  case.variants["dt/2"] = nil
  T.equal(gait.acceptance_judge(case).passes, false)
  T.equal(gait.acceptance_judge(trot_case(trot_outcome{ max_multiplier = false })).passes, false)
end)
