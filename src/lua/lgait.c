/*
 * lgait.c: the helpers every binding file shares (reading arguments and
 * fields with messages that name them, pushing columns and states, the
 * interrupt flag), and the few functions of no area of their own.  The
 * module is opened in lgait_open.c.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"

/* The only mutable global of the binding, as in lua.c: a signal handler can
 * reach nothing else. */
volatile sig_atomic_t lgait_interrupted = 0;

void lgait_consume_interrupt(lua_State *L)
{
    if (!lgait_jobs_note_interrupt(L)) return; /* a gait.jobs worker leaves it to the sweep */
    lgait_interrupted = 0;
    lua_sethook(L, NULL, 0, 0);
}

void *lgait_new_owned(lua_State *L, size_t size, const char *name, lua_CFunction gc)
{
    void *p = lua_newuserdatauv(L, size, 0);
    memset(p, 0, size);
    if (luaL_newmetatable(L, name)) {
        lua_pushcfunction(L, gc);
        lua_setfield(L, -2, "__gc");
    }
    lua_setmetatable(L, -2);
    return p;
}

int lgait_error(lua_State *L, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    lua_pushstring(L, buf);
    return lua_error(L);
}

int lgait_field_error(lua_State *L, const char *where, const char *key,
                      const char *expected, int idx)
{
    idx = lua_absindex(L, idx);
    const char *got;
    switch (lua_type(L, idx)) {
    case LUA_TNUMBER: got = lua_pushfstring(L, "%s", lua_tostring(L, idx)); break;
    case LUA_TSTRING: got = lua_pushfstring(L, "string '%s'", lua_tostring(L, idx)); break;
    case LUA_TNIL: got = "nothing"; break;
    default: got = luaL_typename(L, idx); break;
    }
    return luaL_error(L, "%s: %s: expected %s, got %s", where, key, expected, got);
}

int lgait_table_field(lua_State *L, int t, const char *where, const char *key, const char *expected)
{
    lua_getfield(L, t, key);
    if (!lua_istable(L, -1)) lgait_field_error(L, where, key, expected, -1);
    return lua_gettop(L);
}

void lgait_numbers_field(lua_State *L, int t, const char *where, const char *key, double *v, int n)
{
    int a = lgait_table_field(L, t, where, key, "an array of numbers");
    int len = (int)luaL_len(L, a);
    if (len != n) lgait_error(L, "%s: %s: expected %d numbers, got %d", where, key, n, len);
    for (int i = 0; i < n; i++) {
        lua_geti(L, a, i + 1);
        int isnum;
        double x = lua_tonumberx(L, -1, &isnum);
        if (!isnum || !isfinite(x))
            lgait_error(L, "%s: %s[%d]: expected a finite number, got %s", where, key, i + 1,
                        isnum ? lua_tostring(L, -1) : luaL_typename(L, -1));
        v[i] = x;
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

double lgait_number_field(lua_State *L, int t, const char *where, const char *key,
                          int required, double dflt)
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        if (required) lgait_field_error(L, where, key, "a number", -1);
        lua_pop(L, 1);
        return dflt;
    }
    int isnum;
    double v = lua_tonumberx(L, -1, &isnum);
    if (lua_type(L, -1) != LUA_TNUMBER || !isnum) lgait_field_error(L, where, key, "a number", -1);
    if (!isfinite(v)) lgait_field_error(L, where, key, "a finite number", -1);
    lua_pop(L, 1);
    return v;
}

void lgait_vec2_field(lua_State *L, int t, const char *where, const char *key,
                      int required, double dflt[2])
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        if (required) lgait_field_error(L, where, key, "a vector {x, y}", -1);
        lua_pop(L, 1);
        return;
    }
    if (!lua_istable(L, -1) || luaL_len(L, -1) != 2) lgait_field_error(L, where, key, "a vector {x, y}", -1);
    for (int k = 0; k < 2; k++) {
        lua_geti(L, -1, k + 1);
        int isnum;
        double v = lua_tonumberx(L, -1, &isnum);
        if (lua_type(L, -1) != LUA_TNUMBER || !isfinite(v)) {
            char key2[64];
            snprintf(key2, sizeof key2, "%s[%d]", key, k + 1);
            lgait_field_error(L, where, key2, "a finite number", -1);
        }
        dflt[k] = v;
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

void lgait_push_column(lua_State *L, const double *buf, size_t nrow, size_t ncol, size_t col)
{
    lua_createtable(L, (int)nrow, 0);
    for (size_t i = 0; i < nrow; i++) {
        lua_pushnumber(L, buf[i * ncol + col]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

void lgait_set_state_columns(lua_State *L, const gait_model *m, const double *buf, size_t nrow,
                             size_t ncol, size_t qcol, size_t fcol)
{
    const size_t nq = (size_t)m->nq, nf = (size_t)m->nfoot;
    const char *groups[2] = {"q", "qd"};
    for (size_t g = 0; g < 2; g++) {
        lua_createtable(L, (int)nq, 0);
        for (size_t i = 0; i < nq; i++) {
            lgait_push_column(L, buf, nrow, ncol, qcol + g * nq + i);
            lua_rawseti(L, -2, (lua_Integer)i + 1);
        }
        lua_setfield(L, -2, groups[g]);
    }
    const char *forces[2] = {"force_x", "force_y"};
    for (size_t g = 0; g < 2; g++) {
        lua_createtable(L, (int)nf, 0);
        for (size_t f = 0; f < nf; f++) {
            lgait_push_column(L, buf, nrow, ncol, fcol + 2 * f + g);
            lua_rawseti(L, -2, (lua_Integer)f + 1);
        }
        lua_setfield(L, -2, forces[g]);
    }
    lua_createtable(L, (int)nq, 0);
    for (size_t i = 0; i < nq; i++) {
        lua_pushstring(L, m->qname[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, "names");
    lua_pushinteger(L, (lua_Integer)nrow);
    lua_setfield(L, -2, "n");
}

/* gait.wall_clock() -> seconds on the monotonic clock: for timing a script's
 * stages in wall time, where os.clock's CPU time counts every thread. */
static int l_wall_clock(lua_State *L)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    lua_pushnumber(L, (lua_Number)ts.tv_sec + 1e-9 * (lua_Number)ts.tv_nsec);
    return 1;
}

/* gait.code_class() -> "x86-64-v3", "x86-64" or "single": which compiled
 * version of the hot functions runs here (runs agree bit for bit only
 * within one). */
static int l_code_class(lua_State *L)
{
    lua_pushstring(L, gait_code_class());
    return 1;
}

/* The functions of no other area: gait.wall_clock, gait.code_class. */
void lgait_open_misc(lua_State *L)
{
    lua_pushcfunction(L, l_wall_clock);
    lua_setfield(L, -2, "wall_clock");
    lua_pushcfunction(L, l_code_class);
    lua_setfield(L, -2, "code_class");
}
