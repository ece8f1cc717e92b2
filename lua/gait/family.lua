-- gait.family: one gait's limit cycle followed along a parameter at a held
-- speed, each point certified by its Floquet multipliers, and where the
-- stable, valid family ends.
--
--   f = gait.family(a, "trot" | "gallop", { param =, from =, to =, points = N })
--   f.points[i]: value, found, max_multiplier, stable, valid, failing, speed,
--                k_leg, k_vert, stride_frequency, duty_factor (per leg),
--                cot, cot_work, ...
--   f.boundary = { value =, kind = "unstable" | "invalid" | "none", side = "from" | "to" }
--   print(f); f:csv(path); f:plot{ output = "x.png" }
--
-- param: "k_leg" (a factor on both limb springs, fore.stiffness and
-- hind.stiffness), "stride_frequency" (gallop: a factor on the clock's
-- frequency, 1 / gallop.period), or a parameter path as in gait.search
-- ("trot.delay", "fore.stiffness", "pd.leg"), in its own units.
--
-- The walk (what gait.continue does, with the speed held): the first cycle
-- is found at the animal's own value (the base) from its own start; the
-- grid of `points` values from `from` to `to` is then walked outward from
-- the grid point nearest the base, each point's cycle found by Newton from
-- the last one's (gait.cycle with its run_state, settle = 0).  At every
-- point the stance target speeds (fore_target and hind_target, by one
-- factor) are re-solved by a secant until the cycle's speed is the target
-- (opts.speed, default the base cycle's own speed) to opts.speed_tolerance
-- (relative, 1e-3); the factor is predicted from the last two points.  A
-- point whose cycle is lost is retried once from half the step; if that
-- fails too, the family has ended on that side and the points beyond are
-- reported not found.  Unstable and invalid cycles are followed on (Newton
-- needs no stability), so a curve of max |multiplier| shows the crossing.
--
-- The boundary: the end of the stable, valid run of points that holds the
-- base (the grid point nearest it), on the `from` side if it ends there,
-- else on the `to` side (f.boundaries holds both; each also has the
-- final bracket's values good and bad and their points, good_point and
-- bad_point).  It is located by
-- bisection between the last good and the first bad point to
-- opts.tolerance (relative to the value, default 0.002); where the bad side
-- is unstable the crossing of max |multiplier| through opts.stable_below
-- (default 1) is interpolated linearly between the bracket's two cycles.
-- kind "invalid" covers a cycle that is not a valid gait and one that is
-- lost (failing = { "found" }).
--
-- The reference hopper (gait.cycle_hopper) is a family too: a = { restitution
-- =, lift =, lift_gain = }, g = "hopper", param one of those three.
--
-- opts: param, from, to, points (25), stable_below (1), threads (all CPUs,
-- at most 16: each certificate's Jacobian is spread over them; the points
-- follow one another, each from the last), speed, speed_tolerance,
-- tolerance, max_speed_iter (8), and gait.cycle's fd_step, tolerance of the
-- cycle (cycle_tolerance), check_strides, dt.
--
-- Ctrl-C stops the walk: f.interrupted is true and f.points holds the
-- points done so far.
local core = require "gait.core"
local cycle = require "gait.cycle"
local problem = require "gait.problem"
local run = require "gait.run"
local files = require "gait.files"
local plot = require "gait.plot"

local M = {}
local format = string.format

local Family = { __name = "gait.family" }
Family.__index = Family

-- The data lines the ratios are taken against.
-- Farley, Glasheen & McMahon (1993): k_leg = 0.715 M^0.67 kN/m.
-- Heglund, Taylor & McMahon (1974): stride frequency at the trot-gallop
-- transition 269 M^-0.14 /min, the gallop's line in Herr, Huang & McMahon
-- (2002, Fig. 3A) and the top of the trot's range.  Heglund & Taylor (1988,
-- abstract) find the frequencies at every equivalent speed of the trot and
-- gallop but the slowest trot scaling with about M^-0.15, the same slope;
-- their preferred-trot coefficient could not be checked here, so the trot
-- is measured against the transition line too (a trot at its preferred
-- speed sits below it).
function M.stride_frequency_line(mass) return 269 * mass ^ -0.14 / 60 end

