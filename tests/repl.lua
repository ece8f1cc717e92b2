-- tests/repl.lua: the prompt.  The compiler of typed lines is tested
-- directly; the real REPL through a pseudo-terminal driven by tmux (each
-- run on its own tmux socket, every session killed afterwards).

local T = require "gait.test"
local repl = require "gait.repl"

local exe = rawget(_G, "GAIT_EXECUTABLE")

local function sh(cmd)
  local p = io.popen(cmd .. " 2>&1")
  local out = p:read("a")
  local ok, _, code = p:close()
  return out, ok, code
end

local function quote(s) return "'" .. s:gsub("'", "'\\''") .. "'" end

-- ------------------------------------------------------------------------
-- Compiling typed lines, without a terminal.

local function run(env, text)
  local fn, err, mode = repl.compile(text, env)
  if not fn then return nil, err, mode end
  local r = table.pack(pcall(fn))
  getmetatable(env).__pending.x = nil
  return r, nil, mode
end

T.test("an expression compiles as such and returns its values", function()
  local env = repl.newenv()
  local r, _, mode = run(env, "1 + 1, 'a'")
  T.equal(mode, "expr")
  T.equal(r[2], 2); T.equal(r[3], "a")
  T.equal(select(3, repl.compile("= 2 * 3", env)), "expr")
  T.equal(select(3, repl.compile("2 * 3;", env)), "quiet")
end)

