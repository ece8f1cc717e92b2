-- The acceptance test of the stored gaits: every animal trots and gallops
-- 20 strides, upright and periodic by the paper's test, at its Table 1
-- speed (within 5 %); in the trot its k_leg lies within 15 % of Farley et
-- al.'s (1993) 0.715 M^0.67 kN/m, from the body-support force (gait.accepts'
-- measure; a trot still in tests/data/strict_pending.lua, of 2026-12-20,
-- by the ground-force peak it was searched by: the large dog's trot found
-- by the strict recipe meets Farley's on the legs' force within 1.4 %
-- while its ground-force peak, the damper's touchdown transient, gives
-- 19 % more: doc/research-log.md, 2026-12-24); every
-- run is a valid gait (touchdowns
-- while retracting, full legs at touchdown, diagonal pairs half a stride
-- apart in the trot, four distinct footfalls in the gallop).
--
-- Gaits listed in tests/data/pending.lua have no stored parameter set that
-- passes yet; they are skipped with its reason.
local T = require "gait.test"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local pending = dofile(here .. "/data/pending.lua")
local strict_pending = dofile(here .. "/data/strict_pending.lua")
local animals = gait.paper_animals

local function farley(mass) return 715 * mass ^ 0.67 end  -- N/m

for _, name in ipairs(animals) do
  for _, g in ipairs{ "trot", "gallop" } do
    T.test(name .. " " .. g .. ": 20 periodic strides at the Table 1 speed", function()
      if pending[name] and pending[name][g] then T.skip(name .. " " .. g .. ": " .. pending[name][g]) end
      local a = gait.animal(name)
      local r = gait.run(a, g, { strides = 20 })
      T.equal(r.status, "ok", r.reason)
      T.truthy(r.periodic, "periodic (p: height " .. tostring(r.p_values.height) .. ", speed " ..
        tostring(r.p_values.speed) .. ", pitch " .. tostring(r.p_values.pitch) .. ")")
      T.rel(r.speed, a[g].speed, 0.05, "mean speed against Table 1")
      T.truthy(r.valid, "a valid gait")
      if g == "trot" then
        local old = strict_pending[name] and strict_pending[name][g]
        T.rel(old and r.k_leg_ground or r.k_leg, farley(a.mass), 0.15,
          "k_leg (" .. (old and "ground force" or "body support") .. ") against Farley et al. 1993")
      end
    end)
  end
end

-- The strict acceptance (gait.acceptance: margins, the landing and gallop
-- checks, four nuisance variants each certified stable), for the gaits
-- that have left tests/data/strict_pending.lua.
for _, name in ipairs(animals) do
  for _, g in ipairs{ "trot", "gallop" } do
    T.test(name .. " " .. g .. ": the strict acceptance, dt/2 and the ground variants included", function()
      if strict_pending[name] and strict_pending[name][g] then
        T.skip(name .. " " .. g .. " (strict): " .. strict_pending[name][g])
      end
      -- Under the sanitizers one animal's two gaits walk the acceptance's
      -- code (five runs, five certificates each); the plain run judges all.
      if os.getenv("GAIT_SANITIZED") == "1" and name ~= "goat" then
        T.skip(name .. " " .. g .. " (strict): judged by the plain run; under the sanitizers only the goat's")
      end
      local v = gait.acceptance(gait.animal(name), g)
      local failed = {}
      for _, c in ipairs(v.checks) do
        if not c.pass then failed[#failed + 1] = c.name .. " (" .. tostring(c.value) .. ")" end
      end
      T.truthy(v.passes, table.concat(failed, "; "))
    end)
  end
end
