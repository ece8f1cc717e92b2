/*
 * lgait_sandbox_lib.c: the library an animal file's Lua state sees (see
 * lgait_sandbox.c): only the parts of base, string, table and math that a
 * data file needs, without pcall, setmetatable or string.dump.  Every C
 * function left to it whose work is not O(1) charges that work to the
 * instruction budget before doing it, so no single call runs long where the
 * count hook cannot fire; pattern calls above a worst-case step bound are
 * refused.  doc/robustness.md explains the bounds.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "lua/lgait_sandbox.h"

/* One pattern call may take at most this many matcher steps (about 0.1 s). */
#define PATTERN_MAX_STEPS 1e7

/* "1e7" for 1e7, as the limit is written in lua/gait/animal.lua. */
static void number_text(char *buf, size_t n, double x)
{
    if (x >= 1e3) {
        int e = (int)floor(log10(x));
        double mant = x / pow(10, e);
        if (fabs(mant - round(mant)) < 1e-9) {
            snprintf(buf, n, "%.0fe%d", round(mant), e);
            return;
        }
    }
    snprintf(buf, n, "%.15g", x);
}

int lgait_sandbox_budget_error(lua_State *C, const char *where)
{
    char lim[32];
    number_text(lim, sizeof lim, limits_of(C)->max_work);
    lua_pushfstring(C, "%sinstruction limit (%s) exceeded: an animal file must be plain data, "
                    "not a long computation (an endless loop?)", where, lim);
    return lua_error(C);
}

/* Charges units of work to the budget before a C function does it. */
static void charge(lua_State *C, double units)
{
    child_limits *c = limits_of(C);
    c->work += units;
    if (c->work > c->max_work) {
        luaL_where(C, 1);
        lgait_sandbox_budget_error(C, lua_tostring(C, -1));
    }
}

/* Whether msg starts with a position "source:line: ". */
static int has_position(const char *msg)
{
    const char *colon = strchr(msg, ':');
    if (!colon || colon - msg > 200 || colon[1] < '0' || colon[1] > '9') return 0;
    const char *p = colon + 1;
    while (*p >= '0' && *p <= '9') p++;
    return p[0] == ':' && p[1] == ' ';
}

/* Calls the original function (upvalue 1) with this call's arguments.  Its
 * own errors would name no line and no function (it is called from C), so
 * they get the caller's position and the name (upvalue 2). */
static int call_original(lua_State *C)
{
    int n = lua_gettop(C);
    lua_pushvalue(C, lua_upvalueindex(1));
    lua_insert(C, 1);
    if (lua_pcall(C, n, LUA_MULTRET, 0) == LUA_OK) return lua_gettop(C);
    if (lua_type(C, -1) == LUA_TSTRING && !has_position(lua_tostring(C, -1))) {
        int msg = lua_gettop(C);
        luaL_where(C, 1);
        const char *name = lua_pushfstring(C, "to '%s'", lua_tostring(C, lua_upvalueindex(2)));
        luaL_gsub(C, lua_tostring(C, msg), "to '?'", name);
        lua_remove(C, -2);
        lua_concat(C, 2);
    }
    return lua_error(C);
}

/* Bytes of the string arguments: the work of a linear string function. */
static double string_bytes(lua_State *C)
{
    double b = 0;
    for (int i = 1; i <= lua_gettop(C); i++)
        if (lua_type(C, i) == LUA_TSTRING) b += (double)lua_rawlen(C, i);
    return b;
}

static int linear(lua_State *C)
{
    charge(C, 1 + lua_gettop(C) + string_bytes(C) / 16);
    int n = call_original(C);
    charge(C, n);
    return n;
}

static int w_rep(lua_State *C)
{
    size_t l, lsep = 0;
    luaL_checklstring(C, 1, &l);
    lua_Integer n = luaL_checkinteger(C, 2);
    luaL_optlstring(C, 3, "", &lsep);
    /* n itself is charged: rep("", n) loops n times making nothing */
    if (n > 0) charge(C, (double)n * (double)(1 + l + lsep) / 16);
    return call_original(C);
}

/* An upper bound on the matcher's steps for subject length n and pattern
 * p, from the shape of Lua's backtracking matcher: each single-character
 * class with *, + or - tries up to n + 1 lengths for the rest of the
 * pattern, each ? two, %b and back-references scan up to n once, anything
 * else is one step; every start position of the subject is tried. */
static double pattern_steps(const char *p, size_t m, size_t n)
{
    double q = 0, r = 0, k = 0;
    size_t i = 0;
    while (i < m) {
        char ch = p[i];
        if (ch == '%') {
            if (i + 1 < m && (p[i + 1] == 'b' || (p[i + 1] >= '1' && p[i + 1] <= '9'))) k++;
            i += 2;
        } else if (ch == '[') {
            /* as Lua's classEnd: the first member may be ']' */
            size_t j = i + 1;
            if (j < m && p[j] == '^') j++;
            do {
                if (j >= m) return q ? HUGE_VAL : (double)(n + 1) * (double)(m + 1);
                if (p[j++] == '%' && j < m) j++;
            } while (j >= m || p[j] != ']');
            i = j + 1;
        } else {
            if (ch == '*' || ch == '+' || ch == '-') q++;
            else if (ch == '?') r++;
            i++;
        }
    }
    double nn = (double)n + 1;
    return nn * ((double)m + 1 + k * (double)n) * pow(nn, q) * pow(2, r);
}

