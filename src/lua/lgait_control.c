/*
 * lgait_control.c: controllers written in Lua (gait.controller in
 * lua/gait/controller.lua).  A Lua controller is the core's held-action
 * controller (gait_ctrl_actions) with this file as its host: at the start
 * and at each event it calls the controller's Lua function with a view of
 * the state and reads back one action per joint, phases, per-leg numbers,
 * scheduled times and angle crossings; a step function, if any, is called
 * before each step for torques.
 *
 * Every call is protected: an error, a runaway loop (an instruction
 * budget, and Ctrl-C through lgait_interrupted), a NaN or a wrong-shaped
 * return fails the host, and the core ends the run with status "error"
 * and the message with its traceback.  Nothing reaches the core as a Lua
 * error, which would unwind through the integrator.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lua/lgait_control.h"

#define IMPL_MT "gait.controller_impl"
#define HOST_MT "gait.controller_host"
#define HOOK_EVERY 1000

/* ---- the implementation: name, added parameters, per-leg numbers ---------- */

static const char *const dimension_names[] = {"none", "speed", "time", "rate", "gain", "angle", "fraction", NULL};
static const char *const domain_names[] = {"positive", "nonneg", "fraction1", "angle", NULL};
static const char *const range_names[] = {"none", "scale", "shift", "upto", NULL};

static int pick(lua_State *L, int t, const char *key, const char *const *names, const char *dflt, const char *where)
{
    lua_getfield(L, t, key);
    const char *v = lua_isnil(L, -1) ? dflt : lua_tostring(L, -1);
    for (int k = 0; v && names[k]; k++)
        if (strcmp(names[k], v) == 0) { lua_pop(L, 1); return k; }
    char expected[160];
    size_t used = (size_t)snprintf(expected, sizeof expected, "one of");
    for (int k = 0; names[k] && used < sizeof expected; k++)
        used += (size_t)snprintf(expected + used, sizeof expected - used, " \"%s\"", names[k]);
    return lgait_field_error(L, where, key, expected, -1);
}

static void copy_name(lua_State *L, int t, const char *key, char *out, size_t n, const char *where)
{
    lua_getfield(L, t, key);
    size_t len = 0;
    const char *s = lua_type(L, -1) == LUA_TSTRING ? lua_tolstring(L, -1, &len) : NULL;
    if (!s || len == 0 || len >= n) {
        char expected[64];
        SAY(expected, "a name of 1 to %zu characters", n - 1);
        lgait_field_error(L, where, key, expected, -1);
    }
    memcpy(out, s, len + 1);
    lua_pop(L, 1);
}

/* gait.core._controller_impl{ name =, params = { {name =, unit =, dimension =,
 * domain =, default =, range = {kind, a, b}, searched = bool}, ... },
 * state = { names } } -> the implementation (userdata). */
