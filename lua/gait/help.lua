-- gait.help: the registry behind help() and `?name` at the prompt.
--
--   local H = require "gait.help"
--   H.register("gait.fit", "gait.fit(masses, values) -> fit",
--              "fits y = a M^b on log-log axes", "longer text ...")
--   H.lookup(x)   -> entry | nil   by dotted name or by the value itself
--   H.text(x)     -> string        what help(x) prints
--   gait.help(x)  prints it; help() with no argument lists every entry
--
-- Entries are keyed by dotted name ("gait.fit") or, for methods, by the
-- object's usual variable and the method ("r:plot").  Each object type names
-- its method table once, beside the table:
--   H.methods("r", Run [, metatable])   "r:plot" denotes Run.plot
-- so `help(r.csv)` finds "r:csv" by value, and `?x:plot` finds "r:plot" for
-- any x whose metatable is Run (H.kind(x) -> "r").
-- Lookup by value resolves each name to its value when asked, so a function
-- registered before it exists, or replaced later, is still found.

local core = require "gait.core"

local H = {}
local entries = {}
-- The public namespace the "gait." names resolve in: init.lua hands it over
-- once it is built (H.bind).
local namespace = core

function H.bind(ns) namespace = ns end
-- The public namespace (settings such as gait.progress_after live there).
function H.namespace() return namespace end

-- prefix -> method table; metatable -> prefix.
local method_tables, kinds, type_names = {}, {}, {}

