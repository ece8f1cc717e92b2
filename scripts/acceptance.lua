-- scripts/acceptance.lua: the stored gaits against the strict acceptance.
--
--   gait scripts/acceptance.lua [--full] [--no-cycle] [animal ...]
--
-- For every animal and gait, gait.acceptance (lua/gait/acceptance.lua):
-- the base run and its four variants (dt/2, ground damping x0.5 and x2,
-- ground stiffness x0.8), each run 20 strides and certified by gait.cycle.
-- One line per gait: the verdict, the speed and k_leg errors, whether the
-- base is a gallop by gait_classify_gallop (flight, gaps, duty factor),
-- and per variant its state (ok/periodic/valid, max |multiplier|, the
-- largest measure change from the base); then the failed checks by name
-- with their margins (bound - |value|; negative fails).  --full lists
-- every check.
local gait = rawget(_G, "gait") or require "gait"

local full, cycle, names = false, true, {}
for _, a in ipairs(arg) do
  if a == "--full" then full = true
  elseif a == "--no-cycle" then cycle = false
  elseif a:sub(1, 1) == "-" then io.stderr:write("acceptance.lua: unknown option ", a, "\n"); os.exit(1)
  else names[#names + 1] = a end
end
if #names == 0 then names = gait.paper_animals end

local rules = gait.acceptance_rules

local function pct(x) return type(x) == "number" and x == x and string.format("%+.1f%%", 100 * x) or "-" end
local function num(x, f) return type(x) == "number" and x == x and string.format(f or "%.3f", x) or "-" end

local function describe(o, g, base)
  if o.status ~= "ok" then return o.status end
  local flags = (o.periodic and "P" or "p") .. (o.valid and "V" or "v")
  local worst = 0
  for _, k in ipairs(rules.measures[g]) do
    if base and base[k] and o[k] then worst = math.max(worst, math.abs((o[k] - base[k]) / base[k])) end
  end
  return string.format("%s mu %s d %s", flags, num(o.max_multiplier, "%.2f"), base and pct(worst) or "")
end

local function why_invalid(o, g)
  local v = o.validity
  if not v then return "" end
  local out = {}
  if not v.landing then
    out[#out + 1] = string.format("lands %.2f%% short or %.3f sqrt(gL0) lengthening", 100 * v.length_error, v.length_rate_max)
  end
  if g == "gallop" and v.gallop and not v.gallop.gallop then
    local c = v.gallop
    local bad = {}
    if not c.running then bad[#bad + 1] = string.format("duty %.3f", c.duty_max) end
    if not c.flight then bad[#bad + 1] = string.format("flight %.3f", c.flight_min) end
    if not c.order then bad[#bad + 1] = "order" end
    if not c.gaps then bad[#bad + 1] = string.format("gap %.3f", c.gap_min) end
    if not c.lags then bad[#bad + 1] = string.format("lag %.3f", c.lag_min) end
    out[#out + 1] = "not a gallop (" .. table.concat(bad, ", ") .. ")"
  end
  if not o.valid_old then
    local old = {}
    for _, k in ipairs{ "touchdowns_retracting", "full_length", "clearance", "distinct_footfalls", "gallop_order" } do
      if v[k] == false then old[#old + 1] = k end
    end
    if v.period2 then old[#old + 1] = "period2" end
    if g == "trot" and v.pair_phase and math.abs(v.pair_phase - 0.5) >= 0.1 then
      old[#old + 1] = string.format("pair_phase %.3f", v.pair_phase)
    end
    out[#out + 1] = "invalid by valid too (" .. table.concat(old, ", ") .. ")"
  end
  if o.cycle_reason then out[#out + 1] = "no cycle: " .. o.cycle_reason end
  return table.concat(out, "; ")
end

local header = { "animal", "gait", "verdict", "speed", "k_leg", "base" }
for _, v in ipairs(rules.variants) do header[#header + 1] = v.name end
print(string.format("%-11s %-6s %-7s %-7s %-7s %-20s" .. string.rep(" %-22s", #rules.variants), table.unpack(header)))
local summary = {}
for _, name in ipairs(names) do
  local a = gait.animal(name)
  for _, g in ipairs{ "trot", "gallop" } do
    local v = gait.acceptance(a, g, { cycle = cycle })
    local case = v.case
    local dk = g == "trot" and case.base.k_leg and (case.base.k_leg - gait.farley_k_leg(a.mass)) / gait.farley_k_leg(a.mass)
    local cols = { name, g, v.passes and "passes" or "fails", pct((case.base.speed or 0 / 0) / a[g].speed - 1),
                   g == "trot" and pct(dk) or "", describe(case.base, g) }
    for _, var in ipairs(rules.variants) do cols[#cols + 1] = describe(case.variants[var.name], g, case.base) end
    print(string.format("%-11s %-6s %-7s %-7s %-7s %-20s" .. string.rep(" %-22s", #rules.variants), table.unpack(cols)))
    local failed = {}
    for _, c in ipairs(v.checks) do
      if full or not c.pass then
        failed[#failed + 1] = string.format("    %s %-48s value %-10s margin %s", c.pass and "pass" or "FAIL", c.name,
          type(c.value) == "number" and num(c.value, "%.4g") or tostring(c.value),
          type(c.margin) == "number" and num(c.margin, "%+.4g") or "-")
      end
    end
    local inv = why_invalid(case.base, g)
    if inv ~= "" then failed[#failed + 1] = "    base: " .. inv end
    for _, var in ipairs(rules.variants) do
      local o = case.variants[var.name]
      local why = (o.status ~= "ok" and (o.status .. ": " .. tostring(o.reason))) or why_invalid(o, g)
      if why ~= "" and why ~= inv then failed[#failed + 1] = "    " .. var.name .. ": " .. why end
    end
    summary[#summary + 1] = { name .. " " .. g, failed }
  end
end
print("")
print("P/p periodic or not, V/v valid_strict or not, mu max |multiplier|, d largest change of the gait's measures from the base")
for _, s in ipairs(summary) do
  print(s[1] .. ":")
  for _, l in ipairs(s[2]) do print(l) end
end
