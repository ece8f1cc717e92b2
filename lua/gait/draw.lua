-- gait.draw: pictures of a model and of a run.
--
--   gait.draw(model, state, path [, opts])  -- stick figure of a model at a state: .svg, .png
--   r:draw(t, path [, opts])                -- the animal at time t of a traced run
--   r:animate(path [, opts])                -- a stride as animated SVG (SMIL) or GIF
--   r:plot(what [, path | opts])            -- time series or per-stride series (gnuplot)
--   scene = gait.draw_scene(model, state [, opts])  -- the geometry alone (world metres)
--
-- A stick figure: every body a segment from its joint to its children's
-- joints and its feet (the trunk halves, the legs' upper and telescoping
-- lower segments), joints as open circles, feet as filled ones, the ground
-- line at y = 0 (src/engine/ground.c) with ticks every half leg length so that
-- motion shows, and ground reaction forces as arrows from the feet (one body
-- weight = half a leg length).  Far-side legs (the "right" ones) are drawn
-- lighter.  The neck and head need the animal's shape, which the model does
-- not keep: given opts.animal, or found when the run's animal file still
-- builds the same bodies; otherwise the head-neck body is drawn as a rod
-- from its pin through its centre of mass.
--
-- SVG is written by this file (no gnuplot needed); PNG and GIF go through
-- gnuplot (pngcairo, gif animate).  Every file is written to a temporary
-- name and renamed.
local core = require "gait.core"
local quadruped = require "gait.quadruped"
local plot = require "gait.plot"

local format = string.format
local cos, sin, sqrt, max, min, huge = math.cos, math.sin, math.sqrt, math.max, math.min, math.huge
local D = {}

D.gnuplot = nil  -- nil: gait.plot's command (plot.gnuplot)

local function fail(msg, level) error(msg, (level or 1) + 1) end

local files = require "gait.files"
local shq = files.shq

local function is_model(m)
  if type(m) ~= "userdata" and type(m) ~= "table" then return false end
  local ok, yes = pcall(function() return type(m.poses) == "function" and type(m.description) == "function" end)
  return ok and yes
end

---------------------------------------------------------------------------
-- Files
---------------------------------------------------------------------------

-- Every file goes through the core's atomic writer (gait.files).
local function write_atomic(who, path, text)
  local ok, err = core._write_atomic(path, text)
  if not ok then fail(format("%s: %s", who, err), 3) end
  return path
end

local function extension(who, path, allowed)
  if type(path) ~= "string" or path == "" then
    fail(format("%s: path: expected a file name ending in %s, got %s", who, allowed,
      type(path) == "string" and '""' or type(path)), 3)
  end
  local ext = path:match("%.(%w+)$")
  ext = ext and ext:lower()
  if not ext or not allowed:find("%." .. ext .. "%f[%W]") then
    fail(format("%s: %s: cannot tell the format from the extension (known: %s)", who, path, allowed), 3)
  end
  return ext
end

---------------------------------------------------------------------------
-- Geometry
---------------------------------------------------------------------------

local function world(p, x, y)
  local c, s = cos(p.angle), sin(p.angle)
  return p.x + c * x - s * y, p.y + s * x + c * y
end

local function kind_of(name)
  if name:find("trunk") then return "trunk" end
  if name:find("head") or name:find("neck") then return "head" end
  if name:find("lower") then return "lower" end
  return "upper"
end

-- The shape the model lost: lengths of the rump, chest, neck and head and
-- the neck's and head's angles, from the animal (gait.quadruped_def's
-- layout).  Used only if the animal's bodies are the model's bodies.
local function shape_of(animal, def, gname)
  if type(animal) ~= "table" then return nil end
  local ok, adef, L = pcall(quadruped.def, animal, { gait = gname or "trot" })
  if not ok or #adef.bodies ~= #def.bodies then return nil end
  for i, b in ipairs(adef.bodies) do
    local o = def.bodies[i]
    if b.name ~= o.name or math.abs(b.mass - o.mass) > 1e-9 * max(1, o.mass) then return nil end
  end
  return { rump = L.length.rump, chest = L.length.chest, neck = L.length.neck, head = L.length.head,
           neck_angle = animal.shape.neck_angle, head_angle = animal.shape.head_angle,
           leg = L.length.leg, mass = L.mass.total }
end

-- Length of the leg of foot f at rest: the foot's offset and the joints'
-- offsets up to the first pin (hip or shoulder).
local function rest_leg(def, f)
  local byname = {}
  for _, b in ipairs(def.bodies) do byname[b.name] = b end
  local foot = def.feet[f]
  local len = sqrt(foot.at[1] ^ 2 + foot.at[2] ^ 2)
  local b = byname[foot.body]
  while b and b.joint ~= "pin" and b.joint ~= "free" do
    len = len + sqrt(b.at[1] ^ 2 + b.at[2] ^ 2)
    b = byname[b.parent]
  end
  return len
end

