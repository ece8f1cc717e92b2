/*
 * lgait_run.c: controlled runs of a quadruped model (gait._run, used by
 * gait.run in lua/gait/run.lua): the parameters read, the trace sampled,
 * the progress line, the result pushed (its records by lgait_measure.c).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lua/lgait.h"

/* ---- parameters ------------------------------------------------------------ */

static double num(lua_State *L, int t, const char *where, const char *key, int required, double dflt)
{
    return lgait_number_field(L, t, where, key, required, dflt);
}

gait_controller *lgait_controller_args(lua_State *L, const char *where, const gait_model *m,
                                       const char **gname, gait_ctrl_params *p)
{
    *gname = luaL_checkstring(L, 2);
    if (strcmp(*gname, "trot") && strcmp(*gname, "gallop"))
        lgait_error(L, "%s: gait: expected \"trot\" or \"gallop\", got '%s'", where, *gname);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    lgait_read_ctrl_params(L, 3, *gname, p);
    /* opts.controller: a controller written in Lua (gait.controller), its
     * added parameters read from the gait table by their descriptors. */
    const gait_ctrl_impl *impl = NULL;
    const gait_action_host *host = NULL;
    lua_getfield(L, 4, "controller");
    if (!lua_isnil(L, -1)) {
        if (!lua_istable(L, -1)) lgait_field_error(L, where, "controller", "a controller (gait.controller)", -1);
        host = lgait_lua_controller(L, -1, 3, &impl);   /* pushes its host */
        lua_remove(L, -2);
        lgait_read_added_params(L, 3, *gname, impl, host, p);
    } else {
        lua_pop(L, 1);
    }
    gait_controller *c = lua_newuserdatauv(L, sizeof *c, 0);  /* freed by Lua */
    char err[200];
    if (gait_controller_init_impl(c, m, p, impl, host, err, sizeof err)) lgait_error(L, "%s: %s", *gname, err);
    return c;
}

void lgait_read_start(lua_State *L, int t, const char *gname, gait_start *st)
{
    int s = lgait_table_field(L, t, gname, "start", "a table {speed=, vy=, height=}");
    char where[64];
    snprintf(where, sizeof where, "%s.start", gname);
    st->speed = num(L, s, where, "speed", 1, 0);
    st->vy = num(L, s, where, "vy", 0, 0);
    st->height = num(L, s, where, "height", 1, 0);
    lua_pop(L, 1);
}

/* ---- trace sampling -------------------------------------------------------- */

typedef struct {
    double *buf;
    size_t rows, cap, ncol;
    size_t max_bytes;    /* the trace's cap (option trace_bytes) */
    const gait_controller *c;
    int failed;          /* 1: out of memory, 2: the cap was reached */
} trace_buf;

static size_t trace_cols(const gait_model *m) { return 3 + 2 * (size_t)m->nq + 2 * (size_t)m->nfoot + GAIT_NLEG; }

static void sample_row(void *ctx, const gait_model *m, gait_data *d)
{
    trace_buf *tb = ctx;
    if (tb->failed) return;
    if (tb->rows == tb->cap) {
        size_t cap = tb->cap ? 2 * tb->cap : 1024;
        size_t row_bytes = tb->ncol * sizeof *tb->buf;
        if (cap * row_bytes > tb->max_bytes) cap = tb->max_bytes / row_bytes;
        if (cap <= tb->rows) { tb->failed = 2; return; }
        double *nb = realloc(tb->buf, cap * tb->ncol * sizeof *nb);
        if (!nb) { tb->failed = 1; return; }
        tb->buf = nb;
        tb->cap = cap;
    }
    double *r = tb->buf + tb->rows++ * tb->ncol;
    double c[2];
    gait_com(m, d, c, NULL);
    r[0] = d->t; r[1] = c[0]; r[2] = c[1];
    memcpy(r + 3, d->q, (size_t)m->nq * sizeof *r);
    memcpy(r + 3 + m->nq, d->qd, (size_t)m->nq * sizeof *r);
    double *f = r + 3 + 2 * m->nq;
    for (int k = 0; k < m->nfoot; k++) {
        f[2 * k] = d->contact[k].force[0];
        f[2 * k + 1] = d->contact[k].force[1];
    }
    for (int l = 0; l < GAIT_NLEG; l++) f[2 * m->nfoot + l] = tb->c->leg[l].phase;
}

static void push_col(lua_State *L, const trace_buf *tb, size_t col)
{
    lgait_push_column(L, tb->buf, tb->rows, tb->ncol, col);
}