local function cpus()
  local ok, list = pcall(function() return core._bench.cpus() end)
  local n = ok and type(list) == "table" and #list or 2
  return math.max(1, math.min(16, n))
end

local known = {
  param = true, from = true, to = true, points = true, stable_below = true, threads = true,
  speed = true, speed_tolerance = true, tolerance = true, max_speed_iter = true,
  fd_step = true, cycle_tolerance = true, check_strides = true, dt = true,
}

-- The names of a cycle's failed validity checks, as a run's validity
-- names them.
local function failing_checks(c, g)
  local v = c.validity
  if not c.found then return { "found" } end
  if not v then return { "measured" } end
  local out = {}
  for _, k in ipairs{ "touchdowns_retracting", "full_length", "clearance", "distinct_footfalls", "gallop_order" } do
    if v[k] == false then out[#out + 1] = k end
  end
  if g == "trot" and v.pair_phase and math.abs(v.pair_phase - 0.5) >= 0.1 then out[#out + 1] = "pair_phase" end
  if v.period2 then out[#out + 1] = "period2" end
  if #out == 0 and not v.valid then out[#out + 1] = "footfalls" end
  return out
end

---------------------------------------------------------------------------
-- The systems a family walks: solve(value, from) -> point, solution
---------------------------------------------------------------------------

local function hopper_system(spec, opts)
  local base = { restitution = spec.restitution, lift = spec.lift, lift_gain = spec.lift_gain or 0 }
  if base[opts.param] == nil then
    error(format("gait.family: param: the hopper's parameters are restitution, lift and lift_gain, got %q", tostring(opts.param)), 3)
  end
  local sys = { base = base[opts.param], name = "hopper", gait = "hopper" }
  function sys.apply(spec2, value) spec2[opts.param] = value end
  function sys.solve(value, from)
    local o = { restitution = base.restitution, lift = base.lift, lift_gain = base.lift_gain,
                threads = opts.threads, fd_step = opts.fd_step, tolerance = opts.cycle_tolerance }
    o[opts.param] = value
    local e, k = o.restitution, o.lift_gain
    o.height = from and from.height or o.lift / math.max(1 - e * e + k, 1e-3)
    local ok, c = pcall(cycle.cycle_hopper, o)
    if not ok then
      return { value = value, found = false, stable = false, valid = false, failing = { "found" }, reason = tostring(c) }
    end
    local p = { value = value, found = c.found, residual = c.residual, period = c.period,
                max_multiplier = c.max_multiplier, multipliers = c.multipliers, valid = c.found,
                failing = c.found and {} or { "found" }, reason = c.reason, height = c.x and c.x[1] }
    p.stable = c.found and c.max_multiplier < opts.stable_below
    return p, c.found and { height = c.x[1] } or nil, c.reason
  end
  return sys
end

local function animal_system(a0, g, opts)
  if type(a0[g]) ~= "table" then error(format("gait.family: the animal %s has no %s parameters", tostring(a0.name), g), 3) end
  local a = a0:copy()
  local P = a[g]
  -- set_on(b, v): the parameter at v on the animal b, the family's own
  -- copy a or one fam:apply moves.
  local set_on, base
  if opts.param == "k_leg" then
    local kf, kh = a.fore.stiffness, a.hind.stiffness
    base = 1
    set_on = function(b, v) b.fore.stiffness, b.hind.stiffness = kf * v, kh * v end
  elseif opts.param == "stride_frequency" then
    if g ~= "gallop" then error('gait.family: param "stride_frequency" is the gallop\'s clock; for the trot follow "trot.delay" or "k_leg"', 3) end
    if type(P.period) ~= "number" then error("gait.family: the gallop has no clock period to scale", 3) end
    local T0 = P.period
    base = 1
    set_on = function(b, v) b[g].period = T0 / v end
  else
    local name = opts.param
    local top, rest = name:match("^(%a+)%.(.+)$")
    if top == g then name = rest end
    local t, k = problem.slot(a, g, name)
    if type(t) ~= "table" or type(t[k]) ~= "number" then
      error(format("gait.family: param: expected \"k_leg\", \"stride_frequency\" or the path of a number of the %s, got %q", g, tostring(opts.param)), 3)
    end
    base = t[k]
    set_on = function(b, v)
      local tb, kb = problem.slot(b, g, name)
      tb[kb] = v
    end
  end
  local function set(v) set_on(a, v) end
  local ft, ht = P.fore_target, P.hind_target
  local function targets(s) P.fore_target, P.hind_target = ft * s, ht * s end
  local farley = run.farley_k_leg(a.mass)
  local line = M.stride_frequency_line(a.mass)
  local sys = { base = base, name = a.name, gait = g, mass = a.mass, farley_k_leg = farley, line = line, cycles = 0 }
  local vtarget
  function sys.apply(b, value, s)
    set_on(b, value)
    b[g].fore_target, b[g].hind_target = ft * (s or 1), ht * (s or 1)
  end

  local function certify(state, settle)
    local o = { state = state, settle = settle, threads = opts.threads, fd_step = opts.fd_step,
                tolerance = opts.cycle_tolerance, check_strides = opts.check_strides, dt = opts.dt }
    sys.cycles = sys.cycles + 1
    local c = cycle.cycle(a, g, o)
    -- The binding consumes Ctrl-C and returns what it has; the walk must
    -- stop too, whether Newton or the check strides were cut.
    if tostring(c.reason or ""):find("interrupt") or tostring(c.check_reason or ""):find("interrupt") then
      sys.interrupted = true
    end
    return c
  end

  local function point_of(value, c, s)
    local p = { value = value, found = c.found, residual = c.residual, period = c.found and c.period or nil,
                max_multiplier = c.found and c.max_multiplier or nil, multipliers = c.found and c.multipliers or nil,
                reason = c.reason,
                speed = c.speed, target_speed = vtarget, target_factor = s,
                fore_target = ft * s, hind_target = ht * s }
    p.valid = c.found and c.valid or false
    p.stable = c.found and c.max_multiplier ~= nil and c.max_multiplier < opts.stable_below or false
    p.failing = failing_checks(c, g)
    p.validity = c.found and c.validity or nil
    if c.found and c.measured and c.measured > 0 then
      p.k_leg, p.k_vert, p.stride_frequency = c.k_leg, c.k_vert, c.stride_frequency
      p.duty_factor, p.cot, p.cot_work = c.duty_factors, c.cot, c.cot_work
      if p.k_leg then p.k_leg_ratio = p.k_leg / farley end
      if p.stride_frequency then p.stride_frequency_ratio = p.stride_frequency / line end
    end
    if c.found then p.state = c.run_state end
    return p
  end

  -- The cycle at value with its speed held: a secant on the targets' factor.
  -- from = { state =, s =, slope = } of the last point; s0 its prediction.
  function sys.solve(value, from, s0)
    set(value)
    local s = s0 or from.s
    targets(s)
    local c = certify(from.state, 0)
    if not c.found then return point_of(value, c, s), nil, c.reason end
    local slope = from.slope or (c.speed / s)
    local tol = opts.speed_tolerance * math.abs(vtarget)
    local prev_s, prev_v
    for _ = 1, opts.max_speed_iter do
      local err = c.speed - vtarget
      if math.abs(err) <= tol then break end
      if prev_s and c.speed ~= prev_v then
        local sl = (c.speed - prev_v) / (s - prev_s)
        if sl > 0 and sl == sl then slope = sl end
      end
      prev_s, prev_v = s, c.speed
      local step = -err / slope
      -- At most a fifth of the factor per step: a cycle moved further is
      -- seldom found again from the last one.
      local cap = 0.2 * s
      if step > cap then step = cap elseif step < -cap then step = -cap end
      s = s + step
      targets(s)
      local cn = certify(c.run_state, 0)
      if not cn.found then
        targets(prev_s)
        return point_of(value, cn, s), nil, cn.reason
      end
      c = cn
    end
    local p = point_of(value, c, s)
    if math.abs(c.speed - vtarget) > tol then
      p.reason = format("speed %.5g m/s, not held at %.5g m/s", c.speed, vtarget)
    end
    return p, { state = c.run_state, s = s, slope = slope }, c.reason
  end

  -- The first cycle: at the animal's own value, from its own start.
  function sys.start()
    set(base)
    targets(1)
    local c = certify(nil, nil)
    if not c.found then return nil, c.reason end
    vtarget = opts.speed or c.speed
    if opts.speed then
      local p, sol, why = sys.solve(base, { state = c.run_state, s = 1 }, 1)
      if not sol then return nil, why end
      return p, sol
    end
    return point_of(base, c, 1), { state = c.run_state, s = 1, slope = c.speed }
  end
  return sys
end

---------------------------------------------------------------------------
-- The walk
---------------------------------------------------------------------------

local function good(p) return p and p.found and p.valid and p.stable end

local function kind_of(p)
  if p.found and p.valid and not p.stable then return "unstable" end
  return "invalid"
end


function M.family(a, g, opts)
  if type(opts) ~= "table" then error("gait.family: opts: expected a table { param =, from =, to = }, got " .. type(opts), 2) end
  for k in pairs(opts) do
    if not known[k] then error("gait.family: opts: unknown option '" .. tostring(k) .. "'", 2) end
  end
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  if type(o.param) ~= "string" then error("gait.family: param: expected a parameter name, got " .. type(o.param), 2) end
  if type(o.from) ~= "number" or type(o.to) ~= "number" or o.from == o.to or o.from ~= o.from or o.to ~= o.to then
    error(format("gait.family: from, to: expected two different numbers, got %s and %s", tostring(o.from), tostring(o.to)), 2)
  end
  o.points = o.points or 25
  if math.type(o.points) ~= "integer" or o.points < 2 or o.points > 10000 then
    error("gait.family: points: expected a whole number from 2 to 10000, got " .. tostring(o.points), 2)
  end
  o.stable_below = o.stable_below or 1
  if type(o.stable_below) ~= "number" or not (o.stable_below > 0) then
    error("gait.family: stable_below: expected a positive number, got " .. tostring(o.stable_below), 2)
  end
  o.threads = o.threads or cpus()
  if math.type(o.threads) ~= "integer" or o.threads < 1 or o.threads > 16 then
    error("gait.family: threads: expected a whole number from 1 to 16, got " .. tostring(o.threads), 2)
  end
  o.speed_tolerance = o.speed_tolerance or 1e-3
  o.tolerance = o.tolerance or 0.002
  o.max_speed_iter = o.max_speed_iter or 8
  if o.speed ~= nil and not (type(o.speed) == "number" and o.speed > 0) then
    error("gait.family: speed: expected a positive speed in m/s, got " .. tostring(o.speed), 2)
  end
  local sys
  if g == "hopper" then
    if type(a) ~= "table" or type(a.restitution) ~= "number" or type(a.lift) ~= "number" then
      error("gait.family: the hopper: expected { restitution =, lift = [, lift_gain =] }", 2)
    end
    sys = hopper_system(a, o)
  else
    if type(a) ~= "table" or a.leg_length == nil then error("gait.family: expected an animal (gait.animal), got " .. type(a), 2) end
    if g ~= "trot" and g ~= "gallop" then error('gait.family: gait: expected "trot" or "gallop", got ' .. tostring(g), 2) end
    sys = animal_system(a, g, o)
  end

  local function interrupted(why)
    return sys.interrupted or (type(why) == "string" and why:find("interrupt") ~= nil)
  end
  -- Ctrl-C between two C calls arrives as the error "interrupted!": it
  -- ends the walk like one inside a call, and keeps the points so far.
  local function solve(value, from, s0)
    local ok, p, sol, why = pcall(sys.solve, value, from, s0)
    if ok then return p, sol, why end
    if tostring(p):find("interrupted!", 1, true) then
      sys.interrupted = true
      return { value = value, found = false, stable = false, valid = false, failing = { "found" }, reason = "interrupted" },
        nil, "interrupted"
    end
    error(p, 0)
  end
  local start = sys.start
  if start then
    start = function()
      local ok, p, sol = pcall(sys.start)
      if ok then return p, sol end
      if tostring(p):find("interrupted!", 1, true) then sys.interrupted = true; return nil, "interrupted" end
      error(p, 0)
    end
  end
  local t0 = os.time()
  local clock0 = os.clock()
  local grid = {}
  for i = 1, o.points do grid[i] = o.from + (o.to - o.from) * (i - 1) / (o.points - 1) end
  -- The base is a point of its own when it falls inside the range between
  -- grid points: the stored gait's own cycle is always shown.
  do
    local lo, hi = math.min(o.from, o.to), math.max(o.from, o.to)
    local on_grid = false
    for _, v in ipairs(grid) do
      if math.abs(v - sys.base) <= 1e-9 * math.max(1, math.abs(v)) then on_grid = true end
    end
    if not on_grid and sys.base > lo and sys.base < hi then
      grid[#grid + 1] = sys.base
      local up = o.to > o.from
      table.sort(grid, function(x, y) if up then return x < y end return x > y end)
    end
  end
  local N = #grid
  local f = setmetatable({ animal = sys.name, gait = sys.gait, param = o.param, from = o.from, to = o.to,
                           base = sys.base, mass = sys.mass, farley_k_leg = sys.farley_k_leg,
                           stride_frequency_line = sys.line, stable_below = o.stable_below,
                           threads = o.threads, points = {}, boundaries = {}, apply_to = sys.apply }, Family)
  local at = {}            -- grid index -> point
  local sols = {}          -- grid index -> solution (found points)
  local stop

  -- The base: nearest grid point.
  local i0, best = 1, math.huge
  for i = 1, N do
    local d = math.abs(grid[i] - sys.base)
    if d < best then i0, best = i, d end
  end

  local base_p, base_sol, why
  if start then
    base_p, base_sol = start()
    if not base_p then why = base_sol; base_sol = nil end
  else
    base_p, base_sol, why = solve(sys.base, nil)
    if base_p and not base_p.found then base_sol = nil end
  end
  if not base_sol then
    if interrupted(why) then f.interrupted = true end
    f.reason = "no cycle at the base value " .. tostring(sys.base) .. ": " .. tostring(why)
    f.boundary = { kind = "invalid", note = f.reason }
    f.target_speed = nil
    return f
  end
  f.target_speed = base_p.target_speed
  local base_point = base_p

  -- A solve from sol with the factor predicted from the two points before.
  local function predict(hist, value)
    local n = #hist
    if n >= 2 and sys.start then
      local p1, p2 = hist[n - 1], hist[n]
      if p2.value ~= p1.value then
        return p2.sol.s + (p2.sol.s - p1.sol.s) * (value - p2.value) / (p2.value - p1.value)
      end
    end
    return hist[n].sol.s
  end

  local function walk(first, last, dir)
    local hist = { { value = sys.base, sol = base_sol } }
    local ended
    for i = first, last, dir do
      if stop or sys.interrupted then stop = true; return end
      if ended then
        at[i] = { value = grid[i], found = false, stable = false, valid = false, failing = { "found" },
                  reason = "not followed: " .. ended }
      elseif math.abs(grid[i] - sys.base) <= 1e-9 * math.max(1, math.abs(grid[i])) and sys.start then
        at[i], sols[i] = base_point, base_sol
        hist[#hist + 1] = { value = grid[i], sol = base_sol }
      else
        -- Toward grid[i] from the last cycle, halving the step where the
        -- cycle is lost, down to an eighth of it.
        local p, sol
        local function toward(value, depth)
          local from = hist[#hist]
          local q, qs, qw = solve(value, from.sol, predict(hist, value))
          if interrupted(qw) then stop = true; return q end
          if qs or depth >= 3 then return q, qs end
          local mid = 0.5 * (from.value + value)
          local _, ms = toward(mid, depth + 1)
          if stop or not ms then return q end
          hist[#hist + 1] = { value = mid, sol = ms }
          return toward(value, depth + 1)
        end
        p, sol = toward(grid[i], 0)
        if stop then return end
        at[i] = p
        if sol then
          sols[i] = sol
          hist[#hist + 1] = { value = grid[i], sol = sol }
        else
          ended = format("the cycle was lost at %.6g (%s)", grid[i], tostring(p.reason))
        end
      end
    end
  end
  walk(i0, N, 1)
  walk(i0 - 1, 1, -1)

  for i = 1, N do if at[i] then f.points[#f.points + 1] = at[i] end end
  if stop then f.interrupted = true end

  -- The boundary of the good run holding the base (or the good point
  -- nearest it).
  local ig
  for d = 0, N do
    for _, i in ipairs{ i0 - d, i0 + d } do
      if not ig and i >= 1 and i <= N and good(at[i]) then ig = i end
    end
  end
  local function locate(ia, ib, side)
    -- ia: good, ib: bad, neighbours on the grid.
    local va, vb = grid[ia], grid[ib]
    local pa, pb, sa, sb = at[ia], at[ib], sols[ia], sols[ib]
    local kind = kind_of(pb)
    local steps = 0
    while math.abs(vb - va) > o.tolerance * math.max(math.abs(va), math.abs(vb), 1e-300) and steps < 40 do
      if stop then break end
      local vm = 0.5 * (va + vb)
      local pm, sm, w = solve(vm, sa, sa.s)
      if interrupted(w) then stop = true; break end
      -- Lost from the good side: from the bad side's cycle, where it has one.
      if not pm.found and sb then
        pm, sm, w = solve(vm, sb, sb.s)
        if interrupted(w) then stop = true; break end
      end
      steps = steps + 1
      if good(pm) then va, pa, sa = vm, pm, sm
      else vb, pb, sb, kind = vm, pm, sm or sb, kind_of(pm) end
    end
    local value = 0.5 * (va + vb)
    if kind == "unstable" and pb.found and pa.max_multiplier and pb.max_multiplier and pb.max_multiplier ~= pa.max_multiplier then
      local t = (o.stable_below - pa.max_multiplier) / (pb.max_multiplier - pa.max_multiplier)
      if t >= 0 and t <= 1 then value = va + t * (vb - va) end
    end
    return { value = value, kind = kind, side = side, good = va, bad = vb, bisections = steps,
             failing = pb.failing, good_point = pa, bad_point = pb }
  end
  if ig and not stop then
    local lo, hi = ig, ig
    while lo > 1 and good(at[lo - 1]) do lo = lo - 1 end
    while hi < N and good(at[hi + 1]) do hi = hi + 1 end
    if lo > 1 and at[lo - 1] then f.boundaries.from = locate(lo, lo - 1, "from") end
    if hi < N and at[hi + 1] and not stop then f.boundaries.to = locate(hi, hi + 1, "to") end
    f.stable_from, f.stable_to = grid[lo], grid[hi]
    f.boundary = f.boundaries.from or f.boundaries.to or { kind = "none" }
  elseif not ig then
    f.boundary = { kind = kind_of(at[i0] or base_point), note = "no stable valid cycle on the family" }
  else
    f.boundary = { kind = "none", note = "interrupted" }
  end
  if stop then f.interrupted = true end
  f.cycles = sys.cycles
  f.cpu_time = os.clock() - clock0
  f.wall_seconds = os.time() - t0
  return f
end

---------------------------------------------------------------------------
-- Printing, CSV, plot
---------------------------------------------------------------------------

local function fmt(v, d)
  if v == nil then return "-" end
  if type(v) == "boolean" then return v and "yes" or "no" end
  if v ~= v then return "nan" end
  return format("%." .. (d or 4) .. "g", v)
end

local function mean(t)
  if type(t) ~= "table" or #t == 0 then return nil end
  local s = 0
  for _, x in ipairs(t) do s = s + x end
  return s / #t
end

function Family:__tostring()
  local lines = {}
  lines[1] = format("gait.family: %s %s along %s from %s to %s, %d points%s%s", tostring(self.animal), tostring(self.gait),
    tostring(self.param), fmt(self.from), fmt(self.to), #self.points,
    self.target_speed and format(", speed held at %.4g m/s", self.target_speed) or "",
    self.interrupted and " (interrupted)" or "")
  lines[2] = format("  %10s %5s %8s %6s %5s %8s %8s %8s %8s %6s %7s %8s  %s", "value", "found", "max|mu|", "stable", "valid",
    "speed", "k_leg/F", "f_s (Hz)", "f_s/line", "duty", "cot", "cot_work", "failing")
  for _, p in ipairs(self.points) do
    lines[#lines + 1] = format("  %10s %5s %8s %6s %5s %8s %8s %8s %8s %6s %7s %8s  %s", fmt(p.value, 5), fmt(p.found),
      fmt(p.max_multiplier), fmt(p.stable), fmt(p.valid), fmt(p.speed), fmt(p.k_leg_ratio, 3), fmt(p.stride_frequency),
      fmt(p.stride_frequency_ratio, 3), fmt(mean(p.duty_factor), 3), fmt(p.cot, 3), fmt(p.cot_work, 3),
      table.concat(p.failing or {}, ","))
  end
  local b = self.boundary or {}
  lines[#lines + 1] = format("  boundary: %s%s%s", tostring(b.kind), b.value and format(" at %s = %.6g", self.param, b.value) or "",
    b.side and format(" (%s side)", b.side) or (b.note and (" (" .. b.note .. ")") or ""))
  return table.concat(lines, "\n")
end

local columns = { "animal", "gait", "param", "value", "found", "max_multiplier", "stable", "valid", "failing", "speed",
                  "target_speed", "target_factor", "k_leg", "k_leg_ratio", "k_vert", "stride_frequency",
                  "stride_frequency_ratio", "duty_factor_1", "duty_factor_2", "duty_factor_3", "duty_factor_4",
                  "cot", "cot_work", "residual", "period" }

-- Moves the animal b (the family's animal or a copy of it) to point p:
-- the parameter at p.value and, for an animal's gait, the stance targets
-- at the factor that held the speed there.  For the hopper, b is its spec.
function Family:apply(b, p)
  if type(b) ~= "table" then error("fam:apply: expected the family's animal (or the hopper's spec), got " .. type(b), 2) end
  if type(p) ~= "table" or type(p.value) ~= "number" then
    error("fam:apply: point: expected one of the family's points (fam.points[i]), got " .. type(p), 2)
  end
  if self.gait ~= "hopper" and (type(b[self.gait]) ~= "table" or b.leg_length == nil) then
    error(format("fam:apply: expected an animal with %s parameters, got %s", tostring(self.gait), type(b[self.gait])), 2)
  end
  self.apply_to(b, p.value, p.target_factor)
  return b
end

-- The points as CSV rows (one per point, duty factors per leg).
function Family:rows()
  local rows = {}
  for _, p in ipairs(self.points) do
    local r = {}
    for k, v in pairs(p) do if type(v) ~= "table" then r[k] = v end end
    r.animal, r.gait, r.param = self.animal, self.gait, self.param
    r.failing = table.concat(p.failing or {}, " ")
    for i = 1, 4 do r["duty_factor_" .. i] = p.duty_factor and p.duty_factor[i] end
    rows[#rows + 1] = r
  end
  return rows
end

function Family:csv(path)
  if type(path) ~= "string" or path == "" then error("fam:csv: path: expected a file name, got " .. type(path), 2) end
  files.write_atomic(path, files.csv_text(columns, self:rows()), "fam:csv")
  return path
end

-- x for a point: k_leg / Farley's for "k_leg", stride frequency over the
-- line for "stride_frequency" and "trot.delay", else the value.
function Family:axis()
  if self.param == "k_leg" then return "k_leg_ratio", "k_leg / Farley's 0.715 M^0.67 kN/m" end
  if self.param == "stride_frequency" or self.param:find("delay") then
    return "stride_frequency_ratio", "stride frequency / 269 M^-0.14 per min"
  end
  return "value", self.param
end

function Family:plot(spec)
  spec = spec or {}
  if type(spec) ~= "table" then error("fam:plot: expected a table of gait.plot options, got " .. type(spec), 2) end
  local y = spec.y or "max_multiplier"
  local xkey, xlabel = self:axis()
  local xs, ys = {}, {}
  for _, p in ipairs(self.points) do
    local xv = p[xkey] or (xkey == "value" and p.value)
    if p.found and xv and p[y] then xs[#xs + 1], ys[#ys + 1] = xv, p[y] end
  end
  local s = { series = { { x = xs, y = ys, title = format("%s %s", tostring(self.animal), tostring(self.gait)), with = "linespoints" } },
              xlabel = xlabel, ylabel = y == "max_multiplier" and "max |multiplier|" or y,
              title = format("%s %s along %s", tostring(self.animal), tostring(self.gait), self.param) }
  for k, v in pairs(spec) do if k ~= "y" then s[k] = v end end
  return plot.plot(s)
end

M.Family = Family

local ok, help = pcall(require, "gait.help")
if ok and help.register then
  pcall(help.register, "gait.family", "f = gait.family(animal, \"trot\"|\"gallop\", { param =, from =, to =, points = 25 })",
    "follows the gait's limit cycle along a parameter at a held speed, certifying each point, and finds where the stable family ends",
    "param: \"k_leg\" (factor on both limb springs), \"stride_frequency\" (gallop clock factor) or a path (\"trot.delay\").\n" ..
    "opts: stable_below (1), threads, speed (held; default the base cycle's), speed_tolerance (1e-3), tolerance (0.002).\n" ..
    "f.points[i]: value, found, max_multiplier, stable, valid, failing, speed, k_leg, k_vert, stride_frequency,\n" ..
    "duty_factor, cot, cot_work; f.boundary = {value, kind = unstable|invalid|none, side = from|to}.\n" ..
    "The hopper: gait.family({restitution =, lift =, lift_gain =}, \"hopper\", {param = \"lift_gain\", ...}).")
  pcall(help.register, "gait.stride_frequency_line", "f = gait.stride_frequency_line(mass)",
    "Heglund, Taylor & McMahon's (1974) stride frequency at the trot-gallop transition, 269 M^-0.14 /min, in Hz")
  pcall(help.methods, "fam", Family)
  pcall(help.register, "fam:csv", "path = fam:csv(path)", "writes the family's points as CSV (atomically), one row per point")
  pcall(help.register, "fam:apply", "a = fam:apply(a, fam.points[i])",
    "moves the animal (the family's, or a copy) to a point: the parameter at its value, the stance targets at the factor that held the speed")
  pcall(help.register, "fam:rows", "rows = fam:rows()", "the family's points as flat rows (the CSV's columns)")
  pcall(help.register, "fam:axis", "key, label = fam:axis()",
    "the point field the figures put on x: k_leg_ratio, stride_frequency_ratio or value")
  pcall(help.register, "fam:plot", "path = fam:plot{ output =, y = \"max_multiplier\" | \"cot\" | ... }",
    "plots a point field (default max |multiplier|) along the family through gait.plot")
end

return M
