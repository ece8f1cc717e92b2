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
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "lua/lgait.h"

#define IMPL_MT "gait.controller_impl"
#define HOST_MT "gait.controller_host"
#define HOOK_EVERY 1000
/* Paths in messages, cut short if they must be: a cut path still names
 * where, and the compiler need not warn of it at every call. */
static void say_(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, n, fmt, ap);
    va_end(ap);
}
#define SAY(buf, ...) say_(buf, sizeof buf, __VA_ARGS__)

/* ---- the implementation: name, added parameters, per-leg numbers ---------- */

typedef struct {
    gait_ctrl_impl impl;
    gait_param_desc param[GAIT_CTRL_NEXTRA];
    char pname[GAIT_CTRL_NEXTRA][48], punit[GAIT_CTRL_NEXTRA][16];
    char sname[GAIT_CTRL_NSTATE][48];
    const char *sptr[GAIT_CTRL_NSTATE];
    char name[64];
} lua_impl;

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

/* ---- the host: calls into Lua, reads what comes back ---------------------- */

typedef struct {
    lua_State *L;
    const lua_impl *li;
    gait_action_host host;
    long budget, count;       /* instructions per call */
    int interrupted;
    int has_step;
    char why[1024];           /* the failure, traceback included */
    /* the call being read (set around each protected call) */
    gait_controller *c;
    const gait_model *m;
    gait_data *d;
    const gait_ctrl_event *ev;
    const char *fname;
} lua_host;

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

static const char *const joint_names[] = {"hip", "length", "back", "neck"};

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

static double finite_num(lua_State *L, int idx, const char *what)
{
    int isnum;
    double v = lua_tonumberx(L, idx, &isnum);
    if (!isnum) lgait_error(L, "%s: expected a number, got %s", what, luaL_typename(L, idx));
    if (!isfinite(v)) lgait_error(L, "%s: expected a finite number, got %f", what, v);
    return v;
}

static double field_num(lua_State *L, int t, const char *k, const char *what)
{
    lua_getfield(L, t, k);
    char w[160];
    SAY(w, "%s.%s", what, k);
    double v = finite_num(L, -1, w);
    lua_pop(L, 1);
    return v;
}

/* Only the keys in allowed[] (NULL-terminated) in table t. */
static void only_keys(lua_State *L, int t, const char *const *allowed, const char *what)
{
    lua_pushnil(L);
    while (lua_next(L, t)) {
        int ok = 0;
        if (lua_type(L, -2) == LUA_TSTRING)
            for (int k = 0; allowed[k]; k++) ok |= strcmp(allowed[k], lua_tostring(L, -2)) == 0;
        if (!ok) {
            char list[200];
            size_t used = 0;
            list[0] = 0;
            for (int k = 0; allowed[k] && used < sizeof list; k++)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", allowed[k]);
            lgait_error(L, "%s: unknown field '%s' (expected %s)", what,
                       lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : luaL_typename(L, -2), list);
        }
        lua_pop(L, 1);
    }
}

/* One action at idx (a table with one law, or false for none) into a. */
static void read_action(lua_State *L, int idx, int joint, gait_action *a, const char *what)
{
    idx = lua_absindex(L, idx);
    if (lua_isboolean(L, idx) && !lua_toboolean(L, idx)) { memset(a, 0, sizeof *a); return; }
    if (!lua_istable(L, idx))
        lgait_error(L, "%s: expected an action ({torque=}, {pd=}, {spring=}, {speed=}) or false, got %s", what,
                   luaL_typename(L, idx));
    static const char *const laws[] = {"torque", "pd", "spring", "speed", NULL};
    only_keys(L, idx, laws, what);
    int n = 0;
    char w[160];
    gait_action x = {GAIT_ACT_PASSIVE, 0, 0, 0};
    lua_getfield(L, idx, "torque");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s.torque", what);
        x.kind = GAIT_ACT_TORQUE;
        x.a = finite_num(L, -1, w);
        n++;
    }
    lua_pop(L, 1);
    static const struct { const char *law; gait_action_kind kind; const char *a, *b; } two[] = {
        {"pd", GAIT_ACT_PD, "angle", "omega_n"}, {"spring", GAIT_ACT_SPRING, "k", "rest"},
    };
    for (int k = 0; k < 2; k++) {
        lua_getfield(L, idx, two[k].law);
        if (!lua_isnil(L, -1)) {
            SAY(w, "%s.%s", what, two[k].law);
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {%s =, %s =}", w, two[k].a, two[k].b);
            const char *const keys[] = {two[k].a, two[k].b, NULL};
            only_keys(L, lua_gettop(L), keys, w);
            x.kind = two[k].kind;
            x.a = field_num(L, -1, two[k].a, w);
            x.b = field_num(L, -1, two[k].b, w);
            if (x.kind == GAIT_ACT_PD && !(x.b > 0)) lgait_error(L, "%s.omega_n: expected a positive rate, got %g", w, x.b);
            n++;
        }
        lua_pop(L, 1);
    }
    lua_getfield(L, idx, "speed");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s.speed", what);
        if (joint >= GAIT_AJ_LENGTH) lgait_error(L, "%s: a speed law drives a hip, not this joint", w);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {target =, gain = | omega_n =, radius =}", w);
        static const char *const keys[] = {"target", "gain", "omega_n", "radius", NULL};
        int t = lua_gettop(L);
        only_keys(L, t, keys, w);
        x.a = field_num(L, t, "target", w);
        lua_getfield(L, t, "gain");
        int has_gain = !lua_isnil(L, -1);
        lua_pop(L, 1);
        x.kind = has_gain ? GAIT_ACT_SPEED : GAIT_ACT_SPEED_AIR;
        x.b = field_num(L, t, has_gain ? "gain" : "omega_n", w);
        lua_getfield(L, t, "radius");
        const char *r = lua_isnil(L, -1) ? "current" : lua_tostring(L, -1);
        if (!r || (strcmp(r, "current") && strcmp(r, "rest")))
            lgait_error(L, "%s.radius: expected \"current\" or \"rest\"", w);
        x.rest = strcmp(r, "rest") == 0;
        lua_pop(L, 1);
        n++;
    }
    lua_pop(L, 1);
    if (n != 1) lgait_error(L, "%s: expected exactly one law (torque, pd, spring or speed), got %d", what, n);
    *a = x;
}