static void push_run_trace(lua_State *L, const gait_model *m, const trace_buf *tb)
{
    lua_createtable(L, 0, 10);
    push_col(L, tb, 0); lua_setfield(L, -2, "t");
    push_col(L, tb, 1); lua_setfield(L, -2, "com_x");
    push_col(L, tb, 2); lua_setfield(L, -2, "com_y");
    lgait_set_state_columns(L, m, tb->buf, tb->rows, tb->ncol, 3, 3 + 2 * (size_t)m->nq);
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        push_col(L, tb, 3 + 2 * (size_t)m->nq + 2 * (size_t)m->nfoot + (size_t)l);
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "phase");
}

/* ---- the progress line ----------------------------------------------------- */

/* A run's progress on the terminal (option progress = s of wall clock
 * before the first line; lua/gait/run.lua asks for it only when stdout is
 * a terminal and the run is not quiet): strides done, simulated time, time
 * left, rewritten in place at most 4 times a second and cleared at the
 * end.  It rides on the run's sampler, which reads the state and changes
 * nothing, so a run with the line is step for step the run without it. */
typedef struct {
    trace_buf *tb;               /* the trace's sampler too, or NULL */
    const gait_controller *c;
    double after;                /* s of wall clock before the first line */
    double t0, next;             /* wall clock: the start, the next line */
    double sim0;                 /* s simulated at the start */
    int want;                    /* strides asked for, settling included */
    long events0;                /* the controller's stride count at the start */
    int shown;
} run_progress;

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void progress_sample(void *ctx, const gait_model *m, gait_data *d)
{
    run_progress *p = ctx;
    if (p->tb) sample_row(p->tb, m, d);
    double now = wall_now();
    if (now < p->next) return;
    p->next = now + 0.25;
    double elapsed = now - p->t0;
    if (elapsed < p->after) return;
    /* Strides begin at the reference leg's touchdowns: the first one
     * starts stride 1, so the count of complete strides is one less. */
    long done = p->c->stride_events - p->events0 - 1;
    if (done < 0) done = 0;
    if (done > p->want) done = p->want;
    char left[32] = "time left unknown";
    if (done > 0) {
        double s = elapsed / (double)done * (double)(p->want - done);
        if (s < 1) snprintf(left, sizeof left, "under 1 s left");
        else snprintf(left, sizeof left, "about %.0f s left", s);
    }
    printf("\r  run: stride %ld of %d, %.2f s simulated, %s   ", done, p->want, d->t - p->sim0, left);
    fflush(stdout);
    p->shown = 1;
}

static void progress_clear(run_progress *p)
{
    if (!p->shown) return;
    printf("\r\033[K");
    fflush(stdout);
}

/* ---- gait._run ------------------------------------------------------------- */

typedef struct {
    gait_data *d;
    gait_stride *strides;
    trace_buf tb;
    run_progress pr;
} run_res;

static int run_res_gc(lua_State *L)
{
    run_res *rr = luaL_checkudata(L, 1, "gait.runbuf");
    gait_data_free(rr->d);
    free(rr->strides);
    free(rr->tb.buf);
    memset(rr, 0, sizeof *rr);
    return 0;
}


/* The run's and its measures' options from the table at O (gait.run's,
 * less the trace and the progress line), checked. */
