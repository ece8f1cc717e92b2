-- gait.complete: Tab completion at the prompt.
--
--   complete.candidates(text, env) -> { "gait.model", ... }
--
-- `text` is the word readline hands over (it does not break at "." or ":").
-- Its trailing name chain a.b.c or a.b:c is completed: the part before the
-- last separator is evaluated by indexing (no calls), then the keys of the
-- result are offered: its own string keys and, through metatables, the keys
-- of __index tables (so userdata methods appear), or with an __index
-- function the metatable's own keys and the names a __complete(obj)
-- metamethod returns; after ":" only what can be called (functions, and
-- tables with __call such as an animal's trot and gallop).  Names starting
-- with "_" (private fields, metamethods) are offered only once "_" is typed.
-- With no separator, the names visible at the prompt and Lua's keywords.
-- A lone candidate gets a suffix telling what it is: "(" a function, "."
-- a table.
--
--   complete.in_string(text, before, env) -> { ... } | nil
-- Inside an open string: `before` is the line up to the quote.  After
-- gait.animal( the animal names of gait.find_animal's search path, after
-- r:plot( the run's series names; nil elsewhere (readline then completes
-- file names).
--
--   complete.in_table(text, before, env) -> { "strides = ", ... } | nil
-- In a key's place inside `{` given to a function with registered options
-- (help.options: `a:trot{st`, `gait.search(a, "trot", {gen`, or one level
-- down, `a:trot{disturb = {at`): the options not given yet; nil elsewhere.

local path = require "gait.path"
local help = require "gait.help"
local files = require "gait.files"
local draw = require "gait.draw"

local M = {}

local keywords = {}
for w in ([[and break do else elseif end false for function goto if in
  local nil not or repeat return then true until while]]):gmatch("%a+") do keywords[#keywords + 1] = w end

local function index(v, k)
  local ok, r = pcall(function() return v[k] end)
  if ok then return r end
  return nil
end

-- Adds the string keys of t, and of its __index chain, to set.
local function collect(v, set, depth)
  if depth > 8 or v == nil then return end
  if type(v) == "table" then
    for k in pairs(v) do
      if type(k) == "string" and k:match("^[%a_][%w_]*$") then set[k] = true end
    end
  end
  local mt = getmetatable(v)
  if type(mt) == "table" then
    local ix = rawget(mt, "__index")
    if type(ix) == "table" then
      collect(ix, set, depth + 1)
    elseif type(ix) == "function" then
      -- A lookup function cannot be enumerated: offer the metatable's own
      -- non-metamethod keys (where such methods usually live) ...
      for k in pairs(mt) do
        if type(k) == "string" and k:match("^[%a_][%w_]*$") and k:sub(1, 2) ~= "__" then set[k] = true end
      end
    end
    -- ... and whatever the object lists itself: __complete(obj) -> names.
    local lister = rawget(mt, "__complete")
    if type(lister) == "function" then
      local ok, names = pcall(lister, v)
      if ok and type(names) == "table" then
        for _, k in ipairs(names) do if type(k) == "string" then set[k] = true end end
      end
    end
  end
end

local function callable(v)
  if type(v) == "function" then return true end
  local mt = getmetatable(v)
  return type(mt) == "table" and rawget(mt, "__call") ~= nil
end

function M.candidates(text, env)
  env = env or _G
  local before, chain = text:match("^(.-)([%a_][%w_%.:]*)$")
  if not chain then
    before, chain = text, ""
  end
  local base, sep, partial = chain:match("^(.*)([.:])([%w_]*)$")
  local names = {}
  local subject
  if base then
    if base:find(":") or base == "" then return {} end
    for part in base:gmatch("[^.]+") do
      subject = (subject == nil) and index(env, part) or index(subject, part)
      if subject == nil then return {} end
    end
    collect(subject, names, 0)
  else
    partial, base, sep = chain, "", ""
    collect(env, names, 0)
    collect(_G, names, 0)   -- the REPL's env reaches _G through a function
    local vars = getmetatable(env) and getmetatable(env).__names
    if vars then for k in pairs(vars()) do names[k] = true end end
    for _, w in ipairs(keywords) do names[w] = true end
  end

  local out = {}
  local private = partial:sub(1, 1) == "_"
  for k in pairs(names) do
    if k:sub(1, #partial) == partial and (private or k:sub(1, 1) ~= "_") then
      local v = subject ~= nil and index(subject, k) or (base == "" and index(env, k))
      if sep ~= ":" or callable(v) then out[#out + 1] = { k = k, v = v } end
    end
  end
  table.sort(out, function(a, b) return a.k < b.k end)
  local list = {}
  for i, c in ipairs(out) do list[i] = before .. base .. sep .. c.k end
  if #out == 1 then
    local v = out[1].v
    local mt = getmetatable(v)
    if type(v) == "function" or (type(mt) == "table" and rawget(mt, "__call")) then
      list[1] = list[1] .. "("
    elseif type(v) == "table" and not (type(mt) == "table" and rawget(mt, "__tostring")) then
      list[1] = list[1] .. "."
    end
  end
  return list
end

-- The animal names on the search path, each once, sorted.
function M.animal_names()
  local seen, out = {}, {}
  for _, d in ipairs(path.dirs()) do
    local p = io.popen("ls -1 " .. files.shq(d) .. " 2>/dev/null")
    if p then
      for f in p:lines() do
        local n = f:match("^(.+)%.lua$")
        if n and not seen[n] then seen[n] = true; out[#out + 1] = n end
      end
      p:close()
    end
  end
  table.sort(out)
  return out
end

-- The brackets still open at the end of src, outside strings: a stack of
-- { ch =, pos = }; nil when src ends inside a string or a comment.
local function open_brackets(src)
  local stack, i, n = {}, 1, #src
  while i <= n do
    local c = src:sub(i, i)
    if c == '"' or c == "'" then
      local j = i + 1
      while j <= n and src:sub(j, j) ~= c do
        if src:sub(j, j) == "\\" then j = j + 1 end
        j = j + 1
      end
      if j > n then return nil end
      i = j + 1
    elseif src:sub(i, i + 1) == "--" then
      return nil
    elseif c == "[" and src:match("^%[=*%[", i) then
      local eq = src:match("^%[(=*)%[", i)
      local _, e = src:find("]" .. eq .. "]", i, true)
      if not e then return nil end
      i = e + 1
    else
      if c == "(" or c == "{" or c == "[" then stack[#stack + 1] = { ch = c, pos = i }
      elseif c == ")" or c == "}" or c == "]" then stack[#stack] = nil end
      i = i + 1
    end
  end
  return stack
end

local function value_of(chain, env)
  local v
  for part in chain:gmatch("[^.]+") do
    v = (v == nil) and index(env, part) or index(v, part)
    if v == nil then return nil end
  end
  return v
end

-- The help entry a called expression names: "a:trot" for any animal a
-- (by its kind), "gait.run" by name or by value.
local function entry_of(chain, env)
  local obj, meth = chain:match("^([%a_][%w_%.]*):([%a_][%w_]*)$")
  if obj then
    local k = help.kind(value_of(obj, env))
    return k and (k .. ":" .. meth)
  end
  if not chain:match("^[%a_][%w_%.]*$") then return nil end
  if help.options_of(chain) then return chain end
  local v = value_of(chain, env)
  local e = v ~= nil and help.lookup(v)
  return e and e.name or nil
end

function M.in_table(text, before, env)
  env = env or _G
  if not text:match("^[%a_]?[%w_]*$") then return nil end
  local stack = open_brackets(before)
  if not stack or #stack == 0 or stack[#stack].ch ~= "{" then return nil end
  local depth = #stack
  local inside = before:sub(stack[depth].pos + 1)
  -- A key's place: right after the brace or a separator.
  local last = inside:match("(%S)%s*$")
  if last and last ~= "," and last ~= ";" then return nil end
  -- One level down: `opt = {` inside the options table.
  local lead = before:sub(1, stack[depth].pos - 1)
  local sub = lead:match("([%a_][%w_]*)%s*=%s*$")
  if sub then
    if depth < 2 or stack[depth - 1].ch ~= "{" then return nil end
    depth = depth - 1
    lead = before:sub(1, stack[depth].pos - 1)
  end
  -- f{ ... or f(x, y, { ...
  local callee = lead:match("([%a_][%w_%.:]*)%s*$")
  if not callee and lead:match("[(,]%s*$") and depth >= 2 and stack[depth - 1].ch == "(" then
    callee = before:sub(1, stack[depth - 1].pos - 1):match("([%a_][%w_%.:]*)%s*$")
  end
  if not callee then return nil end
  local name = entry_of(callee, env)
  local names = name and help.options_of(name, sub)
  if not names then return nil end
  local given = {}
  for k in inside:gmatch("([%a_][%w_]*)%s*=[^=]") do given[k] = true end
  local out = {}
  for _, n in ipairs(names) do
    if n:sub(1, #text) == text and not given[n] and (text:sub(1, 1) == "_" or n:sub(1, 1) ~= "_") then
      out[#out + 1] = n
    end
  end
  if #out == 0 then return nil end
  if #out == 1 then out[1] = out[1] .. " = " end
  return out
end

function M.in_string(text, before, env)
  env = env or _G
  local names
  if before:match("gait%.animal%s*%(?%s*$") then
    names = M.animal_names()
  else
    local var = before:match("([%a_][%w_%.]*):plot%s*%(%s*$")
    if not var then return nil end
    local obj
    for part in var:gmatch("[^.]+") do
      obj = (obj == nil) and index(env, part) or index(obj, part)
      if obj == nil then return nil end
    end
    if type(obj) ~= "table" or index(obj, "plot") ~= draw.run_plot then return nil end
    names = draw.series_names(obj)
  end
  local out = {}
  for _, n in ipairs(names) do
    if n:sub(1, #text) == text then out[#out + 1] = n end
  end
  return out
end

return M
