-- tests/shell.lua: the Lua side of the prompt and the environment: the
-- pretty printer, completion, the help registry and the animal search path.

local T = require "gait.test"
local pretty = require "gait.pretty"
local complete = require "gait.complete"
local help = require "gait.help"
local path = require "gait.path"

T.test("tables print with sorted keys, nesting limit and cycle marks", function()
  T.equal(pretty.format({ 3, 1, b = 2, a = "x", [10] = true }), '{3, 1, [10] = true, a = "x", b = 2}')
  T.equal(pretty.format({ a = { b = { c = { d = 1 } } } }), "{a = {b = {c = {...}}}}")
  local t = { name = "loop" }; t.self = t
  T.equal(pretty.format(t), '{name = "loop", self = <cycle>}')
  T.equal(pretty.format({}), "{}")
  T.equal(pretty.format({ ["not an ident"] = 1, ["end"] = 2 }), '{["end"] = 2, ["not an ident"] = 1}')
end)

T.test("long arrays are elided, wide tables broken over lines", function()
  local a = {}
  for i = 1, 1000 do a[i] = i end
  T.equal(pretty.format(a), "{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, ... 990 more}")
  local wide = {}
  for i = 1, 8 do wide["field" .. i] = string.rep("v", 10) end
  local s = pretty.format(wide)
  T.truthy(s:find("^{\n  field1 = \"vvvvvvvvvv\",\n"), s)
end)

T.test("objects print through __tostring or their gait. name, never an address", function()
  local obj = setmetatable({}, { __tostring = function() return "model: 11 bodies, 34.5 kg" end })
  T.equal(pretty.format(obj), "model: 11 bodies, 34.5 kg")
  T.equal(pretty.format({ obj }), "{model: 11 bodies, 34.5 kg}")
  T.equal(pretty.format(setmetatable({}, { __name = "gait.thing" })), "<gait.thing>")
  local broken = setmetatable({}, { __name = "gait.bad", __tostring = function() error("no") end })
  T.truthy(pretty.format(broken):find("^<gait.bad: __tostring failed"))
end)

T.test("completion walks tables, metatables' __index and keywords", function()
  local methods = { trot = function() end, gallop = function() end, mass = 3 }
  local obj = setmetatable({}, { __index = methods })
  local env = setmetatable({ obj = obj, gait = { model = function() end, mode = 1 } }, { __index = _G })
  T.same(complete.candidates("gait.mo", env), { "gait.mode", "gait.model" })
  T.same(complete.candidates("gait.mod", env), { "gait.mode", "gait.model" })
  T.same(complete.candidates("gait.model", env), { "gait.model(" })
  T.same(complete.candidates("obj:", env), { "obj:gallop", "obj:trot" })
  T.same(complete.candidates("x=obj.ma", env), { "x=obj.mass" })
  T.same(complete.candidates("whil", env), { "while" })
  T.same(complete.candidates("nosuch.x", env), {})
  T.same(complete.candidates("str", env), { "string." })
  local mt = { size = function() end }
  mt.__index = function(_, k) return mt[k] or (k == "hidden" and 1 or nil) end
  mt.__complete = function() return { "hidden" } end
  env.u = setmetatable({}, mt)
  T.same(complete.candidates("u.", env), { "u.hidden", "u.size" })
  T.same(complete.candidates("1+gait.mo", env), { "1+gait.mode", "1+gait.model" })
end)

T.test("help lists registered functions and shows usage by name or value", function()
  local f = function() end
  gait.test_help_probe = f
  help.register("gait.test_help_probe", "gait.test_help_probe(x) -> y", "a probe for the tests", "More words.")
  T.equal(help.lookup("gait.test_help_probe").summary, "a probe for the tests")
  T.equal(help.lookup(f).name, "gait.test_help_probe")
  T.equal(help.text(f), "gait.test_help_probe(x) -> y\n  a probe for the tests\n\nMore words.")
  T.truthy(help.text():find("\n  gait.test_help_probe%s+a probe for the tests"), help.text())
  T.truthy(help.text():find("gait.model", 1, true))
  T.truthy(help.text(print):find("no help"))
  T.errors(function() help.register("x", 1, "s") end, "usage of 'x' must be a string")
  gait.test_help_probe = nil
end)

T.test("find_animal: paths as given, names through ./animals, GAIT_PATH, sharedir", function()
  local dir = os.tmpname()
  os.remove(dir)
  os.execute("mkdir -p " .. dir .. "/animals")
  local f = assert(io.open(dir .. "/animals/test_beast.lua", "w"))
  f:write("return {}\n")
  f:close()
  T.equal(gait.find_animal(dir .. "/animals/test_beast.lua"), dir .. "/animals/test_beast.lua")
  T.errors(function() gait.find_animal("no/such/file.lua") end, "cannot read animal file 'no/such/file.lua'")
  -- The search list: ./animals first, then GAIT_PATH, then the share dir.
  local dirs = path.dirs()
  T.equal(dirs[1], "./animals")
  T.equal(dirs[#dirs - (gait.prefix and 1 or 0)], gait.sharedir .. "/animals")
  local msg = T.errors(function() gait.find_animal("no_such_beast") end, "no animal 'no_such_beast'")
  T.truthy(msg:find("./animals/no_such_beast.lua", 1, true), msg)
  T.truthy(msg:find(gait.sharedir .. "/animals/no_such_beast.lua", 1, true), msg)
  os.execute("rm -rf " .. dir)
end)

T.test("GAIT_PATH directories are searched (in a child process)", function()
  local interp, i = arg[-1], -1
  while arg[i - 1] do i = i - 1; interp = arg[i] end
  local dir = os.tmpname()
  os.remove(dir)
  os.execute("mkdir -p " .. dir)
  local f = assert(io.open(dir .. "/pathbeast.lua", "w")); f:write("return {}\n"); f:close()
  local p = io.popen(("GAIT_PATH=/nonexistent:%s '%s' -e 'print(require(\"gait\").find_animal(\"pathbeast\"))' 2>&1")
    :format(dir, interp))
  local out = p:read("a")
  p:close()
  os.execute("rm -rf " .. dir)
  T.equal(out, dir .. "/pathbeast.lua\n")
end)