void lgait_read_measured_opts(lua_State *L, int O, const char *where, gait_measured_opts *mo)
{
    char err[200];
    gait_measured_defaults(mo);
    gait_run_opts *o = &mo->run;
    /* Range checks before the cast: (int)1e10 is undefined behaviour. */
    double ns = num(L, O, where, "strides", 0, GAIT_DEFAULT_STRIDES), nst = num(L, O, where, "settle", 0, GAIT_DEFAULT_SETTLE);
    if (!(ns >= 3 && ns <= 100000 && ns == floor(ns)))
        lgait_error(L, "%s: strides: expected a whole number from 3 to 100000, got %.15g", where, ns);
    if (!(nst >= 0 && nst <= 100000 && nst == floor(nst)))
        lgait_error(L, "%s: settle: expected a whole number from 0 to 100000, got %.15g", where, nst);
    o->strides = (int)ns;
    o->settle = (int)nst;
    o->max_time = num(L, O, where, "max_time", 0, o->max_time);
    o->pitch_limit = num(L, O, where, "pitch_limit", 0, o->pitch_limit);
    o->energy_tolerance = num(L, O, where, "energy_tolerance", 0, o->energy_tolerance);
    mo->efficiency = num(L, O, where, "efficiency", 0, mo->efficiency);
    lua_getfield(L, O, "disturb");
    if (lua_istable(L, -1)) {
        int t = lua_gettop(L);
        double at = num(L, t, "disturb", "at_stride", 0, 0);
        if (!(at >= 0 && at <= 1e6 && at == floor(at)))
            lgait_error(L, "disturb: at_stride: expected a whole number from 0 to 1000000, got %.15g", at);
        o->disturb_stride = (int)at;
        o->disturb_time = num(L, t, "disturb", "at_time", 0, -1);
        o->disturb_ground = num(L, t, "disturb", "ground_stiffness", 1, 1);
        if (!(o->disturb_ground > 0))
            lgait_error(L, "disturb: ground_stiffness: expected a positive factor, got %g", o->disturb_ground);
    }
    lua_pop(L, 1);
    lua_getfield(L, O, "integrator");
    const char *integ = luaL_optstring(L, -1, "rk4");
    if (strcmp(integ, "rk4") == 0) mo->integrator = GAIT_RK4;
    else if (strcmp(integ, "adaptive") == 0) mo->integrator = GAIT_ADAPTIVE;
    else lgait_error(L, "%s: integrator: expected \"rk4\" or \"adaptive\", got '%s'", where, integ);
    lua_pop(L, 1);
    mo->dt = num(L, O, where, "dt", 0, mo->dt);
    mo->tolerance = num(L, O, where, "tolerance", 0, mo->tolerance);
    /* Every run ends: at most GAIT_MAX_STEPS steps, whether max_time is
     * given or not (the step checked first, as the core checks it). */
    if (mo->dt >= GAIT_MIN_DT && mo->dt <= GAIT_MAX_DT) {
        if (isinf(o->max_time) && o->max_time > 0) o->max_time = GAIT_MAX_STEPS * mo->dt;
        else if (!(o->max_time > 0) || o->max_time / mo->dt > GAIT_MAX_STEPS)
            lgait_error(L, "%s: max_time: expected a positive time of at most 1e9 steps "
                        "(1e9 * dt = %g s), got %g s", where, GAIT_MAX_STEPS * mo->dt, o->max_time);
    }
    if (gait_measured_validate(mo, err, sizeof err)) lgait_error(L, "%s: %s", where, err);
}

/* A run's data and stride buffer (cap records), owned by a userdata left
 * on the stack. */
static run_res *new_runbuf(lua_State *L, const gait_model *m, int cap)
{
    run_res *rr = lgait_new_owned(L, sizeof *rr, "gait.runbuf", run_res_gc);
    rr->d = gait_data_new(m);
    rr->strides = calloc((size_t)cap, sizeof *rr->strides);
    if (!rr->d || !rr->strides) luaL_error(L, "run: out of memory");
    return rr;
}

gait_data *lgait_new_runbuf(lua_State *L, const gait_model *m, int cap, gait_stride **strides)
{
    run_res *rr = new_runbuf(L, m, cap);
    *strides = rr->strides;
    return rr->d;
}

/* The result table of a finished run (gait._run's, without its trace). */
void lgait_push_run_result(lua_State *L, const gait_model *m, const gait_controller *c, const char *gname,
                           const gait_measured *r, const gait_data *d, int settle)
{
    if (r->run.status == GAIT_RUN_INTERRUPTED) lgait_consume_interrupt(L);
    lua_createtable(L, 0, 32);
    lua_pushstring(L, gait_run_status_name(r->run.status)); lua_setfield(L, -2, "status");
    if (r->run.reason[0]) { lua_pushstring(L, r->run.reason); lua_setfield(L, -2, "reason"); }
    lua_pushstring(L, gname); lua_setfield(L, -2, "gait");
    lua_pushstring(L, c->impl->name); lua_setfield(L, -2, "controller");
    const char *cerr = lgait_controller_error(c);
    if (cerr) { lua_pushstring(L, cerr); lua_setfield(L, -2, "error"); }
    lgait_setnum(L, "time", r->run.time);
    lgait_setnum(L, "energy_error", r->run.energy_error);
    lua_pushinteger(L, settle); lua_setfield(L, -2, "settle");
    lua_pushinteger(L, d->steps); lua_setfield(L, -2, "steps");
    lgait_setnum(L, "dt", d->dt);
    lua_createtable(L, r->run.nstride, 0);
    for (int i = 0; i < r->run.nstride; i++) {
        lgait_push_stride(L, &r->run.strides[i]);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "strides");
    lua_pushinteger(L, r->n); lua_setfield(L, -2, "measured");
    if (r->have_measures) lgait_push_measures(L, &r->measures, c->p.gait);
    lua_pushboolean(L, r->periodic);
    lua_setfield(L, -2, "periodic");
    lua_createtable(L, 0, 3);
    lgait_setnum(L, "height", r->p[0]); lgait_setnum(L, "speed", r->p[1]); lgait_setnum(L, "pitch", r->p[2]);
    lua_setfield(L, -2, "p_values");
    lua_createtable(L, 0, 3);
    lgait_setnum(L, "height", r->change[0]); lgait_setnum(L, "speed", r->change[1]); lgait_setnum(L, "pitch", r->change[2]);
    lua_setfield(L, -2, "changes");
    lgait_push_state(L, m, d->q, d->qd);
    lua_setfield(L, -2, "state");
}

