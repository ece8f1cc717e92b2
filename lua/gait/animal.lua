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


local core = require "gait.core"
local schema = require "gait.schema"
local quadruped = require "gait.quadruped"
local run = require "gait.run"
local paths = require "gait.path"

local A = {}

local fmt, concat = string.format, table.concat
local number_text, show = schema.number_text, schema.show
local scan, locate, check_animal = schema.scan, schema.locate, schema.check_animal
local info, label = schema.info, schema.label
A.number_text, A.show = number_text, show
A.schema, A.gaits = schema.schema, schema.gaits
A.check, A.check_body = schema.check, schema.check_body

------------------------------------------------------------------------------
-- Loading files in a sandbox

A.instruction_limit = 1e7   -- instructions, plus the work of library calls
A.max_file_size = 1e6
A.memory_limit = 16 * 2^20   -- bytes the file's Lua state may hold
A.time_limit = 0.5           -- seconds of wall clock, a net under the limits above

-- Runs the file at path in a Lua state of its own (gait._load_data,
-- src/lua/lgait_sandbox.c): returns a plain-data copy of what it returned and
-- the file's text, or raises a message naming the file.
local function run_sandboxed(path)
  local ok, v, text = core._load_data(path, { instructions = A.instruction_limit,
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

local exists = core._path_exists

function A.find(name)
  if name:find("[/\\]") or name:match("%.lua$") then
    if exists(name) then return name end
    if not name:match("%.lua$") and exists(name .. ".lua") then return name .. ".lua" end
    error(fmt("gait.animal: cannot open %s: no such file", name), 0)
  end
  do
    local ok, p, err = pcall(paths.find_animal, name)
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

-- The fields of a gait table, from the schema: { {name=, spec=}, ... }.
local gait_fields = {}
for _, x in ipairs(A.schema.fields) do
  if x.name == "trot" or x.name == "gallop" then gait_fields[x.name] = x.spec.fields end
end

-- Units of a gait table's values: the controller's from its parameter list
-- (gait.parameters), the animal's own values of a gait table by hand.
local units = { speed = "m/s", neck_stiffness = "N m/rad", back_stiffness = "N m/rad",
                ["start.speed"] = "m/s", ["start.vy"] = "m/s", ["start.height"] = "m" }
for _, p in ipairs(core.parameters) do units[p.name] = p.unit end

local function value_line(name, v)
  local unit = units[name]
  local text = type(v) == "number" and fmt("%.6g", v) or (type(v) == "string" and fmt("%q", v) or tostring(v))
  return fmt("  %-16s %s%s", name, text, (unit and unit ~= "") and (" " .. unit) or "")
end

-- a.trot at the prompt: every value with its unit, in the schema's order.
local function parameters_text(t, g)
  local lines = { fmt("%s parameters:", g) }
  for _, x in ipairs(gait_fields[g]) do
    local v = rawget(t, x.name)
    if type(v) == "table" and x.name == "state" then
      lines[#lines + 1] = fmt("  %-16s %s", "state", "a limit cycle's starting state (c:apply)")
    elseif type(v) == "table" then
      for _, y in ipairs(x.spec.fields or {}) do
        if rawget(v, y.name) ~= nil then lines[#lines + 1] = value_line(x.name .. "." .. y.name, rawget(v, y.name)) end
      end
    elseif v ~= nil then
      lines[#lines + 1] = value_line(x.name, v)
    end
  end
  return table.concat(lines, "\n")
end

-- a:trot(opts) indexes the trot parameters, so they are callable.  A new
-- field must be one the gait table takes: a.trot.gaim = 1 is refused at
-- once, not at the next run.
for _, g in ipairs(A.gaits) do
  GaitMT[g] = { __name = "gait.parameters",
    __call = function(_, self, opts)
      if getmetatable(self) ~= Animal then
        error(fmt("gait: call %s parameters as a:%s(opts), with a colon", g, g), 2)
      end
      -- Not a tail call: a traceback names a:trot, the call the user typed.
      local r = methods.run(self, g, opts)
      return r
    end,
    __tostring = function(t) return parameters_text(t, g) end,
    __newindex = function(t, k, v)
      local known = false
      for _, x in ipairs(gait_fields[g]) do if x.name == k then known = true end end
      if not known then
        error(fmt("%s.%s: unknown field%s", g, tostring(k),
          type(k) == "string" and schema.suggestion(k, gait_fields[g]) or ""), 2)
      end
      rawset(t, k, v)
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
  return run.run(self, g, opts)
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
  return quadruped.build(self, o)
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
  if type(v) == "table" then
    -- Plain data (a starting state) on one line: the list part, then the
    -- named fields in order.
    local parts, names = {}, {}
    for i = 1, #v do parts[#parts + 1] = value_text(v[i]) end
    for k in next, v do
      if not (math.type(k) == "integer" and k >= 1 and k <= #v) then names[#names + 1] = k end
    end
    table.sort(names, function(a, b) return tostring(a) < tostring(b) end)
    for _, k in ipairs(names) do
      local key = type(k) == "string" and k:match("^[%a_][%w_]*$") and k or ("[" .. value_text(k) .. "]")
      parts[#parts + 1] = key .. " = " .. value_text(v[k])
    end
    return "{ " .. concat(parts, ", ") .. " }"
  end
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
        if ctx.original and old ~= v and x.spec.kind ~= "data" and not (trail and trail:find("^was ")) then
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
  local ok, err = core._write_atomic(path, text)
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
-- The methods, for a module that defines one and requires this one (a:tune,
-- lua/gait/recipe.lua).
A.methods = methods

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

-- The paper's six animals (animals/<name>.lua), smallest first.
A.paper_animals = { "chipmunk", "dog_small", "dog_large", "goat", "horse_small", "horse_large" }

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
  pcall(help.methods, "a", methods, Animal)
  for _, g in ipairs(A.gaits) do pcall(help.alias, GaitMT[g].__call, "a:" .. g) end
  pcall(help.register, "a:run", "r = a:run(\"trot\"|\"gallop\", opts)", "checks the animal, then gait.run(a, gait, opts)")
  pcall(help.register, "a:copy", "b = a:copy()", "an independent copy of the animal (its source and comments kept for a:save)")
  pcall(help.register, "a:check", "a:check()", "checks every field of the animal; an error names the field, what it expects and what it got")
  pcall(help.register, "a:trot", "r = a:trot(opts)", "runs the animal's trot: gait.run(a, \"trot\", opts)")
  pcall(help.register, "a:gallop", "r = a:gallop(opts)", "runs the animal's gallop: gait.run(a, \"gallop\", opts)")
  -- gait.animal{ takes the schema's fields; a table field its own.
  local top, nested = {}, {}
  for _, x in ipairs(A.schema.fields) do
    top[#top + 1] = x.name
    if x.spec.kind == "table" then
      nested[x.name] = {}
      for _, y in ipairs(x.spec.fields) do table.insert(nested[x.name], y.name) end
    end
  end
  pcall(help.options, "gait.animal", top, nested)
  -- a:trot{ takes gait.run's options.
  for _, m in ipairs{ "a:trot", "a:gallop", "a:run" } do
    pcall(help.options, m, run.known_opts, { disturb = { "at_stride", "at_time", "ground_stiffness" } })
  end
  pcall(help.register, "a:model", "m, layout = a:model([gait])", "the quadruped model of the animal (gait.quadruped)")
  pcall(help.register, "a:save", "a:save(path [, comment])",
    "writes the animal as a readable file (temp file, then rename), keeping the source's comments")
end

return A
