/*
 * lgait_runs.c: gait._runs, many runs of one model at once, in the lanes
 * of a batch (gait_run_measured_batch), each the run gait._run makes of
 * the same parameters to the last bit; and the batch userdata the
 * binding's batched calls share.
 *
 * A sweep over a gait's control parameters (its gain, its targets, its
 * start) or its limb springs keeps the animal's body: models the same but
 * for their springs, whose data run in one batch, each with its own
 * model's stiffnesses (gait_model_same).  lua/gait/run.lua groups a
 * sweep's animals so and calls this once per group.
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "lua/lgait.h"

/* The batch, freed by __gc even when a call raises. */
typedef struct { gait_batch *b; } lbatch;

static int lbatch_gc(lua_State *L)
{
    lbatch *b = luaL_checkudata(L, 1, "gait.batch");
    gait_batch_free(b->b);
    b->b = NULL;
    return 0;
}

gait_batch *lgait_push_batch(lua_State *L, const gait_model *m, int width, const char *who)
{
    lbatch *ub = lgait_new_owned(L, sizeof *ub, "gait.batch", lbatch_gc);
    char err[200];
    ub->b = gait_batch_new(m, width, err, sizeof err);
    if (!ub->b) luaL_error(L, "%s: %s", who, err);
    return ub->b;
}

/* One thread's share of the runs: every threads-th from `first`, in the
 * lanes of its own batch. */
typedef struct {
    gait_batch *b;
    const gait_model *m;
    const gait_measured_opts *o;
    gait_data **d;
    gait_controller **c;
    gait_stride **s;
    gait_measured **r;
    int n, cap, rc;
    char err[200];
} share;

static void *run_share(void *p)
{
    share *sh = p;
    sh->rc = gait_run_measured_batch(sh->b, sh->m, sh->d, sh->c, sh->o, sh->s, sh->cap, sh->r, sh->n, sh->err,
                                     sizeof sh->err);
    return NULL;
}

/* gait._runs({model, ...}, "trot"|"gallop", {params, ...}, opts) ->
 * {result, ...}: run i of params i on model i, every model the first but
 * for its springs; opts as gait._run's (no trace, no progress line, no
 * controller written in Lua), plus threads (default 1): the runs dealt in
 * turn to that many threads, each with a batch of its own; start_speed for
 * all; each params table may hold its run's starting state (state). */
