/*
 * lgait_bench.c: gait._bench, the timing loops of scripts/bench.lua.
 *
 * The loops run in C so that what is timed is the core, not the Lua calls
 * around it.  One call is one timed repetition; the script repeats calls and
 * takes medians.  Nothing here is part of the user-facing surface.
 *
 *   gait._bench.forward(m, state, n [, ground]) -> wall s, CPU s
 *       n evaluations of gait_forward at one state (no controller).
 *   gait._bench.run(m, opts) -> { seconds =, cpu_seconds =, steps =,
 *                                 evaluations =, events =, t =, status =,
 *                                 hash =, state =, contacts = }
 *       opts: state (default: the model's), steps (number of gait_step
 *       calls) or duration (gait_advance to that time), dt (default 4e-4), ground (false: switched off; a table:
 *       replaces the model's; nil: the model's).  A passive run (no
 *       controller).  hash is FNV-1a (64 bit, hex) over the bytes of the
 *       final t, q, qd and each foot's contact flag and anchor.
 *   gait._bench.hash(state) -> hex FNV-1a of the bytes of q then qd.
 *   gait._bench.batch(m, opts) -> { width =, isa =, hashes = {...}, ... }
 *       Many states advanced together by a gait_batch (see b_batch).
 *   gait._bench.widths() -> { w, ... }: the batch widths the processor runs.
 *   gait._bench.runs(m, "trot" | "gallop", params, opts) -> { lanes = {...}, ... }
 *       Controlled runs (gait_run) from several starts, together on one
 *       batch (gait_run_batch) or one by one (see b_runs).
 *   gait._bench.lane_force(m, "trot" | "gallop", params, lanes) -> {...}
 *       The controller's force over lanes next to the scalar one
 *       (lgait_bench_lanes.c); batch_reports(m, gait, params, starts,
 *       steps): a batch's energy and power after each step against the
 *       run's own (lgait_bench_lanes.c).
 *   gait._bench.cpus(), pin(k | nil): the CPUs this process may run on,
 *       and the calling thread pinned to one (lgait_bench_cpus.c).
 *   gait._bench.probe(n) -> wall s, CPU s
 *       n rounds of a fixed kernel that is not gait's: twelve independent
 *       multiply-add recurrences in registers, bound by the core's
 *       floating-point throughput as the step is.  Timed on each CPU next
 *       to the step, it tells a core the host slows (a virtual CPU whose
 *       physical core's sibling is busy) from code that got slower: on
 *       such a core both slow down alike.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "lua/lgait.h"
#include "engine/internal.h"   /* gait__ground_forces: the check_forces comparison */

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wall time, and the CPU time of this thread: on a shared machine the
 * latter leaves out the time the thread waited for a core. */
static double now(void) { return clock_s(CLOCK_MONOTONIC); }
static double cpu(void) { return clock_s(CLOCK_THREAD_CPUTIME_ID); }

#define FNV_OFFSET UINT64_C(14695981039346656037)
#define FNV_PRIME UINT64_C(1099511628211)

static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) {
        h ^= c[i];
        h *= FNV_PRIME;
    }
    return h;
}

static void push_hash(lua_State *L, uint64_t h)
{
    char buf[17];
    snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    lua_pushstring(L, buf);
}

/* The benchmark's data, freed by __gc even when a call raises. */
typedef struct { gait_data *d; } lbdata;

static int lbdata_gc(lua_State *L)
{
    lbdata *b = luaL_checkudata(L, 1, "gait.bench_data");
    gait_data_free(b->d);
    b->d = NULL;
    return 0;
}

static gait_data *new_data(lua_State *L, const gait_model *m)
{
    lbdata *b = lgait_new_owned(L, sizeof *b, "gait.bench_data", lbdata_gc);
    b->d = gait_data_new(m);
    if (!b->d) luaL_error(L, "gait._bench: out of memory");
    return b->d;
}

/* Loads state (index si, may be nil) and ground (index gi) into a reset d. */
static void load(lua_State *L, const gait_model *m, gait_data *d, int si, int gi)
{
    gait_data_reset(d);
    if (!lua_isnoneornil(L, si)) lgait_read_state(L, si, m, d->q, d->qd);
    if (lua_istable(L, gi)) lgait_read_ground(L, gi, &d->ground);
    else if (lua_isboolean(L, gi) && !lua_toboolean(L, gi)) d->ground.enabled = 0;
    else if (!lua_isnoneornil(L, gi)) luaL_error(L, "gait._bench: ground: expected a table or false");
}

