/*
 * lgait_sandbox.c: gait._load_data(path, limits), the animal-file loader.
 *
 * An animal file is data anyone may send, so it runs in a Lua state of its
 * own, made for the one file and closed after it: the main state's globals,
 * string metatable and registry are out of its reach whatever it does.  The
 * child state has a memory cap (its allocator), an instruction budget and a
 * wall-clock deadline (a count hook, which also stops on Ctrl-C), and only
 * the parts of base, string, table and math that a data file needs, each
 * call charged for its work (lgait_sandbox_lib.c).  Only plain data
 * (numbers, strings, booleans and tables of them) is copied back.
 * doc/robustness.md explains the bounds.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"
#include "lua/lgait_sandbox.h"

/* The hook runs every HOOK_STEP instructions: often enough that the longest
 * gap (HOOK_STEP instructions, each at most a copy or compare of a string
 * under the memory cap) stays far below the deadline, rarely enough to cost
 * little. */
#define HOOK_STEP 16

/* The returned value: how deep and how many entries in all. */
#define COPY_MAX_DEPTH 64
#define COPY_MAX_ENTRIES 1000000

/* What the loader owns, freed by __gc if anything raises on the way. */
typedef struct {
    lua_State *child;
    char *text;
    size_t len;
    child_limits lim;
} load_box;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *capped_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    child_limits *c = ud;
    size_t old = ptr ? osize : 0;
    if (nsize == 0) {
        free(ptr);
        c->used -= old;
        return NULL;
    }
    if (nsize > old && nsize - old > c->limit - c->used) {
        c->memory_hit = 1;
        return NULL;
    }
    void *p = realloc(ptr, nsize);
    if (p) c->used = c->used - old + nsize;
    return p;
}

static void count_hook(lua_State *C, lua_Debug *ar)
{
    child_limits *c = limits_of(C);
    c->work += HOOK_STEP;
    const char *why = NULL;
    if (lgait_interrupted) why = "interrupted";
    else if (c->work > c->max_work) why = "budget";
    else if (now() > c->deadline) why = "time";
    if (!why) return;
    char where[96] = "";
    if (lua_getinfo(C, "Sl", ar) && ar->currentline > 0)
        snprintf(where, sizeof where, "%s:%d: ", ar->short_src, ar->currentline);
    if (why[0] == 'b') lgait_sandbox_budget_error(C, where);
    if (why[0] == 'i') lua_pushfstring(C, "%sloading interrupted (Ctrl-C)", where);
    else lua_pushfstring(C, "%stime limit exceeded: an animal file must be plain data, "
                         "not a long computation", where);
    lua_error(C);
}

/* Runs protected in the child (its memory errors are the child's): opens
 * the library and leaves the compiled file, the box at 1. */
static int prepare_child(lua_State *C)
{
    load_box *b = lua_touserdata(C, 1);
    lgait_sandbox_library(C);

    lua_pushfstring(C, "@%s", b->lim.path);
    if (luaL_loadbufferx(C, b->text, b->len, lua_tostring(C, -1), "t") != LUA_OK) lua_error(C);
    return 1;
}

/* ---- copying the result back ------------------------------------------ */

typedef struct {
    lua_State *L, *C;
    long entries;
    char err[400];
} copier;

static int copy_fail(copier *k, const char *path, const char *what)
{
    size_t n = strlen(path);
    snprintf(k->err, sizeof k->err, "the returned value%s%s%s is %s: an animal file must return "
             "plain data (numbers, strings, booleans and tables of them)",
             *path ? " at " : "", n > 80 ? "..." : "", n > 80 ? path + n - 77 : path, what);
    return 0;
}

static void key_path(char *out, size_t n, const char *path, lua_State *C, int key)
{
    if (lua_type(C, key) == LUA_TSTRING)
        snprintf(out, n, "%s%s%.60s", path, *path ? "." : "", lua_tostring(C, key));
    else if (lua_isinteger(C, key))
        snprintf(out, n, "%s[%lld]", path, (long long)lua_tointeger(C, key));
    else if (lua_type(C, key) == LUA_TNUMBER)
        snprintf(out, n, "%s[%.17g]", path, lua_tonumber(C, key));
    else
        snprintf(out, n, "%s[%s]", path, lua_type(C, key) == LUA_TBOOLEAN
                 ? (lua_toboolean(C, key) ? "true" : "false") : luaL_typename(C, key));
}