static int leg_index(lua_State *L, int idx, const char *what)
{
    int isnum;
    lua_Integer l = lua_tointegerx(L, idx, &isnum);
    if (!isnum || l < 1 || l > GAIT_NLEG) lgait_error(L, "%s: expected a leg 1 to 4 as key", what);
    return (int)l - 1;
}

static int slot_index(lua_State *L, int idx, const char *what)
{
    int isnum;
    lua_Integer k = lua_tointegerx(L, idx, &isnum);
    if (!isnum || k < 1 || k > GAIT_ACT_NSLOT) lgait_error(L, "%s: expected a slot 1 to %d as key", what, GAIT_ACT_NSLOT);
    return (int)k - 1;
}

static int joint_of(lua_State *L, int t, int *leg, const char *what)
{
    lua_getfield(L, t, "joint");
    const char *j = lua_tostring(L, -1);
    int k = -1;
    for (int i = 0; j && i < 4; i++)
        if (strcmp(j, joint_names[i]) == 0) k = i;
    if (k < 0) lgait_error(L, "%s.joint: expected \"hip\", \"length\", \"back\" or \"neck\"", what);
    lua_pop(L, 1);
    *leg = 0;
    if (k < 2) {
        lua_getfield(L, t, "leg");
        char w[160];
        SAY(w, "%s.leg", what);
        int isnum;
        lua_Integer l = lua_tointegerx(L, -1, &isnum);
        if (!isnum || l < 1 || l > GAIT_NLEG) lgait_error(L, "%s: expected a leg 1 to 4", w);
        *leg = (int)l - 1;
        lua_pop(L, 1);
    }
    return k == 0 ? GAIT_AJ_HIP + *leg : k == 1 ? GAIT_AJ_LENGTH + *leg : k == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK;
}

