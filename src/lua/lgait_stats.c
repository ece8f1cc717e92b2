/*
 * lgait_stats.c: Lua binding of the statistics core (stats.c).
 *
 * The binding is deliberately raw: it converts Lua arrays to C arrays and
 * results to plain tables, and returns nil plus a message on bad data rather
 * than raising, so that the Lua layer (lua/gait/fit.lua) can raise the error
 * at its caller's line with the public function's name.  The functions live
 * in one private table, gait._stats:
 *
 *   fit_power(masses, values, level) -> table | nil, msg
 *   trend(values)                    -> table | nil, msg
 *   periodic(trends, alpha, rel_tol) -> boolean
 */
#include <math.h>
#include <string.h>

#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"

#define ERRLEN 256

/* Reads the array t[1..n] into a new GC-managed buffer.  On a non-number
 * entry pushes nil and a message and returns NULL; the caller returns 2.
 * The core checks the values' domain; only the type is checked here. */
static double *read_array(lua_State *L, int t, lua_Integer n, const char *name,
                          const char *expected)
{
    double *a = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *a, 0);
    int buf = lua_gettop(L);
    for (lua_Integer i = 1; i <= n; i++) {
        int isnum;
        lua_geti(L, t, i);
        a[i - 1] = (double)lua_tonumberx(L, -1, &isnum);
        if (!isnum || lua_type(L, -1) != LUA_TNUMBER) {
            /* Numeric strings convert in Lua; here they are a mistake. */
            lua_pushnil(L);
            lua_pushfstring(L, "%s[%I]: expected %s, got %s", name, (LUAI_UACINT)i,
                            expected, luaL_typename(L, -2));
            return NULL;
        }
        lua_pop(L, 1);
    }
    lua_settop(L, buf);
    return a;
}

static void set_number(lua_State *L, const char *key, double v)
{
    lua_pushnumber(L, (lua_Number)v);
    lua_setfield(L, -2, key);
}

/* Pushes {v[0], ..., v[n-1]}. */
static void push_array(lua_State *L, const double *v, int n)
{
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, (lua_Number)v[i]);
        lua_rawseti(L, -2, i + 1);
    }
}

/* Length of the array argument, bounded so that it fits the core's int. */
static lua_Integer array_len(lua_State *L, int arg)
{
    luaL_checktype(L, arg, LUA_TTABLE);
    lua_Integer n = luaL_len(L, arg);
    luaL_argcheck(L, n <= 0x3fffffff, arg, "array too long");
    return n;
}

static int l_fit_power(lua_State *L)
{
    lua_Integer n = array_len(L, 1);
    lua_Integer nv = array_len(L, 2);
    double level = (double)luaL_optnumber(L, 3, 0.95);
    char err[ERRLEN];

    if (n != nv) {
        lua_pushnil(L);
        lua_pushfstring(L, "#masses = %I, #values = %I: expected arrays of the same length",
                        (LUAI_UACINT)n, (LUAI_UACINT)nv);
        return 2;
    }
    const char *want = "a positive finite number";
    double *mass = read_array(L, 1, n, "masses", want);
    if (!mass)
        return 2;
    double *y = read_array(L, 2, n, "values", want);
    if (!y)
        return 2;
    double *res = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *res, 0);

    gait_powerfit f;
    if (gait_fit_power(mass, y, (int)n, level, &f, res, err, sizeof err) != GAIT_OK) {
        lua_pushnil(L);
        lua_pushstring(L, err);
        return 2;
    }

    lua_createtable(L, 0, 14);
    set_number(L, "a", f.a);
    set_number(L, "b", f.b);
    set_number(L, "log_a", f.log_a);
    set_number(L, "se_b", f.se_b);
    set_number(L, "se_log_a", f.se_log_a);
    set_number(L, "cov_log_a_b", f.cov_log_a_b);
    set_number(L, "r2", f.r2);
    set_number(L, "sumsq", f.sumsq);
    set_number(L, "level", f.level);
    set_number(L, "t_crit", f.t_crit);
    push_array(L, f.ci_b, 2);
    lua_setfield(L, -2, "ci_b");
    lua_pushinteger(L, f.n);
    lua_setfield(L, -2, "n");
    push_array(L, res, f.n);
    lua_setfield(L, -2, "residuals");
    return 1;
}

static int l_trend(lua_State *L)
{
    lua_Integer n = array_len(L, 1);
    char err[ERRLEN];
    double *y = read_array(L, 1, n, "values", "a finite number");
    if (!y)
        return 2;

    gait_trend t;
    if (gait_trend_test(y, (int)n, &t, err, sizeof err) != GAIT_OK) {
        lua_pushnil(L);
        lua_pushstring(L, err);
        return 2;
    }
    lua_createtable(L, 0, 9);
    set_number(L, "slope", t.slope);
    set_number(L, "intercept", t.intercept);
    set_number(L, "se", t.se);
    set_number(L, "t", t.t);
    set_number(L, "p", t.p);
    set_number(L, "mean", t.mean);
    set_number(L, "change", t.change);
    set_number(L, "rel_change", t.rel_change);
    lua_pushinteger(L, t.n);
    lua_setfield(L, -2, "n");
    return 1;
}

/* Applies the core's periodicity rule to a list of trend tables (fields p
 * and rel_change), so that Lua and C callers share one definition. */
static int l_periodic(lua_State *L)
{
    lua_Integer n = array_len(L, 1);
    double alpha = (double)luaL_checknumber(L, 2);
    double rel_tol = (double)luaL_checknumber(L, 3);
    gait_trend *tr = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *tr, 0);

    memset(tr, 0, (size_t)(n > 0 ? n : 1) * sizeof *tr);
    for (lua_Integer i = 1; i <= n; i++) {
        lua_geti(L, 1, i);
        luaL_argcheck(L, lua_istable(L, -1), 1, "expected a list of trend tables");
        lua_getfield(L, -1, "p");
        lua_getfield(L, -2, "rel_change");
        /* A missing field reads as NaN, which the rule counts as a change. */
        tr[i - 1].p = lua_isnumber(L, -2) ? (double)lua_tonumber(L, -2) : NAN;
        tr[i - 1].rel_change = lua_isnumber(L, -1) ? (double)lua_tonumber(L, -1) : NAN;
        lua_pop(L, 3);
    }
    lua_pushboolean(L, gait_periodic(tr, (int)n, alpha, rel_tol));
    return 1;
}

static const luaL_Reg stats_funcs[] = {
    {"fit_power", l_fit_power},
    {"trend", l_trend},
    {"periodic", l_periodic},
    {NULL, NULL}
};

void lgait_open_stats(lua_State *L)
{
    luaL_newlib(L, stats_funcs);
    lua_setfield(L, -2, "_stats");
}