function H.methods(prefix, tbl, mt)
  if type(prefix) ~= "string" or not prefix:match("^[%a_][%w_]*$") then
    error("help.methods: prefix must be a name, got " .. tostring(prefix), 2)
  end
  if type(tbl) ~= "table" then error("help.methods: method table of '" .. prefix .. "' must be a table", 2) end
  -- A second type under a prefix (a refinement shares the search's apply)
  -- only adds its metatable; the first one's table stays the listed one.
  if method_tables[prefix] == nil then method_tables[prefix] = tbl end
  local name = rawget(mt or tbl, "__name")
  if type(name) == "string" then
    type_names[prefix] = type_names[prefix] and (type_names[prefix] .. ", " .. name) or name
  end
  kinds[mt or tbl] = prefix
end

-- The prefix of an object's methods ("r" for a run), or nil.
function H.kind(x)
  local mt = getmetatable(x)
  if mt == nil then return nil end
  return kinds[mt]
end

-- Every registered method table: { prefix = table }.
function H.method_tables()
  local out = {}
  for k, v in pairs(method_tables) do out[k] = v end
  return out
end

-- The option names a function's options table takes, for completion inside
-- `{` at the prompt: H.options("gait.run", known [, nested]) with known a
-- set (the function's own table of known options, so the two cannot drift)
-- or a list; nested: { disturb = set | list } for an option whose value is
-- a table of its own.
local option_sets = {}

local function names_of(set)
  local out = {}
  if set[1] ~= nil then
    for _, n in ipairs(set) do out[#out + 1] = n end
  else
    for n in pairs(set) do if type(n) == "string" then out[#out + 1] = n end end
  end
  table.sort(out)
  return out
end

function H.options(name, known, nested)
  if type(name) ~= "string" or type(known) ~= "table" then
    error("help.options: expected a name and a table of option names", 2)
  end
  option_sets[name] = { known = known, nested = nested or {} }
end

-- The sorted option names of entry `name` (or of option `sub` of it), or nil.
function H.options_of(name, sub)
  local o = option_sets[name]
  if not o then return nil end
  if sub then
    local n = o.nested[sub]
    return n and names_of(n) or nil
  end
  return names_of(o.known)
end

function H.register(name, usage, summary, details)
  if type(name) ~= "string" or name == "" then error("help.register: name must be a non-empty string", 2) end
  if type(usage) ~= "string" then error("help.register: usage of '" .. name .. "' must be a string", 2) end
  if type(summary) ~= "string" then error("help.register: summary of '" .. name .. "' must be a string", 2) end
  if details ~= nil and type(details) ~= "string" then
    error("help.register: details of '" .. name .. "' must be a string or nil", 2)
  end
  entries[name] = { name = name, usage = usage, summary = summary, details = details }
end

-- The value a dotted name denotes now: gait.* from the module itself (it
-- need not be a global), anything else from _G.
local function resolve(name)
  local obj, meth = name:match("^([%a_][%w_]*):([%a_][%w_]*)$")
  if obj then
    local t = method_tables[obj]
    return t and rawget(t, meth)
  end
  if name:find(":") then return nil end
  local v
  for part in name:gmatch("[^.]+") do
    if v == nil then
      v = (part == "gait") and namespace or _G[part]
    else
      local ok, x = pcall(function() return v[part] end)
      v = ok and x or nil
    end
    if v == nil then return nil end
  end
  return v
end
H.resolve = resolve

-- Public names of functions that are no entry's value (the __call of an
-- animal's trot table is what a:trot runs): for tracebacks.
local aliases = setmetatable({}, { __mode = "k" })
function H.alias(fn, name) aliases[fn] = name end

-- The public name of function fn, or nil.
function H.name_of(fn)
  if aliases[fn] then return aliases[fn] end
  local e = H.lookup(fn)
  return e and e.name or nil
end

function H.lookup(x)
  if type(x) == "string" then return entries[x] end
  if type(x) ~= "function" and type(x) ~= "table" and type(x) ~= "userdata" then return nil end
  for name, e in pairs(entries) do
    if rawequal(resolve(name), x) then return e end
  end
  return nil
end

function H.list()
  local out = {}
  for _, e in pairs(entries) do out[#out + 1] = e end
  table.sort(out, function(a, b) return a.name < b.name end)
  return out
end

local function listing(prefix)
  local lines, width = {}, 0
  local list = {}
  for _, e in ipairs(H.list()) do
    if not prefix or e.name:sub(1, #prefix) == prefix then list[#list + 1] = e end
  end
  for _, e in ipairs(list) do width = math.max(width, #e.name) end
  -- One line each: long summaries are cut to fit a terminal.
  local room = math.max(30, 100 - width - 4)
  for _, e in ipairs(list) do
    local s = e.summary:gsub("%s+", " ")
    if #s > room then s = s:sub(1, room - 3):gsub("%s*%S*$", "") .. "..." end
    lines[#lines + 1] = ("  %-" .. width .. "s  %s"):format(e.name, s)
  end
  return lines
end

-- The areas help() lists, in order: gait.* functions, then each object
-- type's methods under the object's variable name.
local function areas()
  local lines = { "gait " .. tostring(core.version) .. ": help(f) or ?f shows the usage of f; ?r:plot a method." }
  local function section(title, prefix)
    local l = listing(prefix)
    if #l == 0 then return end
    lines[#lines + 1] = ""
    lines[#lines + 1] = title
    for _, x in ipairs(l) do lines[#lines + 1] = x end
  end
  section("functions:", "gait.")
  local prefixes = {}
  for p in pairs(method_tables) do prefixes[#prefixes + 1] = p end
  table.sort(prefixes)
  for _, p in ipairs(prefixes) do
    local name = type_names[p]
    section("methods of " .. p .. (name and (" (" .. name .. ")") or "") .. ":", p .. ":")
  end
  return table.concat(lines, "\n")
end

-- env: where `?x:m` looks x up (the prompt's variables); _G by default.
function H.text(x, env)
  if x == nil then return areas() end
  if type(x) == "string" and not entries[x] then
    -- ?x:m with x any object of a registered kind (a run named r2, ...).
    local var, meth = x:match("^([%a_][%w_]*):([%a_][%w_]*)$")
    if var and not method_tables[var] then
      local ok, v = pcall(function() return (env or _G)[var] end)
      if not ok then v = nil end
      local k = v ~= nil and H.kind(v)
      if k and entries[k .. ":" .. meth] then x = k .. ":" .. meth end
    end
  end
  local e = H.lookup(x)
  if e then
    local t = e.usage .. "\n  " .. e.summary
    if e.details then t = t .. "\n\n" .. e.details end
    return t
  end
  if x == gait then return H.text(nil) end
  if type(x) == "string" then
    local under = listing(x .. ".")
    if #under > 0 then return table.concat(under, "\n") end
    return "no help for '" .. x .. "'; help() lists what there is"
  end
  if type(x) == "function" then
    local info = debug.getinfo(x, "S")
    local where = info.what == "C" and "a C function" or ("defined at " .. info.short_src .. ":" .. info.linedefined)
    return "no help for this function (" .. where .. ")"
  end
  return "no help for this " .. type(x) .. "; help() lists what there is"
end

function H.help(x, env) print(H.text(x, env)) end

H.register("gait.help", "help([f])  or  ?f at the prompt",
  "lists gait's functions, or shows the usage of one")
H.register("gait.version", "gait.version", "gait's version string, e.g. \"" .. tostring(core.version) .. "\"")
H.register("gait.model", "gait.model{ bodies = {...}, feet = {...}, ground = {...}, ... } -> model",
  "builds a planar multibody model (an immutable tree of rigid bodies)",
  "Each body names its parent and its joint (free, pin, slide or fixed), with mass,\n" ..
  "inertia and centre of mass; feet are contact points on bodies.  Errors name the\n" ..
  "field at fault.")

-- The model's methods and the simulation's are C functions (src/lua/
-- lgait_model.c, lgait_sim.c); their entries are written here, beside
-- gait.model's.
local reg = debug.getregistry()
local function c_methods(prefix, name)
  local mt = reg[name]
  if type(mt) == "table" and type(rawget(mt, "__index")) == "table" then H.methods(prefix, mt.__index, mt) end
end
c_methods("m", "gait.model")
c_methods("sim", "gait.simulation")
H.register("m:state", "s = m:state([q [, qd]])", "a state of the model (zero coordinates and rates by default)")
H.register("m:coordinates", "names = m:coordinates()", "the names of the model's generalised coordinates, in order")
H.register("m:energy", "e = m:energy(s)", "kinetic, potential and total energy (J) at state s")
H.register("m:momentum", "p = m:momentum(s)", "linear momentum (kg m/s) at state s")
H.register("m:com", "c = m:com(s)", "the centre of mass (m) and its velocity (m/s) at state s")
H.register("m:dynamics", "qdd = m:dynamics(s, tau)",
  "forward dynamics with given joint forces, no ground or passive elements")
H.register("m:inverse", "tau = m:inverse(s, qdd)", "inverse dynamics: the joint forces that give accelerations qdd")
H.register("m:mass_matrix", "rows = m:mass_matrix(s)", "the joint-space mass matrix at state s, as rows")
H.register("m:feet", "feet = m:feet(s)", "each foot's position (m) and velocity (m/s) at state s")
H.register("m:poses", "bodies = m:poses(s)", "each body's world pose at state s: name, x, y (m), angle (rad)")
H.register("m:description", "t = m:description()", "the table the model was built from, checked and completed")
H.register("m:simulate", "sim = m:simulate{ state = s, duration = t, dt =, integrator =, sample =, ... }",
  "integrates the model from state s (passive, or under a controller); sim:trace() holds the samples")
H.register("sim:trace", "tr = sim:trace()", "the samples a simulation kept")
-- The lock a gait.jobs checkpoint holds while its sweep runs (lgait_jobs.c).
c_methods("lock", "gait.jobs_lock")
H.register("lock:unlock", "lock:unlock()",
  "releases a gait.jobs checkpoint's lock (also on collection or when a <close> variable holding it goes)")

-- The functions that make a prefix's objects ("gait.run" for r), or nil:
-- what help() heads a method list with; scripts/manpage.lua reads it too.
function H.type_name(prefix) return type_names[prefix] end

return H
