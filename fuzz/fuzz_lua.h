/*
 * fuzz_lua.h: what the harnesses over gait's file loaders share: one Lua
 * state with the gait module and this tree's Lua layer, a driver chunk run
 * once with (gait, path) that returns the function called per input, and
 * the input written to that path before each call.  A harness is one .c
 * file (libFuzzer wants one entry point per binary), so this header holds
 * the static functions they share.
 */
#ifndef FUZZ_LUA_H
#define FUZZ_LUA_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#ifndef GAIT_SRCDIR
#define GAIT_SRCDIR "."
#endif

int luaopen_gait(lua_State *L);

typedef struct {
    lua_State *L;
    char path[64];     /* the input's file, one per process */
    int driver_ref;    /* the per-input function in the registry */
} fuzz_lua;

/* Opens the state and runs the driver chunk; aborts on any failure, since
 * a harness that cannot start has nothing to report. */
static void fuzz_lua_open(fuzz_lua *z, const char *name, const char *driver, size_t len)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(z->path, sizeof z->path, "%.40s/%s_%ld.lua", tmp && *tmp ? tmp : "/tmp", name, (long)getpid());
    lua_State *L = z->L = luaL_newstate();
    if (!L) abort();
    luaL_openlibs(L);
    lua_getglobal(L, "package");
    lua_pushliteral(L, GAIT_SRCDIR "/lua/?.lua;" GAIT_SRCDIR "/lua/?/init.lua");
    lua_setfield(L, -2, "path");
    lua_pop(L, 1);
    luaL_requiref(L, "gait", luaopen_gait, 1);
    char chunk[64];
    snprintf(chunk, sizeof chunk, "=%s", name);
    if (luaL_loadbuffer(L, driver, len, chunk) != LUA_OK) {
        fprintf(stderr, "%s: driver: %s\n", name, lua_tostring(L, -1));
        abort();
    }
    lua_pushvalue(L, -2);
    lua_pushstring(L, z->path);
    if (lua_pcall(L, 2, 1, 0) != LUA_OK) {
        fprintf(stderr, "%s: driver: %s\n", name, lua_tostring(L, -1));
        abort();
    }
    z->driver_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    lua_settop(L, 0);
}

/* Writes the input to the path, calls the driver's function with the
 * input's text when with_text is set, and aborts (so libFuzzer keeps the
 * input) when it raises. */
static void fuzz_lua_run(fuzz_lua *z, const uint8_t *data, size_t size, int with_text)
{
    FILE *f = fopen(z->path, "wb");
    if (!f) abort();
    if (size && fwrite(data, 1, size, f) != size) abort();
    if (fclose(f)) abort();
    lua_State *L = z->L;
    lua_rawgeti(L, LUA_REGISTRYINDEX, z->driver_ref);
    if (with_text) lua_pushlstring(L, (const char *)data, size);
    if (lua_pcall(L, with_text ? 1 : 0, 0, 0) != LUA_OK) {
        fprintf(stderr, "%s\n", lua_tostring(L, -1));
        abort();
    }
    lua_settop(L, 0);
    remove(z->path);
}

#endif /* FUZZ_LUA_H */
