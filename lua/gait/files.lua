-- gait.files: writing result files safely, shared by scripts and results.
--
--   local files = require "gait.files"
--   files.write_atomic(path, text [, who [, opts]])  -- a temporary file, then a rename
--   files.mkdir_p(dir [, who])
--   files.csv_text(header, rows)             -- rows: tables keyed by header names
--   files.csv_field(v), files.shq(s)
--   rows, header = files.csv_rows(text)      -- csv_text's inverse: fields as strings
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

-- The records of a CSV text: lists of fields, quoted ones with "" inside
-- and line breaks kept, as csv_field writes them.
local function csv_records(text)
  local records, record, buf = {}, {}, {}
  local i, n = 1, #text
  local function field() record[#record + 1] = table.concat(buf); buf = {} end
  while i <= n do
    local ch = text:sub(i, i)
    if ch == '"' and #buf == 0 then
      local j = i + 1
      while j <= n do
        local cj = text:sub(j, j)
        if cj ~= '"' then buf[#buf + 1] = cj; j = j + 1
        elseif text:sub(j + 1, j + 1) == '"' then buf[#buf + 1] = '"'; j = j + 2
        else j = j + 1; break end
      end
      i = j
    elseif ch == "," then field(); i = i + 1
    elseif ch == "\n" or ch == "\r" then
      field()
      records[#records + 1] = record
      record = {}
      i = i + ((ch == "\r" and text:sub(i + 1, i + 1) == "\n") and 2 or 1)
    else buf[#buf + 1] = ch; i = i + 1 end
  end
  if #buf > 0 or #record > 0 then field(); records[#records + 1] = record end
  return records
end

-- The rows of a CSV text with a header line, as tables keyed by the
-- header's names (every field as text), and the header.
function M.csv_rows(text)
  local records = csv_records(text)
  local header, rows = records[1] or {}, {}
  for r = 2, #records do
    local row = {}
    for k, h in ipairs(header) do row[h] = records[r][k] end
    rows[#rows + 1] = row
  end
  return rows, header
end

return M
