-- gait.traceback: the short tracebacks of errors at the prompt and in
-- scripts.  They show the user's frames (typed lines, scripts, the user's
-- own files) and, for each call into gait, only its public entry point,
-- named as the user calls it (help.name_of: "gait.run", "a:trot"), not as
-- Lua guesses from package.loaded ("gait.run.run").  At most M.max_lines
-- lines in all; gait.traceback = "full" shows every frame.  The prompt's
-- xpcall handler (lua/gait/repl.lua) and the command line's message
-- handler (src/interrupt.c) both call M.format.
local help = require "gait.help"

local M = {}

M.max_lines = 5

local function gait_source(src)
  return src:find("[/\\]gait[/\\][%w_]+%.lua$") ~= nil
end

-- Whether a frame is the REPL's own (where the typed chunk was called).
local function repl_source(src)
  return src:find("[/\\]gait[/\\]repl%.lua$") ~= nil
end

local function message_text(msg)
  if type(msg) == "string" then return msg end
  local mt = getmetatable(msg)
  if type(mt) == "table" and mt.__tostring then
    local ok, s = pcall(tostring, msg)
    if ok and type(s) == "string" then return s end
  end
  return ("(error object is a %s value)"):format(type(msg))
end

local function traceback_mode()
  local g = package.loaded.gait or rawget(_G, "gait")
  return type(g) == "table" and rawget(g, "traceback") or nil
end

local function user_line(info, typed)
  local where = info.short_src .. ":" .. (info.currentline or "?")
  if info.what == "main" then return where .. (typed and ": in the typed chunk" or ": in main chunk") end
  if info.name then return ("%s: in %s '%s'"):format(where, info.namewhat ~= "" and info.namewhat or "function", info.name) end
  return where .. ": in a function defined at line " .. tostring(info.linedefined)
end

local function entry_line(info)
  local name = help.name_of(info.func)
  if not name then
    name = info.name and ("'" .. info.name .. "'") or "a gait function"
  end
  if info.what == "C" then return "  in " .. name end
  return ("  in %s (%s:%s)"):format(name, info.short_src:match("[^/\\]+$"), tostring(info.currentline))
end

-- The message with a short traceback of the stack from `level` (the
-- frame that raised, as debug.getinfo counts inside format: 3 when format
-- is called by a message handler) outwards, to an xpcall or the REPL's own
-- frames; `typed`: a main chunk is a line typed at the prompt.
function M.format(msg, level, typed)
  local text = message_text(msg)
  local full = traceback_mode() == "full"
  local frames = {}
  level = level or 3
  while true do
    local info = debug.getinfo(level, "Slnf")
    if not info then break end
    if info.func == xpcall or (info.what ~= "C" and repl_source(info.source)) then break end
    info.user = info.what ~= "C" and not gait_source(info.source)
    frames[#frames + 1] = info
    level = level + 1
  end
  -- Below a script's main chunk are the front end's C frames (its pcall
  -- of the script): nothing a user called.
  while #frames > 0 and frames[#frames].what == "C" do frames[#frames] = nil end
  -- Innermost first: each user frame, and the outermost gait frame of each
  -- run of gait (or C) frames below a user frame: the entry point.
  -- With gait.traceback = "full", every frame, named alike.
  local lines = {}
  local function add(l)
    -- A recursion's repeated frame once, with a count.
    local last = lines[#lines]
    if last and last.text == l then last.n = last.n + 1 else lines[#lines + 1] = { text = l, n = 1 } end
  end
  for i, f in ipairs(frames) do
    if f.user then
      add("  " .. user_line(f, typed))
    elseif full or frames[i + 1] == nil or frames[i + 1].user then
      -- The error function itself is no entry point.
      if full or not (f.what == "C" and f.func == error) then add(entry_line(f)) end
    end
  end
  for i, l in ipairs(lines) do lines[i] = l.n > 1 and (l.text .. (" (%d times)"):format(l.n)) or l.text end
  local out = {}
  for line in (text .. "\n"):gmatch("(.-)\n") do out[#out + 1] = line end
  if full then
    for _, l in ipairs(lines) do out[#out + 1] = l end
    return table.concat(out, "\n")
  end
  local room = M.max_lines - #out
  if #lines > 0 and room > 0 then
    if #lines > room then
      local n = #lines - room + 1
      for i = room, #lines do lines[i] = nil end
      lines[room] = ('  ... %d more (gait.traceback = "full" shows them)'):format(n)
    end
    for _, l in ipairs(lines) do out[#out + 1] = l end
  end
  return table.concat(out, "\n")
end

help.register("gait.traceback", 'gait.traceback = "full"',
  "errors at the prompt and in scripts show every frame; unset (nil), the user's frames and gait's entry point, at most 5 lines")

return M
