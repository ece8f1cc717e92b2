-- gait.plain: plain data (tables of numbers, strings, booleans) as Lua
-- source text and back, for job lists, results and checkpoints.
--
--   local plain = require "gait.plain"
--   text = plain.encode(value [, where])   -- raises on functions, userdata, cycles
--   value = plain.decode(text, name)       -- nil, message on bad text
--   plain.hash(text)                       -- 16 hex digits (FNV-1a, 64 bit)
--
-- The text is canonical: keys sorted, every float with all 17 digits, so
-- one value always encodes to the same bytes and decodes to the same bits.
-- That is what makes a sweep's results identical whichever thread or rank
-- computed them, and its checkpoint hash a fingerprint of the job list.
local format, concat, sort = string.format, table.concat, table.sort
local mtype, huge, mininteger = math.type, math.huge, math.mininteger

local M = {}

local function number_text(v)
  if mtype(v) == "integer" then
    -- "-9223372036854775808" would read back as a float.
    if v == mininteger then return "(-9223372036854775807-1)" end
    return format("%d", v)
  end
  if v ~= v then return "(0/0)" end
  if v == huge then return "(1/0)" end
  if v == -huge then return "(-1/0)" end
  local s = format("%.17g", v)
  if not s:find("[.eEn]") then s = s .. ".0" end -- stays a float, and -0.0 keeps its sign
  return s
end

local function key_text(k)
  if type(k) == "string" and k:match("^[%a_][%w_]*$") then return k end
  if type(k) == "string" then return "[" .. format("%q", k) .. "]" end
  return "[" .. number_text(k) .. "]"
end

-- Numbers before strings, each in their own order: a total order on keys.
local function key_less(a, b)
  local ta, tb = type(a), type(b)
  if ta ~= tb then return ta == "number" end
  return a < b
end

local function encode(v, out, where, open)
  local t = type(v)
  if t == "number" then
    out[#out + 1] = number_text(v)
  elseif t == "string" then
    out[#out + 1] = format("%q", v)
  elseif t == "boolean" then
    out[#out + 1] = tostring(v)
  elseif t == "table" then
    if open[v] then error(where .. ": a table that contains itself is not plain data", 0) end
    if getmetatable(v) ~= nil then error(where .. ": a table with a metatable is not plain data", 0) end
    open[v] = true
    local n = #v
    local keys = {}
    for k in pairs(v) do
      local tk = type(k)
      if tk ~= "string" and tk ~= "number" then
        error(format("%s: a %s key is not plain data", where, tk), 0)
      end
      if k ~= k then error(where .. ": a nan key is not plain data", 0) end
      if not (mtype(k) == "integer" and k >= 1 and k <= n) then keys[#keys + 1] = k end
    end
    sort(keys, key_less)
    out[#out + 1] = "{"
    for i = 1, n do
      encode(v[i], out, where .. "[" .. i .. "]", open)
      out[#out + 1] = ","
    end
    for _, k in ipairs(keys) do
      out[#out + 1] = key_text(k) .. "="
      local sub = type(k) == "string" and k:match("^[%a_][%w_]*$") and (where .. "." .. k)
                  or (where .. "[" .. (type(k) == "string" and format("%q", k) or number_text(k)) .. "]")
      encode(v[k], out, sub, open)
      out[#out + 1] = ","
    end
    out[#out + 1] = "}"
    open[v] = nil
  else
    error(format("%s: a %s is not plain data (only tables, numbers, strings and booleans)", where, t), 0)
  end
end

function M.encode(v, where)
  local out = {}
  encode(v, out, where or "value", {})
  return concat(out)
end

-- Text is loaded with no environment and a bound on the instructions it may
-- run, so a foreign or damaged file can neither call anything nor loop.
local STEPS = 1e8

function M.decode(text, name)
  local chunk, err = load("return " .. text, "=" .. (name or "text"), "t", {})
  if not chunk then return nil, err end
  local co = coroutine.create(chunk)
  debug.sethook(co, function() error("not plain data: it runs too long", 0) end, "", STEPS)
  local ok, v = coroutine.resume(co)
  if not ok then return nil, tostring(v) end
  return v
end

-- FNV-1a over the bytes; Lua's integers wrap, which is the 64-bit product.
function M.hash(text)
  local h = -3750763034362895579 -- 0xcbf29ce484222325
  for i = 1, #text do
    h = (h ~ text:byte(i)) * 1099511628211
  end
  return format("%016x", h)
end

return M