static int l_controller_impl(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    lua_impl *li = lua_newuserdatauv(L, sizeof *li, 0);
    memset(li, 0, sizeof *li);
    luaL_setmetatable(L, IMPL_MT);
    copy_name(L, 1, "name", li->name, sizeof li->name, "gait.controller");
    li->impl = gait_ctrl_actions;
    li->impl.name = li->name;
    int pt = lgait_table_field(L, 1, "gait.controller", "params", "a list of parameter descriptions");
    lua_Integer np = luaL_len(L, pt);
    if (np > GAIT_CTRL_NEXTRA) return lgait_error(L, "gait.controller: params: expected at most %d, got %lld", GAIT_CTRL_NEXTRA, (long long)np);
    for (int k = 0; k < (int)np; k++) {
        lua_geti(L, pt, k + 1);
        int t = lua_gettop(L);
        if (!lua_istable(L, t)) return lgait_field_error(L, "gait.controller", "params[k]", "a table", t);
        gait_param_desc *d = &li->param[k];
        char where[80];
        copy_name(L, t, "name", li->pname[k], sizeof li->pname[k], "gait.controller: params");
        SAY(where, "gait.controller: params.%s", li->pname[k]);
        if (gait_ctrl_param_find_impl(&li->impl, li->pname[k]))
            return lgait_error(L, "%s: the name is taken (a built-in or an earlier parameter)", where);
        lua_getfield(L, t, "unit");
        const char *u = lua_isnil(L, -1) ? "" : lua_tostring(L, -1);
        if (!u || strlen(u) >= sizeof li->punit[k]) return lgait_field_error(L, where, "unit", "a short unit string", -1);
        memcpy(li->punit[k], u, strlen(u) + 1);
        lua_pop(L, 1);
        d->name = li->pname[k];
        d->field = li->pname[k];
        d->offset = gait_ctrl_extra_offset(k);
        d->unit = li->punit[k];
        d->off = d->on = NULL;
        d->dimension = (gait_dimension)pick(L, t, "dimension", dimension_names, "none", where);
        d->domain = (gait_domain)pick(L, t, "domain", domain_names, NULL, where);
        d->gaits = GAIT_FOR_BOTH;
        lua_getfield(L, t, "default");
        d->required = lua_isnil(L, -1);
        d->dflt = d->required ? 0 : lgait_number_field(L, t, where, "default", 1, 0);
        lua_pop(L, 1);
        if (!d->required && !gait_domain_holds(d->domain, d->dflt))
            return lgait_error(L, "%s: default: expected %s, got %g", where, gait_domain_expect(d->domain), d->dflt);
        lua_getfield(L, t, "range");
        if (lua_istable(L, -1)) {
            int r = lua_gettop(L);
            d->range = (gait_range_kind)pick(L, r, "kind", range_names, NULL, where);
            d->range_a = lgait_number_field(L, r, where, "a", 1, 0);
            d->range_b = lgait_number_field(L, r, where, "b", 1, 0);
        } else if (!lua_isnil(L, -1)) {
            return lgait_field_error(L, where, "range", "a table {kind =, a =, b =}", -1);
        }
        lua_pop(L, 1);
        lua_getfield(L, t, "searched");
        d->searched = lua_toboolean(L, -1) ? GAIT_FOR_BOTH : 0;
        lua_pop(L, 2);
    }
    lua_pop(L, 1);
    li->impl.nparam = (int)np;
    li->impl.param = li->param;
    int st = lgait_table_field(L, 1, "gait.controller", "state", "a list of per-leg number names");
    lua_Integer ns = luaL_len(L, st);
    if (ns > GAIT_CTRL_NSTATE) return lgait_error(L, "gait.controller: state: expected at most %d names, got %lld", GAIT_CTRL_NSTATE, (long long)ns);
    for (int k = 0; k < (int)ns; k++) {
        lua_geti(L, st, k + 1);
        size_t len = 0;
        const char *s = lua_type(L, -1) == LUA_TSTRING ? lua_tolstring(L, -1, &len) : NULL;
        if (!s || !len || len >= sizeof li->sname[k]) return lgait_field_error(L, "gait.controller", "state[k]", "a name", -1);
        memcpy(li->sname[k], s, len + 1);
        li->sptr[k] = li->sname[k];
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    li->impl.nstate = (int)ns;
    li->impl.state_names = li->sptr;
    return 1;
}

/* ---- the host: calls into Lua (lgait_control_read.c reads what comes back) */

static char hook_key;

static void budget_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    lua_rawgetp(L, LUA_REGISTRYINDEX, &hook_key);
    lua_host *h = lua_touserdata(L, -1);
    lua_pop(L, 1);
    if (!h) return;
    if (lgait_interrupted) {
        h->interrupted = 1;
        lgait_error(L, "interrupted");
    }
    h->count += HOOK_EVERY;
    if (h->count > h->budget)
        lgait_error(L, "the controller's %s callback ran past its budget of %ld instructions (a loop?)",
                   h->fname, h->budget);
}

static void set_num(lua_State *L, int t, const char *k, double v)
{
    lua_pushnumber(L, v);
    lua_setfield(L, t, k);
}

/* The view updated in place from c and d: the same tables every call,
 * their fields overwritten.  vt: the view's own table; lt, st: the lists
 * of the legs' and their states' own tables (the callbacks see read-only
 * proxies of them). */
