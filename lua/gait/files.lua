-- gait.files: writing result files safely, shared by scripts and results.
--
--   local files = require "gait.files"
--   files.write_atomic(path, text [, who [, opts]])  -- a temporary file, then a rename
--   files.mkdir_p(dir [, who])
--   files.csv_text(header, rows)             -- rows: tables keyed by header names
--   files.csv_field(v), files.shq(s)
--   files.read(path)                         -- the whole file, or nil, message
--
-- Under mpirun only rank 0 writes, but inside gait.jobs' jobs (see
-- gait.mpi.writes).  A half-written file is never left behind: a write that fails removes its
-- temporary and raises an error naming the file (prefixed by `who`, e.g.
-- "paper.lua").
local core = require "gait.core"
local mpi = require "gait.mpi"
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

-- Through the core's atomic writer (src/atomic_file.c): a temporary with
-- a unique name beside the target, every write checked, fsync, rename; a
-- symlink is written through and the old file's mode kept.  opts: kind =
-- the text an existing file must begin with, force = true to replace one
-- that does not.
function M.write_atomic(path, text, who, opts)
  if type(path) ~= "string" then fail(who, "path: expected a file name, got %s", type(path)) end
  -- Under mpirun only rank 0 writes (gait.mpi.writes; doc/sweeps.md).
  if not mpi.writes() then return path end
  local ok, err = core._write_atomic(path, text, opts)
  if not ok then fail(who, "%s", err) end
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
