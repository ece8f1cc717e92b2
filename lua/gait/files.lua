-- gait.files: writing result files safely, shared by scripts and results.
--
--   local files = require "gait.files"
--   files.write_atomic(path, text [, who])   -- a temporary file, then a rename
--   files.mkdir_p(dir [, who])
--   files.csv_text(header, rows)             -- rows: tables keyed by header names
--   files.csv_field(v), files.shq(s)
--   files.read(path)                         -- the whole file, or nil, message
--
-- Under mpirun only rank 0 writes, but inside gait.jobs' jobs (see
-- gait.mpi.writes).  A half-written file is never left behind: a write that fails removes its
-- temporary and raises an error naming the file (prefixed by `who`, e.g.
-- "paper.lua").
local format = string.format

local M = {}

-- A shell word: single-quoted, with embedded quotes escaped.
function M.shq(s) return "'" .. tostring(s):gsub("'", "'\\''") .. "'" end

function M.read(path)
  local f, err = io.open(path, "rb")
  if not f then return nil, err end
  local s = f:read("a")
  f:close()
  return s
end

local function fail(who, fmt, ...)
  error((who and (who .. ": ") or "") .. format(fmt, ...), 0)
end

function M.write_atomic(path, text, who)
  -- Under mpirun only rank 0 writes (gait.mpi.writes; doc/sweeps.md).
  local has_mpi, mpi = pcall(require, "gait.mpi")
  if has_mpi and not mpi.writes() then return path end
  local tmp = format("%s.tmp%d", path, math.random(1, 1 << 30))
  local f, err = io.open(tmp, "wb")
  if not f then fail(who, "%s: cannot write: %s", path, tostring(err)) end
  local ok, werr = f:write(text)
  local cok, cerr = f:close()
  if not ok or not cok then
    os.remove(tmp)
    fail(who, "%s: cannot write: %s", path, tostring(werr or cerr))
  end
  local rok, rerr = os.rename(tmp, path)
  if not rok then
    os.remove(tmp)
    fail(who, "%s: cannot replace it with %s: %s", path, tmp, tostring(rerr))
  end
  return path
end

function M.mkdir_p(dir, who)
  if not os.execute("mkdir -p " .. M.shq(dir)) then fail(who, "%s: cannot create the directory", dir) end
end

-- A CSV field: numbers with all their digits, quoted text when it holds a
-- comma, a quote or a line break.
function M.csv_field(v)
  if v == nil then return "" end
  if type(v) == "number" then
    if v ~= v then return "nan" end
    if math.type(v) == "integer" then return tostring(v) end
    return format("%.17g", v)
  end
  if type(v) == "boolean" then return v and "true" or "false" end
  local s = tostring(v)
  if s:find('[,"\r\n]') then s = '"' .. s:gsub('"', '""') .. '"' end
  return s
end

function M.csv_text(header, rows)
  local lines = { table.concat(header, ",") }
  for _, row in ipairs(rows) do
    local cells = {}
    for i, h in ipairs(header) do cells[i] = M.csv_field(row[h]) end
    lines[#lines + 1] = table.concat(cells, ",")
  end
  return table.concat(lines, "\n") .. "\n"
end

return M
