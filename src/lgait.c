/*
 * lgait.c: the `gait` Lua module.  luaopen_gait builds the table of C
 * functions, then loads the Lua layer (lua/gait/init.lua) on top of it.
 */
#include <lua.h>
#include <lauxlib.h>

#include "lgait.h"

/* The only mutable global of the binding, as in lua.c: a signal handler can
 * reach nothing else. */
volatile sig_atomic_t lgait_interrupted = 0;

int luaopen_gait(lua_State *L)
{
    lua_newtable(L);
    lua_pushliteral(L, GAIT_VERSION);
    lua_setfield(L, -2, "version");
    lgait_open_model(L);
    lgait_open_stats(L);

    /* Publish the table before the Lua layer requires "gait" itself. */
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "loaded");
    lua_pushvalue(L, -3);
    lua_setfield(L, -2, "gait");
    lua_pop(L, 2);

    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.init");
    if (lua_pcall(L, 1, 0, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        return luaL_error(L, "gait: cannot load its Lua layer (lua/gait/init.lua): %s\n"
                          "(set LUA_PATH to include the gait source tree's lua/?.lua)",
                          msg ? msg : "?");
    }
    return 1;
}
