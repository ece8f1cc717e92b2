/*
 * fuzz_sandbox.c: libFuzzer harness over the separate-state loader,
 * gait._load_data (src/lua/lgait_sandbox.c), alone: no schema, no model.
 *
 * Each input is the text of a file, run in its own limited Lua state with
 * small limits (1e5 instructions, 4 MB, 2 s of wall clock as the net).
 * Checked beyond the sanitizers' own checks:
 *   - the call returns true, a value and the exact text of the file, or
 *     false and a message that names the file;
 *   - the value is plain data: only numbers, strings, booleans and tables
 *     without metatables, at most 64 levels deep;
 *   - the main state is untouched: its string functions, the string
 *     metatable and its globals are the same objects after every load.
 * A broken invariant aborts, so libFuzzer keeps the input; a hang is a
 * libFuzzer timeout (make fuzz: -timeout=10).
 *
 * Build and run: make fuzz (FUZZ_TIME seconds per harness).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_lua.h"

static fuzz_lua Z;

static const char driver[] =
    "local gait, path = ...\n"
    "local limits = { instructions = 1e5, memory = 4 * 2^20, seconds = 2 }\n"
    "local function esc(s) return (s:gsub('%p', '%%%0')) end\n"
    "local function snapshot()\n"
    "  local s = { mt = getmetatable(''), index = getmetatable('').__index }\n"
    "  for k, v in pairs(string) do s['string.' .. k] = v end\n"
    "  for k, v in pairs(_G) do s['_G.' .. tostring(k)] = v end\n"
    "  return s\n"
    "end\n"
    "local function plain(v, depth, where)\n"
    "  local t = type(v)\n"
    "  if t == 'number' or t == 'string' or t == 'boolean' then return end\n"
    "  if t ~= 'table' then error('fuzz_sandbox: a ' .. t .. ' at ' .. where, 0) end\n"
    "  if getmetatable(v) ~= nil then error('fuzz_sandbox: a metatable at ' .. where, 0) end\n"
    "  if depth > 64 then error('fuzz_sandbox: deeper than 64 at ' .. where, 0) end\n"
    "  for k, x in next, v do plain(k, depth + 1, where .. '/key'); plain(x, depth + 1, where .. '/' .. tostring(k)) end\n"
    "end\n"
    "local before = snapshot()\n"
    "return function(text)\n"
    "  local ok, v, got = gait._load_data(path, limits)\n"
    "  local after = snapshot()\n"
    "  for k, x in pairs(before) do\n"
    "    if after[k] ~= x then error('fuzz_sandbox: the main state changed at ' .. k, 0) end\n"
    "  end\n"
    "  for k in pairs(after) do\n"
    "    if before[k] == nil then error('fuzz_sandbox: the main state gained ' .. k, 0) end\n"
    "  end\n"
    "  if ok == false then\n"
    "    if type(v) ~= 'string' then error('fuzz_sandbox: a failure without a message', 0) end\n"
    "    if not (v:find('^' .. esc(path) .. '[:]') or v:find('^gait%.animal: cannot')) then\n"
    "      error('fuzz_sandbox: message does not name the file: ' .. v, 0)\n"
    "    end\n"
    "    return\n"
    "  end\n"
    "  if ok ~= true then error('fuzz_sandbox: first result ' .. tostring(ok), 0) end\n"
    "  if got ~= text then error('fuzz_sandbox: the text returned is not the file', 0) end\n"
    "  if v ~= nil then plain(v, 0, 'value') end\n"
    "end\n";

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    fuzz_lua_open(&Z, "fuzz_sandbox", driver, sizeof driver - 1);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_lua_run(&Z, data, size, 1);
    return 0;
}