/* Pushes onto L a copy of the child's value at idx; 0 and k->err if it is
 * not plain data.  Keys are copied as values (strings, numbers, booleans). */
static int copy_value(copier *k, int idx, int depth, const char *path)
{
    lua_State *L = k->L, *C = k->C;
    if (++k->entries > COPY_MAX_ENTRIES)
        return copy_fail(k, path, "past the size limit (" "1e6 entries in all; shared tables count "
                         "each time they appear)");
    switch (lua_type(C, idx)) {
    case LUA_TNIL:
        if (depth > 0) return copy_fail(k, path, "nil");
        lua_pushnil(L);   /* the schema check says what a file must return */
        return 1;
    case LUA_TNUMBER:
        if (lua_isinteger(C, idx)) lua_pushinteger(L, lua_tointeger(C, idx));
        else lua_pushnumber(L, lua_tonumber(C, idx));
        return 1;
    case LUA_TBOOLEAN:
        lua_pushboolean(L, lua_toboolean(C, idx));
        return 1;
    case LUA_TSTRING: {
        size_t n;
        const char *s = lua_tolstring(C, idx, &n);
        lua_pushlstring(L, s, n);
        return 1;
    }
    case LUA_TTABLE:
        break;
    default: {
        char what[40];
        snprintf(what, sizeof what, "a %s", luaL_typename(C, idx));
        return copy_fail(k, path, what);
    }
    }
    if (depth >= COPY_MAX_DEPTH)
        return copy_fail(k, path, "nested too deep (64 levels; a table that contains itself?)");
    if (lua_getmetatable(C, idx)) {
        lua_pop(C, 1);
        return copy_fail(k, path, "a table with a metatable");
    }
    if (!lua_checkstack(C, 4) || !lua_checkstack(L, 4))
        return copy_fail(k, path, "too large to copy");
    idx = lua_absindex(C, idx);
    lua_newtable(L);
    lua_pushnil(C);
    while (lua_next(C, idx)) {
        char sub[256];
        key_path(sub, sizeof sub, path, C, -2);
        if (!copy_value(k, -2, depth + 1, sub) || !copy_value(k, -1, depth + 1, sub)) {
            lua_pop(C, 2);
            return 0;
        }
        lua_rawset(L, -3);
        lua_pop(C, 1);
    }
    return 1;
}

/* ---- the loader ----------------------------------------------------------- */

static int box_gc(lua_State *L)
{
    load_box *b = lua_touserdata(L, 1);
    if (b->child) lua_close(b->child);
    b->child = NULL;
    free(b->text);
    b->text = NULL;
    return 0;
}

static const char *file_kind(mode_t mode)
{
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

/* Reads at most max + 1 bytes of the regular file at path into b->text;
 * NULL, or a message (pushed onto L) on failure. */
static const char *read_text(lua_State *L, load_box *b, const char *path, size_t max)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return lua_pushfstring(L, "gait.animal: cannot open %s: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return lua_pushfstring(L, "gait.animal: cannot read %s: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return lua_pushfstring(L, "%s: expected an animal file (a regular text file), got %s",
                               path, file_kind(st.st_mode));
    }
    /* st_size is not trusted (0 for /proc files): read up to max + 1 */
    size_t cap = max + 1;
    b->text = malloc(cap);
    if (!b->text) {
        close(fd);
        return lua_pushfstring(L, "%s: out of memory reading the file", path);
    }
    size_t len = 0;
    while (len < cap) {
        ssize_t got = read(fd, b->text + len, cap - len);
        if (got < 0 && errno == EINTR && !lgait_interrupted) continue;
        if (got < 0) {
            int e = errno;
            close(fd);
            return lua_pushfstring(L, "gait.animal: cannot read %s: %s", path, strerror(e));
        }
        if (got == 0) break;
        len += (size_t)got;
    }
    close(fd);
    if (len > max)
        return lua_pushfstring(L, "%s: an animal file is small data, this one is above %d bytes",
                               path, (int)max);
    b->len = len;
    return NULL;
}

static double limit_field(lua_State *L, int t, const char *key, double dflt, double lo, double hi)
{
    double v = lgait_number_field(L, t, "gait._load_data", key, 0, dflt);
    if (!(v >= lo && v <= hi))
        lgait_error(L, "gait._load_data: %s: expected a number in [%g, %g], got %g", key, lo, hi, v);
    return v;
}