static void update_view(lua_State *L, int vt, int lt, int stt, const lua_host *h)
{
    const gait_controller *c = h->c;
    const gait_data *d = h->d;
    const gait_quad_layout *Y = &c->lay;
    static const char *const phase_names[] = {"stance", "swing", "retract"};
    set_num(L, vt, "t", d->t);
    set_num(L, vt, "L0", Y->leg_length);
    const int tq = h->m->body[Y->trunk].qadr + 2;
    set_num(L, vt, "pitch", d->q[tq]);
    set_num(L, vt, "pitch_rate", d->qd[tq]);
    set_num(L, vt, "back", d->q[Y->back_q]);
    set_num(L, vt, "back_rate", d->qd[Y->back_q]);
    set_num(L, vt, "neck", d->q[Y->neck_q]);
    set_num(L, vt, "neck_rate", d->qd[Y->neck_q]);
    for (int l = 0; l < GAIT_NLEG; l++) {
        lua_geti(L, lt, l + 1);
        const int t = lua_gettop(L);
        set_num(L, t, "hip", d->q[Y->hip_q[l]]);
        set_num(L, t, "hip_rate", d->qd[Y->hip_q[l]]);
        set_num(L, t, "length", Y->leg_length + d->q[Y->slide_q[l]]);
        set_num(L, t, "length_rate", d->qd[Y->slide_q[l]]);
        lua_pushboolean(L, d->contact[l].active);
        lua_setfield(L, t, "contact");
        set_num(L, t, "touchdown_time", d->contact[l].touchdown_time);
        set_num(L, t, "liftoff_time", d->contact[l].liftoff_time);
        lua_pushstring(L, phase_names[c->leg[l].phase]);
        lua_setfield(L, t, "phase");
        lua_geti(L, stt, l + 1);
        const int st = lua_gettop(L);
        for (int k = 0; k < h->li->impl.nstate; k++) set_num(L, st, h->li->sname[k], c->state[l][k]);
        lua_pop(L, 2);
    }
}

static const char *const kind_names[] = {"start", "touchdown", "liftoff", "timer", "cross"};

/* The table under the read-only proxy at idx (its __index). */
static void proxied(lua_State *L, int idx)
{
    if (!lua_getmetatable(L, idx)) { lua_pushnil(L); return; }
    lua_getfield(L, -1, "__index");
    lua_remove(L, -2);
}

static void set_param(lua_State *L, int t, const char *key, const gait_param_desc *d, const gait_ctrl_params *p)
{
    const double v = gait_ctrl_param_get(p, d);
    if (d->is_switch) lua_pushstring(L, v >= 0.5 ? d->on : d->off);
    else lua_pushnumber(L, v);
    lua_setfield(L, t, key);
}

/* The view's parameters from the run's own (c->p), at its start: a
 * search's candidate reaches the callbacks as the gait table's values
 * reach those of gait.run (the same numbers, read from it).  pt: the
 * parameters' copy; a group ("pd") is a proxy over its own table. */