static int b_forward(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    lua_Integer n = luaL_checkinteger(L, 3);
    luaL_argcheck(L, n > 0, 3, "expected a positive number of evaluations");
    gait_data *d = new_data(L, m);
    load(L, m, d, 2, 4);
    /* Separate input and output buffers, as the integrator has them. */
    double *q = d->q, *qd = d->qd, *qdd = d->qdd;
    gait_forward(m, d, d->t, q, qd, qdd);   /* warm the caches */
    double c0 = cpu(), t0 = now();
    for (lua_Integer i = 0; i < n; i++) gait_forward(m, d, d->t, q, qd, qdd);
    double s = now() - t0, c = cpu() - c0;
    if (!isfinite(qdd[0])) return luaL_error(L, "gait._bench.forward: accelerations not finite");
    lua_pushnumber(L, s);
    lua_pushnumber(L, c);
    return 2;
}

static uint64_t state_hash(const gait_model *m, const gait_data *d)
{
    uint64_t h = FNV_OFFSET;
    h = fnv1a(h, &d->t, sizeof d->t);
    h = fnv1a(h, d->q, (size_t)m->nq * sizeof *d->q);
    h = fnv1a(h, d->qd, (size_t)m->nq * sizeof *d->qd);
    for (int f = 0; f < m->nfoot; f++) {
        int32_t a = d->contact[f].active;
        h = fnv1a(h, &a, sizeof a);
        h = fnv1a(h, &d->contact[f].anchor, sizeof d->contact[f].anchor);
    }
    return h;
}

static int b_run(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    /* lgait_checkmodel leaves its guard above the arguments: index by top */
    lua_getfield(L, 2, "state");
    const int si = lua_gettop(L);
    lua_getfield(L, 2, "ground");
    const int gi = lua_gettop(L);
    double dt = lgait_number_field(L, 2, "run", "dt", 0, GAIT_DEFAULT_DT);
    luaL_argcheck(L, dt > 0, 2, "dt: expected a positive step");
    double duration = lgait_number_field(L, 2, "run", "duration", 0, 0);
    lua_Integer nstep = 0;
    if (duration > 0) {
        luaL_argcheck(L, duration / dt < 1e10, 2, "duration: too many steps");
    } else {
        lua_getfield(L, 2, "steps");
        nstep = luaL_checkinteger(L, -1);
        lua_pop(L, 1);
        luaL_argcheck(L, nstep > 0, 2, "steps or duration: expected a positive number");
    }

    gait_data *d = new_data(L, m);
    /* One untimed step sizes the integrator's buffers; then start over. */
    load(L, m, d, si, gi);
    d->dt = dt;
    gait_step(m, d);
    load(L, m, d, si, gi);
    d->dt = dt;

    int rc = GAIT_OK, done = 0;
    double c0 = cpu(), t0 = now();
    if (duration > 0) {
        /* gait_advance lands on the end exactly and polls the interrupt. */
        d->interrupt = &lgait_interrupted;
        rc = gait_advance(m, d, duration);
        done = rc == GAIT_OK;
    } else {
        lua_Integer k = 0;
        while (k < nstep) {
            lua_Integer end = k + 4096 < nstep ? k + 4096 : nstep;
            for (; k < end && rc == GAIT_OK; k++) rc = gait_step(m, d);
            if (rc != GAIT_OK || lgait_interrupted) break;
        }
        done = k == nstep && rc == GAIT_OK;
    }
    double s = now() - t0, c = cpu() - c0;

    const char *status = "ok";
    if (rc == GAIT_EDIVERGED) status = "diverged";
    else if (rc == GAIT_EINTERRUPTED || (rc == GAIT_OK && !done)) {
        status = "interrupted";
        lgait_consume_interrupt(L);
    } else if (rc != GAIT_OK) status = "failed";

    lua_createtable(L, 0, 8);
    lua_pushstring(L, status); lua_setfield(L, -2, "status");
    lua_pushnumber(L, s); lua_setfield(L, -2, "seconds");
    lua_pushnumber(L, c); lua_setfield(L, -2, "cpu_seconds");
    lua_pushinteger(L, d->steps); lua_setfield(L, -2, "steps");
    lua_pushinteger(L, d->evaluations); lua_setfield(L, -2, "evaluations");
    lua_pushinteger(L, d->events); lua_setfield(L, -2, "events");
    lua_pushnumber(L, d->t); lua_setfield(L, -2, "t");
    push_hash(L, state_hash(m, d)); lua_setfield(L, -2, "hash");
    lgait_push_state(L, m, d->q, d->qd); lua_setfield(L, -2, "state");
    int touching = 0;
    for (int f = 0; f < m->nfoot; f++) touching += d->contact[f].active != 0;
    lua_pushinteger(L, touching); lua_setfield(L, -2, "contacts");
    return 1;
}

