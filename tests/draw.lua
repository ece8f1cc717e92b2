-- gait.draw, r:draw, r:animate, r:plot: stick figures whose geometry is the
-- engine's, written atomically, with clear errors.
local T = require "gait.test"
local gait = require "gait"
local D = require "gait.draw"

local have_gnuplot = os.execute("gnuplot --version >/dev/null 2>&1") == true
local function need_gnuplot()
  if not have_gnuplot then T.skip("gnuplot is not installed (apt-get install gnuplot-nox)") end
end

local shq, tmpdir, cleanup, slurp = T.shq, T.tmpdir, T.remove_tree, T.read
local function listing(dir)
  local names = {}
  for n in io.popen("ls -A " .. shq(dir)):lines() do names[#names + 1] = n end
  table.sort(names)
  return names
end

local ANIMALS = gait.paper_animals

-- The attributes of every element <tag class="cls..." ...> of an SVG text.
local function elements(svg, tag, cls)
  local out = {}
  for attrs in svg:gmatch("<" .. tag .. "(%s[^>]*)>") do
    local c = attrs:match('class="([^"]*)"')
    if c and (c == cls or c:find("^" .. cls .. " ")) then
      local e = {}
      for k, v in attrs:gmatch('([%w%-]+)="([^"]*)"') do e[k] = tonumber(v) or v end
      out[#out + 1] = e
    end
  end
  return out
end

-- A short traced run, shared by the tests below (traces are large).
local traced
local function traced_run()
  if not traced then
    traced = gait.animal("horse_small"):trot { strides = 4, settle = 0, trace = 0.002 }
  end
  return traced
end

T.test("a standing animal's feet are on the ground line, under hip and shoulder", function()
  local dir = tmpdir()
  for _, name in ipairs(ANIMALS) do
    local a = gait.animal(name)
    local m = gait.quadruped(a)
    local s = m:state()
    local path = dir .. "/" .. name .. ".svg"
    T.equal(gait.draw(m, s, path, { animal = a }), path)
    local svg = slurp(path)
    local ground = elements(svg, "line", "ground")
    T.equal(#ground, 1, name .. ": one ground line")
    local gy = ground[1].y1
    T.equal(ground[1].y2, gy, name .. ": the ground is level")
    local feet = elements(svg, "circle", "foot")
    T.equal(#feet, 4, name .. ": four feet")
    -- The engine's feet (src/lua/lgait_model.c) stand at y = 0 on vertical legs.
    local ef = m:feet(s)
    for _, f in ipairs(feet) do
      T.near(f.cy, gy, 1e-3, name .. ": foot " .. f["data-foot"] .. " on the ground line")
    end
    -- Scale from the ground ticks (every L0 / 2): the feet's horizontal
    -- spacing in the picture is the engine's hip-to-shoulder spacing.
    local ticks = elements(svg, "line", "tick")
    T.less(1, #ticks, name .. ": ticks")
    local px_per_m = (ticks[2].x1 - ticks[1].x1) / (a.leg_length / 2)
    local byfoot = {}
    for _, f in ipairs(feet) do byfoot[f["data-foot"]] = f end
    for f = 2, 4 do
      T.near(byfoot[f].cx - byfoot[1].cx, (ef[f].x - ef[1].x) * px_per_m, 2e-3 * px_per_m + 2e-3,
        name .. ": foot " .. f .. " spacing")
    end
    -- Each lower segment ends at its foot.
    local lower = elements(svg, "line", "segment lower")
    T.equal(#lower, 4, name .. ": four lower segments")
    local foot_of = {}
    for f, ft in ipairs(m:description().feet) do foot_of[ft.body] = f end
    for _, l in ipairs(lower) do
      local f = foot_of[l["data-body"]]
      T.truthy(f, name .. ": lower segment of a foot's body: " .. tostring(l["data-body"]))
      T.near(l.x2, byfoot[f].cx, 1e-3, name .. ": " .. l["data-body"] .. " ends at its foot (x)")
      T.near(l.y2, byfoot[f].cy, 1e-3, name .. ": " .. l["data-body"] .. " ends at its foot (y)")
    end
  end
  T.same(#listing(dir), #ANIMALS, "one file each, no temporaries")
  cleanup(dir)
end)

T.test("the drawing's feet are the engine's feet at any state", function()
  local r = traced_run()
  local m = r.model
  local sc = gait.draw_scene(m, r.state)
  local ef = m:feet(r.state)
  T.equal(#sc.feet, #ef)
  for f = 1, #ef do
    T.near(sc.feet[f].x, ef[f].x, 1e-12, "foot " .. f .. " x")
    T.near(sc.feet[f].y, ef[f].y, 1e-12, "foot " .. f .. " y")
  end
  -- Hip and shoulder joints are where the bodies' poses put them.
  local poses = m:poses(r.state)
  local found = 0
  for _, j in ipairs(sc.joints) do
    for _, p in ipairs(poses) do
      if p.name == "rear_trunk" and j.x == p.x and j.y == p.y then found = found + 1 end
    end
  end
  T.less(0, found, "the hip is drawn as a joint")
end)

T.test("gait.draw writes PNG through gnuplot", function()
  need_gnuplot()
  local dir = tmpdir()
  local a = gait.animal("goat")
  local m = gait.quadruped(a)
  local path = dir .. "/goat.png"
  T.equal(gait.draw(m, m:state(), path), path)
  T.equal(slurp(path):sub(1, 8), "\137PNG\r\n\26\n", "PNG signature")
  T.same(listing(dir), { "goat.png" }, "no temporary files left")
  cleanup(dir)
end)

T.test("gait.draw: bad arguments are named", function()
  local m = gait.quadruped(gait.animal("goat"))
  T.errors(function() gait.draw({}, m:state(), "x.svg") end, "model: expected a gait.model")
  T.errors(function() gait.draw(m, 42, "x.svg") end, "state: expected a state")
  T.errors(function() gait.draw(m, { q = { 1, 2 }, qd = { 1, 2 } }, "x.svg") end, "state: q: expected 13 numbers")
  T.errors(function() gait.draw(m, m:state(), "x.bmp") end, "x.bmp: cannot tell the format")
  T.errors(function() gait.draw(m, m:state(), nil) end, "path: expected a file name")
  T.errors(function() gait.draw(m, m:state(), "x.svg", { colour = "red" }) end, "opts.colour: unknown option")
  T.errors(function() gait.draw(m, m:state(), "/nonexistent/dir/x.svg") end, "cannot write /nonexistent/dir/x.svg")
end)

T.test("r:draw: a frame of a traced run, with ground reaction arrows", function()
  local r = traced_run()
  local dir = tmpdir()
  -- A time in stance: the largest vertical force of the trace.
  local tr = r:trace()
  local best, t_best = -1, nil
  for i = 1, tr.n do
    local f = tr.force_y[1][i] + tr.force_y[2][i] + tr.force_y[3][i] + tr.force_y[4][i]
    if f > best then best, t_best = f, tr.t[i] end
  end
  local path = dir .. "/frame.svg"
  T.equal(r:draw(t_best, path), path)
  local svg = slurp(path)
  local arrows = elements(svg, "line", "force")
  T.less(0, #arrows, "feet in stance get arrows")
  for _, a in ipairs(arrows) do T.less(a.y2, a.y1, "the ground pushes up (SVG y points down)") end
  T.truthy(svg:find("t = " .. string.format("%.3f", t_best), 1, true), "the time is labelled")
  if have_gnuplot then
    T.equal(r:draw(t_best, dir .. "/frame.png"), dir .. "/frame.png")
    T.equal(slurp(dir .. "/frame.png"):sub(1, 8), "\137PNG\r\n\26\n")
  end
  T.errors(function() r:draw(tr.t[tr.n] + 1, path) end, "is outside the trace")
  T.errors(function() r:draw("soon", path) end, "t: expected a time")
  cleanup(dir)
end)

T.test("r:draw, r:animate and time series say when the run has no trace", function()
  local r = gait.animal("horse_small"):trot { strides = 3, settle = 0 }
  T.errors(function() r:draw(0.1, "x.svg") end, "kept no trace; run it with trace = true")
  T.errors(function() r:animate("x.svg") end, "kept no trace; run it with trace = true")
  T.errors(function() r:plot("forces") end, "\"forces\" is a time series and this run kept no trace")
end)

T.test("r:animate: an SVG of one stride's frames, and a GIF", function()
  local r = traced_run()
  local dir = tmpdir()
  local path = dir .. "/stride.svg"
  T.equal(r:animate(path, { frames = 12, stride = 2 }), path)
  local svg = slurp(path)
  local frames = elements(svg, "g", "frame")
  T.equal(#frames, 12, "frames")
  local n = 0
  for _ in svg:gmatch('<animate attributeName="visibility"') do n = n + 1 end
  T.equal(n, 12, "each frame is shown in turn")
  -- Frames span the stride: first and last labels.
  local s = r.strides[2]
  T.truthy(svg:find(string.format("t = %.3f s", s.t0), 1, true), "starts at the stride's start")
  if have_gnuplot then
    T.equal(r:animate(dir .. "/stride.gif", { frames = 6 }), dir .. "/stride.gif")
    T.equal(slurp(dir .. "/stride.gif"):sub(1, 6), "GIF89a", "GIF signature")
  end
  T.same(listing(dir), have_gnuplot and { "stride.gif", "stride.svg" } or { "stride.svg" }, "no temporaries")
  T.errors(function() r:animate(path, { stride = 99 }) end, "opts.stride: expected a stride number from 1 to")
  T.errors(function() r:animate(path, { frames = 1 }) end, "opts.frames: expected a whole number from 2")
  T.errors(function() r:animate(dir .. "/x.png") end, "cannot tell the format from the extension %(known: .svg, .gif%)")
  cleanup(dir)
end)

T.test("r:plot: per-stride and time series, to a file or the terminal", function()
  need_gnuplot()
  local r = traced_run()
  local dir = tmpdir()
  for _, what in ipairs { "height", "speed", "pitch", "strides", "com", "forces", "pitch_t", "joints",
                          "rear_trunk.y" } do
    local path = dir .. "/" .. what .. ".svg"
    T.equal(r:plot(what, path), path, what)
    T.truthy(slurp(path):find("<svg", 1, true), what .. " is SVG")
  end
  T.equal(slurp(r:plot("forces", dir .. "/forces.png")):sub(1, 8), "\137PNG\r\n\26\n")
  -- Without a path: text for the terminal (gnuplot dumb).
  local text = r:plot("height", { echo = false })
  T.truthy(type(text) == "string" and text:find("stride", 1, true), "dumb terminal text")
  T.errors(function() r:plot("wobble") end, "unknown series \"wobble\"")
  -- The settling strides apart from the measured ones, each labelled.
  local settled = gait.animal("horse_small"):trot { strides = 3, settle = 2 }
  local strides = settled:plot("height", { echo = false })
  T.truthy(strides:find("settling", 1, true) and strides:find("measured", 1, true), strides)
  T.truthy(not r:plot("height", { echo = false }):find("settling", 1, true), "no settling: no mark")
  -- No two joint or foot lines in one colour.
  for _, what in ipairs{ "joints", "forces" } do
    local svg = slurp(r:plot(what, dir .. "/" .. what .. "2.svg"))
    local colours, n = {}, 0
    for c in svg:gmatch("stroke='(rgb%([^)]*%))'") do
      if not colours[c] and c ~= "rgb(  0,   0,   0)" and c ~= "rgb(255, 255, 255)" then colours[c] = true; n = n + 1 end
    end
    local lines = what == "joints" and 6 or 4
    T.less(lines - 1, n, what .. ": distinct colours " .. n)
  end
  T.errors(function() r:plot(nil) end, "what: expected one of")
  T.errors(function() r:plot("height", 5) end, "expected a file name or an options table")
  cleanup(dir)
end)