/* find/match/gmatch/gsub: subject at 1, pattern at 2, plain find at 4. */
static int w_pattern(lua_State *C)
{
    size_t n, m;
    luaL_checklstring(C, 1, &n);
    const char *p = luaL_checklstring(C, 2, &m);
    const char *name = lua_tostring(C, lua_upvalueindex(2));
    double steps = lua_toboolean(C, 4) && strcmp(name, "find") == 0
        ? ((double)n + 1) * ((double)m + 1) : pattern_steps(p, m, n);
    if (!(steps <= PATTERN_MAX_STEPS)) {
        char msg[300];
        snprintf(msg, sizeof msg, "string.%s: this pattern on a %zu-byte string could take up to "
                 "%.3g steps (at most %g in an animal file): use fewer repetitions (*, +, -, ?) "
                 "or a shorter string", name, n, steps, PATTERN_MAX_STEPS);
        luaL_where(C, 1);
        lua_pushstring(C, msg);
        lua_concat(C, 2);
        return lua_error(C);
    }
    charge(C, steps + string_bytes(C) / 16);
    return call_original(C);
}

static lua_Integer opt_int(lua_State *C, int i, lua_Integer dflt)
{
    return lua_isnoneornil(C, i) ? dflt : luaL_checkinteger(C, i);
}

/* Elements from i to j, or 0 for an empty range (no overflow). */
static double span(lua_Integer i, lua_Integer j)
{
    return j >= i ? (double)j - (double)i + 1 : 0;
}

static int w_move(lua_State *C)
{
    lua_Integer f = luaL_checkinteger(C, 2), e = luaL_checkinteger(C, 3);
    charge(C, span(f, e));
    return call_original(C);
}

static int w_concat(lua_State *C)
{
    luaL_checktype(C, 1, LUA_TTABLE);
    lua_Integer i = opt_int(C, 3, 1), j = opt_int(C, 4, (lua_Integer)lua_rawlen(C, 1));
    charge(C, span(i, j) + string_bytes(C) * span(i, j) / 16);
    int n = call_original(C);
    charge(C, (double)lua_rawlen(C, -1) / 16);
    return n;
}

static int w_unpack(lua_State *C)
{
    luaL_checktype(C, 1, LUA_TTABLE);
    lua_Integer i = opt_int(C, 2, 1), j = opt_int(C, 3, (lua_Integer)lua_rawlen(C, 1));
    charge(C, span(i, j));
    return call_original(C);
}

/* insert and remove shift the elements after the position. */
static int w_shift(lua_State *C)
{
    luaL_checktype(C, 1, LUA_TTABLE);
    charge(C, 1 + (double)lua_rawlen(C, 1));
    return call_original(C);
}

/* sort compares n log n times; a comparison of strings is as long as the
 * longer string. */
static int w_sort(lua_State *C)
{
    luaL_checktype(C, 1, LUA_TTABLE);
    lua_Integer n = (lua_Integer)lua_rawlen(C, 1);
    charge(C, (double)n);
    double longest = 0;
    for (lua_Integer i = 1; i <= n; i++) {
        if (lua_rawgeti(C, 1, i) == LUA_TSTRING && (double)lua_rawlen(C, -1) > longest)
            longest = (double)lua_rawlen(C, -1);
        lua_pop(C, 1);
    }
    charge(C, (double)n * log2((double)n + 2) * (1 + longest / 16));
    return call_original(C);
}

static void wrap(lua_State *C, const char *name, lua_CFunction f)
{
    lua_getfield(C, -1, name);
    lua_pushstring(C, name);
    lua_pushcclosure(C, f, 2);
    lua_setfield(C, -2, name);
}

static void drop(lua_State *C, const char *const *names)
{
    for (int i = 0; names[i]; i++) {
        lua_pushnil(C);
        lua_setfield(C, -2, names[i]);
    }
}

void lgait_sandbox_library(lua_State *C)
{
    luaL_requiref(C, LUA_GNAME, luaopen_base, 1);
    /* pcall/xpcall would let a file catch the limit errors and go on;
     * setmetatable would allow __gc, which runs with hooks off. */
    static const char *const base_out[] = {"collectgarbage", "dofile", "getmetatable", "load",
                                           "loadfile", "pcall", "print", "setmetatable", "warn",
                                           "xpcall", "rawequal", "rawget", "rawlen", "rawset",
                                           NULL};
    drop(C, base_out);
    wrap(C, "select", linear);
    wrap(C, "tonumber", linear);
    wrap(C, "tostring", linear);
    lua_pop(C, 1);

    luaL_requiref(C, LUA_STRLIBNAME, luaopen_string, 1);
    static const char *const string_out[] = {"dump", "pack", "packsize", "unpack", NULL};
    drop(C, string_out);
    static const char *const string_linear[] = {"byte", "char", "format", "lower", "reverse",
                                                "sub", "upper", NULL};
    for (int i = 0; string_linear[i]; i++) wrap(C, string_linear[i], linear);
    wrap(C, "rep", w_rep);
    static const char *const patterns[] = {"find", "match", "gmatch", "gsub", NULL};
    for (int i = 0; patterns[i]; i++) wrap(C, patterns[i], w_pattern);
    lua_pop(C, 1);

    luaL_requiref(C, LUA_TABLIBNAME, luaopen_table, 1);
    wrap(C, "move", w_move);
    wrap(C, "concat", w_concat);
    wrap(C, "unpack", w_unpack);
    wrap(C, "insert", w_shift);
    wrap(C, "remove", w_shift);
    wrap(C, "sort", w_sort);
    wrap(C, "pack", linear);
    lua_pop(C, 1);

    luaL_requiref(C, LUA_MATHLIBNAME, luaopen_math, 1);
    static const char *const math_out[] = {"random", "randomseed", NULL};  /* determinism */
    drop(C, math_out);
    lua_pop(C, 1);
}