T.test("an expression ending in a call is a call: all-nil results print nothing", function()
  local env = repl.newenv()
  for _, t in ipairs{ "f()", "a:m{1}", "f 'x'", "gait.x.y(1)(2)", "(f())", "x = 1; f()" } do
    T.equal(select(3, repl.compile(t, env)), "call", t)
  end
  for _, t in ipairs{ "x", "{f()}", "'a' .. 'b'", "1 + f(2) * 3", "x.y", "f()[1]" } do
    T.equal(select(3, repl.compile(t, env)), "expr", t)
  end
  T.equal(select(3, repl.compile("f();", env)), "quiet")
  -- What execute prints, with call() a plain pcall.
  local C = { call = pcall }
  local function printed(text)
    local fn, err, mode = repl.compile(text, env)
    local saved, out = io.write, {}
    io.write = function(...) for _, s in ipairs{ ... } do out[#out + 1] = s end end
    local ok, e = pcall(repl.execute, C, env, fn, err, mode)
    io.write = saved
    assert(ok, e)
    return table.concat(out)
  end
  T.equal(printed("(function() end)()"), "", "no values")
  T.equal(printed("(function() return nil, nil end)()"), "", "only nils")
  T.equal(printed("(function() return nil, 2 end)()"), "nil\t2\n")
  T.equal(printed("nothing_here"), "nil\n", "a name prints even when nil")
end)

T.test("statements cut short ask for more, syntax errors do not", function()
  local env = repl.newenv()
  T.equal(select(3, repl.compile("function f(x)", env)), "incomplete")
  T.equal(select(3, repl.compile("t = {", env)), "incomplete")
  T.equal(select(3, repl.compile("s = [[abc", env)), "incomplete")
  local fn, err, mode = repl.compile("x = = 1", env)
  T.equal(fn, nil); T.equal(mode, "error"); T.truthy(err:find("unexpected symbol"), err)
end)

T.test("stmt; expr runs the statements and returns the last expression", function()
  local G = setmetatable({}, { __index = _G })
  local env = repl.newenv(G)
  local r, _, mode = run(env, "sx = 1; sx + 1")
  T.equal(mode, "expr"); T.equal(r[2], 2); T.equal(rawget(G, "sx"), 1)
  r, _, mode = run(env, "local lb = 2; lb = lb * 5; lb, lb + 1")
  T.equal(mode, "expr"); T.equal(r[2], 10); T.equal(r[3], 11)
  T.equal(run(env, "lb")[2], 10, "the local declared before the ; persists")
  T.equal(rawget(G, "lb"), nil)
  -- A ; that ends the line, or sits inside brackets, strings or blocks,
  -- is no split.
  T.equal(select(3, repl.compile("sy = 1; sy + 1;", env)), "quiet")
  T.equal(select(3, repl.compile("st = {1; 2}", env)), "stat")
  T.equal(select(3, repl.compile("ss = 'a;b'", env)), "stat")
  T.equal(select(3, repl.compile("do sz = 1; sz = 2 end", env)), "stat")
  T.equal(select(3, repl.compile("sa = 1; sb = 2", env)), "stat", "a statement after the ; prints nothing")
  T.same({ repl.split_last("a = f(1; 2); b -- c;") }, { "a = f(1; 2)", " b -- c;" })
end)

T.test("top-level locals become REPL variables, nested ones stay local", function()
  local src, names = repl.rewrite("local a, b <const> = 1, 2 do local c = 3 end local function f() local d end local e")
  T.equal(src, " a, b  = 1, 2 do local c = 3 end  function f() local d end  e = nil;")
  T.same(names, { "a", "b", "f", "e" })
  -- Strings and comments are not code; line numbers are kept.
  src = repl.rewrite("x = 'local y'  -- local z\nlocal w = [[\nlocal v]]")
  T.equal(src, "x = 'local y'  -- local z\n w = [[\nlocal v]]")
  T.equal(select(2, repl.rewrite("local f <close> = nil"))[1], nil)
end)

T.test("locals persist, shadow globals and see the old value while declared", function()
  local G = setmetatable({}, { __index = _G })
  local env = repl.newenv(G)
  run(env, "local a = 41")
  T.equal(run(env, "a + 1")[2], 42)
  T.equal(rawget(G, "a"), nil, "a REPL local is not a global")
  run(env, "g = 5")
  T.equal(rawget(G, "g"), 5, "an assignment to an undeclared name is a global")
  run(env, "local print = print")
  T.equal(run(env, "print")[2], print)
  run(env, "local type")
  T.equal(run(env, "type")[2], nil, "a local declared without value is nil, not the global")
  run(env, "local n = 0 function bump() n = n + 1 end")
  run(env, "bump() bump()")
  T.equal(run(env, "n")[2], 2)
end)

-- ------------------------------------------------------------------------
-- Completion, without a terminal.

local complete = require "gait.complete"
local gait = require "gait"

local function has(list, x)
  for _, v in ipairs(list) do if v == x then return true end end
  return false
end

T.test("after : the methods, callable gait tables too, no _private or __meta", function()
  local env = { a = gait.animal("goat"), r = setmetatable({}, gait.Run) }
  local c = complete.candidates("a:", env)
  for _, m in ipairs{ "a:trot", "a:gallop", "a:check", "a:copy", "a:model", "a:save" } do
    T.truthy(has(c, m), m .. " offered: " .. table.concat(c, " "))
  end
  T.truthy(not has(c, "a:name") and not has(c, "a:fore"), "data fields are not methods: " .. table.concat(c, " "))
  T.same(complete.candidates("a:tr", env), { "a:trot(" })
  c = complete.candidates("r:", env)
  T.truthy(has(c, "r:plot") and has(c, "r:csv"), table.concat(c, " "))
  for _, x in ipairs(c) do T.truthy(not x:find(":_"), x .. " offered") end
  c = complete.candidates("gait.", { gait = gait })
  T.truthy(has(c, "gait.run") and not has(c, "gait._bench"), "gait. offers " .. table.concat(c, " "))
  -- Typing "_" asks for them.
  T.truthy(has(complete.candidates("gait._", { gait = gait }), "gait._bench"))
  T.same(complete.candidates("r:__", env), { "r:__tostring(" })
end)

T.test("inside gait.animal \" the animal names, inside r:plot(\" the series", function()
  local names = complete.animal_names()
  for _, n in ipairs(gait.paper_animals) do T.truthy(has(names, n), n .. " on the search path") end
  T.same(complete.in_string("go", 'a = gait.animal ', {}), { "goat" })
  T.same(complete.in_string("go", 'a = gait.animal(', {}), { "goat" })
  local env = { r = setmetatable({}, gait.Run) }
  T.same(complete.in_string("aer", "r:plot(", env), { "aerial_time" })
  T.truthy(has(complete.in_string("", "r:plot(", env), "strides"))
  -- Elsewhere nothing: readline completes file names.
  T.equal(complete.in_string("te", "io.open(", env), nil)
  T.equal(complete.in_string("x", "q:plot(", env), nil, "q is no run")
end)

T.test("inside { of a known function its option names, not yet given", function()
  local env = { a = gait.animal("goat"), gait = gait, r = setmetatable({}, gait.Run) }
  local run = require "gait.run"
  local c = complete.in_table("", "a:trot{", env)
  local want = {}
  for k in pairs(run.known_opts) do want[#want + 1] = k end
  table.sort(want)
  T.same(c, want, "a:trot{ offers gait.run's options")
  T.same(complete.in_table("str", "a:trot{", env), { "strides = " })
  T.same(complete.in_table("st", "a:gallop{ trace = true, ", env), { "state", "strides" })
  T.truthy(not has(complete.in_table("", "a:trot{strides = 5, ", env), "strides"), "a given option is not offered again")
  T.same(complete.in_table("at_s", "a:trot{disturb = {", env), { "at_stride = " })
  T.same(complete.in_table("gen", 'gait.search(a, "trot", {', env), { "generations = " })
  T.same(complete.in_table("outp", 'r:plot("strides", {', env), { "output = " })
  T.same(complete.in_table("ma", "b = gait.animal{", env), { "mass", "mass_fraction" })
  -- Not in a key's place, not a known function, or a string: nothing.
  T.equal(complete.in_table("st", "a:trot{strides = ", env), nil)
  T.equal(complete.in_table("st", "x = {", env), nil)
  T.equal(complete.in_table("st", "print({", env), nil)
  T.equal(complete.in_table("st", "a:trot{ label = '{", env), nil)
end)

-- ------------------------------------------------------------------------
-- Tracebacks.

-- The traceback of typed text, as the prompt reports it.
local function traceback_of(text, env)
  local fn, err = repl.compile(text, env)
  assert(fn, err)
  local ok, msg = xpcall(fn, repl.handler)
  T.equal(ok, false, text .. " raised")
  return msg
end

local function lines_of(s)
  local out = {}
  for l in (s .. "\n"):gmatch("(.-)\n") do out[#out + 1] = l end
  return out
end

T.test("a traceback: the typed line and gait's entry point by its public name, at most 5 lines", function()
  local G = setmetatable({ a = gait.animal("goat") }, { __index = _G })
  local env = repl.newenv(G)
  local msg = traceback_of("a:trot{strides = 2}", env)
  T.same(lines_of(msg), { "run: strides: expected a whole number from 3 to 100000, got 2",
    "  in a:trot (animal.lua:" .. msg:match("animal%.lua:(%d+)") .. ")", "  stdin:1: in the typed chunk" })
  msg = traceback_of('gait.run(a, "trot", {stides = 3})', env)
  T.truthy(msg:find("^stdin:1: gait%.run: opts: unknown option 'stides'\n  in gait%.run %(run%.lua:%d+%)\n"), msg)
  msg = traceback_of('gait.cycle(a, "trot", {bad = 1})', env)
  T.truthy(msg:find("\n  in gait%.cycle %(cycle%.lua:%d+%)\n"), msg)
  -- The user's own functions between: each frame, gait's internals not.
  repl.compile("function tb_f(x) local r = gait.run(x, 'trot', {strides = 1}) return r end", env)()
  msg = traceback_of("tb_f(a)", env)
  T.same(lines_of(msg), { "run: strides: expected a whole number from 3 to 100000, got 1",
    "  in gait.run (run.lua:" .. msg:match("run%.lua:(%d+)") .. ")", "  stdin:1: in global 'tb_f'",
    "  stdin:1: in the typed chunk" })
  for _, bad in ipairs{ "gait.run.run", "gait.init", "gait.fit.run", "'_run'", "xpcall" } do
    T.truthy(not msg:find(bad, 1, true), bad .. " in\n" .. msg)
  end
  -- A deep recursion: its frame once, counted; never more than 5 lines.
  repl.compile("function tb_h(n) if n == 0 then error('deep') end tb_h(n - 1) end", env)()
  msg = traceback_of("tb_h(10)", env)
  T.same(lines_of(msg), { "stdin:1: deep", "  stdin:1: in global 'tb_h' (11 times)", "  stdin:1: in the typed chunk" })
  -- Six functions deep: cut to 5 lines, the last saying how to see all.
  repl.compile("function tb_c6() error('deep') end", env)()
  for i = 5, 1, -1 do repl.compile(("function tb_c%d() return 1 + tb_c%d() end"):format(i, i + 1), env)() end
  msg = traceback_of("tb_c1()", env)
  T.equal(#lines_of(msg), 5, msg)
  T.truthy(lines_of(msg)[5]:find('more %(gait%.traceback = "full" shows them%)'), msg)
  -- gait.traceback = "full": every frame, gait's own too.
  local saved = rawget(gait, "traceback")
  gait.traceback = "full"
  local ok, full = pcall(traceback_of, "a:trot{strides = 2}", env)
  gait.traceback = saved
  assert(ok, full)
  T.less(3, #lines_of(full), full)
  T.truthy(full:find("\n  in gait%.run %(run%.lua:%d+%)\n  in a:trot"), full)
end)

-- ------------------------------------------------------------------------
-- Printing a gait's parameters.

local pretty = require "gait.pretty"

T.test("a gait's parameter table prints every value with its unit", function()
  local a = gait.animal("goat")
  for _, g in ipairs{ "trot", "gallop" } do
    local text = pretty.format(a[g])
    T.truthy(text:find("^" .. g .. " parameters:\n"), text)
    local shown = 0
    for _, q in ipairs(gait.parameters) do
      local group, key = q.name:match("^(%a+)%.(.+)$")
      local v = group and a[g][group] and a[g][group][key] or (not group and rawget(a[g], q.name))
      if type(v) == "number" then
        local line = ("\n  %-16s %s%s"):format(q.name, ("%.6g"):format(v), q.unit ~= "" and (" " .. q.unit) or "")
        T.truthy(text:find(line .. "\n", 1, true) or text:sub(-#line) == line, q.name .. ": " .. line .. " in\n" .. text)
        shown = shown + 1
      end
    end
    T.less(5, shown, g .. ": parameters checked")
    T.truthy(text:find("\n  speed            " .. ("%.6g"):format(a[g].speed) .. " m/s\n", 1, true), text)
  end
end)

T.test("an unknown field of a gait's parameters is refused at once, with a suggestion", function()
  local a = gait.animal("goat")
  T.errors(function() a.trot.gaim = 1 end, "trot%.gaim: unknown field %(did you mean 'gain'%?%)")
  T.errors(function() a.gallop.hip_targt = 1 end, "gallop%.hip_targt: unknown field %(did you mean 'hip_target'%?%)")
  T.errors(function() a.trot.period = 1 end, "trot%.period: unknown field")   -- a gallop parameter
  T.errors(function() a:copy().trot.zzz = 1 end, "trot%.zzz: unknown field$")
  -- Known fields, present or not, are set as before.
  a.trot.gain = 30; T.equal(a.trot.gain, 30)
  a.gallop.state = nil; a.gallop.state = { q = { 1 } }; T.equal(a.gallop.state.q[1], 1)
end)

-- ------------------------------------------------------------------------
-- The real prompt, through tmux.

local socket = ("gait-test-%d-%d"):format(os.time(), math.random(1, 1e9))
local counter = 0

local function need_tmux()
  if not exe then T.skip("needs the gait executable (running under " .. tostring(arg and arg[-1]) .. ")") end
  if not os.execute("command -v tmux >/dev/null 2>&1") then T.skip("tmux is not installed") end
end

local Session = {}
Session.__index = Session

local function start(history)
  counter = counter + 1
  local s = setmetatable({ name = "s" .. counter }, Session)
  -- The shell lingers after gait exits so that its last words stay visible.
  local cmd = ("env GAIT_HISTORY=%s %s; sleep 30"):format(quote(history), quote(exe))
  local out, ok
  for _ = 1, 3 do
    out, ok = sh(("tmux -L %s new-session -d -s %s -x 200 -y 120 %s"):format(socket, s.name, quote(cmd)))
    -- The server exits with its last session; a new session racing that
    -- exit fails so, and the next attempt starts a fresh server.
    if ok or not out:find("server exited unexpectedly", 1, true) then break end
  end
  if not ok then error("tmux new-session failed: " .. out) end
  -- capture-pane drops trailing blanks: the prompt shows as "gait>".
  s:wait("gait>")
  return s
end

function Session:keys(...)
  sh(("tmux -L %s send-keys -t %s %s"):format(socket, self.name, table.concat({ ... }, " ")))
end

-- Types text literally, then presses Enter unless told not to.
function Session:type(text, noenter)
  -- tmux reads an argument's final ";" as a command separator.
  text = text:gsub(";$", "\\;")
  sh(("tmux -L %s send-keys -t %s -l %s"):format(socket, self.name, quote(text)))
  if not noenter then self:keys("Enter") end
end

function Session:screen()
  return (sh(("tmux -L %s capture-pane -p -t %s"):format(socket, self.name)))
end

-- Waits until the screen shows `text` (plain) `count` times; fails with
-- the screen after a few seconds.
function Session:wait(text, count)
  count = count or 1
  local screen
  for _ = 1, 160 do
    screen = self:screen()
    local n, at = 0, 1
    while true do
      local s, e = screen:find(text, at, true)
      if not s then break end
      n, at = n + 1, e + 1
    end
    if n >= count then return screen end
    os.execute("sleep 0.05")
  end
  T.fail(("screen never showed %q (x%d); it shows:\n%s"):format(text, count, screen))
end

-- A line of output exactly equal to text.
function Session:wait_line(text)
  for _ = 1, 160 do
    local screen = self:screen()
    for line in screen:gmatch("[^\n]*") do
      if line:gsub("%s+$", "") == text then return screen end
    end
    os.execute("sleep 0.05")
  end
  T.fail(("no line %q on screen:\n%s"):format(text, self:screen()))
end

function Session:kill()
  sh(("tmux -L %s kill-session -t %s"):format(socket, self.name))
end

local function with_repl(fn, history)
  need_tmux()
  local hist = history or os.tmpname()
  local s = start(hist)
  local ok, err = pcall(fn, s)
  s:kill()
  if not history then os.remove(hist) end
  if not ok then error(err, 0) end
end

T.test("a function typed over three lines, then called", function()
  with_repl(function(s)
    s:type("function sq(x)")
    s:wait("...>")
    s:type("  local y = x * x")
    s:type("  return y end")
    s:type("sq(7)")
    s:wait_line("49")
  end)
end)

T.test("expressions print, = too, a trailing ; does not", function()
  with_repl(function(s)
    s:type("'ab' .. 'cd'")
    s:wait_line("abcd")
    s:type("= 1+1")
    s:wait_line("2")
    s:type("5 * 5;")
    s:type("= 6 * 6")
    local screen = s:wait_line("36")
    T.truthy(not screen:find("\n25\n"), "5 * 5; printed:\n" .. screen)
    s:type("{1, 2, x = {y = 'z'}}")
    s:wait_line('{1, 2, x = {y = "z"}}')
  end)
end)

T.test("stmt; expr on one line prints the expression", function()
  with_repl(function(s)
    s:type("ta = {}; ta.x = 20; ta.x + 1")
    s:wait_line("21")
  end)
end)

T.test("a function typed over three lines is one history entry", function()
  local hist = os.tmpname()
  with_repl(function(s)
    s:type("function cube(x)")
    s:wait("...>")
    s:type("  local y = x * x")
    s:type("  return y * x end")
    s:type("cube(3)")
    s:wait_line("27")
  end, hist)
  local text = T.read(hist) or ""
  T.truthy(text:find("function cube(x)\n  local y = x * x\n  return y * x end\n", 1, true), "history file holds: " .. text)
  -- A second prompt recalls it whole: Up twice passes cube(3), then the
  -- function; Enter defines it again.
  with_repl(function(s)
    s:keys("Up", "Up")
    s:wait("  return y * x end")
    s:keys("Enter")
    s:type("cube(4)")
    s:wait_line("64")
  end, hist)
  os.remove(hist)
end)

T.test("a.trot prints with units; a.trot.gaim = 1 says did you mean", function()
  with_repl(function(s)
    s:type('a = gait.animal "goat"')
    s:type("a.trot")
    s:wait("trot parameters:")
    s:wait(" N s")
    s:type("a.trot.gaim = 1")
    s:wait("trot.gaim: unknown field (did you mean 'gain'?)")
  end)
end)

T.test("r:plot on the terminal prints the plot, not true nil", function()
  with_repl(function(s)
    s:type('a = gait.animal "goat"')
    s:type('r = a:trot{strides = 3, settle = 1}')
    s:type('r:plot("height")')
    s:wait("maximum height of the centre of mass")
    s:type("= 'after' .. 'plot'")
    local screen = s:wait_line("afterplot")
    for line in screen:gmatch("[^\n]+") do
      T.truthy(not line:match("^%s*true") and not line:match("^nil%s+nil"), "printed: " .. line)
    end
  end)
end)

T.test("a local stays visible to later lines", function()
  with_repl(function(s)
    s:type("local a = 41")
    s:type("a + 1")
    s:wait_line("42")
  end)
end)

T.test("Tab completes gait.mo to gait.model", function()
  with_repl(function(s)
    s:type("gait.mo", true)
    s:keys("Tab")
    s:wait("gait> gait.model")
    s:keys("C-u")
    s:type("local my_local_var = 1")
    s:type("my_local_v", true)
    s:keys("Tab")
    s:wait("gait> my_local_var")
    s:keys("C-u")
    s:type("prin", true)
    s:keys("Tab")
    s:wait("gait> print(")
  end)
end)

T.test("Tab completes a:tr to a:trot(, animal and series names in strings", function()
  with_repl(function(s)
    s:type('a = gait.animal "go', true)
    s:keys("Tab")
    s:wait('gait> a = gait.animal "goat"')
    s:keys("Enter")
    s:type("a:tr", true)
    s:keys("Tab")
    s:wait("gait> a:trot(")
    s:keys("C-u")
    s:type("r = setmetatable({}, gait.Run)")
    s:type('r:plot("aer', true)
    s:keys("Tab")
    s:wait('gait> r:plot("aerial_time"')
  end)
end)

T.test("Tab inside { of a:trot completes an option name", function()
  with_repl(function(s)
    s:type('a = gait.animal "goat"')
    s:type("a:trot{stri", true)
    s:keys("Tab")
    s:wait("gait> a:trot{strides =")
    s:type("2, sett", true)
    s:keys("Tab")
    s:wait("gait> a:trot{strides = 2, settle =")
  end)
end)

T.test("Tab inside a string completes a file name", function()
  with_repl(function(s)
    s:type('f = io.open("tests/runn', true)
    s:keys("Tab")
    s:wait('gait> f = io.open("tests/runner.lua"')
  end)
end)

T.test("history reaches a second REPL started afterwards", function()
  local hist = os.tmpname()
  with_repl(function(s)
    s:type("history_marker = 12345")
    s:keys("C-d")
    s:wait("gait> history_marker = 12345\ngait>")
  end, hist)
  local f = io.open(hist)
  local text = f and f:read("a") or ""
  if f then f:close() end
  T.truthy(text:find("history_marker = 12345", 1, true), "history file holds: " .. text)
  with_repl(function(s)
    s:keys("Up")
    s:wait("gait> history_marker = 12345")
  end, hist)
  os.remove(hist)
end)

T.test("a line above 4 KB runs but stays out of the history file", function()
  local hist = os.tmpname()
  local long = "long_line = #'" .. ("x"):rep(5000) .. "'"
  with_repl(function(s)
    s:type(long)
    s:type("short_marker = long_line")
    s:type("short_marker")
    s:wait_line("5000")
  end, hist)
  local text = T.read(hist) or ""
  os.remove(hist)
  T.truthy(text:find("short_marker = long_line", 1, true), "history file holds the short line: " .. text:sub(1, 200))
  T.truthy(not text:find("xxxxxxxxxx", 1, true), "history file holds no long line (" .. #text .. " bytes)")
end)

T.test("Ctrl-C interrupts a loop, the prompt returns with variables intact", function()
  with_repl(function(s)
    s:type("keep = 7")
    s:type("while true do end")
    os.execute("sleep 0.3")
    s:keys("C-c")
    s:wait("interrupted!")
    s:type("keep * 6")
    s:wait_line("42")
  end)
end)

T.test("Ctrl-C at the prompt drops the line being typed", function()
  with_repl(function(s)
    s:type("this is not lua", true)
    s:keys("C-c")
    s:type("= 2 + 3")
    s:wait_line("5")
  end)
end)

T.test("Ctrl-C ending a run early: the next prompt starts on a line of its own, not after ^C", function()
  with_repl(function(s)
    s:type('a = gait.animal "horse_small"')
    -- The marker is printed only once the run is about to start.
    s:type('print("run" .. "ning"); r = a:trot{strides = 100000}')
    s:wait_line("running")
    s:keys("C-c")
    -- Typed only at the new prompt, so the terminal does not echo it
    -- after ^C before the prompt is drawn.
    s:wait("gait>", 3)
    s:type("= #r.strides < 100000")
    local screen = s:wait_line("true")
    T.truthy(not screen:find("^Cgait>", 1, true), "the prompt follows ^C on its line:\n" .. screen)
    local alone = false
    for line in screen:gmatch("[^\n]*") do
      if line:gsub("%s+$", "") == "^C" then alone = true end
    end
    T.truthy(alone, "^C ends its line:\n" .. screen)
  end)
end)

T.test("syntax and runtime errors are reported and the REPL goes on", function()
  with_repl(function(s)
    s:type("x = = 1")
    s:wait("unexpected symbol near '='")
    s:type("error('boom')")
    s:wait("stdin:1: boom")
    s:type("= 3 * 3")
    s:wait_line("9")
  end)
end)

T.test("an error at the prompt: a short traceback naming a:trot", function()
  with_repl(function(s)
    s:type('a = gait.animal "goat"')
    s:type("a:trot{strides = 2}")
    s:wait("run: strides: expected a whole number from 3 to 100000, got 2")
    s:wait("  in a:trot (animal.lua:")
    local screen = s:wait("  stdin:1: in the typed chunk")
    T.truthy(not screen:find("stack traceback", 1, true), screen)
    T.truthy(not screen:find("gait.run.run", 1, true), screen)
  end)
end)

T.test("a run's progress line on a terminal: after gait.progress_after, not when quiet", function()
  local log = os.tmpname()
  with_repl(function(s)
    -- Everything the pane receives, cleared lines too.
    sh(("tmux -L %s pipe-pane -t %s %s"):format(socket, s.name, quote("cat >> " .. log)))
    s:type('a = gait.animal "goat"')
    s:type("r = a:trot{strides = 5, settle = 2}; 'short' .. 'done'")
    s:wait_line("shortdone")
    s:type("gait.progress_after = 0")
    s:type("r = a:trot{strides = 300, settle = 2, quiet = true}; 'quiet' .. 'done'")
    s:wait_line("quietdone")
    s:type("r = a:trot{strides = 300, settle = 2}; 'loud' .. 'done'")
    s:wait("run: stride ")
    s:wait_line("louddone")
    s:type("#r.strides")
    s:wait_line("302")
    sh(("tmux -L %s pipe-pane -t %s"):format(socket, s.name))
  end)
  local text = T.read(log) or ""
  os.remove(log)
  local before = text:match("^(.-)quietdone")
  T.truthy(before, "the log holds the quiet run's end")
  T.truthy(not before:find("run: stride", 1, true),
    "a short run (under 2 s) and a quiet one print no progress:\n" .. before:gsub("\r", "\\r"))
  local loud = text:match("quietdone(.-)louddone") or ""
  T.truthy(loud:find("run: stride %d+ of 302, [%d.]+ s simulated, "), "the progress line:\n" .. loud)
  T.truthy(loud:find("\r\27%[K"), "the line is cleared at the end")
  -- The strides counted grow, up to the strides asked for.
  local last = -1
  for k in loud:gmatch("run: stride (%d+) of 302") do
    T.less(last, tonumber(k) + 1, "strides done never go back"); last = tonumber(k)
  end
  T.less(last, 303)
end)

T.test("no progress line when stdout is not a terminal", function()
  if not exe then T.skip("needs the gait executable") end
  local out = sh(quote(exe) .. " -e " .. quote("gait.progress_after = 0; local r = gait.animal('goat'):trot{strides = 100, settle = 2}; print(#r.strides)"))
  T.equal(out, "102\n")
end)

T.test("help() lists, ?name shows usage", function()
  with_repl(function(s)
    s:type("?gait.model")
    s:wait("gait.model{")
    s:type("help()")
    -- The list is longer than the screen: its last sections show.
    s:wait("methods of sim")
  end)
end)

-- ------------------------------------------------------------------------
-- Stock lua5.4 loads gait.so as README says.

T.test("lua5.4 loads gait.so with README's LUA_CPATH and LUA_PATH", function()
  if not os.execute("command -v lua5.4 >/dev/null 2>&1") then T.skip("lua5.4 is not installed") end
  local f = io.open("gait.so")
  if not f then T.skip("no ./gait.so (run from the source tree after make)") end
  f:close()
  local out, ok = sh([[LUA_CPATH='./?.so;;' LUA_PATH='./lua/?.lua;;' lua5.4 -e 'print(require("gait").version)']])
  T.truthy(ok, out)
  T.equal(out, gait.version .. "\n")
end)
