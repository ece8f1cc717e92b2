/*
 * lgait_workers.c: hosts for the evaluators of a search over a controller
 * written in Lua.  A Lua state cannot be shared between threads, so each
 * evaluator (one per search thread) gets a state of its own, made here when
 * the core's gait_evaluator_new asks the factory (on the calling thread,
 * before the search starts): the calling state's package paths, gait, the
 * controller loaded from its file, and a copy of the gait table for the
 * view.  The core holds only the host (gait_host_factory); the state is
 * closed when the evaluator gives its host back.
 */
#include <stdio.h>
#include <string.h>

#include <lauxlib.h>

#include "lua/lgait_control.h"

#define FACTORY_MT "gait.host_factory"

typedef struct {
    gait_host_factory f;
    lua_State *L;                 /* the calling state, which holds what follows */
    int params;                   /* the gait table, in L */
    const char *path;             /* the controller's file (a string kept by L's stack) */
    const gait_ctrl_impl *impl;   /* the calling state's implementation */
    const lua_host *made;         /* the host the last worker_open made */
} host_factory;

/* A copy of the plain data (tables, numbers, strings, booleans) at idx in
 * L onto W's stack: a gait table. */
static void copy_plain(lua_State *L, int idx, lua_State *W, int depth)
{
    idx = lua_absindex(L, idx);
    if (depth > 8) luaL_error(W, "controller: params: nested deeper than 8 tables");
    luaL_checkstack(W, 4, "controller: params");
    if (!lua_checkstack(L, 3)) luaL_error(W, "controller: params: no Lua stack left");
    switch (lua_type(L, idx)) {
    case LUA_TNUMBER:
        if (lua_isinteger(L, idx)) lua_pushinteger(W, lua_tointeger(L, idx));
        else lua_pushnumber(W, lua_tonumber(L, idx));
        return;
    case LUA_TSTRING: {
        size_t n;
        const char *s = lua_tolstring(L, idx, &n);
        lua_pushlstring(W, s, n);
        return;
    }
    case LUA_TBOOLEAN: lua_pushboolean(W, lua_toboolean(L, idx)); return;
    case LUA_TTABLE: break;
    default: lua_pushnil(W); return;
    }
    lua_newtable(W);
    lua_pushnil(L);
    while (lua_next(L, idx)) {
        copy_plain(L, -2, W, depth + 1);
        copy_plain(L, -1, W, depth + 1);
        if (lua_isnil(W, -2) || lua_isnil(W, -1)) lua_pop(W, 2);
        else lua_rawset(W, -3);
        lua_pop(L, 1);
    }
}

static int same_impl(const gait_ctrl_impl *a, const gait_ctrl_impl *b)
{
    if (strcmp(a->name, b->name) || a->nparam != b->nparam || a->nstate != b->nstate) return 0;
    for (int k = 0; k < a->nparam; k++)
        if (strcmp(a->param[k].name, b->param[k].name) || a->param[k].offset != b->param[k].offset) return 0;
    for (int k = 0; k < a->nstate; k++)
        if (strcmp(a->state_names[k], b->state_names[k])) return 0;
    return 1;
}

/* In the worker's state W, protected: gait, the controller from its file,
 * the gait table's copy and the host, left on W's stack for its life. */
static int worker_open(lua_State *W)
{
    host_factory *hf = lua_touserdata(W, 1);
    lua_State *L = hf->L;
    /* The calling state's package paths, read while it waits. */
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "path");
    lua_getfield(L, -2, "cpath");
    size_t np = 0, nc = 0;
    const char *path = lua_tolstring(L, -2, &np), *cpath = lua_tolstring(L, -1, &nc);
    lgait_worker_gait(W, path, np, cpath, nc);
    lua_pop(L, 3);
    lua_getfield(W, -1, "find_controller");
    lua_pushstring(W, hf->path);
    lua_call(W, 1, 1);
    const int spec = lua_gettop(W);
    copy_plain(L, hf->params, W, 0);
    const gait_ctrl_impl *impl;
    const gait_action_host *host = lgait_lua_controller(W, spec, spec + 1, &impl);
    if (!same_impl(impl, hf->impl))
        return luaL_error(W, "controller %s: the file gave a controller of other parameters or per-leg numbers "
                             "in a search thread's own state than in this one", hf->path);
    hf->made = host->ctx;
    return lua_gettop(W) - 1;
}

static const gait_action_host *factory_make(void *ctx, char *err, size_t errlen)
{
    host_factory *hf = ctx;
    lua_State *W = luaL_newstate();
    if (!W) {
        snprintf(err, errlen, "a search thread cannot create its Lua state: out of memory");
        return NULL;
    }
    lua_pushcfunction(W, worker_open);
    lua_pushlightuserdata(W, hf);
    hf->made = NULL;
    if (lua_pcall(W, 1, LUA_MULTRET, 0) != LUA_OK) {
        const char *msg = lua_tostring(W, -1);
        snprintf(err, errlen, "a search thread's Lua state: %s", msg ? msg : "an error that is not a string");
        lua_close(W);
        return NULL;
    }
    return &hf->made->host;
}

/* The host's own state goes with it (nothing else is in it). */
static void factory_drop(const gait_action_host *host)
{
    lua_close(((const lua_host *)host->ctx)->L);
}

const gait_host_factory *lgait_host_factory(lua_State *L, const char *path, int params, const gait_ctrl_impl *impl)
{
    host_factory *hf = lua_newuserdatauv(L, sizeof *hf, 0);
    memset(hf, 0, sizeof *hf);
    luaL_newmetatable(L, FACTORY_MT);
    lua_setmetatable(L, -2);
    hf->L = L;
    hf->params = lua_absindex(L, params);
    hf->path = path;
    hf->impl = impl;
    hf->f.ctx = hf;
    hf->f.make = factory_make;
    hf->f.drop = factory_drop;
    return &hf->f;
}
