-- gait.help: the registry behind help() and `?name` at the prompt.
--
--   local H = require "gait.help"
--   H.register("gait.fit", "gait.fit(masses, values) -> fit",
--              "fits y = a M^b on log-log axes", "longer text ...")
--   H.lookup(x)   -> entry | nil   by dotted name or by the value itself
--   H.text(x)     -> string        what help(x) prints
--   gait.help(x)  prints it; help() with no argument lists every entry
--
-- Entries are keyed by dotted name ("gait.fit"; methods may use "a:trot").
-- Lookup by value resolves each name to its value when asked, so a function
-- registered before it exists, or replaced later, is still found.

local core = require "gait.core"

local H = {}
local entries = {}
-- The public namespace the "gait." names resolve in: init.lua hands it over
-- once it is built (H.bind).
local namespace = core

function H.bind(ns) namespace = ns end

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

function H.text(x)
  if x == nil then
    local lines = listing()
    table.insert(lines, 1, "gait " .. tostring(core.version) .. ": help(f) or ?f shows the usage of f.")
    return table.concat(lines, "\n")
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

function H.help(x) print(H.text(x)) end

H.register("gait.help", "help([f])  or  ?f at the prompt",
  "lists gait's functions, or shows the usage of one")
H.register("gait.version", "gait.version", "gait's version string, e.g. \"" .. tostring(core.version) .. "\"")
H.register("gait.model", "gait.model{ bodies = {...}, feet = {...}, ground = {...}, ... } -> model",
  "builds a planar multibody model (an immutable tree of rigid bodies)",
  "Each body names its parent and its joint (free, pin, slide or fixed), with mass,\n" ..
  "inertia and centre of mass; feet are contact points on bodies.  Errors name the\n" ..
  "field at fault.")

return H
