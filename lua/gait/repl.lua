-- gait.repl: the read-eval-print loop of the gait executable.
--
-- src/main.c owns the terminal and hands run() its primitives: readline,
-- history, completion and an interruptible call.  Everything about what a
-- typed line means is here, and testable without a terminal:
--
--   repl.compile(text, env) -> fn, err, mode
--     mode "expr" (prints its values), "call" (an expression ending in a
--     call: prints its values unless they are all nil, as IPython does not
--     print None), "quiet" (trailing ;), "stat",
--     "help" (?name), "incomplete" (read another line), "error"
--
-- Locals typed at the prompt.  lua.c compiles each line as its own chunk, so
-- `local a = 1` is gone by the next line.  Here every chunk runs in one
-- persistent environment `env` (empty proxy; reads fall back to _G), and
-- the top-level `local` statements of a chunk are rewritten, token by token
-- and keeping line numbers, into plain assignments:
--     local a, b <const> = f()    ->    a, b = f()
--     local x                     ->    x = nil;
--     local function g() end      ->    function g() end
-- Before the chunk runs, the names it declares are marked "pending"; an
-- assignment to a pending or declared name lands in the REPL's own variable
-- table (not _G), and from then on reading the name sees that variable, even
-- when it is nil.  A read while still pending falls through to the global,
-- so `local print = print` works.  Assignments to other names are globals
-- as in lua.  Not kept: <close> locals (they close at the end of their
-- line, as they should) and `local _ENV`; <const> is not enforced.  A
-- closure made by an earlier line sees a redeclared name's new value.

local pretty = require "gait.pretty"
local help = require "gait.help"
local complete = require "gait.complete"
local traceback = require "gait.traceback"

local M = {}

M.PROMPT, M.PROMPT2 = "gait> ", "...> "

-- ------------------------------------------------------------------------
-- A minimal Lua lexer: enough to find top-level `local` statements.
-- Returns nil for text it cannot finish (an open string or comment), which
-- the compiler then reports itself.

