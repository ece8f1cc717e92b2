-- tests/module.lua: the C module is gait.core and lua/gait/init.lua builds
-- the public namespace from it, so require "gait" works with the paths
-- LuaRocks and most users set (LUA_PATH with ?/init.lua), in the
-- executable, and from a tree that `luarocks make` installed.
local T = require "gait.test"

local function sh(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read("a")
  local ok = p:close()
  return out, ok
end

local function have(cmd) return os.execute("command -v " .. cmd .. " >/dev/null 2>&1") end

-- What each way of loading must show: the namespace, its core, one run.
local probe = [[
local g = require "gait"
local core = require "gait.core"
assert(g == require "gait", "one namespace")
assert(g.core == core and type(core._run) == "function", "gait.core holds the C functions")
assert(g.run ~= core.run and type(g.run) == "function", "gait.run is the Lua layer's")
local r = g.animal("goat"):trot{ strides = 3, settle = 0 }
print(g.version, r.status)
]]

local function probe_file()
  local dir = T.tmpdir()
  local path = dir .. "/probe.lua"
  T.write(path, probe)
  return path, dir
end

T.test("stock lua5.4 with LUA_PATH ./lua/?.lua;./lua/?/init.lua loads gait (no C stack overflow)", function()
  if not have("lua5.4") then T.skip("lua5.4 is not installed") end
  local f = io.open("gait.so")
  if not f then T.skip("no ./gait.so (run from the source tree after make)") end
  f:close()
  local path, dir = probe_file()
  local out, ok = sh("LUA_PATH='./lua/?.lua;./lua/?/init.lua;;' LUA_CPATH='./?.so;;' lua5.4 " .. T.shq(path))
  T.remove_tree(dir)
  T.truthy(ok, out)
  T.equal(out, gait.version .. "\tok\n")
end)

T.test("the executable preloads gait.core and gait is built from it", function()
  T.truthy(gait.core == require "gait.core", "gait.core")
  T.truthy(type(gait.core._run) == "function" and gait._run == gait.core._run)
end)

T.test("luarocks make installs gait into a tree that require \"gait\" loads from", function()
  if not have("luarocks") then T.skip("luarocks is not installed (Debian: apt-get install luarocks)") end
  if not have("lua5.4") then T.skip("lua5.4 is not installed") end
  local rockspec = io.popen("ls gait-*.rockspec 2>/dev/null"):read("l")
  if not rockspec then T.skip("no gait-*.rockspec here (run from the source tree)") end
  local tree = T.tmpdir()
  local out, ok = sh("luarocks --lua-version 5.4 make --tree " .. T.shq(tree) .. " " .. T.shq(rockspec))
  T.truthy(ok, out)
  local path, dir = probe_file()
  -- From elsewhere than the source tree: only the rock tree can answer.
  local run_out, run_ok = sh("cd " .. T.shq(dir) .. " && eval \"$(luarocks --lua-version 5.4 --tree " ..
    T.shq(tree) .. " path)\" && lua5.4 " .. T.shq(path))
  T.remove_tree(tree)
  T.remove_tree(dir)
  T.truthy(run_ok, run_out)
  T.equal(run_out, gait.version .. "\tok\n")
end)

-- The Lua layer's modules, as text: each returns a table of its own, none
-- requires "gait" or adds to it (init.lua alone builds the namespace),
-- and none requires inside a function (to dodge a load-order cycle).
local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local layer = here .. "/../lua/gait"

local function strip_strings(line)
  return (line:gsub('\\.', ""):gsub('"[^"]*"', '""'):gsub("'[^']*'", "''"))
end

T.test("lua/gait/*.lua: modules return their own tables; only init.lua builds gait", function()
  local p = io.popen('ls "' .. layer .. '"/*.lua')
  local n = 0
  for file in p:lines() do
    local name = file:match("([^/]+)%.lua$")
    local text = T.read(file)
    local last = text:match("return%s+([%a_][%w_]*)%s*$")
    T.truthy(last and text:find("local " .. last .. "%s*=") , name .. ": ends with return <a local table>")
    if name ~= "init" then
      local i = 0
      for line in (text .. "\n"):gmatch("(.-)\n") do
        i = i + 1
        local raw = line:gsub("^%s*%-%-.*$", "")
        local code = strip_strings(raw):gsub("%-%-.*$", "")
        local where = name .. ".lua:" .. i .. ": "
        T.truthy(not raw:find("require%s*%(?%s*[\"']gait[\"']"), where .. "requires \"gait\": " .. line)
        T.truthy(not code:find("^%s*function%s+gait%.") and not code:find("^%s*gait%.[%w_]+%s*="),
          where .. "adds to gait: " .. line)
        T.truthy(not code:find("^%s+.*%f[%w_]require%f[^%w_]"), where .. "requires inside a function: " .. line)
      end
    end
    n = n + 1
  end
  p:close()
  T.less(10, n, "the modules were found")
end)