/* gait._bench.batch(m, opts): opts.states (a list of states; nil entries
 * not allowed), opts.grounds (optional list, one per state: a ground
 * table, false for none, or true for the model's), duration (or steps:
 * that many gait_batch_step calls instead), dt, width
 * (0: the widest).  Every state is advanced to duration by one batch (a
 * passive run, as run's).  Returns { width =, isa =, seconds =,
 * cpu_seconds =, batched =, scalar =, mixed =, groups = (gait_batch_counts),
 * hashes = {...}, steps = {...},
 * events = {...}, evaluations = {...}, status = {...} }. */
static int b_batch(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    double dt = lgait_number_field(L, 2, "batch", "dt", 0, GAIT_DEFAULT_DT);
    luaL_argcheck(L, dt > 0, 2, "dt: expected a positive step");
    double duration = lgait_number_field(L, 2, "batch", "duration", 0, 0);
    lua_Integer nstep = 0;
    if (!(duration > 0)) {
        lua_getfield(L, 2, "steps");
        nstep = luaL_optinteger(L, -1, 0);
        lua_pop(L, 1);
        luaL_argcheck(L, nstep > 0, 2, "duration or steps: expected a positive number");
    }
    luaL_argcheck(L, duration / dt < 1e10, 2, "duration: too many steps");
    int width = (int)lgait_number_field(L, 2, "batch", "width", 0, 0);
    int chunks = (int)lgait_number_field(L, 2, "batch", "checkpoints", 0, 1);
    luaL_argcheck(L, chunks >= 1 && chunks <= 10000, 2, "checkpoints: expected 1 to 10000");
    lua_getfield(L, 2, "states");
    const int si = lua_gettop(L);
    luaL_argcheck(L, lua_istable(L, si), 2, "states: expected a list of states");
    lua_getfield(L, 2, "grounds");
    const int gi = lua_gettop(L);
    const int n = (int)luaL_len(L, si);
    luaL_argcheck(L, n > 0 && n <= 4096, 2, "states: expected 1 to 4096 states");

    gait_batch *batch = lgait_push_batch(L, m, width, "gait._bench.batch");
    gait_data **d = lua_newuserdatauv(L, (size_t)n * sizeof *d, 0);
    /* Each data's userdata is kept alive in this table. */
    lua_createtable(L, n, 0);
    const int keep = lua_gettop(L);
    for (int i = 0; i < n; i++) {
        d[i] = new_data(L, m);
        lua_rawseti(L, keep, i + 1);
    }
    for (int r = 0; r < 2; r++) {
        /* Once untimed to size the buffers, as run does, then timed. */
        for (int i = 0; i < n; i++) {
            lua_geti(L, si, i + 1);
            const int sti = lua_gettop(L);
            int gti = 0;
            if (lua_istable(L, gi)) {
                lua_geti(L, gi, i + 1);
                gti = lua_gettop(L);
                if (lua_isboolean(L, gti) && lua_toboolean(L, gti)) { lua_pushnil(L); gti = lua_gettop(L); }
            }
            load(L, m, d[i], sti, gti ? gti : lua_gettop(L) + 1);
            d[i]->dt = dt;
            lua_settop(L, keep);
            if (r == 0) gait_step(m, d[i]);
        }
    }
    int *rc = lua_newuserdatauv(L, (size_t)n * sizeof *rc, 0);
    uint64_t *traj = lua_newuserdatauv(L, (size_t)n * sizeof *traj, 0);
    for (int i = 0; i < n; i++) {
        d[i]->interrupt = &lgait_interrupted;
        rc[i] = GAIT_OK;
        traj[i] = FNV_OFFSET;
    }
    lua_getfield(L, 2, "check_forces");
    const int check_forces = lua_toboolean(L, -1);
    lua_pop(L, 1);
    long forces_checked = 0, forces_differ = 0;
    double *fsave = lua_newuserdatauv(L, 2 * (size_t)(m->nfoot ? m->nfoot : 1) * sizeof *fsave, 0);
    double s = 0, c = 0;
    if (nstep > 0) {
        /* gait_step on each, nstep times, through the batch; with
         * check_forces (untimed use), every lane's contact forces after
         * each step against gait__ground_forces at the state it reached */
        double c1 = cpu(), t1 = now();
        for (lua_Integer k = 0; k < nstep && !lgait_interrupted; k++) {
            if (gait_batch_step(batch, d, n, rc) != GAIT_OK) break;
            for (int i = 0; check_forces && i < n; i++) {
                const int nf = m->nfoot;
                for (int j = 0; j < nf; j++) memcpy(fsave + 2 * j, d[i]->contact[j].force, 2 * sizeof *fsave);
                gait__ground_forces(m, d[i]);
                for (int j = 0; j < nf; j++)
                    forces_differ += memcmp(fsave + 2 * j, d[i]->contact[j].force, 2 * sizeof *fsave) != 0;
                forces_checked += nf;
            }
        }
        s = now() - t1;
        c = cpu() - c1;
        chunks = 0;
    }
    for (int k = 1; k <= chunks; k++) {
        const double tk = k == chunks ? duration : duration * k / chunks;
        double c1 = cpu(), t1 = now();
        int bad = gait_batch_advance(batch, d, n, tk, rc);
        s += now() - t1;
        c += cpu() - c1;
        /* hashed between the timed stretches */
        for (int i = 0; i < n; i++) {
            traj[i] = fnv1a(traj[i], &d[i]->t, sizeof d[i]->t);
            traj[i] = fnv1a(traj[i], d[i]->q, (size_t)m->nq * sizeof *d[i]->q);
            traj[i] = fnv1a(traj[i], d[i]->qd, (size_t)m->nq * sizeof *d[i]->qd);
        }
        if (bad) break;  /* a failed lane would be stepped again */
    }
    long nb, ns, nm, ng;
    gait_batch_counts(batch, &nb, &ns, &nm, &ng);
    lua_createtable(L, 0, 12);
    lua_pushinteger(L, gait_batch_width(batch)); lua_setfield(L, -2, "width");
    lua_pushstring(L, gait_batch_isa(batch)); lua_setfield(L, -2, "isa");
    lua_pushnumber(L, s); lua_setfield(L, -2, "seconds");
    lua_pushnumber(L, c); lua_setfield(L, -2, "cpu_seconds");
    lua_pushinteger(L, nb); lua_setfield(L, -2, "batched");
    lua_pushinteger(L, ns); lua_setfield(L, -2, "scalar");
    lua_pushinteger(L, nm); lua_setfield(L, -2, "mixed");
    lua_pushinteger(L, ng); lua_setfield(L, -2, "groups");
    if (check_forces) {
        lua_pushinteger(L, forces_checked); lua_setfield(L, -2, "forces_checked");
        lua_pushinteger(L, forces_differ); lua_setfield(L, -2, "forces_differ");
    }
    const char *keys[6] = {"hashes", "steps", "events", "evaluations", "status", "trajectories"};
    for (int k = 0; k < 6; k++) {
        lua_createtable(L, n, 0);
        for (int i = 0; i < n; i++) {
            if (k == 0) push_hash(L, state_hash(m, d[i]));
            else if (k == 1) lua_pushinteger(L, d[i]->steps);
            else if (k == 2) lua_pushinteger(L, d[i]->events);
            else if (k == 3) lua_pushinteger(L, d[i]->evaluations);
            else if (k == 4) lua_pushstring(L, rc[i] == GAIT_OK ? "ok" : rc[i] == GAIT_EDIVERGED ? "diverged" : "failed");
            else push_hash(L, traj[i]);
            lua_rawseti(L, -2, i + 1);
        }
        lua_setfield(L, -2, keys[k]);
    }
    return 1;
}