local function lex(src)
  local toks, i, n = {}, 1, #src
  local function push(kind, s, e)
    toks[#toks + 1] = { kind = kind, text = src:sub(s, e), s = s, e = e }
  end
  while i <= n do
    local s, e = src:find("^%s+", i)
    if s then i = e + 1 goto next end
    if src:sub(i, i + 1) == "--" then
      local eq = src:match("^%[(=*)%[", i + 2)
      if eq then
        local _, close = src:find("]" .. eq .. "]", i + 4 + #eq, true)
        if not close then return nil end
        i = close + 1
      else
        local nl = src:find("\n", i, true)
        i = nl and nl + 1 or n + 1
      end
      goto next
    end
    do
      local c = src:sub(i, i)
      if c:match("[%a_]") then
        s, e = src:find("^[%a_][%w_]*", i)
        push("name", s, e)
      elseif c:match("%d") or (c == "." and src:sub(i + 1, i + 1):match("%d")) then
        e = i
        while true do
          local _, e2 = src:find("^[%w%.]*", e + 1)
          e = e2
          local last, nxt = src:sub(e, e), src:sub(e + 1, e + 1)
          if last:match("[eEpP]") and nxt:match("[+-]") then e = e + 1 else break end
        end
        push("number", i, e)
      elseif c == '"' or c == "'" then
        local j = i + 1
        while true do
          local ch = src:sub(j, j)
          if ch == "" or ch == "\n" then return nil end
          if ch == "\\" then j = j + 2
          elseif ch == c then break
          else j = j + 1 end
        end
        push("string", i, j)
        e = j
      elseif c == "[" and src:match("^%[=*%[", i) then
        local eq = src:match("^%[(=*)%[", i)
        local _, close = src:find("]" .. eq .. "]", i + 2 + #eq, true)
        if not close then return nil end
        push("string", i, close)
        e = close
      else
        local three, two = src:sub(i, i + 2), src:sub(i, i + 1)
        if three == "..." then e = i + 2
        elseif ({ ["=="] = 1, ["~="] = 1, ["<="] = 1, [">="] = 1, ["//"] = 1, ["::"] = 1,
                  ["<<"] = 1, [">>"] = 1, [".."] = 1 })[two] then e = i + 1
        else e = i end
        push("op", i, e)
      end
      i = e + 1
    end
    ::next::
  end
  return toks
end
M.lex = lex

local opens = { ["function"] = true, ["do"] = true, ["if"] = true, ["repeat"] = true }
local closes = { ["end"] = true, ["until"] = true }

-- Rewrites the top-level locals of src; returns the new text and the names
-- declared, or nil when src cannot be lexed.
function M.rewrite(src)
  local toks = lex(src)
  if not toks then return nil end
  local edits, names = {}, {}   -- edits: { s, e, replacement }, in order
  local depth, i = 0, 1
  local function isname(t) return t and t.kind == "name" end
  while i <= #toks do
    local t = toks[i]
    if t.kind == "name" and opens[t.text] then
      depth = depth + 1
    elseif t.kind == "name" and closes[t.text] then
      depth = depth - 1
    elseif depth == 0 and t.kind == "name" and t.text == "local" then
      local nx = toks[i + 1]
      if isname(nx) and nx.text == "function" and isname(toks[i + 2]) then
        edits[#edits + 1] = { t.s, t.e, "" }
        names[#names + 1] = toks[i + 2].text
      else
        -- name [<attrib>] {, name [<attrib>]}
        local j, decl, attribs, keep = i + 1, {}, {}, false
        while isname(toks[j]) do
          decl[#decl + 1] = toks[j].text
          if toks[j].text == "_ENV" then keep = true end
          local last = j
          if toks[j + 1] and toks[j + 1].text == "<" and isname(toks[j + 2]) and
             toks[j + 3] and toks[j + 3].text == ">" then
            if toks[j + 2].text == "close" then keep = true end
            attribs[#attribs + 1] = { toks[j + 1].s, toks[j + 3].e, "" }
            last = j + 3
          end
          if toks[last + 1] and toks[last + 1].text == "," then
            j = last + 2
          else
            j = last + 1
            break
          end
        end
        if #decl > 0 and not keep then
          edits[#edits + 1] = { t.s, t.e, "" }
          for _, a in ipairs(attribs) do edits[#edits + 1] = a end
          local after = toks[j]
          if not (after and after.text == "=") then
            local lastt = toks[j - 1]
            edits[#edits + 1] = { lastt.e + 1, lastt.e, " = nil;" }
          end
          for _, d in ipairs(decl) do names[#names + 1] = d end
        end
        i = j - 1
      end
    end
    i = i + 1
  end
  local out, pos = {}, 1
  for _, ed in ipairs(edits) do
    out[#out + 1] = src:sub(pos, ed[1] - 1)
    out[#out + 1] = ed[3]
    pos = ed[2] + 1
  end
  out[#out + 1] = src:sub(pos)
  return table.concat(out), names
end

-- ------------------------------------------------------------------------
-- The persistent environment.

function M.newenv(G)
  G = G or _G
  local vars, declared, pending = {}, {}, {}
  local mt = {}
  function mt.__index(_, k)
    if declared[k] then return vars[k] end
    return G[k]
  end
  function mt.__newindex(_, k, v)
    if declared[k] or pending[k] then
      declared[k], pending[k] = true, nil
      vars[k] = v
    else
      G[k] = v
    end
  end
  -- For completion: the names declared at the prompt.
  function mt.__names() return declared end
  mt.__pending = pending
  return setmetatable({}, mt)
end

local function clear_pending(env)
  local pending = getmetatable(env).__pending
  for k in pairs(pending) do pending[k] = nil end
end

-- ------------------------------------------------------------------------
-- Compiling a typed chunk.

-- Splits src at its last top-level ";" (outside blocks, brackets, strings
-- and comments): the statements before it and the text after, or nil when
-- there is none or nothing but blanks follows it.
function M.split_last(src)
  local toks = lex(src)
  if not toks then return nil end
  local depth, last = 0, nil
  for _, t in ipairs(toks) do
    if t.kind == "name" and opens[t.text] then depth = depth + 1
    elseif t.kind == "name" and closes[t.text] then depth = depth - 1
    elseif t.kind == "op" then
      if t.text == "(" or t.text == "{" or t.text == "[" then depth = depth + 1
      elseif t.text == ")" or t.text == "}" or t.text == "]" then depth = depth - 1
      elseif t.text == ";" and depth == 0 then last = t end
    end
  end
  if not last then return nil end
  local tail = src:sub(last.e + 1)
  if not tail:find("%S") then return nil end
  return src:sub(1, last.s - 1), tail
end

-- The chunk as the prompt runs it: the names it declares are marked
-- pending first (see newenv).
function M.declaring(chunk, names, env)
  local pending = getmetatable(env).__pending
  return function(...)
    for _, n in ipairs(names) do pending[n] = true end
    -- Not a tail call: this frame marks where tracebacks are cut.
    local r = table.pack(chunk(...))
    return table.unpack(r, 1, r.n)
  end
end

-- Whether expression text ends in a call (f(x), a:m{...}, f "s"), as
-- opposed to a name, a constant or a table constructor.
function M.is_call(text)
  local toks = lex(text)
  if not toks or #toks == 0 then return false end
  local first, last = toks[1], toks[#toks]
  if first.kind ~= "name" and first.text ~= "(" then return false end
  return last.text == ")" or last.text == "}" or last.kind == "string"
end

local function expr_mode(text, quiet)
  if quiet then return "quiet" end
  return M.is_call((text:gsub(";%s*$", ""))) and "call" or "expr"
end

-- The chunk `head return expr` without its tail call: `return f(x)` would
-- replace the typed line's frame with f's, and the traceback would lose
-- the line (and gait's entry point).  The values are packed by a function
-- passed in as the chunk's vararg (the user's `table` may be shadowed) and
-- unpacked outside.  Same line numbers: nothing is added before expr.
local function untail(head, expr, env)
  local g = load(head .. " local __gait_pack = ...; return __gait_pack(" .. expr .. "\n)", "=stdin", "t", env)
  if not g then return nil end
  local pack, unpack = table.pack, table.unpack
  return function()
    local r = g(pack)
    return unpack(r, 1, r.n)
  end
end

function M.compile(text, env)
  local q = text:match("^%s*%?(.*)$")
  if q then
    q = q:match("^%s*(.-)%s*$")
    return function()
      if q == "" then return help.help() end
      local f = load("return " .. q, "=stdin", "t", env)
      local ok, v = false, nil
      if f then ok, v = pcall(f) end
      help.help((ok and v ~= nil) and v or q, env)
    end, nil, "help"
  end

  local quiet = text:match(";%s*$") ~= nil
  local eq = text:match("^%s*=(.*)$")
  local f = load("return " .. (eq or text), "=stdin", "t", env)
  if f then return untail("", eq or text, env) or f, nil, expr_mode(eq or text, quiet) end
  if eq then text = "return " .. eq end

  -- `stmt; expr`: the statements run and the last expression prints, as
  -- in IPython; `stmt; expr;` runs them quietly.
  local head, tail = M.split_last(quiet and text:gsub(";%s*$", "") or text)
  if head and load("return " .. tail, "=stdin", "t", env) then
    local code, names = M.rewrite(head)
    local chunk = untail((code or head) .. ";", tail, env)
    if chunk then return M.declaring(chunk, names or {}, env), nil, expr_mode(tail, quiet) end
  end

  local code, names = M.rewrite(text)
  local chunk, err = load(code or text, "=stdin", "t", env)
  if not chunk then
    if err:match("<eof>$") then return nil, err, "incomplete" end
    return nil, err, "error"
  end
  return M.declaring(chunk, names or {}, env), nil, "stat"
end

-- Error text without the REPL's own frames: the traceback is cut where it
-- reaches this file.
function M.trim(msg)
  msg = tostring(msg)
  local out = {}
  for line in (msg .. "\n"):gmatch("(.-)\n") do
    -- The frames below the typed chunk: this file, and C's call().
    if line:find("gait/repl%.lua:") or line:find("%[C%]: in %?") or
       line:find("^%s*%[C%]: in field 'call'$") or line:find("^%s*%[C%]: in function 'call'$") then
      break
    end
    out[#out + 1] = line
  end
  if out[#out] == "stack traceback:" then out[#out] = nil end
  return table.concat(out, "\n")
end

-- Tracebacks of typed code (lua/gait/traceback.lua): the walk stops at
-- the xpcall below, and a main chunk is the typed one.
function M.handler(msg)
  return traceback.format(msg, 3, true)
end

local function report(msg)
  io.stdout:flush()
  io.stderr:write(M.trim(msg), "\n")
  io.stderr:flush()
end

-- Runs what compile gave and prints the outcome.
function M.execute(C, env, fn, err, mode)
  if not fn then return report(err) end
  -- xpcall inside the interruptible call: the handler writes the traceback
  -- (C's would name frames as Lua guesses); an error escaping the wrapper
  -- itself (an interrupt landing there) still comes back through C.
  local cr = table.pack(C.call(function() return table.pack(xpcall(fn, M.handler)) end))
  local r = cr
  if cr[1] then r = cr[2] end
  clear_pending(env)
  if not r[1] then
    -- The terminal echoed ^C without a newline.
    if C.tty and tostring(r[2]):find("^interrupted!") then io.write("\n") end
    return report(r[2])
  end
  local shown = r.n > 1
  if mode == "call" then
    -- A call that returns nothing useful (all nil) prints nothing.
    shown = false
    for i = 2, r.n do if r[i] ~= nil then shown = true end end
  end
  if (mode == "expr" or mode == "call") and shown then
    local ok, e = C.call(pretty.print, table.unpack(r, 2, r.n))
    if not ok then report("error while printing the result: " .. tostring(e)) end
  end
  io.stdout:flush()
end

-- The loop.  C: readline(prompt), addhistory(line), loadhistory(),
-- call(f, ...), setcompleter(f), tty (stdin is a terminal).
function M.run(C)
  local env = M.newenv()
  M.env = env
  C.loadhistory()
  C.setcompleter(function(text, line, start, quote)
    if quote then
      -- The line before the string: `start` counts the characters before
      -- text, the last of which is the quote.
      local before = (line or ""):sub(1, start or 0):gsub("[\"']$", "")
      return complete.in_string(text, before, env)
    end
    -- Inside `{` of a function with options, its option names.
    return complete.in_table(text, (line or ""):sub(1, start or 0), env) or complete.candidates(text, env)
  end)
  if C.tty then print("help() lists gait's functions, ?name shows one; Ctrl-D leaves.") end
  while true do
    local line, why = C.readline(rawget(_G, "_PROMPT") or M.PROMPT)
    if not line then
      if why == "eof" then return end
      goto continue
    end
    do
      local chunk = line
      -- The whole statement, however many lines it took, is one history
      -- entry (an abandoned one too: it can be recalled and finished).
      local function remember()
        if chunk:find("%S") then C.addhistory(chunk) end
      end
      local fn, err, mode = M.compile(chunk, env)
      while mode == "incomplete" do
        local more, why2 = C.readline(rawget(_G, "_PROMPT2") or M.PROMPT2)
        if not more then
          remember()
          -- Ctrl-C or Ctrl-D abandon the statement; at the end of piped
          -- input there is nothing more to read.
          if why2 == "eof" and not C.tty then return end
          if why2 == "eof" then io.write("\n") end
          goto continue
        end
        chunk = chunk .. "\n" .. more
        fn, err, mode = M.compile(chunk, env)
      end
      remember()
      M.execute(C, env, fn, err, mode)
    end
    ::continue::
  end
end

return M
