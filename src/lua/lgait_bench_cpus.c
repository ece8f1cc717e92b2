/*
 * lgait_bench_cpus.c: gait._bench.cpus and gait._bench.pin, the CPUs the
 * benchmark may run on and its thread pinned to one.
 *
 *   gait._bench.cpus() -> { k, ... }: the CPUs this process may run on
 *       (empty where the system does not say).
 *   gait._bench.pin(k | nil) -> true if the calling thread now runs on CPU
 *       k only (nil: on all of cpus() again).  The two virtual CPUs of the
 *       machine the README measures on differ by up to a third in speed,
 *       and which is the slower changes by the hour, so a timing names its
 *       CPU.
 */
#if defined(__linux__)
#define _GNU_SOURCE  /* sched_getaffinity, sched_setaffinity: the bench's per-CPU timings */
#include <sched.h>
#endif

#include "lua/lgait.h"

#if defined(__linux__)
/* The mask the process started with, for pin(nil). */
static int start_mask(cpu_set_t *set)
{
    CPU_ZERO(set);
    return sched_getaffinity(0, sizeof *set, set) == 0;
}
#endif

int lgait_bench_cpus(lua_State *L)
{
    lua_newtable(L);
#if defined(__linux__)
    cpu_set_t set;
    if (start_mask(&set)) {
        int n = 0;
        for (int k = 0; k < CPU_SETSIZE; k++)
            if (CPU_ISSET(k, &set)) { lua_pushinteger(L, k); lua_rawseti(L, -2, ++n); }
    }
#endif
    return 1;
}

int lgait_bench_pin(lua_State *L)
{
#if defined(__linux__)
    /* The process's own mask is kept in the Lua registry the first time, so
     * pin(nil) can give it back after pins have narrowed it. */
    cpu_set_t set;
    lua_getfield(L, LUA_REGISTRYINDEX, "gait.bench.mask");
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        if (!start_mask(&set)) { lua_pushboolean(L, 0); return 1; }
        cpu_set_t *keep = lua_newuserdatauv(L, sizeof set, 0);
        *keep = set;
        lua_setfield(L, LUA_REGISTRYINDEX, "gait.bench.mask");
    } else {
        set = *(cpu_set_t *)lua_touserdata(L, -1);
        lua_pop(L, 1);
    }
    if (!lua_isnoneornil(L, 1)) {
        lua_Integer k = luaL_checkinteger(L, 1);
        if (k < 0 || k >= CPU_SETSIZE || !CPU_ISSET((int)k, &set)) { lua_pushboolean(L, 0); return 1; }
        CPU_ZERO(&set);
        CPU_SET((int)k, &set);
    }
    lua_pushboolean(L, sched_setaffinity(0, sizeof set, &set) == 0);
#else
    lua_pushboolean(L, 0);
#endif
    return 1;
}