static int l_runs(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    lua_geti(L, 1, 1);
    const gait_model *m = lgait_checkmodel(L, -1);
    lua_pop(L, 1);   /* the models table holds it */
    const char *gname = luaL_checkstring(L, 2);
    if (strcmp(gname, "trot") && strcmp(gname, "gallop"))
        return lgait_error(L, "runs: gait: expected \"trot\" or \"gallop\", got '%s'", gname);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    const int O = 4;
    static const char *const refused[] = {"trace", "progress", "controller", "state"};
    for (size_t k = 0; k < sizeof refused / sizeof refused[0]; k++) {
        lua_getfield(L, O, refused[k]);
        if (!lua_isnil(L, -1))
            return lgait_error(L, "runs: opts: %s: not taken by a batch of runs (gait.run takes it)%s", refused[k],
                               k == 3 ? "; a run's own state goes in its params table" : "");
        lua_pop(L, 1);
    }
    gait_measured_opts mo;
    lgait_read_measured_opts(L, O, "runs", &mo);
    const double threads = lgait_number_field(L, O, "runs", "threads", 0, 1);
    if (!(threads >= 1 && threads <= 64 && threads == (int)threads))
        return lgait_error(L, "runs: threads: expected a whole number from 1 to 64, got %g", threads);
    const double start_speed = lgait_number_field(L, O, "runs", "start_speed", 0, NAN);
    const lua_Integer n = luaL_len(L, 3);
    if (n < 1 || n > 100000) return lgait_error(L, "runs: expected 1 to 100000 parameter tables, got %lld", (long long)n);
    if (luaL_len(L, 1) != n)
        return lgait_error(L, "runs: expected a model per parameter table (%lld), got %lld", (long long)n,
                           (long long)luaL_len(L, 1));
    const int N = (int)n, cap = mo.run.settle + mo.run.strides + 1;

    /* Everything the runs own hangs off one anchor table, so nothing is
     * collected while they run and everything is when an error unwinds. */
    lua_createtable(L, 2 * N + 1, 0);
    const int anchor = lua_gettop(L);
    void **mem = lua_newuserdatauv(L, (size_t)N * (3 * sizeof(void *) + sizeof(gait_stride *) + sizeof(gait_measured)), 0);
    lua_rawseti(L, anchor, 2 * N + 1);
    gait_data **d = (gait_data **)mem;
    gait_controller **c = (gait_controller **)(mem + N);
    gait_measured **r = (gait_measured **)(mem + 2 * N);
    gait_stride **s = (gait_stride **)(mem + 3 * N);
    gait_measured *res = (gait_measured *)(mem + 4 * N);
    char err[200];
    for (int i = 0; i < N; i++) {
        lua_geti(L, 3, i + 1);
        const int P = lua_gettop(L);
        if (!lua_istable(L, P)) return lgait_error(L, "runs: %d: expected a gait's parameters (a table), got %s", i + 1, luaL_typename(L, P));
        gait_ctrl_params p;
        lgait_read_ctrl_params(L, P, gname, &p);
        c[i] = lua_newuserdatauv(L, sizeof *c[i], 0);
        lua_rawseti(L, anchor, 2 * i + 1);
        if (gait_controller_init(c[i], m, &p, err, sizeof err)) return lgait_error(L, "runs: %d: %s: %s", i + 1, gname, err);
        d[i] = lgait_new_runbuf(L, m, cap, &s[i]);
        lua_rawseti(L, anchor, 2 * i + 2);
        gait_start st;
        lgait_read_start(L, P, gname, &st);
        if (start_speed == start_speed) st.speed = start_speed;
        gait_controller_start(c[i], m, d[i], &st);
        /* the run's own springs (gait_controller_start reset the data to m's) */
        lua_geti(L, 1, i + 1);
        const gait_model *mi = lgait_checkmodel(L, -1);
        if (!gait_model_same(m, mi, 0))
            return lgait_error(L, "runs: %d: its model is not the first's (other than in its springs)", i + 1);
        for (int b = 0; b < m->nbody; b++) d[i]->stiffness[b] = mi->body[b].stiffness;
        lua_pop(L, 1);
        lua_getfield(L, P, "state");
        if (!lua_isnil(L, -1)) lgait_apply_run_state(L, lua_gettop(L), m, c[i], d[i]);
        lua_settop(L, anchor);
        d[i]->interrupt = &lgait_interrupted;
        r[i] = &res[i];
    }

    /* Thread t takes runs t, t + T, t + 2 T, ...: neighbours in a sweep
     * cost alike, so each thread gets its share of the long ones. */
    const int T = (int)threads < N ? (int)threads : N;
    share sh[64];
    void **lists = lua_newuserdatauv(L, (size_t)N * (3 * sizeof(void *) + sizeof(gait_stride *)), 0);
    lua_rawseti(L, anchor, 2 * N + 2);
    for (int t = 0, at = 0; t < T; t++) {
        share *h = &sh[t];
        memset(h, 0, sizeof *h);
        h->b = lgait_push_batch(L, m, 0, "runs");
        lua_rawseti(L, anchor, 2 * N + 3 + t);
        h->m = m;
        h->o = &mo;
        h->cap = cap;
        h->d = (gait_data **)(lists + at);
        h->c = (gait_controller **)(lists + N + at);
        h->r = (gait_measured **)(lists + 2 * N + at);
        h->s = (gait_stride **)(lists + 3 * N + at);
        for (int i = t; i < N; i += T) {
            h->d[h->n] = d[i];
            h->c[h->n] = c[i];
            h->r[h->n] = r[i];
            h->s[h->n] = s[i];
            h->n++;
        }
        at += h->n;
    }
    pthread_t th[64];
    int started[64] = {0};
    for (int t = 1; t < T; t++) started[t] = pthread_create(&th[t], NULL, run_share, &sh[t]) == 0;
    run_share(&sh[0]);
    for (int t = 1; t < T; t++) {
        if (started[t]) pthread_join(th[t], NULL);
        else run_share(&sh[t]);   /* no thread for it: this one takes the share */
    }
    for (int t = 0; t < T; t++)
        if (sh[t].rc) return lgait_error(L, "runs: %s", sh[t].err);

    lua_createtable(L, N, 0);
    for (int i = 0; i < N; i++) {
        lgait_push_run_result(L, m, c[i], gname, r[i], d[i], mo.run.settle);
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* gait._same_model(a, b, springs): whether two models are the same numbers
 * (bodies, joints, feet, gravity, ground; their springs too unless springs
 * is false), gait_model_same. */
static int l_same_model(lua_State *L)
{
    const int springs = lua_isnoneornil(L, 3) || lua_toboolean(L, 3);
    lua_pushboolean(L, gait_model_same(lgait_checkmodel(L, 1), lgait_checkmodel(L, 2), springs));
    return 1;
}

void lgait_open_runs(lua_State *L)
{
    lua_pushcfunction(L, l_runs);
    lua_setfield(L, -2, "_runs");
    lua_pushcfunction(L, l_same_model);
    lua_setfield(L, -2, "_same_model");
}
