-- gait.schema: the animal-file schema and its checks, shared by the loader
-- (gait.animal) and the model builder (gait.quadruped), which must not
-- depend on each other.
--
-- The schema's gait tables come from the core's parameter list
-- (gait.core.parameters); every check raises `where[:line]: field.path:
-- expected ..., got ...`, with the line when the animal came from a file.

local core = require "gait.core"

local A = {}

local fmt, concat = string.format, table.concat
local huge = math.huge

------------------------------------------------------------------------------
-- Showing values in messages

-- Shortest decimal that reads back as the same number.
local function number_text(x)
  if x ~= x then return "nan" end
  if x == huge then return "inf" end
  if x == -huge then return "-inf" end
  if math.type(x) == "integer" then return tostring(x) end
  for p = 1, 17 do
    local s = fmt("%." .. p .. "g", x):gsub("e%+0*", "e"):gsub("e%-0+", "e-")
    if tonumber(s) == x then
      -- keep a float a float when it reads back (526000.0, not 526000)
      if not s:find("[%.eEn]") then s = s .. ".0" end
      return s
    end
  end
  return fmt("%.17g", x)
end
A.number_text = number_text

function A.show(v)
  local t = type(v)
  if t == "number" then return number_text(v) end
  if t == "string" then
    if #v > 40 then v = v:sub(1, 37) .. "..." end
    return fmt("%q (a string)", v)
  end
  if t == "nil" then return "nil (missing)" end
  if t == "boolean" then return tostring(v) end
  return "a " .. t
end
local show = A.show

------------------------------------------------------------------------------
-- The schema.  Each leaf: kind, test, what it expects.  Each table: ordered
-- fields.  The order is the order of saved files.

local function finite(x) return x == x and x > -huge and x < huge end

local function num(expect, test)
  return { kind = "number", expect = expect, test = function(x) return finite(x) and test(x) end }
end
local POS     = num("a positive number", function(x) return x > 0 end)
local NONNEG  = num("a number >= 0", function(x) return x >= 0 end)
local FINITE  = num("a finite number", function() return true end)
local FRAC    = num("a fraction in (0, 1)", function(x) return x > 0 and x < 1 end)
local FRAC1   = num("a fraction in (0, 1]", function(x) return x > 0 and x <= 1 end)
local UNIT    = num("a number in [0, 1]", function(x) return x >= 0 and x <= 1 end)
local ANGLE   = num("an angle in [-pi/2, pi/2] rad", function(x) return math.abs(x) <= math.pi / 2 end)
-- dt >= 1e-6 s: a smaller step would make a run of seconds take days.
local STEP    = num("a time step in [1e-6, 0.01] s", function(x) return x >= 1e-6 and x <= 0.01 end)
local NAME    = { kind = "string", expect = "a name (letters, digits, _ or -)",
                  test = function(s) return s:match("^[%w_%-]+$") ~= nil end }
