-- gait.path: where animal files are found.
--
--   gait.find_animal(name) -> path
--
-- A name holding a "/" or ending in ".lua" is a path, used as it is.  Any
-- other name is looked for as <name>.lua in, in order:
--   ./animals, each directory of $GAIT_PATH (colon-separated),
--   <gait.sharedir>/animals, and <gait.prefix>/share/gait/animals.
-- gait.sharedir is the tree this Lua layer was loaded from (the source tree,
-- or PREFIX/share/gait once installed): the directory holding lua/ and
-- animals/.  gait.prefix is the install prefix compiled into the gait
-- executable (absent under stock lua5.4).

local core = require "gait.core"

local M = {}

local function readable(p)
  local f = io.open(p, "r")
  if f then f:close() return true end
  return false
end

-- The directory holding lua/gait/path.lua, i.e. this file.
local function own_root()
  local src = debug.getinfo(1, "S").source
  if src:sub(1, 1) ~= "@" then return nil end
  local file = src:sub(2)
  if file == "lua/gait/path.lua" then return "." end
  return file:match("^(.*)/lua/gait/path%.lua$")
end

-- The tree this layer was loaded from (the source tree, or PREFIX/share/gait).
M.sharedir = own_root()

-- The directory of this file: a LuaRocks tree keeps the animals beside the
-- Lua layer (make rock-install), in <luadir>/gait/animals; looked in only
-- where this is no source or share tree.
local function own_dir()
  local src = debug.getinfo(1, "S").source
  return src:sub(1, 1) == "@" and src:sub(2):match("^(.*)/path%.lua$") or nil
end
local beside = not M.sharedir and own_dir() or nil

-- The directories searched, in order.
function M.dirs()
  local dirs, seen = {}, {}
  local function add(d)
    if d and d ~= "" and not seen[d] then seen[d] = true; dirs[#dirs + 1] = d end
  end
  add("./animals")
  for d in (os.getenv("GAIT_PATH") or ""):gmatch("[^:]+") do add(d) end
  if M.sharedir then add(M.sharedir .. "/animals") end
  -- The install prefix the executable was built with (gait.core.prefix:
  -- absent under stock lua5.4).
  if core.prefix then add(core.prefix .. "/share/gait/animals") end
  if beside then add(beside .. "/animals") end
  return dirs
end

function M.find_animal(name)
  if type(name) ~= "string" or name == "" then
    error("gait.find_animal: name must be a non-empty string, got " .. tostring(name), 2)
  end
  if name:find("/") or name:match("%.lua$") then
    if readable(name) then return name end
    error("gait.find_animal: cannot read animal file '" .. name .. "'", 2)
  end
  local tried = {}
  for _, d in ipairs(M.dirs()) do
    local p = d .. "/" .. name .. ".lua"
    if readable(p) then return p end
    tried[#tried + 1] = p
  end
  error("gait.find_animal: no animal '" .. name .. "'; looked for:\n  " .. table.concat(tried, "\n  ") ..
        "\n(set GAIT_PATH to a colon-separated list of directories to look in more places)", 2)
end

local ok, help = pcall(require, "gait.help")
if ok then
  help.register("gait.find_animal", "gait.find_animal(name) -> path",
    "finds animals/<name>.lua (./animals, $GAIT_PATH, the installed animals)",
    "A name with a '/' or ending in .lua is a path.  Otherwise <name>.lua is looked\n" ..
    "for in " .. "./animals, each directory of $GAIT_PATH, then gait.sharedir/animals.")
end

return M
