-- gait(3): the committed page is what scripts/manpage.lua writes from the
-- help entries, every entry ?name shows is in it, every public function
-- and method has an entry, and make install puts the page in man3.
local T = require "gait.test"
local gait = require "gait"
local H = require "gait.help"

local function render() return assert(loadfile("scripts/manpage.lua"))("--text") end

-- The page's text with roff's escapes undone, as man shows the words.
local function plain(page)
  return (page:gsub("\\%-", "-"):gsub("\\e", "\\"):gsub("\\&", ""))
end

T.test("the committed gait.3 is what the help entries give (make gait.3 rewrites it)", function()
  local page = T.read("gait.3")
  T.truthy(page, "gait.3 is in the tree")
  T.truthy(page == render(), "gait.3 is stale: run make gait.3 and commit it")
end)

T.test("every help entry's name, usage and summary is in the page", function()
  local page = plain(render())
  local missing = {}
  for _, e in ipairs(H.list()) do
    local ok = page:find("\n.B " .. e.name .. "\n.nf\n" .. e.usage .. "\n.fi\n", 1, true)
      and page:find(e.summary:gsub("%s+", " "), 1, true)
    if not ok then missing[#missing + 1] = e.name end
  end
  T.same(missing, {})
  T.less(40, #H.list(), "the registry is filled when the page is written")
end)

T.test("every public function and method has an entry, so a page", function()
  local missing = {}
  local function check(v, name)
    if type(v) == "function" and not H.lookup(v) then missing[#missing + 1] = name end
  end
  for k, v in pairs(gait) do
    if type(k) == "string" and not k:find("^_") and k ~= "core" then
      check(v, "gait." .. k)
      if type(v) == "table" then
        for k2, v2 in pairs(v) do
          if type(k2) == "string" and not k2:find("^_") then check(v2, "gait." .. k .. "." .. k2) end
        end
      end
    end
  end
  for prefix, tbl in pairs(H.method_tables()) do
    for k, v in pairs(tbl) do
      if type(k) == "string" and not k:find("^_") and type(v) == "function"
         and not H.lookup(prefix .. ":" .. k) and not H.lookup(v) then
        missing[#missing + 1] = prefix .. ":" .. k
      end
    end
  end
  table.sort(missing)
  T.same(missing, {})
end)

T.test("the page's text is safe roff: a leading dot or backslash in an entry is escaped", function()
  -- A throwaway entry in a fresh registry would need a second module
  -- instance; instead the rendered page must have no line that troff would
  -- read as an unknown request, which groff reports with -ww.
  local groff = io.popen("command -v groff 2>/dev/null"):read("l")
  if not groff then T.skip("groff is not installed") end
  local tmp = os.tmpname()
  T.write(tmp, render())
  local p = io.popen("groff -man -Tutf8 -ww -z " .. T.shq(tmp) .. " 2>&1")
  local out = p:read("a")
  p:close()
  os.remove(tmp)
  T.equal(out, "", "groff's warnings")
  local known = { TH = true, SH = true, SS = true, TP = true, IP = true, PP = true,
                  B = true, BR = true, nf = true, fi = true }
  for line in render():gmatch("[^\n]+") do
    if line:find("^%.") then
      local req = line:match("^%.(%S*)")
      T.truthy(known[req] or line:find('^%.\\"'), "a request: " .. line)
    end
  end
end)

T.test("make install puts gait.3 in share/man/man3 beside gait.1", function()
  local f = io.open("Makefile")
  if not f then T.skip("no Makefile here (run from the source tree)") end
  f:close()
  -- Only with a build in place: the test must not be the one that builds.
  for _, built in ipairs { "gait", "gait.so", "gait.3" } do
    if not T.read(built) then T.skip("no " .. built .. " here (make first)") end
  end
  local dir = T.tmpdir()
  -- A make of its own: not the jobserver or variables of a make running the tests.
  local h = io.popen("env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s install DESTDIR=" .. T.shq(dir) .. " 2>&1")
  local log = h:read("a")
  local ok = h:close()
  local function installed(rel)
    local path = io.popen("find " .. T.shq(dir) .. " -path '*/" .. rel .. "' 2>/dev/null"):read("l")
    return path and T.read(path)
  end
  local page, one = installed("share/man/man3/gait.3"), installed("share/man/man1/gait.1")
  T.remove_tree(dir)
  T.truthy(ok, "make install: " .. log)
  T.equal(page, T.read("gait.3"))
  T.truthy(one, "gait.1 installed too")
end)
