-- The tree is the project's record: no file says who did the work or how
-- the work was organised (sessions of work, helpers, agents, worktrees,
-- "we ran", "I tried").  The words in their ordinary senses stay allowed:
-- a tmux session, the prompt's history "across sessions", C helper
-- functions, MPI ranks' jobs.
local T = require "gait.test"

-- Lua patterns over each line, lower-cased.  Each names a way the old
-- README and logs said who or how ("this session's changes", "the
-- session's first runs", "a helper session").
local banned = {
  "%f[%a]this sessions?%f[%A]", "%f[%a]the session%f[%A]", "%f[%a]a session of%f[%A]",
  "%f[%a]latest session", "%f[%a]earlier session", "%f[%a]previous session",
  "%f[%a]sessions? of 20%d%d", "%f[%a]session's", "%f[%a]sessions'",
  "%f[%a]sub%-?agents?%f[%A]", "%f[%a]agents?%f[%A]",
  "%f[%a]helper sessions?", "%f[%a]helper agents?", "%f[%a]helper jobs?",
  "%f[%a]worktrees?%f[%A]", "%f[%a]claude%f[%A]",
  "%f[%a]we ran%f[%A]", "%f[%a]i ran%f[%A]", "%f[%a]we tried%f[%A]", "%f[%a]i tried%f[%A]",
  "%f[%a]i found%f[%A]", "%f[%a]i measured%f[%A]", "%f[%a]i wrote%f[%A]", "%f[%a]i added%f[%A]",
}

local function offending(line)
  local l = line:lower()
  for _, p in ipairs(banned) do
    if l:find(p) then return p end
  end
end

local function files()
  local list = {}
  local p = io.popen("find README.md doc src lua scripts tests animals bench mk fuzz .ci Makefile gait.1 gait.3 " ..
    "-type f 2>/dev/null")
  for f in p:lines() do
    -- This file holds the patterns; fuzz corpora are generated inputs.
    if f ~= "tests/wording.lua" and not f:find("^tests/fuzz/") then list[#list + 1] = f end
  end
  p:close()
  return list
end

T.test("the patterns catch the old wording and spare ordinary uses", function()
  T.truthy(offending("README performance: this session's changes"), "this session's")
  T.truthy(offending("-- session's first runs, before the rescue"), "session's")
  T.truthy(offending("the work of a helper session"), "helper session")
  T.truthy(offending("we ran it twice"), "we ran")
  T.truthy(offending("I tried -O3"), "I tried")
  T.truthy(offending("in this worktree"), "worktree")
  T.equal(offending("History is kept across sessions, up to 1000 lines."), nil)
  T.equal(offending("tmux -L %s new-session -d -s %s"), nil)
  T.equal(offending("one again in the next session (tests/repl.lua recalls it"), nil)
  T.equal(offending("lgait.c: the helpers every binding file shares"), nil)
  T.equal(offending("and the other jobs finish"), nil)
  T.equal(offending("the user agent string"), "%f[%a]agents?%f[%A]", "agent is caught as a word")
end)

T.test("no file in the tree says who did the work or how it was organised", function()
  local list = files()
  if #list == 0 then T.skip("run from the source tree") end
  T.less(50, #list, "files scanned")
  local found = {}
  for _, f in ipairs(list) do
    local h = io.open(f, "rb")
    local text = h and h:read("a") or ""
    if h then h:close() end
    if not text:find("\0", 1, true) then
      local n = 0
      for line in (text .. "\n"):gmatch("(.-)\n") do
        n = n + 1
        local p = offending(line)
        if p then found[#found + 1] = ("%s:%d: %s"):format(f, n, line:sub(1, 100)) end
      end
    end
  end
  T.same(found, {})
end)