/* The decisions of the table at idx into the controller. */
static void read_decisions(lua_State *L, int idx, lua_host *h)
{
    gait_controller *c = h->c;
    gait_action_state *hs = &c->hold;
    const char *fn = h->fname;
    char w[160];
    if (lua_isnil(L, idx)) return;
    if (!lua_istable(L, idx)) lgait_error(L, "%s: expected a table of decisions or nothing, got %s", fn, luaL_typename(L, idx));
    static const char *const keys[] = {"hip", "length", "back", "neck", "phase", "state", "at", "cross", NULL};
    SAY(w, "%s's return", fn);
    only_keys(L, idx, keys, w);
    for (int jn = 0; jn < 2; jn++) {
        lua_getfield(L, idx, joint_names[jn]);
        if (!lua_isnil(L, -1)) {
            SAY(w, "%s: %s", fn, joint_names[jn]);
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of actions by leg", w);
            int t = lua_gettop(L);
            lua_pushnil(L);
            while (lua_next(L, t)) {
                int l = leg_index(L, -2, w);
                char wl[180];
                SAY(wl, "%s[%d]", w, l + 1);
                int j = (jn == 0 ? GAIT_AJ_HIP : GAIT_AJ_LENGTH) + l;
                read_action(L, -1, j, &hs->act[j], wl);
                lua_pop(L, 1);
            }
        }
        lua_pop(L, 1);
    }
    for (int jn = 2; jn < 4; jn++) {
        lua_getfield(L, idx, joint_names[jn]);
        SAY(w, "%s: %s", fn, joint_names[jn]);
        int j = jn == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK;
        if (!lua_isnil(L, -1)) read_action(L, -1, j, &hs->act[j], w);
        lua_pop(L, 1);
    }
    lua_getfield(L, idx, "state");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: state", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of per-leg tables", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int l = leg_index(L, -2, w);
            if (!lua_istable(L, -1)) lgait_error(L, "%s[%d]: expected a table of numbers", w, l + 1);
            int lt = lua_gettop(L);
            lua_pushnil(L);
            while (lua_next(L, lt)) {
                int k = -1;
                for (int i = 0; lua_type(L, -2) == LUA_TSTRING && i < h->li->impl.nstate; i++)
                    if (strcmp(h->li->sname[i], lua_tostring(L, -2)) == 0) k = i;
                if (k < 0)
                    lgait_error(L, "%s[%d]: '%s' is not one of the controller's declared state names", w, l + 1,
                               lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : luaL_typename(L, -2));
                char ws[200];
                SAY(ws, "%s[%d].%s", w, l + 1, h->li->sname[k]);
                double v = lua_isboolean(L, -1) ? lua_toboolean(L, -1) : finite_num(L, -1, ws);
                c->state[l][k] = v;
                lua_pop(L, 1);
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    lua_getfield(L, idx, "at");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: at", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[slot] = time or false}", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int k = slot_index(L, -2, w);
            if (lua_isboolean(L, -1) && !lua_toboolean(L, -1)) {
                hs->at[k] = -1;
            } else {
                char ws[180];
                SAY(ws, "%s[%d]", w, k + 1);
                double v = finite_num(L, -1, ws);
                /* A time not after now could never be crossed. */
                if (!(v > h->d->t)) lgait_error(L, "%s: expected a time after now (t = %.17g s), got %.17g", ws, h->d->t, v);
                hs->at[k] = v;
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    lua_getfield(L, idx, "cross");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: cross", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[slot] = {joint =, leg =, above = | below =} or false}", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int k = slot_index(L, -2, w);
            char ws[180];
            SAY(ws, "%s[%d]", w, k + 1);
            if (lua_isboolean(L, -1) && !lua_toboolean(L, -1)) {
                hs->cross_dir[k] = 0;
            } else {
                if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {joint =, leg =, above = | below =} or false", ws);
                int ct = lua_gettop(L);
                static const char *const ck[] = {"joint", "leg", "above", "below", NULL};
                only_keys(L, ct, ck, ws);
                int leg;
                hs->cross_joint[k] = joint_of(L, ct, &leg, ws);
                lua_getfield(L, ct, "above");
                int above = !lua_isnil(L, -1);
                lua_pop(L, 1);
                hs->cross_at[k] = field_num(L, ct, above ? "above" : "below", ws);
                hs->cross_dir[k] = above ? 1 : -1;
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    /* Phases last: setting one changes the contacts' ghosts. */
    lua_getfield(L, idx, "phase");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: phase", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[leg] = \"stance\" | \"swing\" | \"retract\"}", w);
        int t = lua_gettop(L);
        for (int l = 0; l < GAIT_NLEG; l++) {
            lua_geti(L, t, l + 1);
            if (!lua_isnil(L, -1)) {
                const char *s = lua_tostring(L, -1);
                gait_leg_phase ph = GAIT_LEG_SWING;
                if (s && strcmp(s, "stance") == 0) ph = GAIT_LEG_STANCE;
                else if (s && strcmp(s, "swing") == 0) ph = GAIT_LEG_SWING;
                else if (s && strcmp(s, "retract") == 0) ph = GAIT_LEG_RETRACT;
                else lgait_error(L, "%s[%d]: expected \"stance\", \"swing\" or \"retract\"", w, l + 1);
                gait_action_set_phase(c, h->d, l, ph);
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
}

static void read_step(lua_State *L, int idx, lua_host *h)
{
    gait_action_state *hs = &h->c->hold;
    memset(hs->step_tau, 0, sizeof hs->step_tau);
    if (lua_isnil(L, idx)) return;
    if (!lua_istable(L, idx)) lgait_error(L, "step: expected a table of torques or nothing, got %s", luaL_typename(L, idx));
    static const char *const keys[] = {"hip", "length", "back", "neck", NULL};
    only_keys(L, idx, keys, "step's return");
    for (int jn = 0; jn < 4; jn++) {
        lua_getfield(L, idx, joint_names[jn]);
        char w[80];
        SAY(w, "step: %s", joint_names[jn]);
        if (jn < 2 && !lua_isnil(L, -1)) {
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of torques by leg", w);
            for (int l = 0; l < GAIT_NLEG; l++) {
                lua_geti(L, -1, l + 1);
                char wl[100];
                SAY(wl, "%s[%d]", w, l + 1);
                if (!lua_isnil(L, -1)) hs->step_tau[(jn == 0 ? GAIT_AJ_HIP : GAIT_AJ_LENGTH) + l] = finite_num(L, -1, wl);
                lua_pop(L, 1);
            }
        } else if (!lua_isnil(L, -1)) {
            hs->step_tau[jn == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK] = finite_num(L, -1, w);
        }
        lua_pop(L, 1);
    }
}

static const char *const kind_names[] = {"start", "touchdown", "liftoff", "timer", "cross"};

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
    if (h->ev) read_decisions(L, lua_gettop(L), h);
    else read_step(L, lua_gettop(L), h);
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
}