/* The sampler of gait._bench.runs' sample option: every body's pose and
 * centre of mass and every foot, as gait_eval_* read them after each
 * step, into the run's hash (the run found by its data). */
typedef struct sample_hashes {
    gait_data *const *d;
    uint64_t *h;
    int n;
} sample_hashes;

static void hash_sample(void *ctx, const gait_model *m, gait_data *d)
{
    sample_hashes *sh = ctx;
    int i = 0;
    while (i < sh->n && sh->d[i] != d) i++;
    if (i == sh->n) return;
    for (int b = 0; b < m->nbody; b++) {
        double v[6];
        gait_eval_body(d, b, v, v + 2, v + 3);
        gait_eval_body_com(d, b, v + 4);
        sh->h[i] = fnv1a(sh->h[i], v, sizeof v);
    }
    for (int f = 0; f < m->nfoot; f++) {
        double v[4];
        gait_eval_foot(d, f, v, v + 2);
        sh->h[i] = fnv1a(sh->h[i], v, sizeof v);
    }
}

/* gait._bench.runs(m, gname, params, opts): opts.starts (a list of
 * {speed =, height =, vy =}: one run each, from gait_controller_start),
 * strides, settle, dt, width (0: the widest), batch (false: gait_run on
 * each in turn instead of gait_run_batch), sample (true: a sampler after
 * every step hashes the kinematics gait_eval_* read into each lane's
 * sample_hash), twice (true: the second run is given the first one's data
 * too, which the batch refuses; then every data takes one more step, under
 * whatever callbacks the refused runs left it).  Returns { width =, isa =,
 * seconds =, cpu_seconds =, batched =, scalar =, mixed =, groups = (gait_batch_counts),
 * rc = ("ok", "einval" or "enomem": gait_run_batch's), lanes = { {
 * hash =, status =, reason =, strides =, steps =, events =, time = }, ... } }. */