/* gait._load_data(path [, {instructions=, memory=, bytes=, seconds=}])
 *   -> true, value, text | false, message
 * Runs the file at path in a fresh limited state; value is a plain-data copy
 * of what it returned, text the file's text. */
static int l_load_data(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    if (lua_isnoneornil(L, 2)) lua_newtable(L);
    else luaL_checktype(L, 2, LUA_TTABLE);
    lua_settop(L, 2);
    double instructions = limit_field(L, 2, "instructions", 1e7, 1e3, 1e12);
    double memory = limit_field(L, 2, "memory", 16 * 1048576.0, 1 << 20, 1 << 30);
    double bytes = limit_field(L, 2, "bytes", 1e6, 1, 1 << 26);
    double seconds = limit_field(L, 2, "seconds", 1, 1e-3, 3600);

    load_box *b = lgait_new_owned(L, sizeof *b, "gait.load_box", box_gc);
    const int box = lua_gettop(L);

    if (read_text(L, b, path, (size_t)bytes)) {
        lua_pushboolean(L, 0);
        lua_insert(L, -2);
        return 2;
    }
    b->lim = (child_limits){0, (size_t)memory, 0, 0, instructions, 0, path};
    b->child = lua_newstate(capped_alloc, &b->lim);
    if (!b->child) return luaL_error(L, "%s: cannot make a Lua state for the file (out of memory)", path);
    lua_State *C = b->child;

    lua_pushcfunction(C, prepare_child);
    lua_pushlightuserdata(C, b);
    int st = lua_pcall(C, 1, 1, 0);
    if (st == LUA_OK) {
        b->lim.deadline = now() + seconds;
        lua_sethook(C, count_hook, LUA_MASKCOUNT, HOOK_STEP);
        st = lua_pcall(C, 0, 1, 0);
        lua_sethook(C, NULL, 0, 0);
    }
    int nret = 2;
    if (st != LUA_OK) {
        lua_pushboolean(L, 0);
        if (st == LUA_ERRMEM || b->lim.memory_hit)
            lua_pushfstring(L, "%s: memory limit (%d MB) exceeded: an animal file must be plain data, "
                            "not a large computation", path, (int)(memory / 1048576));
        else if (lua_type(C, -1) == LUA_TSTRING)
            lua_pushstring(L, lua_tostring(C, -1));
        else if (lua_type(C, -1) == LUA_TNUMBER) {
            /* converted in L: a conversion in the child could fail unprotected */
            if (lua_isinteger(C, -1)) lua_pushinteger(L, lua_tointeger(C, -1));
            else lua_pushnumber(L, lua_tonumber(C, -1));
            lua_pushstring(L, lua_tostring(L, -1));
            lua_remove(L, -2);
        } else
            lua_pushfstring(L, "%s: the file raised an error with no message (a %s value)", path,
                            luaL_typename(C, -1));
        /* every message names the file (error("...", 0) and a binary
         * chunk's refusal carry no position) */
        size_t pl = strlen(path);
        const char *msg = lua_tostring(L, -1);
        if (strncmp(msg, path, pl) != 0 || msg[pl] != ':') {
            lua_pushfstring(L, "%s: %s", path, msg);
            lua_remove(L, -2);
        }
    } else {
        copier k = {L, C, 0, ""};
        int top = lua_gettop(L);
        lua_pushboolean(L, 1);
        if (copy_value(&k, -1, 0, "")) {
            lua_pushlstring(L, b->text, b->len);
            nret = 3;
        } else {
            lua_settop(L, top);
            lua_pushboolean(L, 0);
            lua_pushfstring(L, "%s: %s", path, k.err);
        }
    }
    /* the child goes now, not at the next collection */
    lua_pushcfunction(L, box_gc);
    lua_pushvalue(L, box);
    lua_call(L, 1, 0);
    return nret;
}

/* gait._path_exists(path) -> whether something is at path, found without
 * opening it (opening a FIFO blocks); a path that is there but cannot be
 * read counts, so the loader can name the real cause. */
static int l_path_exists(lua_State *L)
{
    struct stat st;
    lua_pushboolean(L, stat(luaL_checkstring(L, 1), &st) == 0 || errno != ENOENT);
    return 1;
}

void lgait_open_sandbox(lua_State *L)
{
    lua_pushcfunction(L, l_path_exists);
    lua_setfield(L, -2, "_path_exists");
    lua_pushcfunction(L, l_load_data);
    lua_setfield(L, -2, "_load_data");
}
