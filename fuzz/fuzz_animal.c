/*
 * fuzz_animal.c: libFuzzer harness over animal-description loading.
 *
 * One Lua state, made once, with the gait module (luaopen_gait from
 * src/lua/lgait.c and the Lua layer of this source tree).  Each input is the
 * text of an animal file: it is written to a temporary file and loaded with
 * gait.animal(path), the loader every user goes through (sandbox,
 * instruction limit, schema check).  An animal that loads is then built
 * (a:model) and run very briefly for each gait it has.  Checked beyond the
 * sanitizers' own checks:
 *   - gait.animal either returns an animal or raises a string message that
 *     names the file ("<path>:..." or "<path>: ...");
 *   - the string metatable is restored after every load;
 *   - building and running a checked animal raises nothing but string
 *     messages, and a run ends with one of the four statuses.
 * A Lua error that escapes these checks aborts, so libFuzzer keeps the input.
 *
 * Build and run: make fuzz (FUZZ_TIME seconds per harness).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_lua.h"

static fuzz_lua Z;

/* Lua-level coverage: liblua5.4 is not instrumented, so the lines of the
 * Lua layer (the schema checker, the sandbox, the quadruped builder) that a
 * run executes are fed to libFuzzer as extra counters, from a line hook.
 * The sandboxed file itself runs under the loader's own count hook. */
#define NCOUNTER (1 << 16)
__attribute__((used, section("__libfuzzer_extra_counters")))
static uint8_t lua_lines[NCOUNTER];

static void line_hook(lua_State *l, lua_Debug *ar)
{
    if (!lua_getinfo(l, "S", ar)) return;
    uintptr_t h = (uintptr_t)ar->source;   /* interned: one pointer per chunk */
    h ^= (uintptr_t)ar->currentline * 2654435761u;
    h ^= h >> 17;
    lua_lines[h & (NCOUNTER - 1)]++;
}

/* The checks, in Lua: driver(path) returns nothing or raises a message
 * starting with "fuzz_animal:" that explains the broken invariant. */
static const char driver[] =
    "local gait, path = ...\n"
    "local A = require 'gait.animal'\n"
    "A.instruction_limit = 1e5  -- fuzz inputs are small: fail loops fast\n"
    "local dump = string.dump\n"
    "local statuses = { ok = true, fell = true, diverged = true, interrupted = true }\n"
    "local function esc(s) return (s:gsub('%p', '%%%0')) end\n"
    "return function()\n"
    "  local ok, a = pcall(gait.animal, path)\n"
    "  if string.dump ~= dump or (''):upper() ~= '' or (''):rep(2) ~= '' then\n"
    "    error('fuzz_animal: the string library was changed by a load', 0)\n"
    "  end\n"
    "  if getmetatable('').__index ~= string then\n"
    "    error('fuzz_animal: the string metatable was not restored', 0)\n"
    "  end\n"
    "  if not ok then\n"
    "    if type(a) ~= 'string' then\n"
    "      error('fuzz_animal: gait.animal raised a ' .. type(a) .. ', not a message', 0)\n"
    "    end\n"
    "    if not a:find('^' .. esc(path) .. '[:]') then\n"
    "      error('fuzz_animal: message does not name the file: ' .. a, 0)\n"
    "    end\n"
    "    return\n"
    "  end\n"
    "  for _, g in ipairs{ 'trot', 'gallop' } do\n"
    "    if rawget(a, g) then\n"
    "      local okm, m = pcall(a.model, a, g)\n"
    "      if not okm and type(m) ~= 'string' then\n"
    "        error('fuzz_animal: a:model raised a ' .. type(m), 0)\n"
    "      end\n"
    "      if okm then\n"
    "        local okr, r = pcall(gait.run, a, g, { strides = 3, settle = 0, max_time = 0.02, dt = 1e-3 })\n"
    "        if not okr and type(r) ~= 'string' then\n"
    "          error('fuzz_animal: gait.run raised a ' .. type(r), 0)\n"
    "        end\n"
    "        if okr and not statuses[r.status] then\n"
    "          error('fuzz_animal: run status ' .. tostring(r.status), 0)\n"
    "        end\n"
    "      end\n"
    "    end\n"
    "  end\n"
    "end\n";

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    fuzz_lua_open(&Z, "fuzz_animal", driver, sizeof driver - 1);
    if (!getenv("FUZZ_ANIMAL_NO_LINES")) lua_sethook(Z.L, line_hook, LUA_MASKLINE, 0);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_lua_run(&Z, data, size, 0);
    return 0;
}