local TEXT    = { kind = "string", expect = "a string", test = function() return true end }
local function enum(...)
  local set, list = {}, {}
  for _, v in ipairs{ ... } do set[v] = true; list[#list + 1] = fmt("%q", v) end
  return { kind = "string", expect = concat(list, " or "), test = function(s) return set[s] end }
end
local SHAPE = enum("box", "ellipsoid", "cylinder")
local FRICTION = { kind = "friction", expect = "false (no limit) or a positive number" }

-- Plain data: nested tables of finite numbers, strings and booleans (a
-- limit cycle's starting state), checked and copied whole.
local DATA = { kind = "data", expect = "plain data (nested tables of numbers, strings and booleans)" }

local function tbl(fields) return { kind = "table", fields = fields } end
local function f(name, spec, optional) return { name = name, spec = spec, optional = optional } end

-- A gait's table: the animal's own values for the gait, then the
-- controller's parameters as the core lists them (gait.parameters, from
-- GAIT_CTRL_PARAMS in src/gait.h: one place to add one), then the start.
local DOMAIN = { positive = POS, nonneg = NONNEG, fraction1 = FRAC1, angle = ANGLE }

local function parameter_spec(p)
  if p.off then return enum(p.off, p.on) end
  return assert(DOMAIN[p.domain.kind], "gait.parameters: unknown domain " .. tostring(p.domain.kind))
end

local function gait_spec(g)
  local fields = {
    f("speed", POS),              -- m/s, Table 1
    f("neck_stiffness", NONNEG),  -- N m/rad, Table 1
    f("back_stiffness", NONNEG),
  }
  local groups = {}
  for _, p in ipairs(core.parameters) do
    if p.gaits[g] then
      local group, key = p.name:match("^(%a+)%.(.+)$")
      local field = f(key or p.name, parameter_spec(p), not p.required)
      if group then
        if not groups[group] then
          groups[group] = {}
          fields[#fields + 1] = f(group, tbl(groups[group]))
        end
        table.insert(groups[group], field)
      else
        fields[#fields + 1] = field
      end
    end
  end
  fields[#fields + 1] = f("start", tbl{ f("speed", FINITE), f("vy", FINITE), f("height", NONNEG) })
  -- A full starting state (a limit cycle's run_state, set by c:apply): a
  -- run of this gait starts from it instead of from `start`.
  fields[#fields + 1] = f("state", DATA, true)
  -- The controller that runs this gait: a name registered with
  -- gait.controller or the path of a Lua file that returns one
  -- (doc/controllers.md); the built-in one of the gait when absent.
  fields[#fields + 1] = f("controller", TEXT, true)
  -- Its own parameters (those it adds to gait.parameters), by name; the
  -- run checks them against the controller's descriptors.
  fields[#fields + 1] = f("controller_params", DATA, true)
  return tbl(fields)
end

A.gaits = { "trot", "gallop" }

A.schema = tbl{
  f("name", NAME),
  f("description", TEXT, true),
  f("mass", num("a positive number of at most 1e6 kg", function(x) return x > 0 and x <= 1e6 end)),  -- kg
  f("leg_length", POS),           -- m, L0
  f("shape", tbl{                 -- units of L0; angles rad
    f("shoulder_hip", POS), f("back_pin", POS), f("neck", POS), f("head", POS),
    f("upper_leg", FRAC), f("trunk_depth", POS), f("neck_depth", POS), f("head_depth", POS),
    f("rump", NONNEG), f("chest", NONNEG), f("neck_angle", ANGLE), f("head_angle", ANGLE),
    f("kind", tbl{ f("trunk", SHAPE, true), f("neck", SHAPE, true), f("head", SHAPE, true),
                   f("leg", SHAPE, true) }, true),
  }),
  f("mass_fraction", tbl{
    f("head_neck", FRAC), f("front_trunk", FRAC), f("rear_trunk", FRAC),
    f("fore_leg", FRAC), f("hind_leg", FRAC), f("upper_leg", FRAC), f("head", FRAC),
  }),
  f("com", tbl{                   -- optional placements
    f("front_trunk", FINITE, true), f("rear_trunk", FINITE, true),
    f("upper_leg", UNIT, true), f("lower_leg", UNIT, true), f("head", UNIT, true),
    f("neck", UNIT, true),
  }, true),
  f("density", tbl{ f("trunk", POS), f("limb", POS), f("head", POS) }),  -- kg/m^3
  f("fore", tbl{ f("stiffness", POS) }),   -- N/m
  f("hind", tbl{ f("stiffness", POS) }),
  f("ground", tbl{
    f("stiffness", POS), f("damping", NONNEG), f("friction", FRICTION),
    f("stiffness_x", POS, true), f("damping_x", NONNEG, true), f("release", NONNEG, true),
    f("model", enum("linear", "hunt-crossley"), true),  -- vertical law (doc/contact.md)
    f("dissipation", NONNEG, true),  -- s/m, the Hunt-Crossley law's c
  }),
  f("dt", STEP),
  f("trot", gait_spec("trot"), true),
  f("gallop", gait_spec("gallop"), true),
}

------------------------------------------------------------------------------
-- Source text: comments, strings and the line of each field

-- Blanks comments and string contents (newlines kept, so positions and lines
-- stay) and collects comments by line: { text =, full = only comment on line }.
local function scan(src)
  local out, comments = {}, {}
  local i, n, line = 1, #src, 1
  local bol = 1   -- where the current line begins (no rescan of the prefix per comment)
  local function blank(s) return (s:gsub("[^\n]", " ")) end
  local function lines_in(s, start)
    local _, k = s:gsub("\n", "")
    if k > 0 then bol = start + s:match("^.*()\n") end
    return k
  end
  while i <= n do
    local c = src:sub(i, i)
    if c == "-" and src:sub(i + 1, i + 1) == "-" then
      local eq = src:match("^%[(=*)%[", i + 2)
      local j, text
      if eq then
        local _, e = src:find("]" .. eq .. "]", i + 2, true)
        j = e or n
        text = src:sub(i + 4 + #eq, j - 2 - #eq)
      else
        j = (src:find("\n", i, true) or n + 1) - 1
        text = src:sub(i + 2, j)
      end
      local before = src:sub(bol, i - 1)
      comments[line] = comments[line] or { text = text:match("^%s*(.-)%s*$"),
                                           full = before:match("^%s*$") ~= nil }
      local s = src:sub(i, j)
      out[#out + 1] = blank(s)
      line = line + lines_in(s, i)
      i = j + 1
    elseif c == '"' or c == "'" then
      local j = i + 1
      while j <= n do
        local d = src:sub(j, j)
        if d == "\\" then j = j + 2
        elseif d == c or d == "\n" then break
        else j = j + 1 end
      end
      local s = src:sub(i + 1, j - 1)
      out[#out + 1] = c .. blank(s) .. c
      line = line + lines_in(s, i + 1)
      i = j + 1
    elseif c == "[" and src:match("^%[=*%[", i) then
      local eq = src:match("^%[(=*)%[", i)
      local _, e = src:find("]" .. eq .. "]", i, true)
      e = e or n
      local s = src:sub(i, e)
      out[#out + 1] = blank(s)
      line = line + lines_in(s, i)
      i = e + 1
    else
      local j = src:find("[%-\"'%[\n]", i + 1) or n + 1
      local s = src:sub(i, j - 1)
      out[#out + 1] = s
      line = line + lines_in(s, i)
      i = j
    end
  end
  return concat(out), comments
end

local function line_of(text, pos)
  local _, k = text:sub(1, pos - 1):gsub("\n", "")
  return k + 1
end

local function matching(clean, s)
  local depth = 0
  for i = s, #clean do
    local c = clean:sub(i, i)
    if c == "{" then depth = depth + 1
    elseif c == "}" then depth = depth - 1; if depth == 0 then return i end end
  end
  return #clean
end

-- Position of `key =` directly inside the table whose braces are s..e.
local function find_key(clean, s, e, key)
  local pat = "%f[%w_]" .. key:gsub("%p", "%%%0") .. "%f[^%w_]%s*=[^=]"
  local pos = s
  while true do
    local a = clean:find(pat, pos)
    if not a or a > e then return nil end
    local inner = clean:sub(s + 1, a - 1)
    local _, opens = inner:gsub("{", "")
    local _, closes = inner:gsub("}", "")
    if opens == closes then return a end
    pos = a + 1
  end
end

-- Line of field path {"trot", "pd", "hip"} in the source; for a missing
-- field, the line of the deepest table that is there.
local function locate(src_info, path)
  local clean = src_info.clean
  local r = nil
  for a in clean:gmatch("()return%s*{") do r = a end
  if not r then return nil end
  local s = clean:find("{", r, true)
  local e = matching(clean, s)
  local line = line_of(clean, s)
  for _, key in ipairs(path) do
    local a = find_key(clean, s, e, key)
    if not a then return line end
    line = line_of(clean, a)
    local b = clean:match("^[%w_]+%s*=%s*(){", a)
    if not b then return line end
    s, e = b, matching(clean, b)
  end
  return line
end

------------------------------------------------------------------------------
-- Checking

local function distance(a, b)
  local prev = {}
  for j = 0, #b do prev[j] = j end
  for i = 1, #a do
    local cur = { [0] = i }
    for j = 1, #b do
      local cost = a:sub(i, i) == b:sub(j, j) and 0 or 1
      cur[j] = math.min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
    end
    prev = cur
  end
  return prev[#b]
end

local function suggestion(key, fields)
  local best, bd = nil, 3
  for _, x in ipairs(fields) do
    local d = distance(key:lower(), x.name)
    if d < bd then best, bd = x.name, d end
  end
  return best and fmt(" (did you mean '%s'?)", best) or ""
end

-- ctx: { where = "path" | "gait.animal", src = scan info or nil }.
local function fail(ctx, path, msg)
  local where = ctx.where
  if ctx.src then
    local line = locate(ctx.src, path)
    if line then where = where .. ":" .. line end
  end
  error(where .. ": " .. concat(path, ".") .. ": " .. msg, 0)
end
local function expected(ctx, path, what, got)
  fail(ctx, path, "expected " .. what .. ", got " .. show(got))
end

-- A checked copy of plain data v (see DATA), at most 8 tables deep.
local function check_data(v, path, ctx, depth)
  local t = type(v)
  if t == "number" then
    if not finite(v) then expected(ctx, path, "a finite number", v) end
    return v
  end
  if t == "string" or t == "boolean" then return v end
  if t ~= "table" or depth >= 8 then expected(ctx, path, DATA.expect, v) end
  local out = {}
  for k, x in next, v do
    local p = { table.unpack(path) }
    p[#p + 1] = type(k) == "string" and k or ("[" .. tostring(k) .. "]")
    if type(k) ~= "string" and math.type(k) ~= "integer" then expected(ctx, p, "a name or an index", k) end
    out[k] = check_data(x, p, ctx, depth + 1)
  end
  return out
end

-- Returns a clean copy of value checked against spec (no aliasing with the
-- input, no metatables, no unknown fields), or raises.
local function check(spec, v, path, ctx, only)
  if spec.kind == "table" then
    if type(v) ~= "table" then expected(ctx, path, "a table", v) end
    local out, known = {}, {}
    for _, x in ipairs(spec.fields) do known[x.name] = true end
    -- Unknown fields first: a misspelt field is reported as such, with a
    -- suggestion, rather than as the missing field it was meant to be.
    if not only then
      local unknown = {}
      for k in next, v do
        if not known[k] then unknown[#unknown + 1] = k end
      end
      if #unknown > 0 then
        table.sort(unknown, function(a, b) return tostring(a) < tostring(b) end)
        local k = unknown[1]
        local p = { table.unpack(path) }
        if type(k) ~= "string" then
          p[#p + 1] = "[" .. tostring(k) .. "]"
          fail(ctx, p, "unexpected entry: expected named fields only")
        end
        p[#p + 1] = k
        fail(ctx, p, "unknown field" .. suggestion(k, spec.fields))
      end
    end
    for _, x in ipairs(spec.fields) do
      if not only or only[x.name] then
        local p = { table.unpack(path) }
        p[#p + 1] = x.name
        local val = rawget(v, x.name)
        if val == nil then
          if not x.optional then expected(ctx, p, x.spec.kind == "table" and "a table" or x.spec.expect, nil) end
        else
          out[x.name] = check(x.spec, val, p, ctx)
        end
      end
    end
    return out
  elseif spec.kind == "number" then
    if type(v) ~= "number" or not spec.test(v) then expected(ctx, path, spec.expect, v) end
    return v
  elseif spec.kind == "string" then
    if type(v) ~= "string" or not spec.test(v) then expected(ctx, path, spec.expect, v) end
    return v
  elseif spec.kind == "data" then
    return check_data(v, path, ctx, 0)
  elseif spec.kind == "friction" then
    if v == false then return false end
    if type(v) ~= "number" or not (finite(v) and v > 0) then expected(ctx, path, spec.expect, v) end
    return v
  end
  error("gait.animal: bad schema node")
end

-- Relations between fields that no single field can check.
local function check_relations(t, ctx)
  local sh = t.shape
  if sh then
    if sh.back_pin >= sh.shoulder_hip then
      fail(ctx, { "shape", "back_pin" }, fmt("expected a number below shape.shoulder_hip (%s), got %s",
        number_text(sh.shoulder_hip), number_text(sh.back_pin)))
    end
  end
  local mf = t.mass_fraction
  if mf then
    local sum = mf.head_neck + mf.front_trunk + mf.rear_trunk + 2 * mf.fore_leg + 2 * mf.hind_leg
    if math.abs(sum - 1) > 1e-9 then
      fail(ctx, { "mass_fraction" }, fmt("expected head_neck + front_trunk + rear_trunk + 2 fore_leg " ..
        "+ 2 hind_leg = 1, got %s", number_text(sum)))
    end
  end
  local com = t.com
  if com and sh then
    if com.front_trunk then
      local len = sh.shoulder_hip - sh.back_pin + sh.chest
      if com.front_trunk <= 0 or com.front_trunk >= len then
        fail(ctx, { "com", "front_trunk" }, fmt("expected a distance ahead of the back pin inside the " ..
          "front trunk, (0, %s) L0, got %s", number_text(len), number_text(com.front_trunk)))
      end
    end
    if com.rear_trunk then
      if com.rear_trunk <= -sh.rump or com.rear_trunk >= sh.back_pin then
        fail(ctx, { "com", "rear_trunk" }, fmt("expected a distance ahead of the hip inside the rear " ..
          "trunk, (%s, %s) L0, got %s", number_text(-sh.rump), number_text(sh.back_pin),
          number_text(com.rear_trunk)))
      end
    end
  end
end

-- Full check of an animal table; returns the clean copy.
local function check_animal(t, ctx)
  if type(t) ~= "table" then
    error(ctx.where .. ": expected the animal file to return a table, got " .. show(t), 0)
  end
  local out = check(A.schema, t, {}, ctx)
  if out.trot == nil and out.gallop == nil then
    fail(ctx, { "trot" }, "expected a table (an animal needs trot or gallop parameters), got nil (missing)")
  end
  check_relations(out, ctx)
  return out
end

local info = setmetatable({}, { __mode = "k" })   -- animal -> { source, src, original, ... }

local function label(a)
  local i = info[a]
  return fmt("animal '%s'", tostring(rawget(a, "name") or (i and i.source) or "?"))
end

-- Checks an animal (object or table) as a whole; raises on the first fault.
function A.check(a)
  return check_animal(a, { where = info[a] and label(a) or "gait.animal" })
end

-- Checks only what the quadruped body needs (and the gait's back and neck
-- stiffness).
local BODY = { mass = true, leg_length = true, shape = true, mass_fraction = true, com = true,
               density = true, fore = true, hind = true, ground = true }
function A.check_body(a, gname)
  local ctx = { where = info[a] and label(a) or "gait.quadruped" }
  if type(a) ~= "table" then expected(ctx, {}, "an animal (table)", a) end
  local out = check(A.schema, a, {}, ctx, BODY)
  check_relations(out, ctx)
  local g = rawget(a, gname)
  if g == nil then
    fail(ctx, { gname }, fmt("expected a table (the %s's back and neck stiffness), got nil (missing)", gname))
  end
  local spec
  for _, x in ipairs(A.schema.fields) do if x.name == gname then spec = x.spec end end
  check(spec, g, { gname }, ctx, { neck_stiffness = true, back_stiffness = true })
  return out
end


A.scan = scan
A.locate = locate
-- " (did you mean 'x'?)" for a misspelt key among fields ({ {name=}, ... }), or "".
A.suggestion = suggestion
A.check_animal = check_animal
A.label = label
-- animal -> { source, src, original, header }: where an animal came from,
-- for the lines of messages and the comments of a:save.  Weak keys.
A.info = info

return A