static int b_runs(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname = luaL_checkstring(L, 2);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    gait_ctrl_params p;
    lgait_read_ctrl_params(L, 3, gname, &p);
    gait_run_opts o;
    gait_run_defaults(&o);
    o.strides = (int)lgait_number_field(L, 4, "runs", "strides", 0, 6);
    o.settle = (int)lgait_number_field(L, 4, "runs", "settle", 0, 0);
    const double dt = lgait_number_field(L, 4, "runs", "dt", 0, GAIT_DEFAULT_DT);
    const int width = (int)lgait_number_field(L, 4, "runs", "width", 0, 0);
    lua_getfield(L, 4, "batch");
    const int batched = lua_isnil(L, -1) || lua_toboolean(L, -1);
    lua_getfield(L, 4, "sample");
    const int sampled = lua_toboolean(L, -1);
    lua_getfield(L, 4, "twice");
    const int twice = lua_toboolean(L, -1);
    lua_getfield(L, 4, "starts");
    const int si = lua_gettop(L);
    luaL_argcheck(L, lua_istable(L, si), 4, "starts: expected a list of starts");
    const int n = (int)luaL_len(L, si);
    luaL_argcheck(L, n > 0 && n <= 1024, 4, "starts: expected 1 to 1024 starts");
    luaL_argcheck(L, !twice || (n >= 2 && batched), 4, "twice: expected 2 or more batched starts");
    char err[200];
    if (gait_run_validate(&o, err, sizeof err)) return luaL_error(L, "gait._bench.runs: %s", err);
    gait_batch *batch = lgait_push_batch(L, m, width, "gait._bench.runs");
    const int cap = o.settle + o.strides + 1;
    gait_data **d = lua_newuserdatauv(L, (size_t)n * sizeof *d, 0);
    gait_controller *c = lua_newuserdatauv(L, (size_t)n * sizeof *c, 0);
    gait_controller **cp = lua_newuserdatauv(L, (size_t)n * sizeof *cp, 0);
    gait_run_result *r = lua_newuserdatauv(L, (size_t)n * sizeof *r, 0);
    gait_run_result **rp = lua_newuserdatauv(L, (size_t)n * sizeof *rp, 0);
    gait_stride *st = lua_newuserdatauv(L, (size_t)n * (size_t)cap * sizeof *st, 0);
    uint64_t *sh = lua_newuserdatauv(L, (size_t)n * sizeof *sh, 0);
    for (int i = 0; i < n; i++) sh[i] = FNV_OFFSET;
    sample_hashes samples = {d, sh, n};
    if (sampled) {
        o.sample = hash_sample;
        o.sample_ctx = &samples;
        o.sample_dt = 0;
    }
    lua_createtable(L, n, 0);
    const int keep = lua_gettop(L);
    for (int i = 0; i < n; i++) {
        d[i] = new_data(L, m);
        lua_rawseti(L, keep, i + 1);
        if (gait_controller_init(&c[i], m, &p, err, sizeof err)) return luaL_error(L, "gait._bench.runs: %s", err);
        lua_geti(L, si, i + 1);
        gait_start s0 = {
            lgait_number_field(L, -1, "start", "speed", 1, 0), lgait_number_field(L, -1, "start", "vy", 0, 0),
            lgait_number_field(L, -1, "start", "height", 1, 0),
        };
        lua_pop(L, 1);
        gait_controller_start(&c[i], m, d[i], &s0);
        d[i]->dt = dt;
        d[i]->interrupt = &lgait_interrupted;
        cp[i] = &c[i];
        memset(&r[i], 0, sizeof r[i]);
        r[i].cap = cap;
        r[i].strides = st + (size_t)i * (size_t)cap;
        rp[i] = &r[i];
    }
    gait_data **given = d;
    if (twice) {
        given = lua_newuserdatauv(L, (size_t)n * sizeof *given, 0);
        for (int i = 0; i < n; i++) given[i] = i == 1 ? d[0] : d[i];
    }
    int rc = GAIT_OK;
    double c1 = cpu(), t1 = now();
    if (batched) rc = gait_run_batch(batch, m, given, cp, &o, rp, n);
    for (int i = 0; !batched && i < n && rc == GAIT_OK; i++) rc = gait_run(m, d[i], &c[i], &o, &r[i]);
    const double s = now() - t1, cs = cpu() - c1;
    if (rc != GAIT_OK && !twice) return luaL_error(L, "gait._bench.runs: run failed (%d)", rc);
    for (int i = 0; twice && i < n; i++) gait_step(m, d[i]);
    long nb, ns, nm, ng;
    gait_batch_counts(batch, &nb, &ns, &nm, &ng);
    lua_createtable(L, 0, 8);
    lua_pushinteger(L, batched ? gait_batch_width(batch) : 1); lua_setfield(L, -2, "width");
    lua_pushstring(L, batched ? gait_batch_isa(batch) : "gait_run"); lua_setfield(L, -2, "isa");
    lua_pushnumber(L, s); lua_setfield(L, -2, "seconds");
    lua_pushnumber(L, cs); lua_setfield(L, -2, "cpu_seconds");
    lua_pushinteger(L, nb); lua_setfield(L, -2, "batched");
    lua_pushinteger(L, ns); lua_setfield(L, -2, "scalar");
    lua_pushinteger(L, nm); lua_setfield(L, -2, "mixed");
    lua_pushinteger(L, ng); lua_setfield(L, -2, "groups");
    lua_pushstring(L, rc == GAIT_OK ? "ok" : rc == GAIT_EINVAL ? "einval" : "enomem"); lua_setfield(L, -2, "rc");
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        uint64_t h = state_hash(m, d[i]);
        for (int k = 0; k < r[i].nstride; k++) h = fnv1a(h, &r[i].strides[k], sizeof r[i].strides[k]);
        lua_createtable(L, 0, 8);
        push_hash(L, h); lua_setfield(L, -2, "hash");
        lua_pushstring(L, gait_run_status_name(r[i].status)); lua_setfield(L, -2, "status");
        lua_pushstring(L, r[i].reason); lua_setfield(L, -2, "reason");
        lua_pushinteger(L, r[i].nstride); lua_setfield(L, -2, "strides");
        lua_pushinteger(L, d[i]->steps); lua_setfield(L, -2, "steps");
        lua_pushinteger(L, d[i]->events); lua_setfield(L, -2, "events");
        lua_pushnumber(L, r[i].time); lua_setfield(L, -2, "time");
        lua_pushnumber(L, r[i].energy_error); lua_setfield(L, -2, "energy_error");
        if (sampled) { push_hash(L, sh[i]); lua_setfield(L, -2, "sample_hash"); }
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "lanes");
    return 1;
}

