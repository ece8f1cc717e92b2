/*
 * lgait_bench_lanes.c: gait._bench.lane_force, the built-in controller's
 * force over a batch's lanes (quadruped/control_lanes.c) next to the
 * scalar force, and gait._bench.batch_reports, what a batch hands a run
 * after a step next to what the run would compute, for tests/batch.lua.
 *
 *   gait._bench.lane_force(m, "trot" | "gallop", params, lanes)
 *       -> { offered =, scalar = { hex, ... }, widths = { { width =, isa =, acts = { hex, ... } }, ... } }
 *   Each lane's positive power too: { ..., power = {hex, ...} } in scalar
 *   (gait_controller_positive_power) and in each width (the law's report).
 *   lanes: a list of { state = {q =, qd =}, phases = {4 of "stance",
 *   "swing", "retract"}, lengthening = {4 booleans}, contacts = {4
 *   booleans}, params = (optional: this lane's, instead of params),
 *   stiffness = (optional factor on every joint spring) }.  Each hex is the
 *   bytes of one lane's nq joint forces: from gait_controller_force
 *   (scalar), and from one prepare and one force call per group of lanes
 *   on every batch width above 1 the processor runs (acts); offered:
 *   whether this build gives a batch the law (gait__ctrl_has_lanes).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lua/lgait.h"
#include "engine/internal.h"

#define MAXLANES 64

typedef struct {
    int n;
    gait_data *d[MAXLANES];
    void *block;
} lanes_ud;

static int lanes_gc(lua_State *L)
{
    lanes_ud *u = luaL_checkudata(L, 1, "gait.bench_lanes");
    for (int i = 0; i < u->n; i++) gait_data_free(u->d[i]);
    u->n = 0;
    free(u->block);
    u->block = NULL;
    return 0;
}

/* The lanes' data, freed by __gc even when a call raises. */
static lanes_ud *new_lanes(lua_State *L)
{
    return lgait_new_owned(L, sizeof(lanes_ud), "gait.bench_lanes", lanes_gc);
}

static void push_bytes(lua_State *L, const double *x, int n)
{
    char buf[2 * 8 * 64 + 1];
    const unsigned char *c = (const unsigned char *)x;
    for (int i = 0; i < 8 * n && i < 8 * 64; i++) {
        static const char hex[] = "0123456789abcdef";
        buf[2 * i] = hex[c[i] >> 4];
        buf[2 * i + 1] = hex[c[i] & 15];
    }
    buf[2 * 8 * (n < 64 ? n : 64)] = 0;
    lua_pushstring(L, buf);
}

static int flag(lua_State *L, int t, const char *key, int k)
{
    lua_getfield(L, t, key);
    int v = 0;
    if (lua_istable(L, -1)) {
        lua_geti(L, -1, k + 1);
        v = lua_toboolean(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    return v;
}

int lgait_bench_lane_force(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname = luaL_checkstring(L, 2);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    const int n = (int)luaL_len(L, 4);
    luaL_argcheck(L, n > 0 && n <= MAXLANES, 4, "lanes: expected 1 to 64 lanes");
    const int nq = m->nq;
    luaL_argcheck(L, nq <= 64, 1, "expected at most 64 coordinates");
    lanes_ud *u = new_lanes(L);
    gait_controller *c = lua_newuserdatauv(L, (size_t)n * sizeof *c, 0);
    u->block = aligned_alloc(64, (gait__ctrl_lanes.bytes + 63) / 64 * 64);
    if (!u->block) return luaL_error(L, "gait._bench.lane_force: out of memory");
    char err[200];
    static const char *const phases[] = {"stance", "swing", "retract", NULL};
    for (int i = 0; i < n; i++) {
        gait_data *d = u->d[i] = gait_data_new(m);
        if (!d) return luaL_error(L, "gait._bench.lane_force: out of memory");
        u->n = i + 1;
        lua_geti(L, 4, i + 1);
        const int li = lua_gettop(L);
        gait_ctrl_params p;
        lua_getfield(L, li, "params");
        lgait_read_ctrl_params(L, lua_istable(L, -1) ? lua_gettop(L) : 3, gname, &p);
        lua_pop(L, 1);
        if (gait_controller_init(&c[i], m, &p, err, sizeof err))
            return luaL_error(L, "gait._bench.lane_force: %s", err);
        lua_getfield(L, li, "state");
        lgait_read_state(L, lua_gettop(L), m, d->q, d->qd);
        lua_pop(L, 1);
        const double kf = lgait_number_field(L, li, "lane", "stiffness", 0, 1);
        for (int b = 0; b < m->nbody; b++) d->stiffness[b] *= kf;
        lua_getfield(L, li, "phases");
        luaL_argcheck(L, lua_istable(L, -1), 4, "lanes: each expected a list of 4 phases");
        for (int k = 0; k < GAIT_NLEG; k++) {
            lua_geti(L, -1, k + 1);
            c[i].leg[k].phase = (gait_leg_phase)luaL_checkoption(L, -1, NULL, phases);
            lua_pop(L, 1);
            c[i].leg[k].lengthening = flag(L, li, "lengthening", k);
            d->contact[k].active = flag(L, li, "contacts", k);
        }
        lua_pop(L, 2);
        gait_controller_hook(&c[i], d);
    }
    lua_createtable(L, 0, 3);
    lua_pushboolean(L, gait__ctrl_has_lanes(&c[0]));
    lua_setfield(L, -2, "offered");
    double act[64];
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        memset(act, 0, sizeof act);
        gait_data *d = u->d[i];
        d->control.force(d->control.ctx, m, d, d->t, d->q, d->qd, act);
        push_bytes(L, act, nq);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "scalar");
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        const double pw = gait_controller_positive_power(&c[i], m, u->d[i]);
        push_bytes(L, &pw, 1);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "power");
    int widths[8], nw = gait_batch_widths(widths, 8), k = 0;
    lua_createtable(L, nw, 0);
    for (int j = 0; j < nw; j++) {
        const int W = widths[j];
        if (W < 2) continue;
        gait_batch *b = gait_batch_new(m, W, err, sizeof err);
        if (!b) return luaL_error(L, "gait._bench.lane_force: %s", err);
        lua_createtable(L, 0, 3);
        lua_pushinteger(L, W); lua_setfield(L, -2, "width");
        lua_pushstring(L, gait_batch_isa(b)); lua_setfield(L, -2, "isa");
        const gait_lanes_isa isa = gait_batch_lane_set(b);
        gait_batch_free(b);
        lua_createtable(L, n, 0);
        lua_createtable(L, n, 0);
        _Alignas(64) double q[64 * 8], qd[64 * 8], av[64 * 8], rep[8];
        for (int g = 0; g < n; g += W) {
            const int nl = n - g < W ? n - g : W;
            void *ctx[8];
            for (int l = 0; l < nl; l++) ctx[l] = &c[g + l];
            for (int l = 0; l < W; l++) {
                const gait_data *d = u->d[g + (l < nl ? l : 0)];
                for (int i = 0; i < nq; i++) { q[i * W + l] = d->q[i]; qd[i * W + l] = d->qd[i]; }
            }
            gait__ctrl_lanes.prepare(ctx, m, u->d + g, nl, W, u->block);
            gait__ctrl_lanes.force(isa, m, u->block, q, qd, av, rep);
            for (int l = 0; l < nl; l++) {
                for (int i = 0; i < nq; i++) act[i] = av[i * W + l];
                push_bytes(L, act, nq);
                lua_rawseti(L, -3, g + l + 1);
                push_bytes(L, &rep[l], 1);
                lua_rawseti(L, -2, g + l + 1);
            }
        }
        lua_setfield(L, -3, "power");
        lua_setfield(L, -2, "acts");
        lua_rawseti(L, -2, ++k);
    }
    lua_setfield(L, -2, "widths");
    return 1;
}

