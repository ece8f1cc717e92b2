-- gait.help: every public function and method has an entry, reachable by
-- name (?gait.run, ?r:plot), by value (help(r.csv)) and listed by help().
local T = require "gait.test"
local gait = require "gait"
local H = require "gait.help"

local function callable(v)
  if type(v) == "function" then return true end
  local mt = getmetatable(v)
  return type(mt) == "table" and rawget(mt, "__call") ~= nil
end

local function public(k) return type(k) == "string" and not k:find("^_") end

-- The public functions of the namespace with no entry, as "gait.x" names:
-- its functions, and those of its public sub-tables (gait.figures,
-- gait.Run, ...) one level down.  gait.core is the C module the namespace
-- copies, not a second set of names.
local function undocumented_functions(ns, prefix)
  local missing = {}
  for k, v in pairs(ns) do
    if public(k) and k ~= "core" then
      if type(v) == "function" and not H.lookup(v) then
        missing[#missing + 1] = prefix .. k
      elseif type(v) == "table" then
        for k2, v2 in pairs(v) do
          if public(k2) and type(v2) == "function" and not H.lookup(v2) then
            missing[#missing + 1] = prefix .. k .. "." .. k2
          end
        end
      end
    end
  end
  table.sort(missing)
  return missing
end

-- The methods of an object with no entry: each public callable its
-- metatable's __index table offers, looked up as ?x:name with x the object.
local function undocumented_methods(obj, label)
  local missing = {}
  local mt = getmetatable(obj)
  local ix = type(mt) == "table" and rawget(mt, "__index")
  if type(ix) ~= "table" then return { label .. ": no method table" } end
  for k, v in pairs(ix) do
    if public(k) and callable(v) then
      local text = H.text("x:" .. k, { x = obj })
      if text:find("^no help") then missing[#missing + 1] = label .. ":" .. k end
      if type(v) == "function" and not H.lookup(v) then missing[#missing + 1] = label .. "." .. k .. " (by value)" end
    end
  end
  table.sort(missing)
  return missing
end

T.test("the walkers find an undocumented function and method", function()
  local fake = { documented = gait.run, undocumented = function() end, _private = function() end }
  T.same(undocumented_functions({ f = fake.undocumented, g = fake.documented, sub = fake }, "gait."),
    { "gait.f", "gait.sub.undocumented" })
  local obj = setmetatable({}, { __index = fake })
  T.same(undocumented_methods(obj, "obj"), { "obj.undocumented (by value)", "obj:documented", "obj:undocumented" })
end)

T.test("every public function of the gait namespace has an entry", function()
  T.same(undocumented_functions(gait, "gait."), {})
end)

-- One object of every type a user meets, with the cheapest constructor.
local function objects()
  local a = gait.animal("goat")
  local m = a:model("trot")
  local objs = {
    { "animal", a }, { "model", m },
    { "run", setmetatable({}, gait.Run) }, { "cycle", setmetatable({}, gait.Cycle) },
    { "search", setmetatable({}, gait.Search) }, { "family", setmetatable({}, gait.Family) }, { "refine", setmetatable({}, gait.Refine) },
    { "fit", gait.fit({ 1, 2, 4, 8 }, { 1, 2.1, 3.9, 8.2 }) },
    { "power law", gait.reference("k_vert").model },
  }
  -- The C module's object types: every metatable "gait.*" in the registry
  -- that has methods (a model's, a simulation's, ...).
  for name, mt in pairs(debug.getregistry()) do
    if type(name) == "string" and name:find("^gait%.") and type(mt) == "table" and
       type(rawget(mt, "__index")) == "table" then
      objs[#objs + 1] = { name, setmetatable({}, mt) }
    end
  end
  return objs, a
end

T.test("every method of every object type has an entry", function()
  local objs = objects()
  local missing = {}
  for _, o in ipairs(objs) do
    for _, name in ipairs(undocumented_methods(o[2], o[1])) do missing[#missing + 1] = name end
  end
  T.same(missing, {})
end)

T.test("an animal's gaits, callable fields, are documented as methods", function()
  local _, a = objects()
  for _, g in ipairs{ "trot", "gallop" } do
    T.truthy(callable(a[g]), g .. " is callable")
    local text = H.text("x:" .. g, { x = a })
    T.truthy(text:find("gait.run(a, \"" .. g .. "\"", 1, true), text)
  end
end)

T.test("?r:plot and help(value) show the usage", function()
  T.truthy(H.text("r:plot"):find("^r:plot%("), H.text("r:plot"))
  T.truthy(H.text(gait.Run.csv):find("^path = r:csv%(path%)"), H.text(gait.Run.csv))
  local m = gait.animal("goat"):model("trot")
  T.truthy(H.text(m.simulate):find("m:simulate", 1, true), H.text(m.simulate))
  local f = gait.fit({ 1, 2, 4 }, { 1, 2, 4 })
  T.truthy(H.text(f.predict):find("f:predict", 1, true), H.text(f.predict))
  -- Any variable name: the object's type finds the entry.
  T.truthy(H.text("run2:plot", { run2 = setmetatable({}, gait.Run) }):find("^r:plot%("))
  T.truthy(H.text("nosuch:plot", {}):find("^no help"))
end)

T.test("help() lists functions and each type's methods by area", function()
  local text = H.text()
  local fpos = text:find("\nfunctions:\n", 1, true)
  local rpos = text:find("\nmethods of r (gait.run):\n", 1, true)
  T.truthy(fpos and rpos and fpos < rpos, text)
  for _, name in ipairs{ "gait.run", "r:plot", "r:csv", "a:trot", "a:gallop", "m:simulate", "f:predict", "c:apply", "s:apply" } do
    T.truthy(text:find("\n  " .. name .. " ", 1, true), name .. " listed")
  end
end)