-- The picture's geometry in world metres.  opts: forces = {{fx, fy}, ...}
-- per foot (N), animal (for the head and trunk ends), gait, t (a label).
function D.scene(model, state, opts)
  opts = opts or {}
  if not is_model(model) then
    fail("gait.draw: model: expected a gait.model (gait.quadruped(animal) or r.model), got " .. type(model), 2)
  end
  if type(state) ~= "table" or type(state.q) ~= "table" then
    fail("gait.draw: state: expected a state {q =, qd =} (m:state(), r.state), got " .. type(state), 2)
  end
  if type(opts) ~= "table" then fail("gait.draw: opts: expected a table, got " .. type(opts), 2) end
  local def = model:description()
  local ok, poses = pcall(model.poses, model, state)
  if not ok then fail("gait.draw: state: " .. tostring(poses):gsub("^.-: ", ""), 2) end
  local shape = opts.shape or shape_of(opts.animal, def, opts.gait)
  local total = 0
  for _, b in ipairs(def.bodies) do total = total + b.mass end
  local L0 = shape and shape.leg or (#def.feet > 0 and rest_leg(def, 1)) or 1
  local sc = { segments = {}, joints = {}, feet = {}, arrows = {}, ground = 0, leg_length = L0,
               mass = total, t = opts.t, label = opts.label }
  local index = {}
  for i, b in ipairs(def.bodies) do index[b.name] = i end
  local children = {}
  for i, b in ipairs(def.bodies) do
    if b.parent then
      local p = index[b.parent]
      children[p] = children[p] or {}
      children[p][#children[p] + 1] = i
    end
  end
  local feet_of = {}
  for f, ft in ipairs(def.feet) do
    local i = index[ft.body]
    feet_of[i] = feet_of[i] or {}
    feet_of[i][#feet_of[i] + 1] = f
  end
  local function seg(x1, y1, x2, y2, kind, far, name)
    if (x2 - x1) ^ 2 + (y2 - y1) ^ 2 < 1e-24 then return end
    sc.segments[#sc.segments + 1] = { x1 = x1, y1 = y1, x2 = x2, y2 = y2, kind = kind, far = far, body = name }
  end
  for i, b in ipairs(def.bodies) do
    local p = poses[i]
    local kind, far = kind_of(b.name), b.name:find("right") ~= nil
    local drew = false
    if kind == "head" and shape and shape.neck_angle then
      -- Neck from the pin at neck_angle, head from its end at head_angle
      -- (angles in the head body's frame; lua/gait/quadruped.lua).
      local nx, ny = shape.neck * cos(shape.neck_angle), shape.neck * sin(shape.neck_angle)
      local hx, hy = nx + shape.head * cos(shape.head_angle), ny + shape.head * sin(shape.head_angle)
      local ax, ay = world(p, nx, ny)
      local bx, by = world(p, hx, hy)
      seg(p.x, p.y, ax, ay, "head", false, b.name)
      seg(ax, ay, bx, by, "head", false, b.name)
      drew = true
    end
    for _, c in ipairs(children[i] or {}) do
      local cb = def.bodies[c]
      local x2, y2 = world(p, cb.at[1], cb.at[2])
      seg(p.x, p.y, x2, y2, kind, far, b.name)
      if cb.joint == "slide" then
        -- The end of the upper segment, where the lower one telescopes.
        sc.joints[#sc.joints + 1] = { x = x2, y = y2, kind = "slide", far = far }
      end
      drew = true
    end
    for _, f in ipairs(feet_of[i] or {}) do
      local at = def.feet[f].at
      local x2, y2 = world(p, at[1], at[2])
      seg(p.x, p.y, x2, y2, kind, far, b.name)
      sc.feet[f] = { x = x2, y = y2, far = far, foot = f }
      drew = true
    end
    if kind == "trunk" and shape then
      -- The trunk ends beyond the joints: the rump behind the hip, the
      -- chest ahead of the shoulder.
      if b.joint == "free" and shape.rump > 0 then
        local x2, y2 = world(p, -shape.rump, 0)
        seg(x2, y2, p.x, p.y, kind, false, b.name)
      elseif b.joint ~= "free" and shape.chest > 0 then
        local last = children[i] and def.bodies[children[i][#children[i]]]
        if last then
          local x1, y1 = world(p, last.at[1], last.at[2])
          local x2, y2 = world(p, last.at[1] + shape.chest, last.at[2])
          seg(x1, y1, x2, y2, kind, false, b.name)
        end
      end
    end
    if not drew and b.com and (b.com[1] ~= 0 or b.com[2] ~= 0) then
      -- A rod from the joint whose middle is the centre of mass.
      local x2, y2 = world(p, 2 * b.com[1], 2 * b.com[2])
      seg(p.x, p.y, x2, y2, kind, far, b.name)
    end
    if b.joint == "pin" or b.joint == "free" then
      sc.joints[#sc.joints + 1] = { x = p.x, y = p.y, kind = b.joint, far = far }
    end
  end
  if opts.forces then
    local unit = 0.5 * L0 / (total * (opts.gravity or 9.81))  -- m per N: a body weight is L0 / 2
    for f, F in ipairs(opts.forces) do
      local ft = sc.feet[f]
      if ft and (F[1] ~= 0 or F[2] ~= 0) then
        sc.arrows[#sc.arrows + 1] = { x = ft.x, y = ft.y, dx = F[1] * unit, dy = F[2] * unit,
                                      fx = F[1], fy = F[2], far = ft.far }
      end
    end
  end
  -- Bounds of everything drawn, with the ground always in view.
  local b = { xmin = huge, xmax = -huge, ymin = 0, ymax = -huge }
  local function grow(x, y)
    b.xmin, b.xmax = min(b.xmin, x), max(b.xmax, x)
    b.ymin, b.ymax = min(b.ymin, y), max(b.ymax, y)
  end
  for _, s in ipairs(sc.segments) do grow(s.x1, s.y1); grow(s.x2, s.y2) end
  for _, a in ipairs(sc.arrows) do grow(a.x + a.dx, a.y + a.dy) end
  for _, f in pairs(sc.feet) do grow(f.x, f.y) end
  if b.xmin > b.xmax then b.xmin, b.xmax, b.ymax = -L0, L0, L0 end
  sc.bounds = b
  return sc
end

-- The window a picture shows: the scene's bounds plus a margin, or a fixed
-- size centred on the scene (animations keep one size for every frame).
local function view_of(sc, size)
  local b, m = sc.bounds, 0.2 * sc.leg_length
  local v = { xmin = b.xmin - m, xmax = b.xmax + m, ymin = min(b.ymin, 0) - m, ymax = b.ymax + m }
  if size then
    local cx = 0.5 * (b.xmin + b.xmax)
    v.xmin, v.xmax = cx - size.w / 2, cx + size.w / 2
    v.ymin, v.ymax = size.ymin, size.ymin + size.h
  end
  return v
end

---------------------------------------------------------------------------
-- SVG
---------------------------------------------------------------------------

local STYLE = {
  trunk = { "#3b3b3b", 5 }, head = { "#3b3b3b", 4 }, upper = { "#1f4e9c", 3.5 }, lower = { "#1f4e9c", 2.5 },
}

-- Pixels of a view of width px: x right, y down, ground at Y(0).
local function mapping(v, width)
  local s = width / (v.xmax - v.xmin)
  local height = math.ceil((v.ymax - v.ymin) * s)
  return { s = s, w = width, h = height,
           X = function(x) return (x - v.xmin) * s end,
           Y = function(y) return (v.ymax - y) * s end }
end
D.mapping = mapping

local function n3(x) return format("%.3f", x) end

-- The SVG elements of one scene (no <svg> wrapper).
local function svg_body(sc, v, mp)
  local out = {}
  local function add(s) out[#out + 1] = s end
  local X, Y = mp.X, mp.Y
  local gy = n3(Y(sc.ground))
  add(format('<rect class="sky" x="0" y="0" width="%s" height="%s" fill="#ffffff"/>', n3(mp.w), n3(mp.h)))
  add(format('<rect class="earth" x="0" y="%s" width="%s" height="%s" fill="#efe6d8"/>', gy, n3(mp.w),
    n3(max(0, mp.h - Y(sc.ground)))))
  add(format('<line class="ground" x1="0" y1="%s" x2="%s" y2="%s" stroke="#6b4f2a" stroke-width="2"/>',
    gy, n3(mp.w), gy))
  -- Ticks fixed to the ground, so a moving animal is seen to move, each
  -- labelled with its distance along the ground in m.
  local step = sc.leg_length / 2
  local text = '<text class="%s" x="%s" y="%s" font-family="sans-serif" font-size="%d" fill="%s"%s>%s</text>'
  for k = math.ceil(v.xmin / step), math.floor(v.xmax / step) do
    local x = n3(X(k * step))
    add(format('<line class="tick" x1="%s" y1="%s" x2="%s" y2="%s" stroke="#6b4f2a" stroke-width="1"/>',
      x, gy, x, n3(Y(sc.ground) + 6)))
    add(format(text, "tick-label", x, n3(Y(sc.ground) + 20), 11, "#6b4f2a", ' text-anchor="middle"',
      format("%.3g", k * step)))
  end
  add(format(text, "ground-label", "8", n3(min(mp.h - 6, Y(sc.ground) + 38)), 11, "#6b4f2a", "",
    format("ground (y = 0); x in m, ticks every L0/2 = %.3g m", step)))
  -- A scale bar: a round length of about a quarter of the view.
  local span = v.xmax - v.xmin
  local bar = 10 ^ math.floor(math.log(span / 4, 10))
  for _, m in ipairs{ 5, 2 } do if m * bar <= span / 4 then bar = m * bar break end end
  local x2, yb = mp.w - 16, 30
  local x1 = x2 - bar * mp.s
  add(format('<path class="scale" d="M%s,%s v8 M%s,%s H%s M%s,%s v8" stroke="#333333" stroke-width="2" fill="none"/>',
    n3(x1), yb - 4, n3(x1), yb, n3(x2), n3(x2), yb - 4))
  add(format(text, "scale-label", n3((x1 + x2) / 2), yb - 8, 12, "#333333", ' text-anchor="middle"',
    format("%g m", bar)))
  -- Far side first, so the near side covers it.
  for pass = 1, 2 do
    for _, s in ipairs(sc.segments) do
      if (pass == 1) == (s.far == true) then
        local st = STYLE[s.kind] or STYLE.upper
        add(format('<line class="segment %s" data-body="%s" x1="%s" y1="%s" x2="%s" y2="%s" stroke="%s" '
          .. 'stroke-width="%s" stroke-linecap="round"%s/>', s.kind, s.body or "", n3(X(s.x1)), n3(Y(s.y1)), n3(X(s.x2)), n3(Y(s.y2)),
          st[1], st[2], s.far and ' stroke-opacity="0.45"' or ""))
      end
    end
  end
  for _, j in ipairs(sc.joints) do
    add(format('<circle class="joint" cx="%s" cy="%s" r="3" fill="#ffffff" stroke="#3b3b3b" stroke-width="1.5"%s/>',
      n3(X(j.x)), n3(Y(j.y)), j.far and ' stroke-opacity="0.45"' or ""))
  end
  for f = 1, #sc.feet do
    local ft = sc.feet[f]
    if ft then
      add(format('<circle class="foot" data-foot="%d" cx="%s" cy="%s" r="3.5" fill="#b03020"%s/>',
        f, n3(X(ft.x)), n3(Y(ft.y)), ft.far and ' fill-opacity="0.5"' or ""))
    end
  end
  for _, a in ipairs(sc.arrows) do
    add(format('<line class="force" x1="%s" y1="%s" x2="%s" y2="%s" stroke="#2a8a3a" stroke-width="2" '
      .. 'marker-end="url(#arrow)"%s/>', n3(X(a.x)), n3(Y(a.y)), n3(X(a.x + a.dx)), n3(Y(a.y + a.dy)),
      a.far and ' stroke-opacity="0.5"' or ""))
  end
  local label = sc.label or (sc.t and format("t = %.3f s", sc.t))
  if label then
    add(format('<text x="8" y="18" font-family="sans-serif" font-size="14" fill="#333333">%s</text>',
      (label:gsub("&", "&amp;"):gsub("<", "&lt;"))))
  end
  return table.concat(out, "\n")
end

local function svg_open(mp)
  return format('<?xml version="1.0" encoding="UTF-8"?>\n'
    .. '<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d">\n'
    .. '<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" markerHeight="6" '
    .. 'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#2a8a3a"/></marker></defs>\n',
    math.ceil(mp.w), mp.h, math.ceil(mp.w), mp.h)
end

function D.svg(sc, opts)
  opts = opts or {}
  local v = view_of(sc)
  local mp = mapping(v, opts.width or 800)
  return svg_open(mp) .. svg_body(sc, v, mp) .. "\n</svg>\n", mp, v
end

-- Frames shown one after another, looping: each frame's visibility is a
-- discrete SMIL animation that shows it during its share of the loop.
function D.svg_animation(scenes, opts)
  opts = opts or {}
  local size = opts.view
  local n = #scenes
  local dur = opts.duration or 2
  local mp0
  local frames = {}
  for i, sc in ipairs(scenes) do
    local v = view_of(sc, size)
    local mp = mapping(v, opts.width or 800)
    mp0 = mp0 or mp
    local k0, k1 = (i - 1) / n, i / n
    local times, values = { "0" }, { i == 1 and "visible" or "hidden" }
    if i > 1 then times[#times + 1] = format("%.6f", k0); values[#values + 1] = "visible" end
    if i < n then times[#times + 1] = format("%.6f", k1); values[#values + 1] = "hidden" end
    frames[#frames + 1] = format('<g class="frame" visibility="%s">\n<animate attributeName="visibility" '
      .. 'calcMode="discrete" dur="%.4fs" repeatCount="indefinite" keyTimes="%s" values="%s"/>\n%s\n</g>',
      i == 1 and "visible" or "hidden", dur, table.concat(times, ";"), table.concat(values, ";"), svg_body(sc, v, mp))
  end
  return svg_open(mp0) .. table.concat(frames, "\n") .. "\n</svg>\n"
end

---------------------------------------------------------------------------
-- gnuplot (PNG, GIF)
---------------------------------------------------------------------------

local function num(x) return format("%.9g", x) end

-- Data blocks and plot command of one scene; blocks counts the blocks so far.
local function gp_frame(sc, v, datafile, data, blocks)
  local cmd = {}
  local idx = blocks.n
  local clauses = {}
  local function block(lines, with)
    if blocks.n > 0 then data[#data + 1] = "\n\n" end
    if #lines == 0 then lines = { "NaN NaN NaN NaN" } end
    data[#data + 1] = table.concat(lines, "\n") .. "\n"
    clauses[#clauses + 1] = format("'%s' index %d %s", datafile, blocks.n, with)
    blocks.n = blocks.n + 1
  end
  local step = sc.leg_length / 2
  local ticks = {}
  for k = math.ceil(v.xmin / step), math.floor(v.xmax / step) do
    ticks[#ticks + 1] = format("%s %s 0 %s", num(k * step), num(sc.ground), num(-0.04 * sc.leg_length))
  end
  block({ format("%s %s %s 0", num(v.xmin), num(sc.ground), num(v.xmax - v.xmin)) },
    "using 1:2:3:4 with vectors nohead lw 2 lc rgb '#6b4f2a'")
  block(ticks, "using 1:2:3:4 with vectors nohead lw 1 lc rgb '#6b4f2a'")
  for pass = 1, 2 do
    for _, kind in ipairs { "trunk", "head", "upper", "lower" } do
      local lines = {}
      for _, s in ipairs(sc.segments) do
        if s.kind == kind and (pass == 1) == (s.far == true) then
          lines[#lines + 1] = format("%s %s %s %s", num(s.x1), num(s.y1), num(s.x2 - s.x1), num(s.y2 - s.y1))
        end
      end
      if #lines > 0 then
        local st = STYLE[kind]
        local colour = pass == 1 and "'#9fb3d6'" or ("'" .. st[1] .. "'")
        if pass == 1 and (kind == "trunk" or kind == "head") then colour = "'#9a9a9a'" end
        block(lines, format("using 1:2:3:4 with vectors nohead lw %s lc rgb %s", st[2] * 0.8, colour))
      end
    end
  end
  local joints, feet, arrows = {}, {}, {}
  for _, j in ipairs(sc.joints) do joints[#joints + 1] = format("%s %s", num(j.x), num(j.y)) end
  for f = 1, #sc.feet do
    local ft = sc.feet[f]
    if ft then feet[#feet + 1] = format("%s %s", num(ft.x), num(ft.y)) end
  end
  for _, a in ipairs(sc.arrows) do
    arrows[#arrows + 1] = format("%s %s %s %s", num(a.x), num(a.y), num(a.dx), num(a.dy))
  end
  block(joints, "using 1:2 with points pt 6 ps 0.9 lc rgb '#3b3b3b'")
  block(feet, "using 1:2 with points pt 7 ps 1.0 lc rgb '#b03020'")
  if #arrows > 0 then block(arrows, "using 1:2:3:4 with vectors head filled lw 2 lc rgb '#2a8a3a'") end
  cmd[#cmd + 1] = format("set xrange [%s:%s]; set yrange [%s:%s]", num(v.xmin), num(v.xmax), num(v.ymin), num(v.ymax))
  local label = sc.label or (sc.t and format("t = %.3f s", sc.t))
  cmd[#cmd + 1] = "unset label"
  if label then
    cmd[#cmd + 1] = format("set label 1 '%s' at graph 0.01, graph 0.96 left", label:gsub("'", "''"))
  end
  cmd[#cmd + 1] = "plot " .. table.concat(clauses, ", \\\n  ")
  return table.concat(cmd, "\n")
end

-- Runs gnuplot on frames (scenes with views) into path with the terminal.
local function gp_render(who, path, term, scenes, views, width)
  -- gnuplot writes a temporary gait created beside the target; gait then
  -- checks it is a whole picture before renaming it over the target.
  local tmpout, rerr = core._reserve_temp(path)
  if not tmpout then fail(format("%s: %s", who, rerr), 3) end
  local kind = term:match("^gif") and "gif" or "png"
  local datafile, script = os.tmpname(), os.tmpname()
  local v = views[1]
  local height = math.ceil(width * (v.ymax - v.ymin) / (v.xmax - v.xmin))
  local cmd = { format("set terminal %s size %d,%d", term, width, height), "set termoption noenhanced",
                format("set output '%s'", tmpout:gsub("'", "''")),
                "set size ratio -1", "unset key", "unset border", "unset tics",
                "set lmargin 0; set rmargin 0; set tmargin 0; set bmargin 0" }
  local data, blocks = {}, { n = 0 }
  for i, sc in ipairs(scenes) do cmd[#cmd + 1] = gp_frame(sc, views[i], datafile, data, blocks) end
  cmd[#cmd + 1] = "unset output"
  local wok, werr = pcall(files.write_atomic, datafile, table.concat(data), who)
  if wok then wok, werr = pcall(files.write_atomic, script, table.concat(cmd, "\n") .. "\n", who) end
  if not wok then
    os.remove(datafile); os.remove(script); os.remove(tmpout)
    fail(werr, 3)
  end
  local errfile = os.tmpname()
  local gp = D.gnuplot or plot.gnuplot
  local okx, _, code = os.execute(format("%s %s 2>%s", gp, shq(script), shq(errfile)))
  local ef = io.open(errfile, "rb")
  local err = ef and ef:read("a") or ""
  if ef then ef:close() end
  os.remove(datafile); os.remove(script); os.remove(errfile)
  if not okx then
    os.remove(tmpout)
    if code == 127 or code == 126 then return nil, plot.missing end
    fail(format("%s: gnuplot failed (exit %s): %s", who, tostring(code), (err:gsub("%s+$", ""))), 3)
  end
  local iok, ierr = core._install_temp(tmpout, path, { format = kind })
  if not iok then fail(format("%s: %s", who, ierr), 3) end
  return path
end

---------------------------------------------------------------------------
-- gait.draw
---------------------------------------------------------------------------

-- Writes a scene to path (.svg here, .png through gnuplot).
local function write_scene(who, sc, path, opts)
  local ext = extension(who, path, ".svg, .png")
  local width = opts.width or 800
  if ext == "svg" then
    return write_atomic(who, path, (D.svg(sc, { width = width })))
  end
  return gp_render(who, path, "pngcairo", { sc }, { view_of(sc) }, width)
end

local draw_opts = { forces = true, animal = true, gait = true, t = true, label = true, width = true,
                    shape = true, gravity = true }
local function check_opts(who, opts, known)
  if opts == nil then return {} end
  if type(opts) ~= "table" then fail(format("%s: opts: expected a table, got %s", who, type(opts)), 3) end
  for k in pairs(opts) do
    if not known[k] then
      local names = {}
      for n in pairs(known) do names[#names + 1] = n end
      table.sort(names)
      fail(format("%s: opts.%s: unknown option (known: %s)", who, tostring(k), table.concat(names, ", ")), 3)
    end
  end
  return opts
end

function D.draw(model, state, path, opts)
  local who = "gait.draw"
  opts = check_opts(who, opts, draw_opts)
  local ok, sc = pcall(D.scene, model, state, opts)
  if not ok then error(sc, 2) end
  local p, msg = write_scene(who, sc, path, opts)
  return p, msg
end

---------------------------------------------------------------------------
-- Runs: states from the trace
---------------------------------------------------------------------------

-- The methods r:draw, r:animate and r:plot of a run (gait.run's Run
-- takes them from here).
local Run = {}

-- Index i with t[i] <= t < t[i + 1] (binary search on the sorted times).
local function bracket(ts, n, t)
  local lo, hi = 1, n
  while hi - lo > 1 do
    local mid = (lo + hi) // 2
    if ts[mid] <= t then lo = mid else hi = mid end
  end
  return lo, hi
end

-- The state and foot forces at time t, linearly between trace samples.
local function trace_at(who, r, t)
  local ok, tr = pcall(r.trace, r)
  if not ok then
    fail(format("%s: this run kept no trace; run it with trace = true (or an interval in s), "
      .. "e.g. a:trot{strides = 5, trace = 0.005}", who), 3)
  end
  if type(t) ~= "number" or t ~= t then fail(format("%s: t: expected a time in s, got %s", who, type(t)), 3) end
  local n = tr.n
  if n == 0 then fail(who .. ": the trace is empty", 3) end
  local t0, t1 = tr.t[1], tr.t[n]
  if t < t0 - 1e-12 or t > t1 + 1e-12 then
    fail(format("%s: t = %.6g s is outside the trace (%.6g .. %.6g s)", who, t, t0, t1), 3)
  end
  local i, j = bracket(tr.t, n, t)
  local w = 0
  if j ~= i and tr.t[j] > tr.t[i] then w = min(1, max(0, (t - tr.t[i]) / (tr.t[j] - tr.t[i]))) end
  local function lerp(col) return col[i] + w * (col[j] - col[i]) end
  local q, qd = {}, {}
  for k = 1, #tr.q do q[k], qd[k] = lerp(tr.q[k]), lerp(tr.qd[k]) end
  local forces = {}
  for f = 1, #tr.force_x do forces[f] = { lerp(tr.force_x[f]), lerp(tr.force_y[f]) } end
  return { q = q, qd = qd }, forces
end

-- The animal that ran (gait.run keeps a copy), if it builds the bodies of
-- the run's model.
local function run_shape(r)
  if r._draw_shape ~= nil then return r._draw_shape or nil end
  local shape = false
  if type(r.subject) == "table" then shape = shape_of(r.subject, r.model:description(), r.gait) or false end
  rawset(r, "_draw_shape", shape)
  return shape or nil
end

local function run_scene(who, r, t, opts)
  local state, forces = trace_at(who, r, t)
  local shape = opts.animal and shape_of(opts.animal, r.model:description(), r.gait) or run_shape(r)
  return D.scene(r.model, state, { forces = opts.forces ~= false and forces or nil, shape = shape,
    t = t, label = opts.label and format("%s  t = %.3f s", opts.label, t) or
      format("%s %s  t = %.3f s", tostring(r.animal), tostring(r.gait), t) })
end

local rdraw_opts = { animal = true, forces = true, label = true, width = true }

-- r:draw(t, path [, opts]): the animal at time t of a traced run.
function Run:draw(t, path, opts)
  local who = "r:draw"
  opts = check_opts(who, opts, rdraw_opts)
  local sc = run_scene(who, self, t, opts)
  local p, msg = write_scene(who, sc, path, opts)
  return p, msg
end

local anim_opts = { stride = true, frames = true, duration = true, t0 = true, t1 = true, width = true,
                    animal = true, forces = true, label = true }

-- r:animate(path [, opts]): one stride (opts.stride, default the last one
-- completed; or opts.t0 .. opts.t1) in opts.frames frames (default 40),
-- looping in opts.duration s (default 2).  .svg: SMIL; .gif: gnuplot.
function Run:animate(path, opts)
  local who = "r:animate"
  opts = check_opts(who, opts, anim_opts)
  local ext = extension(who, path, ".svg, .gif")
  local ok, tr = pcall(self.trace, self)
  if not ok then
    fail(who .. ": this run kept no trace; run it with trace = true (or an interval in s), "
      .. "e.g. a:trot{strides = 5, trace = 0.005}", 2)
  end
  local t0, t1 = opts.t0, opts.t1
  if t0 == nil and t1 == nil then
    local ns = #self.strides
    if ns == 0 then fail(who .. ": the run completed no stride; give opts.t0 and opts.t1", 2) end
    local k = opts.stride or ns
    if math.type(k) ~= "integer" or k < 1 or k > ns then
      fail(format("%s: opts.stride: expected a stride number from 1 to %d, got %s", who, ns, tostring(k)), 2)
    end
    t0, t1 = self.strides[k].t0, self.strides[k].t1
  end
  if type(t0) ~= "number" or type(t1) ~= "number" or not (t1 > t0) then
    fail(format("%s: opts.t0, opts.t1: expected times with t0 < t1, got %s, %s", who, tostring(t0), tostring(t1)), 2)
  end
  t0, t1 = max(t0, tr.t[1]), min(t1, tr.t[tr.n])
  local n = opts.frames or 40
  if math.type(n) ~= "integer" or n < 2 or n > 2000 then
    fail(format("%s: opts.frames: expected a whole number from 2 to 2000, got %s", who, tostring(n)), 2)
  end
  local duration = opts.duration or 2
  if type(duration) ~= "number" or not (duration > 0) then
    fail(format("%s: opts.duration: expected a positive number of seconds, got %s", who, tostring(duration)), 2)
  end
  local scenes = {}
  for i = 1, n do
    -- A loop: the last frame stops one frame short of the first one again.
    local t = t0 + (t1 - t0) * (i - 1) / n
    scenes[i] = run_scene(who, self, t, opts)
  end
  -- One window size for all frames: the largest, at the lowest ground.
  local w, h, ymin = 0, 0, 0
  for _, sc in ipairs(scenes) do
    local v = view_of(sc)
    w, h = max(w, v.xmax - v.xmin), max(h, v.ymax - v.ymin)
    ymin = min(ymin, v.ymin)
  end
  local size = { w = w, h = h, ymin = ymin }
  local width = opts.width or 640
  if ext == "svg" then
    return write_atomic(who, path, D.svg_animation(scenes, { view = size, width = width, duration = duration }))
  end
  local views = {}
  for i, sc in ipairs(scenes) do views[i] = view_of(sc, size) end
  local delay = math.max(1, math.floor(duration * 100 / n + 0.5))  -- gif: 1/100 s units
  local p, msg = gp_render(who, path, format("gif animate delay %d loop 0 optimize", delay), scenes, views, width)
  return p, msg
end

---------------------------------------------------------------------------
-- r:plot
---------------------------------------------------------------------------

-- What r:plot draws.  Per-stride series come from r.strides (every run has
-- them); time series need the trace.
local STRIDE_SERIES = {
  height = { "maximum height of the centre of mass", "m", 1 },
  speed = { "mean forward speed", "m/s", 1 },
  pitch = { "trunk pitch at stride start", "deg", 180 / math.pi },
  peak_force = { "peak total body-support force of the stance legs", "N", 1 },
  peak_force_ground = { "peak total vertical ground force", "N", 1 },
  aerial_time = { "aerial time", "s", 1 },
}
local TIME_SERIES = { com = true, forces = true, pitch_t = true, height_t = true, speed_t = true, joints = true }

local function kinds()
  local s = {}
  for k in pairs(STRIDE_SERIES) do s[#s + 1] = k end
  s[#s + 1] = "strides"
  for k in pairs(TIME_SERIES) do s[#s + 1] = k end
  table.sort(s)
  return table.concat(s, ", ") .. ", or a coordinate name (r.model:coordinates())"
end

-- The names r:plot takes, sorted (the prompt completes them inside
-- r:plot(").  The coordinates need the run's model.
function D.series_names(r)
  local s = {}
  for k in pairs(STRIDE_SERIES) do s[#s + 1] = k end
  s[#s + 1] = "strides"
  for k in pairs(TIME_SERIES) do s[#s + 1] = k end
  local m = type(r) == "table" and rawget(r, "model")
  if m ~= nil then
    local ok, names = pcall(function() return m:coordinates() end)
    if ok and type(names) == "table" then for _, n in ipairs(names) do s[#s + 1] = n end end
  end
  table.sort(s)
  return s
end

-- Distinct colours, and dash patterns as well for print in grey: no two
-- series of a plot alike (gnuplot's own cycle repeats its blues).
local PALETTE = { "#1f4e9c", "#c0392b", "#2e8b3a", "#8e44ad", "#e67e22", "#17a2b8", "#6d4c41", "#d63384" }
local function line_style(k)
  return format("lw 1.5 lc rgb '%s' dt %d", PALETTE[(k - 1) % #PALETTE + 1], (k - 1) // #PALETTE + 1)
end
-- The legend below the axes, clear of the data.
local KEY_BELOW = "outside below center horizontal height 1"
-- The joints under their anatomical names.
local JOINT_TITLES = {
  ["front_trunk.angle"] = "back (front trunk)", ["head.angle"] = "neck (head)",
  ["hind_left.angle"] = "hind left hip", ["hind_right.angle"] = "hind right hip",
  ["fore_left.angle"] = "fore left shoulder", ["fore_right.angle"] = "fore right shoulder",
}

-- A round step giving about n intervals over span.
local function nice_step(span, n)
  if not (span > 0) then return nil end
  local raw = span / n
  local e = 10 ^ math.floor(math.log(raw, 10))
  for _, m in ipairs{ 1, 2, 2.5, 5, 10 } do if m * e >= raw then return m * e end end
  return 10 * e
end

-- Every stride, the settling ones apart (open grey points, left of a
-- dotted line) from the measured ones the run's measures come from (the
-- run policy's choice: after the settling, or all when it stopped sooner).
-- Ticks at round steps, few enough that labels keep apart in a small panel.
local function stride_panel(r, what)
  local d = STRIDE_SERIES[what]
  local n = #r.strides
  local settle = r.settle or 0
  local first = n > settle and settle or 0
  local xs, ys, xm, ym = {}, {}, {}, {}
  local lo, hi = math.huge, -math.huge
  for i, s in ipairs(r.strides) do
    local v = (s[what] or 0 / 0) * d[3]
    if v == v then lo, hi = min(lo, v), max(hi, v) end
    if i <= first then xs[#xs + 1], ys[#ys + 1] = i, v else xm[#xm + 1], ym[#ym + 1] = i, v end
  end
  local series = {}
  if #xs > 0 then
    series[#series + 1] = { x = xs, y = ys, with = "linespoints pt 6 lc rgb '#888888'", title = "settling" }
  end
  series[#series + 1] = { x = xm, y = ym, with = "linespoints pt 7 lc rgb '#1f4e9c'", title = "measured" }
  local commands = {}
  local xstep = math.max(1, math.floor((nice_step(n, 6) or 1) + 0.5))
  commands[#commands + 1] = format("set xtics %d; set mxtics 1", xstep)
  local ystep = nice_step(hi - lo, 3)
  if ystep then commands[#commands + 1] = format("set ytics %.6g", ystep) end
  if first > 0 then
    commands[#commands + 1] = format("set arrow from %g, graph 0 to %g, graph 0.95 nohead dt 3 lc rgb '#888888'",
      first + 0.5, first + 0.5)
    -- Room above the data for the two labels, so no line runs through them.
    commands[#commands + 1] = "set offsets 0, 0, graph 0.2, 0"
    commands[#commands + 1] = format("set label 'settling  ' at %g, graph 0.93 right tc rgb '#555555'", first + 0.5)
    commands[#commands + 1] = format("set label '  measured' at %g, graph 0.93 left tc rgb '#555555'", first + 0.5)
  end
  return { series = series, commands = commands, xrange = { 0.5, max(n, 1) + 0.5 },
           xlabel = "stride", ylabel = format("%s (%s)", what, d[2]), title = d[1], key = false }
end

local function need_trace(who, r, what)
  local ok, tr = pcall(r.trace, r)
  if not ok then
    fail(format("%s: %q is a time series and this run kept no trace; run it with trace = true "
      .. "(or an interval in s), e.g. a:trot{strides = 5, trace = 0.005}; per-stride series "
      .. "(height, speed, pitch, strides) need no trace", who, what), 4)
  end
  return tr
end

local function time_panels(who, r, what)
  local tr = need_trace(who, r, what)
  local names = tr.names
  local function qcol(name)
    for i, n in ipairs(names) do if n == name then return tr.q[i] end end
  end
  local panel = { xlabel = "time (s)" }
  if what == "com" or what == "height_t" then
    panel.series = { { x = tr.t, y = tr.com_y, with = "lines", title = "centre of mass height" } }
    panel.ylabel, panel.title, panel.key = "height (m)", "centre of mass height", false
  elseif what == "speed_t" then
    local v = {}
    for i = 1, tr.n do
      local a, b = max(1, i - 1), min(tr.n, i + 1)
      v[i] = b > a and (tr.com_x[b] - tr.com_x[a]) / (tr.t[b] - tr.t[a]) or 0 / 0
    end
    panel.series = { { x = tr.t, y = v, with = "lines", title = "forward speed" } }
    panel.ylabel, panel.title, panel.key = "speed (m/s)", "forward speed of the centre of mass", false
  elseif what == "pitch_t" then
    local p, y = qcol("rear_trunk.angle"), {}
    if not p then fail(who .. ": the model has no rear_trunk.angle coordinate", 4) end
    for i = 1, tr.n do y[i] = p[i] * 180 / math.pi end
    panel.series = { { x = tr.t, y = y, with = "lines", title = "pitch" } }
    panel.ylabel, panel.title, panel.key = "pitch (deg)", "trunk pitch", false
  elseif what == "forces" then
    -- Each foot by its leg's name in the layout, as r:csv names it.
    local legs = {}
    for _, leg in ipairs(r.layout and r.layout.legs or {}) do
      if leg.foot then legs[leg.foot] = leg.name:gsub("_", " ") end
    end
    panel.series = {}
    for f = 1, #tr.force_y do
      panel.series[f] = { x = tr.t, y = tr.force_y[f], with = "lines " .. line_style(f), title = legs[f] or ("foot " .. f) }
    end
    panel.ylabel, panel.title = "vertical ground force (N)", "vertical ground reaction forces"
    panel.key = KEY_BELOW
  elseif what == "joints" then
    panel.series = {}
    for i, n in ipairs(names) do
      if n:find("%.angle$") and n ~= "rear_trunk.angle" then
        local y = {}
        for k = 1, tr.n do y[k] = tr.q[i][k] * 180 / math.pi end
        local k = #panel.series + 1
        panel.series[k] = { x = tr.t, y = y, with = "lines " .. line_style(k), title = JOINT_TITLES[n] or n }
      end
    end
    panel.ylabel, panel.title = "angle (deg)", "joint angles relative to the parent body"
    panel.key = KEY_BELOW
  else
    local col = qcol(what)
    panel.series = { { x = tr.t, y = col, with = "lines", title = what } }
    panel.ylabel, panel.title, panel.key = what, what, false
  end
  return panel
end

-- r:plot(what [, path | {output =, title =, size =, ...}]): draws to the
-- terminal (gnuplot dumb) without a path, else to .png/.svg/...
function Run:plot(what, opts)
  local who = "r:plot"
  if type(opts) == "string" then opts = { output = opts } end
  if opts ~= nil and type(opts) ~= "table" then
    fail(format("%s: expected a file name or an options table, got %s", who, type(opts)), 2)
  end
  opts = opts or {}
  if type(what) ~= "string" then fail(format("%s: what: expected one of %s; got %s", who, kinds(), type(what)), 2) end
  local spec
  if what == "strides" then
    spec = { panels = { stride_panel(self, "height"), stride_panel(self, "speed"), stride_panel(self, "pitch") },
             layout = { 3, 1 } }
  elseif STRIDE_SERIES[what] then
    spec = stride_panel(self, what)
  else
    local known = TIME_SERIES[what]
    if not known and self.model and self.model.coordinates then
      for _, n in ipairs(self.model:coordinates()) do if n == what then known = true end end
    end
    if not known then fail(format("%s: unknown series %q (known: %s)", who, what, kinds()), 2) end
    spec = time_panels(who, self, what)
  end
  local title = format("%s %s (%s)", tostring(self.animal), tostring(self.gait), tostring(self.status))
  if spec.panels then spec.title = opts.title or title else spec.title = opts.title or (title .. ": " .. spec.title) end
  for k, v in pairs(opts) do if k ~= "title" then spec[k] = v end end
  if spec.panels and not spec.output and not spec.size then spec.size = "79,40" end
  local ok, p, msg = pcall(plot.plot, spec)
  if not ok then error((tostring(p):gsub("^gait%.plot:", who .. ":")), 2) end
  return p, msg
end

local ok, help = pcall(require, "gait.help")
if ok and type(help) == "table" and help.register then
  pcall(help.register, "gait.draw", "gait.draw(model, state, path [, {forces =, animal =, width =}])",
    "writes a stick figure of a model at a state (.svg, or .png through gnuplot)",
    "A standing animal: local m = gait.quadruped(a); gait.draw(m, m:state(), 'a.svg', {animal = a}).")
  pcall(help.register, "gait.draw_scene", "scene = gait.draw_scene(model, state [, opts])",
    "the stick figure's geometry in world metres: segments, joints, feet, arrows, ground, bounds")
  pcall(help.register, "r:draw", "path = r:draw(t, path [, {animal =, forces =, label =, width =}])",
    "the animal at time t of a traced run, as .svg or .png")
  pcall(help.register, "r:animate", "path = r:animate(path [, {stride =, frames =, duration =, t0 =, t1 =, ...}])",
    "one stride of a traced run as a looping animation (.svg with SMIL, .gif through gnuplot)")
  pcall(help.options, "gait.draw", draw_opts)
  pcall(help.options, "r:draw", rdraw_opts)
  pcall(help.options, "r:animate", anim_opts)
  pcall(help.options, "r:plot", plot.top_keys)
  pcall(help.register, "r:plot", "r:plot(what [, path | {output =, title =, size =, ...}])",
    "plots a per-stride series (\"height\", \"speed\", \"pitch\", \"strides\") or a traced one (\"com\", \"forces\", \"joints\", \"speed_t\", a coordinate name) on the terminal or to a file")
end

D.run_draw, D.run_animate, D.run_plot = Run.draw, Run.animate, Run.plot

return D
