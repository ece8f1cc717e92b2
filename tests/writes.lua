-- tests/writes.lua: every file gait writes goes through one atomic writer
-- (src/atomic_file.c).  On a full disk each writer raises and leaves the
-- old file as it was; a path starting with '|' runs nothing; a save keeps
-- the file's mode and writes through a symlink.
--
-- The full disk is a 64 KiB tmpfs filled with zeros when the test runs as
-- root and can mount one (as CI does); otherwise the binding's test hook
-- gait._fail_writes_after(0) makes every write stop half-way with ENOSPC.
local T = require "gait.test"
local gait = require "gait"
local files = require "gait.files"

local shq, read, write = T.shq, T.read, T.write

local have_gnuplot = os.execute("gnuplot --version >/dev/null 2>&1") == true
local function need_gnuplot()
  if not have_gnuplot then T.skip("gnuplot is not installed (apt-get install gnuplot-nox)") end
end

local function listing(dir)
  local names = {}
  local p = io.popen("ls -A " .. shq(dir))
  for n in p:lines() do names[#names + 1] = n end
  p:close()
  table.sort(names)
  return names
end

local function sh(cmd) return os.execute(cmd) == true end

-- A full disk in a fresh directory: returns dir and a function that ends
-- it.  `prepare(dir)` writes the old files before the disk is filled.
-- Under the hook, `allowed` writes succeed first (gnuplot's data and
-- script, which go to /tmp, not to the full disk).
local function full_disk(prepare, allowed)
  local dir = T.tmpdir()
  -- GAIT_TEST_NO_TMPFS=1 takes the hook's path even as root.
  local mounted = not os.getenv("GAIT_TEST_NO_TMPFS")
    and sh("mount -t tmpfs -o size=64k tmpfs " .. shq(dir) .. " 2>/dev/null")
  prepare(dir)
  if mounted then
    sh("dd if=/dev/zero of=" .. shq(dir .. "/filler") .. " bs=4096 2>/dev/null")
    -- Full: not one more byte goes in.
    local f = assert(io.open(dir .. "/probe", "wb"))
    local wrote = f:write(string.rep("x", 8192))
    local closed = f:close()
    local ok = wrote and closed
    os.remove(dir .. "/probe")
    assert(not ok, "the tmpfs is not full")
  else
    gait._fail_writes_after(allowed or 0)
  end
  return dir, function()
    gait._fail_writes_after(nil)
    if mounted then sh("umount " .. shq(dir)) end
    T.remove_tree(dir)
  end, mounted
end

-- Runs writer(dir) on a full disk holding old files; the call must raise
-- an error matching pattern, and every old file keep its content, with no
-- file added.
-- extras: files written too, but neither checked nor listed.
local function on_full_disk(olds, writer, pattern, extras, allowed)
  extras = extras or {}
  local dir, done = full_disk(function(dir)
    for name, text in pairs(olds) do write(dir .. "/" .. name, text) end
    for name, text in pairs(extras) do write(dir .. "/" .. name, text) end
  end, allowed)
  local function files_in()
    local t = {}
    for _, n in ipairs(listing(dir)) do if not extras[n] then t[#t + 1] = n end end
    return t
  end
  local before = files_in()
  local ok, err = pcall(writer, dir)
  local after = files_in()
  local kept = {}
  for name in pairs(olds) do kept[name] = read(dir .. "/" .. name) end
  done()
  T.equal(ok, false, "the write raises on a full disk")
  T.truthy(tostring(err):find(pattern), "message: " .. tostring(err))
  for name, text in pairs(olds) do T.equal(kept[name], text, name .. " is intact") end
  T.same(after, before, "no file added or removed")
end

local OLD_SVG = '<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg"></svg>\n'
local function standing()
  local a = gait.animal("goat")
  local m = gait.quadruped(a)
  return a, m, m:state()
end

T.test("full disk: files.write_atomic raises and keeps the old file", function()
  on_full_disk({ ["out.txt"] = "old\n" }, function(dir)
    files.write_atomic(dir .. "/out.txt", string.rep("new line\n", 20000), "test")
  end, "test: cannot write .*out%.txt")
end)

T.test("full disk: gait.draw to .svg raises and keeps the old picture", function()
  local a, m, s = standing()
  on_full_disk({ ["goat.svg"] = OLD_SVG }, function(dir)
    gait.draw(m, s, dir .. "/goat.svg", { animal = a, width = 4000 })
  end, "gait.draw: cannot write .*goat%.svg")
end)

T.test("full disk: gait.draw to .png (gnuplot) raises and keeps the old picture", function()
  need_gnuplot()
  local a, m, s = standing()
  on_full_disk({ ["goat.png"] = "old png" }, function(dir)
    gait.draw(m, s, dir .. "/goat.png", { animal = a, width = 2000 })
  end, "gait.draw: cannot write .*goat%.png: the new file ", nil, 2)
end)

T.test("full disk: gait.plot to .png and .svg raises and keeps the old picture", function()
  need_gnuplot()
  for _, ext in ipairs{ "png", "svg" } do
    on_full_disk({ ["fig." .. ext] = "old " .. ext }, function(dir)
      gait.plot{ series = { { x = { 1, 2, 3 }, y = { 1, 4, 9 } } }, output = dir .. "/fig." .. ext,
                 size = { 1600, 1200 } }
    end, "gait.plot: cannot write .*fig%." .. ext .. ": the new file ", nil, 2)
  end
end)

T.test("full disk: r:csv raises and keeps the old file", function()
  local r = gait.animal("goat"):trot{ strides = 3, settle = 0, trace = 0.001 }
  on_full_disk({ ["run.csv"] = "t\n0\n" }, function(dir) r:csv(dir .. "/run.csv") end,
    "r:csv: cannot write .*run%.csv")
end)

T.test("full disk: a:save raises and keeps the old animal file", function()
  local a = gait.animal("goat")
  on_full_disk({ ["goat.lua"] = "return {}\n" }, function(dir) a:save(dir .. "/goat.lua") end,
    "a:save: cannot write .*goat%.lua")
end)

T.test("full disk: the search checkpoint raises and keeps the old checkpoint", function()
  local old = "gait-checkpoint 1\nold\n"
  -- A lock left by an earlier search (killed): the pid fits in its page.
  on_full_disk({ ["ck.txt"] = old }, function(dir)
    gait.search(gait.animal("chipmunk"), "trot", { population = 4, generations = 1, strides = 3, settle = 0,
      threads = 1, checkpoint = dir .. "/ck.txt", quiet = true, force = true })
  end, "checkpoint: cannot write .*ck%.txt", { ["ck.txt.lock"] = "12345678\n" })
end)

T.test("the test hook itself: a failed write is reported and the hook is cleared", function()
  local dir = T.tmpdir()
  write(dir .. "/x.txt", "old")
  gait._fail_writes_after(1)
  local first = pcall(files.write_atomic, dir .. "/x.txt", "one")
  local second, err = pcall(files.write_atomic, dir .. "/x.txt", "two")
  gait._fail_writes_after(nil)
  local third = pcall(files.write_atomic, dir .. "/x.txt", "three")
  local text = read(dir .. "/x.txt")
  local names = listing(dir)
  T.remove_tree(dir)
  T.equal(first, true)
  T.equal(second, false)
  T.truthy(err:find("No space left on device", 1, true), err)
  T.equal(third, true)
  T.equal(text, "three")
  T.same(names, { "x.txt" })
end)

T.test("an output path starting with '|' runs no command (gait.plot, gait.draw, every writer)", function()
  local dir = T.tmpdir()
  local pwned = dir .. "/pwned"
  local evil = "|touch " .. pwned .. ";.png"
  local a, m, s = standing()
  local r = gait.animal("goat"):trot{ strides = 3, settle = 0, trace = 0.01 }
  local calls = {
    plot = function() gait.plot{ series = { { x = { 1, 2 }, y = { 1, 2 } } }, output = evil } end,
    draw = function() gait.draw(m, s, evil, { animal = a }) end,
    draw_svg = function() gait.draw(m, s, "|touch " .. pwned .. ";.svg", { animal = a }) end,
    csv = function() r:csv(evil) end,
    save = function() a:save(evil) end,
    files = function() files.write_atomic(evil, "x") end,
    newline = function() files.write_atomic(dir .. "/a\nb", "x") end,
  }
  for name, call in pairs(calls) do
    local ok, err = pcall(call)
    T.equal(ok, false, name .. " raises")
    T.truthy(tostring(err):find("expected a file name", 1, true), name .. ": " .. tostring(err))
  end
  local names = listing(dir)
  T.remove_tree(dir)
  T.same(names, {}, "no command ran, nothing was written")
end)

T.test("a:save keeps a file's mode and writes through a symlink", function()
  local dir = T.tmpdir()
  local a = gait.animal("goat")
  write(dir .. "/private.lua", "return {}\n")
  sh("chmod 600 " .. shq(dir .. "/private.lua"))
  a:save(dir .. "/private.lua")
  local mode = io.popen("stat -c %a " .. shq(dir .. "/private.lua")):read("l")
  write(dir .. "/real.lua", "return {}\n")
  sh("ln -s real.lua " .. shq(dir .. "/link.lua"))
  a:save(dir .. "/link.lua")
  local is_link = sh("test -L " .. shq(dir .. "/link.lua"))
  local text = read(dir .. "/real.lua")
  local names = listing(dir)
  T.remove_tree(dir)
  T.equal(mode, "600", "the mode is kept")
  T.equal(is_link, true, "the link stays a link")
  T.truthy(text:find("name = \"goat\"", 1, true), "the link's target holds the saved animal")
  T.same(names, { "link.lua", "private.lua", "real.lua" }, "no temporary left")
end)

T.test("a gnuplot picture is verified before it replaces the old one", function()
  need_gnuplot()
  local dir = T.tmpdir()
  write(dir .. "/fig.png", "old")
  -- A gnuplot that exits 0 having written nothing, as on a full disk.
  local fake = dir .. "/fake-gnuplot"
  write(fake, "#!/bin/sh\nexit 0\n")
  sh("chmod +x " .. shq(fake))
  local ok, err = pcall(gait.plot, { series = { { x = { 1, 2 }, y = { 1, 2 } } }, output = dir .. "/fig.png",
                                     gnuplot = fake })
  local text = read(dir .. "/fig.png")
  local names = listing(dir)
  T.remove_tree(dir)
  T.equal(ok, false)
  T.truthy(tostring(err):find("the new file is empty", 1, true), tostring(err))
  T.equal(text, "old")
  T.same(names, { "fake-gnuplot", "fig.png" })
end)