/* gait._bench.batch_reports(m, "trot" | "gallop", params, starts, steps)
 *   -> { compared =, energy_differ =, power_differ =, speeds_differ = }
 * Controlled lanes (gait_controller_start from each start) stepped
 * together by gait_batch_step for steps steps; after each step, every
 * lane whose step the vectors took has its batch energy and report
 * (gait__batch_energy, gait_batch_report) compared bit for bit with
 * gait__motion_energy (with gait_eval_com), gait__runaway_speeds and
 * gait_controller_positive_power at its state. */
int lgait_bench_batch_reports(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname = luaL_checkstring(L, 2);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    const int steps = (int)luaL_checkinteger(L, 5);
    const int n = (int)luaL_len(L, 4);
    luaL_argcheck(L, n > 0 && n <= MAXLANES, 4, "starts: expected 1 to 64 starts");
    gait_ctrl_params p;
    lgait_read_ctrl_params(L, 3, gname, &p);
    lanes_ud *u = new_lanes(L);
    gait_controller *c = lua_newuserdatauv(L, (size_t)n * sizeof *c, 0);
    char err[200];
    for (int i = 0; i < n; i++) {
        gait_data *d = u->d[i] = gait_data_new(m);
        if (!d) return luaL_error(L, "gait._bench.batch_reports: out of memory");
        u->n = i + 1;
        if (gait_controller_init(&c[i], m, &p, err, sizeof err))
            return luaL_error(L, "gait._bench.batch_reports: %s", err);
        lua_geti(L, 4, i + 1);
        gait_start s0 = {
            lgait_number_field(L, -1, "start", "speed", 1, 0), lgait_number_field(L, -1, "start", "vy", 0, 0),
            lgait_number_field(L, -1, "start", "height", 1, 0),
        };
        lua_pop(L, 1);
        gait_controller_start(&c[i], m, d, &s0);
    }
    gait_batch *b = gait_batch_new(m, 0, err, sizeof err);
    if (!b) return luaL_error(L, "gait._bench.batch_reports: %s", err);
    long compared = 0, de = 0, dp = 0, ds = 0;
    for (int k = 0; k < steps; k++) {
        if (gait_batch_step(b, u->d, n, NULL) != GAIT_OK) break;
        for (int i = 0; i < n; i++) {
            double e, pw, com[2], com0[2], top[2], top0[2];
            const int he = gait__batch_energy(b, i, &e, com, top), hp = gait_batch_report(b, i, &pw);
            if (!he && !hp) continue;
            compared++;
            const double e0 = gait__motion_energy(m, u->d[i]);
            const double p0 = gait_controller_positive_power(&c[i], m, u->d[i]);
            gait_eval_com(m, u->d[i], com0);
            de += !he || memcmp(&e, &e0, sizeof e) != 0 || memcmp(com, com0, sizeof com) != 0;
            dp += !hp || memcmp(&pw, &p0, sizeof pw) != 0;
            gait__runaway_speeds(m, u->d[i]->qd, top0);
            ds += !he || memcmp(top, top0, sizeof top) != 0;
        }
    }
    gait_batch_free(b);
    lua_createtable(L, 0, 4);
    lua_pushinteger(L, compared); lua_setfield(L, -2, "compared");
    lua_pushinteger(L, de); lua_setfield(L, -2, "energy_differ");
    lua_pushinteger(L, dp); lua_setfield(L, -2, "power_differ");
    lua_pushinteger(L, ds); lua_setfield(L, -2, "speeds_differ");
    return 1;
}
