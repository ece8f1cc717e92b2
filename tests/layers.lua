-- tests/layers.lua: src/ shows its layers, and the #include lines run only
-- downward: engine <- quadruped <- analysis <- lua (the binding) <- front
-- (the files directly in src/: the command line main.c, the prompt
-- prompt.c, the interruptible calls interrupt.c, and their private
-- headers).  The core (engine, quadruped, analysis) builds without Lua's
-- headers on the include path; readline belongs to the front alone.
local T = require "gait.test"

local here = (debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$")) or "tests"
local src = here .. "/../src"

local rank = { engine = 1, quadruped = 2, analysis = 3, lua = 4, front = 5 }

-- The layer of a file under src/, by its directory; src/gait.h, the
-- umbrella of the core, is the analysis layer's (it includes it).
local function layer_of(rel)
  local dir = rel:match("^([%w_]+)/")
  if dir then return dir end
  if rel == "gait.h" then return "analysis" end
  return "front"
end

local function files()
  local out = {}
  local p = io.popen('cd "' .. src .. '" && ls *.c *.h */*.c */*.h 2>/dev/null')
  for f in p:lines() do out[#out + 1] = f end
  p:close()
  return out
end

T.test("src/: the core in engine/, quadruped/, analysis/; the binding in lua/; the front beside them", function()
  local seen = {}
  for _, f in ipairs(files()) do
    local l = layer_of(f)
    T.truthy(rank[l], f .. ": in no known layer")
    seen[l] = (seen[l] or 0) + 1
  end
  for l in pairs(rank) do T.less(0, seen[l] or 0, "layer " .. l .. " has files") end
end)

T.test("#include lines run only downward, only the binding and the front include Lua, only the front readline", function()
  local checked, readline = 0, 0
  for _, f in ipairs(files()) do
    local from = layer_of(f)
    local i = 0
    for line in (T.read(src .. "/" .. f) .. "\n"):gmatch("(.-)\n") do
      i = i + 1
      local quoted = line:match('^%s*#%s*include%s+"([^"]+)"')
      local angled = line:match("^%s*#%s*include%s+<([^>]+)>")
      local where = string.format("src/%s:%d: %s", f, i, line)
      if quoted then
        local to = layer_of(quoted)
        T.truthy(io.open(src .. "/" .. quoted) ~= nil, where .. ": resolves from src/")
        T.truthy(rank[to] <= rank[from], where .. ": " .. from .. " includes the " .. to .. " layer above it")
        checked = checked + 1
      elseif angled and (angled:match("^lua") or angled:match("^lauxlib")) then
        T.truthy(rank[from] >= rank.lua, where .. ": the " .. from .. " layer includes " .. angled)
      elseif angled and angled:match("^readline/") then
        T.truthy(from == "front", where .. ": the " .. from .. " layer includes " .. angled)
        readline = readline + 1
      end
    end
  end
  T.less(20, checked, "the include lines were read")
  T.less(0, readline, "the prompt's readline includes were read")
end)

T.test("no file under src/ is over 650 lines (the layout's bound is about 600)", function()
  local n = 0
  for _, f in ipairs(files()) do
    local lines = select(2, (T.read(src .. "/" .. f) or ""):gsub("\n", ""))
    T.less(lines, 651, "src/" .. f .. ": " .. lines .. " lines: split it by its concerns (doc/layout.md)")
    n = n + 1
  end
  T.less(30, n, "the files were read")
end)

T.test("the core compiles without Lua's headers on the include path", function()
  if not os.execute("command -v cc >/dev/null 2>&1 && pkg-config --exists gsl") then
    T.skip("no cc or no pkg-config gsl here")
  end
  local gsl = io.popen("pkg-config --cflags gsl"):read("a"):gsub("%s+$", "")
  local n = 0
  for _, f in ipairs(files()) do
    local l = layer_of(f)
    if f:match("%.c$") and rank[l] <= rank.analysis then
      local cmd = string.format('cc -std=c11 -fsyntax-only -D_POSIX_C_SOURCE=200809L -I"%s" %s "%s/%s" 2>&1',
        src, gsl, src, f)
      local p = io.popen(cmd)
      local out = p:read("a")
      local ok = p:close()
      T.truthy(ok, "src/" .. f .. " needs more than the core's headers: " .. out)
      n = n + 1
    end
  end
  T.less(10, n, "the core's files were compiled")
end)