/* gait._bench.widths() -> { w, ... }: the batch widths this processor
 * runs, widest first (1, the scalar step, always). */
static int b_widths(lua_State *L)
{
    int w[8], n = gait_batch_widths(w, 8);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) { lua_pushinteger(L, w[i]); lua_rawseti(L, -2, i + 1); }
    return 1;
}

static int b_hash(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    uint64_t h = FNV_OFFSET;
    const char *keys[2] = {"q", "qd"};
    for (int g = 0; g < 2; g++) {
        lua_getfield(L, 1, keys[g]);
        luaL_checktype(L, -1, LUA_TTABLE);
        lua_Integer n = luaL_len(L, -1);
        for (lua_Integer i = 1; i <= n; i++) {
            lua_geti(L, -1, i);
            double x = luaL_checknumber(L, -1);
            h = fnv1a(h, &x, sizeof x);
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    push_hash(L, h);
    return 1;
}

static int b_probe(lua_State *L)
{
    lua_Integer n = luaL_checkinteger(L, 1);
    luaL_argcheck(L, n > 0, 1, "expected a positive number of rounds");
    /* Twelve chains, each one multiply and one add per round: more work in
     * flight than the core's floating-point units can start, so throughput,
     * not latency, bounds it (a latency-bound loop runs alike on both
     * CPUs of the README's machine while the step does not).  volatile
     * seeds keep the compiler from folding the rounds; each chain converges
     * to a fixed point, so nothing overflows or goes subnormal. */
    volatile double seed = 0.5, rate = 0.999999;
    const double r = rate, c = 1e-6;
    double x0 = seed, x1 = seed + 1, x2 = seed + 2, x3 = seed + 3, x4 = seed + 4, x5 = seed + 5;
    double x6 = seed + 6, x7 = seed + 7, x8 = seed + 8, x9 = seed + 9, x10 = seed + 10, x11 = seed + 11;
    double c0 = cpu(), t0 = now();
    for (lua_Integer i = 0; i < n; i++) {
        x0 = x0 * r + c; x1 = x1 * r + c; x2 = x2 * r + c; x3 = x3 * r + c;
        x4 = x4 * r + c; x5 = x5 * r + c; x6 = x6 * r + c; x7 = x7 * r + c;
        x8 = x8 * r + c; x9 = x9 * r + c; x10 = x10 * r + c; x11 = x11 * r + c;
    }
    double s = now() - t0, t = cpu() - c0;
    const double sum = x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + x8 + x9 + x10 + x11;
    if (!isfinite(sum)) return luaL_error(L, "gait._bench.probe: not finite");
    lua_pushnumber(L, s);
    lua_pushnumber(L, t);
    return 2;
}

/* Monotonic wall clock, s: for timing what runs in Lua (searches). */
static int b_now(lua_State *L)
{
    lua_pushnumber(L, now());
    return 1;
}

/* CPU time of the calling thread, s: for timing runs made through gait.run
 * (the controllers' section), where the machine may be shared. */
static int b_cpu(lua_State *L)
{
    lua_pushnumber(L, cpu());
    return 1;
}

void lgait_open_bench(lua_State *L)
{
    static const luaL_Reg fns[] = {
        {"cpus", lgait_bench_cpus},
        {"pin", lgait_bench_pin},
        {"probe", b_probe},
        {"now", b_now},
        {"cpu", b_cpu},
        {"forward", b_forward},
        {"run", b_run},
        {"hash", b_hash},
        {"batch", b_batch},
        {"widths", b_widths},
        {"runs", b_runs},
        {"lane_force", lgait_bench_lane_force},
        {"batch_reports", lgait_bench_batch_reports},
        {NULL, NULL}
    };
    luaL_newlib(L, fns);
    lua_setfield(L, -2, "_bench");
}