static void refresh_params(lua_State *L, int pt, const lua_host *h)
{
    const gait_ctrl_params *p = &h->c->p;
    const int mask = p->gait == GAIT_GALLOP ? GAIT_FOR_GALLOP : GAIT_FOR_TROT;
    for (int k = 0; k < gait_ctrl_nparams(); k++) {
        const gait_param_desc *d = gait_ctrl_param(k);
        if (!(d->gaits & mask)) continue;
        const char *dot = strchr(d->name, '.');
        if (!dot) { set_param(L, pt, d->name, d, p); continue; }
        lua_pushlstring(L, d->name, (size_t)(dot - d->name));
        lua_rawget(L, pt);
        if (lua_istable(L, -1)) {
            proxied(L, -1);
            if (lua_istable(L, -1)) set_param(L, lua_gettop(L), dot + 1, d, p);
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    for (int k = 0; k < h->li->impl.nparam; k++) set_param(L, pt, h->li->impl.param[k].name, &h->li->impl.param[k], p);
}

/* The protected part of a call: the host's registry table {spec, view, ev}
 * is upvalue-free: pushed by the caller as argument 1; h as argument 2. */
static int protected_call(lua_State *L)
{
    lua_host *h = lua_touserdata(L, 2);
    const int R = 1;
    lua_getfield(L, R, "view");
    const int vt = lua_gettop(L);
    lua_getfield(L, R, "legs");
    lua_getfield(L, R, "states");
    update_view(L, vt, vt + 1, vt + 2, h);
    if (h->ev && h->ev->kind == GAIT_EV_START) {
        lua_getfield(L, R, "params");
        refresh_params(L, lua_gettop(L), h);
        lua_pop(L, 1);
    }
    lua_getfield(L, R, "spec");
    lua_getfield(L, -1, h->fname);
    lua_getfield(L, R, "view_ro");
    int nargs = 1;
    if (h->ev && h->ev->kind != GAIT_EV_START) {
        lua_getfield(L, R, "ev");
        int et = lua_gettop(L);
        lua_pushstring(L, kind_names[h->ev->kind]);
        lua_setfield(L, et, "kind");
        if (h->ev->leg >= 0) lua_pushinteger(L, h->ev->leg + 1); else lua_pushnil(L);
        lua_setfield(L, et, "leg");
        if (h->ev->slot >= 0) lua_pushinteger(L, h->ev->slot + 1); else lua_pushnil(L);
        lua_setfield(L, et, "slot");
        if (h->ev->kind == GAIT_EV_TIMER) lua_pushnumber(L, h->ev->at); else lua_pushnil(L);
        lua_setfield(L, et, "at");
        nargs = 2;
    }
    lua_call(L, nargs, 1);
    if (h->ev) lgait_ctl_read_decisions(L, lua_gettop(L), h);
    else lgait_ctl_read_step(L, lua_gettop(L), h);
    return 0;
}

static int traceback(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    luaL_traceback(L, L, msg ? msg : "(an error object that is not a string)", 1);
    return 1;
}

static int call_lua(lua_host *h, gait_controller *c, const gait_model *m, gait_data *d, const gait_ctrl_event *ev,
                    const char *fname)
{
    lua_State *L = h->L;
    h->c = c; h->m = m; h->d = d; h->ev = ev; h->fname = fname;
    if (!lua_checkstack(L, 40)) {
        snprintf(h->why, sizeof h->why, "controller %s: %s: no Lua stack left", h->li->name, fname);
        return 1;
    }
    const int top = lua_gettop(L);
    lua_Hook old = lua_gethook(L);
    int old_mask = lua_gethookmask(L), old_count = lua_gethookcount(L);
    /* A callback may run another controlled run: the outer call's host
     * comes back as the hook's when the inner one returns. */
    lua_rawgetp(L, LUA_REGISTRYINDEX, &hook_key);
    void *outer = lua_touserdata(L, -1);
    lua_pop(L, 1);
    lua_pushlightuserdata(L, h);
    lua_rawsetp(L, LUA_REGISTRYINDEX, &hook_key);
    h->count = 0;
    h->interrupted = 0;
    lua_sethook(L, budget_hook, LUA_MASKCOUNT, HOOK_EVERY);
    lua_pushcfunction(L, traceback);
    lua_pushcfunction(L, protected_call);
    lua_rawgetp(L, LUA_REGISTRYINDEX, h);
    lua_pushlightuserdata(L, h);
    int rc = lua_pcall(L, 2, 0, top + 1);
    lua_sethook(L, old, old_mask, old_count);
    if (outer) lua_pushlightuserdata(L, outer); else lua_pushnil(L);
    lua_rawsetp(L, LUA_REGISTRYINDEX, &hook_key);
    if (rc != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        /* Ctrl-C, through our hook or the prompt's own ("interrupted!"):
         * the flag stays up so that the run ends as interrupted. */
        if (h->interrupted || (msg && strncmp(msg, "interrupted!", 12) == 0)) lgait_interrupted = 1;
        snprintf(h->why, sizeof h->why, "controller %s: %s: %s", h->li->name, fname,
                 msg ? msg : "an error that is not a string");
    }
    lua_settop(L, top);
    return rc != LUA_OK;
}

static int host_decide(void *ctx, gait_controller *c, const gait_model *m, gait_data *d, const gait_ctrl_event *ev)
{
    return call_lua(ctx, c, m, d, ev, ev->kind == GAIT_EV_START ? "init" : "event");
}

static int host_step(void *ctx, gait_controller *c, const gait_model *m, gait_data *d)
{
    return call_lua(ctx, c, m, d, NULL, "step");
}

static const char *host_why(void *ctx)
{
    return ((lua_host *)ctx)->why;
}

static int host_gc(lua_State *L)
{
    lua_host *h = luaL_checkudata(L, 1, HOST_MT);
    lua_pushnil(L);
    lua_rawsetp(L, LUA_REGISTRYINDEX, h);
    return 0;
}

/* ---- the view: read-only proxies of tables the C side refills ---------- */

static int ro_newindex(lua_State *L)
{
    return lgait_error(L, "the controller's view is read-only (field '%s'): return decisions instead",
                       lua_isstring(L, 2) ? lua_tostring(L, 2) : luaL_typename(L, 2));
}

static int ro_len(lua_State *L)
{
    lua_pushinteger(L, (lua_Integer)lua_rawlen(L, lua_upvalueindex(1)));
    return 1;
}

static int ro_next(lua_State *L)
{
    lua_settop(L, 2);
    if (lua_next(L, lua_upvalueindex(1))) return 2;
    lua_pushnil(L);
    return 1;
}

static int ro_pairs(lua_State *L)
{
    lua_pushvalue(L, lua_upvalueindex(1));
    lua_pushcclosure(L, ro_next, 1);
    lua_pushnil(L);
    lua_pushnil(L);
    return 3;
}

/* Replaces the table on top by a read-only proxy of it: reads (and pairs,
 * #) go through to it, writes raise. */
static void readonly(lua_State *L)
{
    const int t = lua_gettop(L);
    lua_newtable(L);
    lua_createtable(L, 0, 5);
    lua_pushvalue(L, t);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, ro_newindex);
    lua_setfield(L, -2, "__newindex");
    lua_pushvalue(L, t);
    lua_pushcclosure(L, ro_len, 1);
    lua_setfield(L, -2, "__len");
    lua_pushvalue(L, t);
    lua_pushcclosure(L, ro_pairs, 1);
    lua_setfield(L, -2, "__pairs");
    lua_pushliteral(L, "read-only");
    lua_setfield(L, -2, "__metatable");
    lua_setmetatable(L, -2);
    lua_replace(L, t);
}

/* A copy of the table at idx, its tables copied too (to depth 8), each
 * behind a read-only proxy: the parameters as the run started with them. */
static void readonly_copy(lua_State *L, int idx, int depth)
{
    idx = lua_absindex(L, idx);
    if (depth > 8) lgait_error(L, "controller: params: nested deeper than 8 tables");
    luaL_checkstack(L, 6, "controller: params");
    lua_newtable(L);
    const int out = lua_gettop(L);
    lua_pushnil(L);
    while (lua_next(L, idx)) {
        lua_pushvalue(L, -2);
        if (lua_istable(L, -2)) {
            readonly_copy(L, -2, depth + 1);
            readonly(L);
        } else {
            lua_pushvalue(L, -2);
        }
        lua_rawset(L, out);
        lua_pop(L, 1);
    }
}

/* The view's tables, made once per run, into the host's registry table at
 * R: view (its own table), view_ro (what the callbacks get), legs and
 * states (the legs' and states' own tables), params (the parameters' copy,
 * before its proxy, for the added ones). */
static void new_view(lua_State *L, int R, const lua_impl *li, int params)
{
    lua_createtable(L, 0, 12);
    const int v = lua_gettop(L);
    lua_createtable(L, GAIT_NLEG, 0);      /* legs' own */
    lua_createtable(L, GAIT_NLEG, 0);      /* states' own */
    lua_createtable(L, GAIT_NLEG, 0);      /* the list of leg proxies */
    for (int l = 0; l < GAIT_NLEG; l++) {
        lua_createtable(L, 0, 10);
        lua_pushvalue(L, -1);
        lua_rawseti(L, v + 1, l + 1);
        lua_createtable(L, 0, li->impl.nstate);
        lua_pushvalue(L, -1);
        lua_rawseti(L, v + 2, l + 1);
        readonly(L);
        lua_setfield(L, -2, "state");
        readonly(L);
        lua_rawseti(L, v + 3, l + 1);
    }
    readonly(L);
    lua_setfield(L, v, "legs");
    lua_setfield(L, R, "states");
    lua_setfield(L, R, "legs");
    readonly_copy(L, params, 0);
    lua_pushvalue(L, -1);
    lua_setfield(L, R, "params");
    readonly(L);
    lua_setfield(L, v, "params");
    lua_pushvalue(L, v);
    lua_setfield(L, R, "view");
    readonly(L);
    lua_setfield(L, R, "view_ro");
}

const gait_action_host *lgait_lua_controller(lua_State *L, int spec, int params, const gait_ctrl_impl **impl)
{
    spec = lua_absindex(L, spec);
    params = lua_absindex(L, params);
    lua_getfield(L, spec, "impl");
    const lua_impl *li = luaL_testudata(L, -1, IMPL_MT);
    if (!li) lgait_error(L, "controller: expected a controller made by gait.controller");
    lua_pop(L, 1);
    lua_host *h = lua_newuserdatauv(L, sizeof *h, 0);
    memset(h, 0, sizeof *h);
    luaL_setmetatable(L, HOST_MT);
    h->L = L;
    h->li = li;
    h->budget = (long)lgait_number_field(L, spec, "controller", "budget", 0, 1e7);
    if (h->budget < HOOK_EVERY) lgait_error(L, "controller: budget: expected at least %d instructions", HOOK_EVERY);
    lua_getfield(L, spec, "step");
    h->has_step = !lua_isnil(L, -1);
    lua_pop(L, 1);
    h->host.ctx = h;
    h->host.decide = host_decide;
    h->host.step = h->has_step ? host_step : NULL;
    h->host.why = host_why;
    /* registry[h] = {spec, view, ev}: reached from the callbacks by h. */
    lua_createtable(L, 0, 3);
    lua_pushvalue(L, spec);
    lua_setfield(L, -2, "spec");
    new_view(L, lua_gettop(L), li, params);
    lua_newtable(L);
    lua_setfield(L, -2, "ev");
    lua_rawsetp(L, LUA_REGISTRYINDEX, h);
    *impl = &li->impl;
    return &h->host;   /* the host userdata stays on the stack */
}

void lgait_read_added_params(lua_State *L, int t, const char *gname, const gait_ctrl_impl *impl,
                             const gait_action_host *host, gait_ctrl_params *p)
{
    t = lua_absindex(L, t);
    char where[96];
    SAY(where, "%s.controller_params", gname);
    lua_getfield(L, t, "controller_params");
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        lua_newtable(L);
    } else if (!lua_istable(L, -1)) {
        lgait_field_error(L, gname, "controller_params", "a table of the controller's added parameters", -1);
    }
    const int cp = lua_gettop(L);
    /* Only the controller's own names: a misspelt one is not a default. */
    lua_pushnil(L);
    while (lua_next(L, cp)) {
        const char *k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : NULL;
        int known = 0;
        for (int i = 0; k && i < impl->nparam; i++) known |= strcmp(impl->param[i].name, k) == 0;
        if (!known) {
            lua_pop(L, 1);
            lgait_error(L, "%s: %s: not a parameter of controller %s", where, k ? k : luaL_typename(L, -1), impl->name);
        }
        lua_pop(L, 1);
    }
    lua_rawgetp(L, LUA_REGISTRYINDEX, host->ctx);
    lua_pushnil(L);   /* (keeps the pops below as they were) */
    lua_getfield(L, -2, "params");
    const int vp = lua_gettop(L);
    for (int k = 0; k < impl->nparam; k++) {
        const gait_param_desc *d = &impl->param[k];
        double v = lgait_number_field(L, cp, where, d->name, d->required, d->dflt);
        if (!gait_domain_holds(d->domain, v))
            lgait_error(L, "%s: %s: expected %s, got %g", where, d->name, gait_domain_expect(d->domain), v);
        gait_ctrl_param_set(p, d, v);
        set_num(L, vp, d->name, v);
    }
    lua_pop(L, 4);
}

