-- README runs as printed: the tour's transcript is typed at a real prompt
-- and must print what README shows, line for line; every ```lua example
-- runs as a script and prints what its `-->` comments say; the quick
-- start's two commands are there verbatim; the pages README points to exist.
local T = require "gait.test"

local exe = rawget(_G, "GAIT_EXECUTABLE")
local readme = T.read("README.md")

local function need()
  if not readme then T.skip("no README.md here (run from the source tree)") end
  if not exe then T.skip("needs the gait executable (the prompt)") end
end

-- The fenced blocks of a markdown text: { info = "lua" | "", lines = {...} }.
local function blocks(text)
  local out, cur = {}, nil
  for line in (text .. "\n"):gmatch("(.-)\n") do
    if cur then
      if line == "```" then out[#out + 1] = cur; cur = nil else table.insert(cur.lines, line) end
    else
      local info = line:match("^```(%w*)$")
      if info then cur = { info = info, lines = {} } end
    end
  end
  return out
end

local function sh(cmd)
  local p = io.popen(cmd)
  local out = p:read("a")
  local _, _, code = p:close()
  return out, code
end

local function tour()
  for _, b in ipairs(blocks(readme)) do
    if b.lines[1] == "$ ./gait" then return b end
  end
end

T.test("the block parser finds fenced blocks and their info strings", function()
  local b = blocks("x\n```lua\na = 1\n```\ny\n```\n$ ./gait\n```\n")
  T.equal(#b, 2)
  T.equal(b[1].info, "lua"); T.same(b[1].lines, { "a = 1" })
  T.equal(b[2].info, ""); T.same(b[2].lines, { "$ ./gait" })
end)

T.test("README's tour, typed at the prompt, prints what README shows", function()
  need()
  local b = tour()
  T.truthy(b, "README has a transcript starting with $ ./gait")
  T.truthy(b.lines[2]:find("^gait " .. gait.version:gsub("%p", "%%%0") .. " %(Lua 5%.4"), "banner: " .. b.lines[2])
  local input = {}
  for i = 3, #b.lines do
    local typed = b.lines[i]:match("^gait> (.*)$") or b.lines[i]:match("^%.%.%.> (.*)$")
    if typed then input[#input + 1] = typed end
  end
  T.less(5, #input, "tour lines")
  local dir = T.tmpdir()
  T.write(dir .. "/in.txt", table.concat(input, "\n") .. "\n")
  -- The prompt echoes each line it reads (input is not a terminal); a wide
  -- COLUMNS keeps readline from redrawing a line at the wrap column.
  local out, code = sh(("cd . && COLUMNS=1000 GAIT_HISTORY=%s %s -i < %s 2>&1"):format(
    T.shq(dir .. "/history"), T.shq(exe), T.shq(dir .. "/in.txt")))
  T.remove_tree(dir)
  T.equal(code, 0, out)
  local got = {}
  for line in out:gmatch("([^\n]*)\n") do got[#got + 1] = line end
  table.remove(got, 1)                             -- the banner, checked above
  if got[#got] == "gait> " or got[#got] == "gait>" then table.remove(got) end
  local want = table.move(b.lines, 3, #b.lines, 1, {})
  for i = 1, math.max(#got, #want) do
    T.equal(got[i], want[i], "transcript line " .. i)
  end
end)

T.test("README's Lua examples run and print what their --> comments say", function()
  need()
  local n = 0
  local gnuplot = os.execute("command -v gnuplot >/dev/null 2>&1")
  for _, b in ipairs(blocks(readme)) do
    if b.info == "lua" then
      n = n + 1
      local code = table.concat(b.lines, "\n") .. "\n"
      local want = {}
      for _, line in ipairs(b.lines) do
        local w = line:match("%-%->%s(.*)$")
        if w then want[#want + 1] = w end
      end
      if code:find(":plot%(") and not gnuplot then goto continue end
      do
        -- In a directory of its own, so files the example writes go there;
        -- the animals come from the tree (gait.sharedir).
        local dir = T.tmpdir()
        T.write(dir .. "/example.lua", code)
        local out, status = sh(("cd %s && %s example.lua 2>&1"):format(T.shq(dir), T.shq(exe)))
        T.remove_tree(dir)
        T.equal(status, 0, "example " .. n .. ": " .. out)
        local got = {}
        for line in out:gmatch("([^\n]*)\n") do got[#got + 1] = line end
        T.same(got, want, "example " .. n .. "'s output")
      end
      ::continue::
    end
  end
  T.less(2, n, "README's Lua examples")
end)

T.test("the quick start's two commands are README's, verbatim", function()
  if not readme then T.skip("no README.md here") end
  T.truthy(readme:find("\n    apt-get update && apt-get install -y make && make paper\n", 1, true), "make paper")
  T.truthy(readme:find("\n    apt-get update && apt-get install -y make && make test\n", 1, true), "make test")
end)

T.test("README stays an introduction, with a table of contents whose sections exist", function()
  if not readme then T.skip("no README.md here") end
  local lines = select(2, readme:gsub("\n", "\n"))
  T.less(lines, 331, "README's lines (the reference belongs in doc/)")
  local anchors = {}
  for title in readme:gmatch("\n## ([^\n]+)") do
    anchors[title:lower():gsub("[^%w%- ]", ""):gsub(" ", "-")] = true
  end
  local n = 0
  for anchor in readme:gmatch("%]%(#([%w%-]+)%)") do
    n = n + 1
    T.truthy(anchors[anchor], "section for #" .. anchor)
  end
  T.less(5, n, "contents entries")
end)

T.test("every doc page README and doc/README.md name exists", function()
  if not readme then T.skip("no README.md here") end
  local missing = {}
  local function scan(text, base)
    for page in text:gmatch("[%w_/%-]*doc/[%w_/%-]+%.md") do
      if not T.read(page) then missing[#missing + 1] = page end
    end
    for page in text:gmatch("%]%(([%w_/%-]+%.[%w]+)%)") do
      if not T.read(base .. page) then missing[#missing + 1] = base .. page end
    end
  end
  scan(readme, "")
  scan(T.read("doc/README.md") or "", "doc/")
  table.sort(missing)
  T.same(missing, {})
end)
