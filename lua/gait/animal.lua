-- gait.animal: virtual animals as editable data.
--
--   a = gait.animal "goat"            -- animals/goat.lua (gait.find_animal), or a path
--   a = gait.animal { name = ..., ... }  -- a table in the animal-file schema
--   a.fore.stiffness = 40e3           -- fields are plain, editable data
--   r = a:trot{ strides = 20 }        -- gait.run(a, "trot", opts); a:gallop likewise
--   m, layout = a:model("trot")       -- the gait.quadruped model
--   b = a:copy(); a:save(path, "seed 7, cost 0.31"); print(a)
--
-- Animal files are data: they run in a sandbox (pure functions of math,
-- string and table only, an instruction limit, text chunks only) and every
-- field is checked against the schema below before an animal exists, with
-- errors of the form `path:line: field.path: expected ..., got ...`.

local gait = require "gait"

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

local function tbl(fields) return { kind = "table", fields = fields } end
local function f(name, spec, optional) return { name = name, spec = spec, optional = optional } end

local GAIT_FIELDS = {
  f("speed", POS),            -- m/s, Table 1
  f("fore_target", POS),      -- m/s, Table 1 stance target foot speeds
  f("hind_target", POS),
  f("neck_stiffness", NONNEG),-- N m/rad, Table 1
  f("back_stiffness", NONNEG),
  f("gain", NONNEG),          -- N s (0: the stance torque off)
  f("foot_speed", enum("current", "rest")),
  f("hip_target", ANGLE),     -- rad, relative to the trunk
  f("shoulder_target", ANGLE),
  f("back_target", ANGLE),
  f("neck_target", ANGLE),
  f("swing_length", FRAC1),   -- fraction of L0
  f("lengthen_at", FRAC1),
  f("lengthen", enum("swing", "aerial"), true),  -- trot: "aerial" waits for the aerial phase
  f("retract_speed", NONNEG), -- fraction of the stance target
  f("delay", NONNEG),         -- s
  f("pd", tbl{ f("hip", POS), f("shoulder", POS), f("back", POS), f("neck", POS), f("leg", POS) }),
  f("start", tbl{ f("speed", FINITE), f("vy", FINITE), f("height", NONNEG) }),
}
local function gait_spec(extra)
  local fields = {}
  for i, x in ipairs(GAIT_FIELDS) do fields[i] = x end
  for _, x in ipairs(extra or {}) do fields[#fields + 1] = x end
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
  }),
  f("dt", STEP),
  f("trot", gait_spec(), true),
  f("gallop", gait_spec{ f("period", POS), f("fore_delay", NONNEG), f("lengthen_at_fore", FRAC1) }, true),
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

------------------------------------------------------------------------------
-- Loading files in a sandbox

A.instruction_limit = 1e7   -- instructions, plus the work of library calls
A.max_file_size = 1e6
A.memory_limit = 16 * 2^20   -- bytes the file's Lua state may hold
A.time_limit = 0.5           -- seconds of wall clock, a net under the limits above