/* gait._run(model, "trot"|"gallop", params, opts) -> result table */
static int l_run(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname;
    gait_ctrl_params p;
    gait_controller *c = lgait_controller_args(L, "run", m, &gname, &p);
    const int P = 3, O = 4;
    char err[200];

    gait_measured_opts mo;
    lgait_read_measured_opts(L, O, "run", &mo);
    gait_run_opts *o = &mo.run;
    int cap = o->settle + o->strides + 1;
    run_res *rr = new_runbuf(L, m, cap);
    gait_data *d = rr->d;

    gait_start st;
    lgait_read_start(L, P, gname, &st);
    st.speed = num(L, O, "run", "start_speed", 0, st.speed);
    gait_controller_start(c, m, d, &st);
    /* A full starting state (a limit cycle's run_state) replaces the start. */
    lua_getfield(L, O, "state");
    if (!lua_isnil(L, -1)) lgait_apply_run_state(L, lua_gettop(L), m, c, d);
    lua_pop(L, 1);

    lua_getfield(L, O, "trace");
    /* trace = true: every step end (event-cut steps too); a number: that
     * interval, at least a step. */
    double sample = -1;
    int every_step = 0;
    if (lua_isnumber(L, -1)) sample = lua_tonumber(L, -1);
    else if (lua_toboolean(L, -1)) { sample = 0; every_step = 1; }
    else if (!lua_isnil(L, -1) && !lua_isboolean(L, -1)) return lgait_error(L, "run: trace: expected true or an interval in s, got %s", luaL_typename(L, -1));
    lua_pop(L, 1);
    if (!every_step && sample != -1 && !(sample > 0 && isfinite(sample)))
        return lgait_error(L, "run: trace: expected true or a positive interval in s, got %g", sample);
    double trace_bytes = num(L, O, "run", "trace_bytes", 0, 256.0 * 1048576);
    if (!(trace_bytes >= 1048576 && trace_bytes <= 1e15))
        return lgait_error(L, "run: trace_bytes: expected a number of bytes from 2^20 to 1e15, got %g", trace_bytes);
    if (every_step || sample > 0) {
        rr->tb.max_bytes = (size_t)trace_bytes;
        rr->tb.ncol = trace_cols(m);
        rr->tb.c = c;
        o->sample = sample_row;
        o->sample_ctx = &rr->tb;
        o->sample_dt = every_step ? 0 : fmax(sample, mo.dt);
    }

    lua_getfield(L, O, "progress");
    if (!lua_isnil(L, -1)) {
        double after = lua_tonumber(L, -1);
        if (!lua_isnumber(L, -1) || !(after >= 0 && isfinite(after)))
            return lgait_error(L, "run: progress: expected a time >= 0 s, got %s", luaL_tolstring(L, -1, NULL));
        run_progress *pr = &rr->pr;
        pr->tb = o->sample ? &rr->tb : NULL;
        pr->c = c;
        pr->after = after;
        pr->t0 = wall_now();
        pr->next = pr->t0;
        pr->sim0 = d->t;
        pr->want = o->settle + o->strides;
        pr->events0 = c->stride_events;
        o->sample = progress_sample;
        o->sample_ctx = pr;
        /* Without a trace, a look at the clock every 10 ms simulated. */
        if (!pr->tb) o->sample_dt = fmax(0.01, mo.dt);
    }
    lua_pop(L, 1);

    d->interrupt = &lgait_interrupted;
    gait_measured r;
    int rc = gait_run_measured(m, d, c, &mo, rr->strides, cap, &r, err, sizeof err);
    progress_clear(&rr->pr);
    if (rc) return lgait_error(L, "run: %s", err);
    if (rr->tb.failed == 1) return luaL_error(L, "run: out of memory for the trace");
    if (rr->tb.failed == 2)
        return lgait_error(L, "run: trace: the trace reached its cap (trace_bytes = %.0f bytes, %zu rows "
                           "to %.6g s): sample less often (trace = an interval in s) or raise trace_bytes",
                           trace_bytes, rr->tb.rows, rr->tb.rows ? rr->tb.buf[(rr->tb.rows - 1) * rr->tb.ncol] : 0.0);
    lgait_push_run_result(L, m, c, gname, &r, d, o->settle);
    if (every_step || sample > 0) {
        push_run_trace(L, m, &rr->tb);
        lua_setfield(L, -2, "_trace");
    }
    return 1;
}

void lgait_open_run(lua_State *L)
{
    lua_pushcfunction(L, l_run);
    lua_setfield(L, -2, "_run");
    lua_pushnumber(L, GAIT_ENERGY_TOLERANCE);
    lua_setfield(L, -2, "energy_tolerance");
}
