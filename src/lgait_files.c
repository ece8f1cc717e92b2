/*
 * lgait_files.c: the core's atomic writer for the Lua layer.
 *
 *   gait._write_atomic(path, text [, {kind =, force =}])  -> path | nil, msg
 *   gait._reserve_temp(path)                              -> tmp  | nil, msg
 *   gait._install_temp(tmp, path [, {format =}])          -> path | nil, msg
 *   gait._fail_writes_after(n | nil)                      -- the test hook
 *
 * The hook lets a test that cannot fill a real disk see every writer fail
 * the way a full disk makes it fail: after n more successful writes, each
 * write stops with ENOSPC half-way (a gnuplot picture is cut to half).  Its
 * count lives in this Lua state's registry, never in the core.
 */
#include <string.h>

#include <lua.h>
#include <lauxlib.h>

#include "lgait.h"

#define HOOK_KEY "gait.fail_writes_after"

long lgait_take_write_failure(lua_State *L, size_t len)
{
    lua_getfield(L, LUA_REGISTRYINDEX, HOOK_KEY);
    int isnum;
    lua_Integer n = lua_tointegerx(L, -1, &isnum);
    lua_pop(L, 1);
    if (!isnum) return -1;
    if (n > 0) {
        lua_pushinteger(L, n - 1);
        lua_setfield(L, LUA_REGISTRYINDEX, HOOK_KEY);
        return -1;
    }
    return (long)(len / 2);
}

static void read_opts(lua_State *L, int idx, gait_write_opts *o)
{
    gait_write_defaults(o);
    if (lua_isnoneornil(L, idx)) return;
    luaL_checktype(L, idx, LUA_TTABLE);
    lua_getfield(L, idx, "force");
    o->force = lua_toboolean(L, -1);
    lua_getfield(L, idx, "kind");
    o->kind = lua_isstring(L, -1) ? lua_tostring(L, -1) : NULL;   /* kept on the stack */
    lua_getfield(L, idx, "format");
    o->format = lua_isstring(L, -1) ? lua_tostring(L, -1) : NULL;
}

static int fail(lua_State *L, const char *msg)
{
    lua_pushnil(L);
    lua_pushstring(L, msg);
    return 2;
}

static int l_write_atomic(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    size_t len;
    const char *text = luaL_checklstring(L, 2, &len);
    gait_write_opts o;
    read_opts(L, 3, &o);
    o.fail_after = lgait_take_write_failure(L, len);
    char err[1024];
    if (gait_write_atomic(path, text, len, &o, err, sizeof err) != GAIT_OK) return fail(L, err);
    lua_pushvalue(L, 1);
    return 1;
}

static int l_reserve_temp(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    char tmp[8192], err[1024];
    if (gait_reserve_temp(path, tmp, sizeof tmp, err, sizeof err) != GAIT_OK) return fail(L, err);
    lua_pushstring(L, tmp);
    return 1;
}

static int l_install_temp(lua_State *L)
{
    const char *tmp = luaL_checkstring(L, 1);
    const char *path = luaL_checkstring(L, 2);
    gait_write_opts o;
    read_opts(L, 3, &o);
    /* Half of an unknown size: cut to zero bytes, as a full disk does. */
    o.fail_after = lgait_take_write_failure(L, 0);
    char err[1024];
    if (gait_install_temp(tmp, path, &o, err, sizeof err) != GAIT_OK) return fail(L, err);
    lua_pushvalue(L, 2);
    return 1;
}

static int l_fail_writes_after(lua_State *L)
{
    if (lua_isnoneornil(L, 1)) lua_pushnil(L);
    else lua_pushinteger(L, luaL_checkinteger(L, 1));
    lua_setfield(L, LUA_REGISTRYINDEX, HOOK_KEY);
    return 0;
}

void lgait_open_files(lua_State *L)
{
    static const luaL_Reg fns[] = {
        {"_write_atomic", l_write_atomic},
        {"_reserve_temp", l_reserve_temp},
        {"_install_temp", l_install_temp},
        {"_fail_writes_after", l_fail_writes_after},
        {NULL, NULL},
    };
    luaL_setfuncs(L, fns, 0);
}