-- Runs the file at path in a Lua state of its own (gait._load_data,
-- src/lgait_sandbox.c): returns a plain-data copy of what it returned and
-- the file's text, or raises a message naming the file.
local function run_sandboxed(path)
  local ok, v, text = gait._load_data(path, { instructions = A.instruction_limit,
    memory = A.memory_limit, bytes = A.max_file_size, seconds = A.time_limit })
  if ok then return v, text end
  local res = v
  if res:find("binary chunk", 1, true) then
    error(fmt("%s: expected a text file of Lua data, got a precompiled (binary) chunk", path), 0)
  end
  -- error("...", 0), or an error in a tail call, carries no position
  if res:sub(1, #path + 1) ~= path .. ":" and not res:find("^gait%.animal: ") then
    res = path .. ": " .. res
  end
  if res:find("nil value %(global '[%w_]+'%)") or res:find("nil value %(%a+ '[%w_]+'%)") then
    res = res .. " (animal files run in a sandbox: math, string and table only; no io, os, " ..
      "require, load, dofile, debug, pcall, print, setmetatable or string.dump)"
  end
  error(res, 0)
end

-- Where the file of an animal named `name` is.
local function here_dir()
  local p = package.searchpath("gait.animal", package.path)
  return p and p:match("^(.*)[/\\]lua[/\\]gait[/\\]animal%.lua$")
end

local exists = gait._path_exists

function A.find(name)
  if name:find("[/\\]") or name:match("%.lua$") then
    if exists(name) then return name end
    if not name:match("%.lua$") and exists(name .. ".lua") then return name .. ".lua" end
    error(fmt("gait.animal: cannot open %s: no such file", name), 0)
  end
  if type(gait.find_animal) == "function" then
    local ok, p, err = pcall(gait.find_animal, name)
    if ok and p then return p end
    if not ok then error(p, 0) end
    if err then error(err, 0) end
  end
  local tried = {}
  for _, dir in ipairs{ "animals", here_dir() and (here_dir() .. "/animals") } do
    local p = dir .. "/" .. name .. ".lua"
    if exists(p) then return p end
    tried[#tried + 1] = p
  end
  error(fmt("gait.animal: no animal named '%s' (looked for %s)", name, concat(tried, ", ")), 0)
end

-- Loads, runs and checks the file at path: returns the clean table and the
-- source info (for lines and comments).
function A.load_file(path)
  local t, src = run_sandboxed(path)
  local clean, comments = scan(src)
  local src_info = { text = src, clean = clean, comments = comments, path = path }
  return check_animal(t, { where = path, src = src_info }), src_info
end

------------------------------------------------------------------------------
-- Animal objects

local Animal = { __name = "gait.animal" }
local methods = {}
local GaitMT = {}

local function deep_copy(v)
  if type(v) ~= "table" then return v end
  local t = {}
  for k, x in next, v do t[k] = deep_copy(x) end
  return t
end

-- a:trot(opts) indexes the trot parameters, so they are callable.
for _, g in ipairs(A.gaits) do
  GaitMT[g] = { __name = "gait.parameters",
    __call = function(_, self, opts)
      if getmetatable(self) ~= Animal then
        error(fmt("gait: call %s parameters as a:%s(opts), with a colon", g, g), 2)
      end
      return methods.run(self, g, opts)
    end }
end

local function attach(a)
  for _, g in ipairs(A.gaits) do
    local t = rawget(a, g)
    if type(t) == "table" and getmetatable(t) == nil then setmetatable(t, GaitMT[g]) end
  end
  return a
end

local function new(data, i)
  local a = setmetatable(data, Animal)
  info[a] = i
  return attach(a)
end

function methods.run(self, g, opts)
  A.check(self)
  if type(gait.run) ~= "function" then
    error("gait." .. g .. ": gait.run is not available in this build", 3)
  end
  return gait.run(self, g, opts)
end

-- Only reached for a gait the animal has no parameters for.
for _, g in ipairs(A.gaits) do
  methods[g] = function(self)
    error(fmt("%s has no %s parameters (no '%s' table)", label(self), g, g), 2)
  end
end

function methods:model(g, opts)
  opts = opts or {}
  if type(g) == "table" then opts, g = g, g.gait end
  local o = {}
  for k, v in pairs(opts) do o[k] = v end
  o.gait = g or o.gait
  return gait.quadruped(self, o)
end

function methods:copy()
  local i = info[self] or {}
  return new(deep_copy(self), { source = i.source, src = i.src, original = i.original,
                                header = i.header })
end

function methods:check()
  A.check(self)
  return true
end

-- Serialising -----------------------------------------------------------------

local function value_text(v)
  if type(v) == "number" then return number_text(v) end
  if type(v) == "string" then return fmt("%q", v) end
  return tostring(v)
end

local function get(t, path)
  for _, k in ipairs(path) do
    if type(t) ~= "table" then return nil end
    t = t[k]
  end
  return t
end

-- Comments that belong to the field at path in the source: the comment at
-- the end of its line and full-line comments right above it.
local function field_comments(src, path)
  if not src then return nil, {} end
  local line = locate(src, path)
  if not line then return nil, {} end
  local c = src.comments[line]
  local trail = c and not c.full and c.text ~= "" and c.text or nil
  local lead, l = {}, line - 1
  while src.comments[l] and src.comments[l].full do
    table.insert(lead, 1, src.comments[l].text)
    l = l - 1
  end
  return trail, lead, line
end

local function all_leaves(spec)
  for _, x in ipairs(spec.fields) do if x.spec.kind == "table" then return false end end
  return true
end

local function emit(out, spec, t, path, indent, ctx)
  local used = ctx.used
  for _, x in ipairs(spec.fields) do
    local v = t[x.name]
    if v ~= nil then
      local p = { table.unpack(path) }
      p[#p + 1] = x.name
      local trail, lead, line = field_comments(ctx.src, p)
      -- a comment on a line already used (one-line tables) is written once
      if line and used[line] then trail, lead = nil, {} end
      if line then used[line] = true end
      for _, c in ipairs(lead) do out[#out + 1] = indent .. "-- " .. c end
      local notes = {}
      if x.spec.kind == "table" and all_leaves(x.spec) then
        local parts = {}
        for _, y in ipairs(x.spec.fields) do
          local w = v[y.name]
          if w ~= nil then
            parts[#parts + 1] = y.name .. " = " .. value_text(w)
            local q = { table.unpack(p) }
            q[#q + 1] = y.name
            local old = get(ctx.original, q)
            -- The first value a field had is kept in its comment; later
            -- saves do not stack their own "was".
            if ctx.original and old ~= w and not (trail and trail:find(y.name .. " was ", 1, true)) then
              notes[#notes + 1] = fmt("%s was %s", y.name, old == nil and "absent" or value_text(old))
            end
          end
        end
        if trail then notes[#notes + 1] = trail end
        out[#out + 1] = fmt("%s%s = { %s },%s", indent, x.name, concat(parts, ", "),
          #notes > 0 and ("  -- " .. concat(notes, "; ")) or "")
      elseif x.spec.kind == "table" then
        out[#out + 1] = fmt("%s%s = {%s", indent, x.name, trail and ("  -- " .. trail) or "")
        emit(out, x.spec, v, p, indent .. "  ", ctx)
        out[#out + 1] = indent .. "},"
      else
        local old = get(ctx.original, p)
        if ctx.original and old ~= v and not (trail and trail:find("^was ")) then
          notes[#notes + 1] = "was " .. (old == nil and "absent" or value_text(old))
        end
        if trail then notes[#notes + 1] = trail end
        out[#out + 1] = fmt("%s%s = %s,%s", indent, x.name, value_text(v),
          #notes > 0 and ("  -- " .. concat(notes, "; ")) or "")
      end
    end
  end
end

-- Full-line comments (and blank lines between them) before the first code.
local function header_of(src)
  local h = {}
  if not src then return h end
  local n = 0
  for line in (src.text .. "\n"):gmatch("([^\n]*)\n") do
    n = n + 1
    local c = src.comments[n]
    if c and c.full then h[#h + 1] = "-- " .. c.text
    elseif line:match("^%s*$") then h[#h + 1] = ""
    else break end
  end
  while h[#h] == "" do h[#h] = nil end
  return h
end

-- The text of a readable animal file for a (checked) animal.
function A.text(a, comment)
  local clean = A.check(a)
  local i = info[a] or {}
  local out = {}
  for _, l in ipairs(i.header or header_of(i.src)) do out[#out + 1] = l end
  local prov = fmt("-- saved %s by gait.animal:save%s", os.date("!%Y-%m-%d %H:%M UTC"),
    i.source and (" from " .. i.source) or "")
  comment = comment ~= nil and tostring(comment) or ""
  if comment:find("\n") then
    out[#out + 1] = prov .. ":"
    for l in (comment .. "\n"):gmatch("([^\n]*)\n") do out[#out + 1] = "--   " .. l end
  elseif comment ~= "" then
    out[#out + 1] = prov .. ": " .. comment
  else
    out[#out + 1] = prov
  end
  out[#out + 1] = "return {"
  emit(out, A.schema, clean, {}, "  ", { src = i.src, original = i.original, used = {} })
  out[#out + 1] = "}"
  return concat(out, "\n") .. "\n"
end

-- Writes the animal to path through the core's atomic writer: a temporary
-- beside the file, then a rename, so a failed save leaves the old file (or
-- none) untouched; the file keeps its mode, and a symlink is written
-- through to its target and stays a link, as editors do.
function methods:save(path, comment)
  if type(path) ~= "string" or path == "" then
    error("a:save: expected a file path (string), got " .. show(path), 2)
  end
  local text = A.text(self, comment)
  local ok, err = gait._write_atomic(path, text)
  if not ok then error("a:save: " .. err, 2) end
  return path
end

-- Summary ---------------------------------------------------------------------

function Animal.__tostring(a)
  local function n(v, scale, unit)
    if type(v) ~= "number" then return "?" end
    return fmt("%.3g%s", v * (scale or 1), unit or "")
  end
  local gaits = {}
  for _, g in ipairs(A.gaits) do
    local t = rawget(a, g)
    if type(t) == "table" then gaits[#gaits + 1] = fmt("%s %s m/s", g, n(t.speed)) end
  end
  local i = info[a]
  return fmt("animal %s: %s kg, L0 %s m, limbs fore %s / hind %s kN/m, %s%s",
    tostring(rawget(a, "name")), n(rawget(a, "mass")), n(rawget(a, "leg_length")),
    n(type(a.fore) == "table" and a.fore.stiffness, 1e-3), n(type(a.hind) == "table" and a.hind.stiffness, 1e-3),
    concat(gaits, ", "), i and i.source and (" (" .. i.source .. ")") or "")
end

Animal.__index = methods

-- A gait table added later (a.gallop = {...} where there was none) is
-- callable too.
function Animal.__newindex(a, k, v)
  rawset(a, k, v)
  if GaitMT[k] and type(v) == "table" and getmetatable(v) == nil then setmetatable(v, GaitMT[k]) end
end

A.Animal = Animal

-- gait.animal(name | path | table)
function A.new(x)
  if type(x) == "table" then
    if getmetatable(x) == Animal then return x:copy() end
    local clean = check_animal(x, { where = "gait.animal" })
    return new(clean, { original = deep_copy(clean) })
  elseif type(x) == "string" then
    local path = A.find(x)
    local clean, src = A.load_file(path)
    return new(clean, { source = path, src = src, original = deep_copy(clean) })
  end
  error("gait.animal: expected an animal name, a file path or a table, got " .. show(x), 2)
end

gait.animal = A.new

-- The paper's six animals (animals/<name>.lua), smallest first.
gait.paper_animals = { "chipmunk", "dog_small", "dog_large", "goat", "horse_small", "horse_large" }

pcall(function()
  local reg = debug.getregistry()
  if reg["gait.animal"] == nil then reg["gait.animal"] = Animal end
end)

local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  pcall(help.register, "gait.animal", "a = gait.animal(name | path | table)",
    "loads a virtual animal (animals/<name>.lua) in a sandbox and checks every field",
    "Fields are plain editable data (a.fore.stiffness = 40e3).  Methods: a:trot(opts),\n" ..
    "a:gallop(opts) (gait.run), a:model(gait) (gait.quadruped), a:copy(), a:check(),\n" ..
    "a:save(path [, comment]) (a readable file, written atomically).")
  pcall(help.register, "a:trot", "r = a:trot(opts)", "runs the animal's trot: gait.run(a, \"trot\", opts)")
  pcall(help.register, "a:gallop", "r = a:gallop(opts)", "runs the animal's gallop: gait.run(a, \"gallop\", opts)")
  pcall(help.register, "a:model", "m, layout = a:model([gait])", "the quadruped model of the animal (gait.quadruped)")
  pcall(help.register, "a:save", "a:save(path [, comment])",
    "writes the animal as a readable file (temp file, then rename), keeping the source's comments")
end

return A
