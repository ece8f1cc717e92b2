-- scripts/gaits.lua: where the twelve stored gaits stand.
--
--   gait scripts/gaits.lua [--no-cycle] [animal ...]
--
-- For every animal and gait: the 20-stride run (status, periodic, valid,
-- mean speed against Table 1, k_leg against Farley et al.'s 0.715 M^0.67
-- kN/m in the trot) and, unless --no-cycle, the limit cycle's largest
-- Floquet multiplier (gait.cycle).  "passes" is tests/gaits.lua's
-- acceptance: ok, periodic, valid, speed within 5 %, k_leg within 15 %;
-- "stable" is tests/cycle.lua's.
local gait = rawget(_G, "gait") or require "gait"

local with_cycle, names = true, {}
for _, a in ipairs(arg) do
  if a == "--no-cycle" then with_cycle = false
  elseif a:sub(1, 1) == "-" then io.stderr:write("gaits.lua: unknown option ", a, "\n"); os.exit(1)
  else names[#names + 1] = a end
end
if #names == 0 then names = gait.paper_animals end

local function pct(x) return x and x == x and string.format("%+.1f %%", 100 * x) or "-" end

print(string.format("%-12s %-6s %-11s %-8s %-6s %-10s %-10s %-9s %-8s %s", "animal", "gait", "status",
  "periodic", "valid", "speed", "k_leg", "max|mu|", "stable", "verdict"))
for _, name in ipairs(names) do
  local a = gait.animal(name)
  for _, g in ipairs{ "trot", "gallop" } do
    local r = gait.run(a, g, { strides = 20 })
    local passes, du, dk = gait.accepts(a, g, r)
    local mu, stable = "-", "-"
    if with_cycle and r.status == "ok" then
      local c = gait.cycle(a, g)
      if c.found then mu, stable = string.format("%.3f", c.max_multiplier), tostring(c.stable)
      else mu = "none" end
    end
    print(string.format("%-12s %-6s %-11s %-8s %-6s %-10s %-10s %-9s %-8s %s", name, g, r.status,
      tostring(r.periodic), tostring(r.valid), pct(du), g == "trot" and pct(dk) or "", mu, stable,
      passes and "passes" or "pending"))
  end
end