const char *lgait_controller_error(const gait_controller *c)
{
    if (!c->host || c->host->why != host_why || !c->hold.failed) return NULL;
    return host_why(c->host->ctx);
}

/* gait.core._controller_params(impl) -> gait.parameters' rows of the
 * parameters the implementation adds, named "controller_params.<name>"
 * (the search's names for them). */
static int l_controller_params(lua_State *L)
{
    const lua_impl *li = luaL_checkudata(L, 1, IMPL_MT);
    lua_createtable(L, li->impl.nparam, 0);
    for (int k = 0; k < li->impl.nparam; k++) {
        char name[80];
        SAY(name, "controller_params.%s", li->param[k].name);
        lgait_push_param_row(L, &li->param[k], name);
        lua_rawseti(L, -2, k + 1);
    }
    return 1;
}

/* gait.core._raise_interrupt(): raises the interrupt flag as SIGINT does,
 * for tests of Ctrl-C inside a controller's callback. */
static int l_raise_interrupt(lua_State *L)
{
    (void)L;
    lgait_interrupted = 1;
    return 0;
}

void lgait_open_control(lua_State *L)
{
    lua_pushcfunction(L, l_raise_interrupt);
    lua_setfield(L, -2, "_raise_interrupt");
    luaL_newmetatable(L, IMPL_MT);
    lua_pop(L, 1);
    luaL_newmetatable(L, HOST_MT);
    lua_pushcfunction(L, host_gc);
    lua_setfield(L, -2, "__gc");
    lua_pop(L, 1);
    lua_pushcfunction(L, l_controller_impl);
    lua_setfield(L, -2, "_controller_impl");
    lua_pushcfunction(L, l_controller_params);
    lua_setfield(L, -2, "_controller_params");
}
