-- gait.pretty: values as the prompt shows them.
--
--   pretty.format(v [, opts]) -> string
--   opts: depth (nesting shown, 3), items (array elements shown, 10),
--         fields (other keys shown, 40), width (one-line limit, 78)
--
-- Tables print with the array part first, then the other keys sorted;
-- deeper tables than `depth` print as {...}, a table met again on the way
-- down as <cycle>.  gait's own objects (a metatable with __tostring, or a
-- __name starting with "gait.") print through their __tostring: a compact
-- summary with units rather than an address.

local M = {}

local defaults = { depth = 3, items = 10, fields = 40, width = 78 }

local keywords = {}
for w in ([[and break do else elseif end false for function goto if in
  local nil not or repeat return then true until while]]):gmatch("%a+") do keywords[w] = true end

local function is_ident(k)
  return type(k) == "string" and k:match("^[%a_][%w_]*$") and not keywords[k]
end

-- The string a value with its own printing shows, or nil.
local function own_tostring(v)
  local mt = getmetatable(v)
  if type(mt) ~= "table" then return nil end
  local name = rawget(mt, "__name")
  if rawget(mt, "__tostring") then
    local ok, s = pcall(tostring, v)
    if ok then return s end
    return "<" .. (type(name) == "string" and name or type(v)) .. ": __tostring failed: " .. tostring(s) .. ">"
  end
  if type(name) == "string" and name:sub(1, 5) == "gait." then return "<" .. name .. ">" end
  return nil
end
M.own_tostring = own_tostring

-- Function names from the help registry, when it is loaded.
local function funcname(f)
  local help = package.loaded["gait.help"]
  local e = help and help.lookup and help.lookup(f)
  return e and e.name
end

local function scalar(v, quote)
  local tv = type(v)
  if tv == "string" then return quote and string.format("%q", v):gsub("\\\n", "\\n") or v end
  if tv == "function" then
    local name = funcname(v)
    return name and ("function: " .. name) or tostring(v)
  end
  return tostring(v)
end

local function keyorder(a, b)
  local ta, tb = type(a), type(b)
  if ta ~= tb then
    if ta == "number" then return true end
    if tb == "number" then return false end
    return ta < tb
  end
  if ta == "number" or ta == "string" then return a < b end
  return tostring(a) < tostring(b)
end

local function keytext(k)
  if is_ident(k) then return k end
  return "[" .. scalar(k, true) .. "]"
end

-- Renders v; `path` holds the tables being rendered above (cycle marks).
local function render(v, o, level, path, indent)
  if type(v) ~= "table" and type(v) ~= "userdata" then return scalar(v, level > 0) end
  local own = own_tostring(v)
  if own then return own end
  if type(v) == "userdata" then return tostring(v) end
  if path[v] then return "<cycle>" end
  if next(v) == nil then return "{}" end
  if level >= o.depth then return "{...}" end
  path[v] = true

  local parts = {}
  local n = #v
  local shown = math.min(n, o.items)
  for i = 1, shown do parts[#parts + 1] = render(v[i], o, level + 1, path, indent .. "  ") end
  if n > shown then parts[#parts + 1] = ("... %d more"):format(n - shown) end

  local keys = {}
  for k in pairs(v) do
    if not (math.type(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
  end
  table.sort(keys, keyorder)
  for i, k in ipairs(keys) do
    if i > o.fields then
      parts[#parts + 1] = ("... %d more"):format(#keys - o.fields)
      break
    end
    parts[#parts + 1] = keytext(k) .. " = " .. render(v[k], o, level + 1, path, indent .. "  ")
  end
  path[v] = nil

  -- One line when it fits, else one entry a line.
  local line = "{" .. table.concat(parts, ", ") .. "}"
  if #line + #indent <= o.width and not line:find("\n") then return line end
  local inner = indent .. "  "
  return "{\n" .. inner .. table.concat(parts, ",\n" .. inner) .. "\n" .. indent .. "}"
end

function M.format(v, opts)
  local o = {}
  for k, d in pairs(defaults) do o[k] = (opts and opts[k]) or d end
  return render(v, o, 0, {}, "")
end

-- Prints values as the REPL does: each formatted, separated by tabs.
function M.print(...)
  local n = select("#", ...)
  local out = {}
  for i = 1, n do out[i] = M.format((select(i, ...))) end
  io.write(table.concat(out, "\t"), "\n")
end

return M
