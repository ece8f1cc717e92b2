/*
 * lgait_open.c: the Lua module gait.core, opened area by area (each
 * lgait_<area>.c adds its functions), and luaopen_gait, which loads the
 * Lua layer on top of it for require "gait" through gait.so.
 */
#include <gsl/gsl_errno.h>
#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"

/* require "gait.core": the C functions of every area, in a fresh table.
 * The public namespace is built from it by lua/gait/init.lua. */
int luaopen_gait_core(lua_State *L)
{
    /* GSL's default handler aborts the process; the core checks return
     * codes instead.  Process-wide, hence here and not in the core. */
    gsl_set_error_handler_off();

    lua_newtable(L);
    lua_pushliteral(L, GAIT_VERSION);
    lua_setfield(L, -2, "version");
    lgait_open_model(L);
    lgait_open_sim(L);
    lgait_open_run(L);
    lgait_open_runs(L);
    lgait_open_measure(L);
    lgait_open_search(L);
    lgait_open_stats(L);
    lgait_open_bench(L);
    lgait_open_cycle(L);
    lgait_open_control(L);
    lgait_open_params(L);
    lgait_open_files(L);
    lgait_open_sandbox(L);
    lgait_open_jobs(L);
    lgait_open_mpi(L);
    lgait_open_misc(L);
    return 1;
}

/* require "gait" found as gait.so (a LUA_PATH without ?/init.lua, or the
 * executable): gait.core, then the Lua layer that builds the namespace.
 * The module's name used to be the C module's own; this keeps such setups
 * working. */
int luaopen_gait(lua_State *L)
{
    luaL_requiref(L, "gait.core", luaopen_gait_core, 0);
    lua_pop(L, 1);
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.init");
    if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        return luaL_error(L, "gait: cannot load its Lua layer (lua/gait/init.lua): %s\n"
                          "(set LUA_PATH to include the gait source tree's lua/?.lua)",
                          msg ? msg : "?");
    }
    return 1;
}
