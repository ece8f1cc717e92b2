/*
 * lgait_run.c: controlled runs of a quadruped model (gait._run, used by
 * gait.run in lua/gait/run.lua) and the measures of recorded strides
 * (gait.measure, which also takes strides constructed by hand).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* ---- pushing results ------------------------------------------------------- */

static void setnum(lua_State *L, const char *k, double v)
{
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
}

static void setnum_array(lua_State *L, const char *k, const double *v, int n)
{
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, v[i]);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, k);
}

static void push_stride(lua_State *L, const gait_stride *s)
{
    lua_createtable(L, 0, 10);
    setnum(L, "t0", s->t0); setnum(L, "t1", s->t1);
    setnum(L, "x0", s->x0); setnum(L, "x1", s->x1);
    setnum(L, "speed", s->speed); setnum(L, "height", s->height);
    setnum(L, "pitch", s->pitch); setnum(L, "peak_force", s->peak_force);
    setnum(L, "peak_force_ground", s->peak_force_ground);
    setnum(L, "aerial_time", s->aerial_time);
    setnum(L, "positive_work", s->positive_work);
    setnum(L, "aerial_fraction", s->t1 > s->t0 ? s->aerial_time / (s->t1 - s->t0) : NAN);
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_record *r = &s->leg[l];
        lua_createtable(L, 0, 10);
        lua_pushboolean(L, r->landed); lua_setfield(L, -2, "landed");
        setnum(L, "touchdown", r->touchdown);
        if (r->liftoff >= 0) setnum(L, "liftoff", r->liftoff);
        setnum(L, "contact_time", r->contact_time);
        setnum(L, "peak_force", r->peak_force);
        setnum(L, "peak_force_ground", r->peak_force_ground);
        setnum(L, "dy", r->dy);
        setnum(L, "angle_touchdown", r->angle_touchdown);
        setnum(L, "excursion", r->excursion);
        setnum(L, "length_touchdown", r->length_touchdown);
        setnum(L, "length_rate_touchdown", r->length_rate_touchdown);
        setnum(L, "swing_depth", r->swing_depth);
        setnum(L, "touchdown_depth", r->touchdown_depth);
        lua_pushboolean(L, r->retracting); lua_setfield(L, -2, "retracting");
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "legs");
}

static void push_gallop_class(lua_State *L, const gait_gallop_class *gc)
{
    lua_createtable(L, 0, 10);
    lua_pushboolean(L, gc->gallop); lua_setfield(L, -2, "gallop");
    lua_pushboolean(L, gc->running); lua_setfield(L, -2, "running");
    lua_pushboolean(L, gc->flight); lua_setfield(L, -2, "flight");
    lua_pushboolean(L, gc->order); lua_setfield(L, -2, "order");
    lua_pushboolean(L, gc->gaps); lua_setfield(L, -2, "gaps");
    lua_pushboolean(L, gc->lags); lua_setfield(L, -2, "lags");
    setnum(L, "duty_max", gc->duty_max);
    setnum(L, "flight_min", gc->flight_min);
    setnum(L, "gap_min", gc->gap_min);
    setnum(L, "lag_min", gc->lag_min);
}

/* Measures into the table on top; gait-specific ones only for their gait. */
void lgait_push_measures(lua_State *L, const gait_measures *me, gait_gait g)
{
    setnum(L, "speed", me->speed);
    setnum(L, "stride_time", me->stride_time);
    setnum(L, "stride_frequency", me->stride_frequency);
    setnum(L, "contact_time", me->contact_time);
    setnum(L, "peak_force", me->peak_force);
    setnum(L, "peak_force_ground", me->peak_force_ground);
    setnum(L, "cot", me->cot);
    setnum(L, "cot_work", me->cot_work);
    setnum(L, "positive_work", me->positive_work);
    setnum(L, "aerial_fraction", me->aerial_fraction);
    setnum_array(L, "duty_factor", me->duty_factor, GAIT_NLEG);
    setnum_array(L, "stance_time", me->stance_time, GAIT_NLEG);
    setnum_array(L, "swing_time", me->swing_time, GAIT_NLEG);
    setnum_array(L, "leg_angle_touchdown", me->touchdown_angle, GAIT_NLEG);
    setnum_array(L, "footfall_phase", me->footfall_phase, GAIT_NLEG);
    /* Footfall order: legs sorted by phase. */
    int order[GAIT_NLEG] = {0, 1, 2, 3};
    for (int i = 1; i < GAIT_NLEG; i++)
        for (int j = i; j > 0 && me->footfall_phase[order[j]] < me->footfall_phase[order[j - 1]]; j--) {
            int t = order[j]; order[j] = order[j - 1]; order[j - 1] = t;
        }
    lua_createtable(L, GAIT_NLEG, 0);
    for (int i = 0; i < GAIT_NLEG; i++) {
        lua_pushinteger(L, order[i] + 1);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "footfall_order");
    if (g == GAIT_TROT) {
        setnum(L, "k_leg", me->k_leg);
        setnum(L, "k_vert", me->k_vert);
        setnum(L, "k_leg_ground", me->k_leg_ground);
        setnum(L, "k_vert_ground", me->k_vert_ground);
        setnum(L, "touchdown_angle", me->theta);
        setnum(L, "dy", me->dy);
        setnum(L, "dl", me->dl);
    } else {
        setnum(L, "hind_excursion", me->hind_excursion);
        setnum(L, "fore_duty_factor", me->fore_duty_factor);
        setnum(L, "force_per_weight", me->force_per_weight);
        setnum(L, "force_per_weight_ground", me->force_per_weight_ground);
    }
    lua_createtable(L, 0, 5);
    lua_pushboolean(L, me->valid); lua_setfield(L, -2, "valid");
    lua_pushboolean(L, me->touchdowns_retracting); lua_setfield(L, -2, "touchdowns_retracting");
    lua_pushboolean(L, me->period2); lua_setfield(L, -2, "period2");
    lua_createtable(L, 0, 3);
    setnum(L, "height", me->alternation[0]); setnum(L, "speed", me->alternation[1]);
    setnum(L, "pitch", me->alternation[2]);
    lua_setfield(L, -2, "alternation");
    lua_pushboolean(L, me->full_length); lua_setfield(L, -2, "full_length");
    setnum(L, "length_error", me->length_error);
    lua_pushboolean(L, me->clearance); lua_setfield(L, -2, "clearance");
    setnum(L, "swing_depth", me->swing_depth);
    setnum(L, "touchdown_depth", me->touchdown_depth);
    if (g == GAIT_TROT) setnum(L, "pair_phase", me->pair_phase);
    else {
        lua_pushboolean(L, me->distinct_footfalls); lua_setfield(L, -2, "distinct_footfalls");
        lua_pushboolean(L, me->gallop_order); lua_setfield(L, -2, "gallop_order");
        push_gallop_class(L, &me->gallop);
        lua_setfield(L, -2, "gallop");
    }
    lua_pushboolean(L, me->landing); lua_setfield(L, -2, "landing");
    setnum(L, "length_rate_max", me->length_rate_max);
    lua_pushboolean(L, me->valid_strict); lua_setfield(L, -2, "valid_strict");
    lua_setfield(L, -2, "validity");
    lua_pushboolean(L, me->valid);
    lua_setfield(L, -2, "valid");
    lua_pushboolean(L, me->valid_strict);
    lua_setfield(L, -2, "valid_strict");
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

/* ---- gait._run ------------------------------------------------------------- */

typedef struct {
    gait_data *d;
    gait_stride *strides;
    trace_buf tb;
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
    gait_measured_defaults(&mo);
    gait_run_opts *o = &mo.run;
    /* Range checks before the cast: (int)1e10 is undefined behaviour. */
    double ns = num(L, O, "run", "strides", 0, GAIT_DEFAULT_STRIDES), nst = num(L, O, "run", "settle", 0, GAIT_DEFAULT_SETTLE);
    if (!(ns >= 3 && ns <= 100000 && ns == floor(ns)))
        return lgait_error(L, "run: strides: expected a whole number from 3 to 100000, got %.15g", ns);
    if (!(nst >= 0 && nst <= 100000 && nst == floor(nst)))
        return lgait_error(L, "run: settle: expected a whole number from 0 to 100000, got %.15g", nst);
    o->strides = (int)ns;
    o->settle = (int)nst;
    o->max_time = num(L, O, "run", "max_time", 0, o->max_time);
    o->pitch_limit = num(L, O, "run", "pitch_limit", 0, o->pitch_limit);
    o->energy_tolerance = num(L, O, "run", "energy_tolerance", 0, o->energy_tolerance);
    mo.efficiency = num(L, O, "run", "efficiency", 0, mo.efficiency);
    lua_getfield(L, O, "disturb");
    if (lua_istable(L, -1)) {
        int t = lua_gettop(L);
        double at = num(L, t, "disturb", "at_stride", 0, 0);
        if (!(at >= 0 && at <= 1e6 && at == floor(at)))
            return lgait_error(L, "disturb: at_stride: expected a whole number from 0 to 1000000, got %.15g", at);
        o->disturb_stride = (int)at;
        o->disturb_time = num(L, t, "disturb", "at_time", 0, -1);
        o->disturb_ground = num(L, t, "disturb", "ground_stiffness", 1, 1);
        if (!(o->disturb_ground > 0))
            return lgait_error(L, "disturb: ground_stiffness: expected a positive factor, got %g", o->disturb_ground);
    }
    lua_pop(L, 1);
    lua_getfield(L, O, "integrator");
    const char *integ = luaL_optstring(L, -1, "rk4");
    if (strcmp(integ, "rk4") == 0) mo.integrator = GAIT_RK4;
    else if (strcmp(integ, "adaptive") == 0) mo.integrator = GAIT_ADAPTIVE;
    else return luaL_error(L, "run: integrator: expected \"rk4\" or \"adaptive\", got '%s'", integ);
    lua_pop(L, 1);
    mo.dt = num(L, O, "run", "dt", 0, mo.dt);
    mo.tolerance = num(L, O, "run", "tolerance", 0, mo.tolerance);
    /* Every run ends: at most GAIT_MAX_STEPS steps, whether max_time is
     * given or not (the step checked first, as the core checks it). */
    if (mo.dt >= GAIT_MIN_DT && mo.dt <= GAIT_MAX_DT) {
        if (isinf(o->max_time) && o->max_time > 0) o->max_time = GAIT_MAX_STEPS * mo.dt;
        else if (!(o->max_time > 0) || o->max_time / mo.dt > GAIT_MAX_STEPS)
            return lgait_error(L, "run: max_time: expected a positive time of at most 1e9 steps "
                               "(1e9 * dt = %g s), got %g s", GAIT_MAX_STEPS * mo.dt, o->max_time);
    }
    if (gait_measured_validate(&mo, err, sizeof err)) return lgait_error(L, "run: %s", err);

    run_res *rr = lua_newuserdatauv(L, sizeof *rr, 0);
    memset(rr, 0, sizeof *rr);
    if (luaL_newmetatable(L, "gait.runbuf")) {
        lua_pushcfunction(L, run_res_gc);
        lua_setfield(L, -2, "__gc");
    }
    lua_setmetatable(L, -2);
    rr->d = gait_data_new(m);
    int cap = o->settle + o->strides + 1;
    rr->strides = calloc((size_t)cap, sizeof *rr->strides);
    if (!rr->d || !rr->strides) return luaL_error(L, "run: out of memory");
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

    d->interrupt = &lgait_interrupted;
    gait_measured r;
    if (gait_run_measured(m, d, c, &mo, rr->strides, cap, &r, err, sizeof err)) return lgait_error(L, "run: %s", err);
    if (rr->tb.failed == 1) return luaL_error(L, "run: out of memory for the trace");
    if (rr->tb.failed == 2)
        return lgait_error(L, "run: trace: the trace reached its cap (trace_bytes = %.0f bytes, %zu rows "
                           "to %.6g s): sample less often (trace = an interval in s) or raise trace_bytes",
                           trace_bytes, rr->tb.rows, rr->tb.rows ? rr->tb.buf[(rr->tb.rows - 1) * rr->tb.ncol] : 0.0);
    if (r.run.status == GAIT_RUN_INTERRUPTED) lgait_consume_interrupt(L);

    lua_createtable(L, 0, 32);
    lua_pushstring(L, gait_run_status_name(r.run.status)); lua_setfield(L, -2, "status");
    if (r.run.reason[0]) { lua_pushstring(L, r.run.reason); lua_setfield(L, -2, "reason"); }
    lua_pushstring(L, gname); lua_setfield(L, -2, "gait");
    lua_pushstring(L, c->impl->name); lua_setfield(L, -2, "controller");
    const char *cerr = lgait_controller_error(c);
    if (cerr) { lua_pushstring(L, cerr); lua_setfield(L, -2, "error"); }
    setnum(L, "time", r.run.time);
    setnum(L, "energy_error", r.run.energy_error);
    lua_pushinteger(L, o->settle); lua_setfield(L, -2, "settle");
    lua_pushinteger(L, d->steps); lua_setfield(L, -2, "steps");
    setnum(L, "dt", d->dt);
    lua_createtable(L, r.run.nstride, 0);
    for (int i = 0; i < r.run.nstride; i++) {
        push_stride(L, &r.run.strides[i]);
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "strides");
    lua_pushinteger(L, r.n); lua_setfield(L, -2, "measured");
    if (r.have_measures) lgait_push_measures(L, &r.measures, p.gait);
    lua_pushboolean(L, r.periodic);
    lua_setfield(L, -2, "periodic");
    lua_createtable(L, 0, 3);
    setnum(L, "height", r.p[0]); setnum(L, "speed", r.p[1]); setnum(L, "pitch", r.p[2]);
    lua_setfield(L, -2, "p_values");
    lua_createtable(L, 0, 3);
    setnum(L, "height", r.change[0]); setnum(L, "speed", r.change[1]); setnum(L, "pitch", r.change[2]);
    lua_setfield(L, -2, "changes");
    lgait_push_state(L, m, d->q, d->qd);
    lua_setfield(L, -2, "state");
    if (every_step || sample > 0) {
        push_run_trace(L, m, &rr->tb);
        lua_setfield(L, -2, "_trace");
    }
    return 1;
}

/* ---- gait.measure ---------------------------------------------------------- */

static double fld(lua_State *L, int t, const char *where, const char *k, int req)
{
    return lgait_number_field(L, t, where, k, req, 0);
}

/* The stride records in the list at index 1 (as gait.run gives them, or
 * made by hand), in a userdata left on the stack; L0 is the default leg
 * length at touchdown. */
static gait_stride *read_strides(lua_State *L, double L0, int *count)
{
    lua_Integer len = luaL_len(L, 1);
    if (len > 100000) lgait_error(L, "measure: strides: expected at most 100000 records, got %lld", (long long)len);
    int n = (int)len;
    *count = n;
    gait_stride *s = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *s, 0);
    memset(s, 0, (size_t)(n > 0 ? n : 1) * sizeof *s);
    for (int i = 0; i < n; i++) {
        lua_geti(L, 1, i + 1);
        int t = lua_gettop(L);
        char where[48];
        snprintf(where, sizeof where, "strides[%d]", i + 1);
        if (!lua_istable(L, t)) lgait_field_error(L, "measure", where, "a stride record (table)", t);
        gait_stride *st = &s[i];
        st->t0 = fld(L, t, where, "t0", 1);
        st->t1 = fld(L, t, where, "t1", 1);
        st->speed = fld(L, t, where, "speed", 1);
        st->height = fld(L, t, where, "height", 0);
        st->pitch = fld(L, t, where, "pitch", 0);
        st->peak_force = fld(L, t, where, "peak_force", 1);
        st->peak_force_ground = lgait_number_field(L, t, where, "peak_force_ground", 0, st->peak_force);
        st->aerial_time = fld(L, t, where, "aerial_time", 0);
        st->positive_work = fld(L, t, where, "positive_work", 0);
        st->x0 = fld(L, t, where, "x0", 0);
        st->x1 = lgait_number_field(L, t, where, "x1", 0, st->x0 + st->speed * (st->t1 - st->t0));
        lua_getfield(L, t, "legs");
        if (!lua_istable(L, -1)) { lgait_error(L, "%s: legs: expected 4 leg records", where); return NULL; }
        int lt = lua_gettop(L);
        for (int l = 0; l < GAIT_NLEG; l++) {
            lua_geti(L, lt, l + 1);
            int r = lua_gettop(L);
            char lw[64];
            snprintf(lw, sizeof lw, "%s.legs[%d]", where, l + 1);
            gait_leg_record *lr = &st->leg[l];
            lr->liftoff = -1;
            if (lua_istable(L, r)) {
                lua_getfield(L, r, "landed");
                lr->landed = lua_isnil(L, -1) ? 1 : lua_toboolean(L, -1);
                lua_pop(L, 1);
                lr->touchdown = fld(L, r, lw, "touchdown", 1);
                lr->liftoff = lgait_number_field(L, r, lw, "liftoff", 0, -1);
                lr->contact_time = lr->liftoff >= 0 ? lr->liftoff - lr->touchdown : 0;
                lr->peak_force = fld(L, r, lw, "peak_force", 0);
                lr->peak_force_ground = lgait_number_field(L, r, lw, "peak_force_ground", 0, lr->peak_force);
                lr->dy = fld(L, r, lw, "dy", 0);
                lr->angle_touchdown = fld(L, r, lw, "angle_touchdown", 0);
                lr->excursion = fld(L, r, lw, "excursion", 0);
                lr->length_touchdown = lgait_number_field(L, r, lw, "length_touchdown", 0, L0);
                lr->length_rate_touchdown = fld(L, r, lw, "length_rate_touchdown", 0);
                lr->swing_depth = fld(L, r, lw, "swing_depth", 0);
                lr->touchdown_depth = fld(L, r, lw, "touchdown_depth", 0);
                lua_getfield(L, r, "retracting");
                lr->retracting = lua_isnil(L, -1) ? 1 : lua_toboolean(L, -1);
                lua_pop(L, 1);
            }
            lua_pop(L, 1);
        }
        lua_pop(L, 2);
    }
    return s;
}

/* gait.measure(strides, {gait=, leg_length=, mass=, gravity=}) -> measures */
static int l_measure(lua_State *L)
{
    if (!lua_istable(L, 1)) lgait_field_error(L, "gait.measure", "strides", "a list of stride records", 1);
    if (!lua_istable(L, 2))
        lgait_field_error(L, "gait.measure", "options", "a table {gait=, leg_length=, mass=, gravity=}", 2);
    lua_getfield(L, 2, "gait");
    const char *gname = luaL_optstring(L, -1, "trot");
    lua_pop(L, 1);
    gait_gait g = strcmp(gname, "gallop") == 0 ? GAIT_GALLOP : GAIT_TROT;
    double L0 = fld(L, 2, "measure", "leg_length", 1);
    double mass = fld(L, 2, "measure", "mass", 1);
    double grav = lgait_number_field(L, 2, "measure", "gravity", 0, GAIT_DEFAULT_GRAVITY);
    double eff = lgait_number_field(L, 2, "measure", "efficiency", 0, GAIT_DEFAULT_EFFICIENCY);
    int n;
    gait_stride *s = read_strides(L, L0, &n);
    gait_measures me;
    char err[200];
    if (gait_measure(s, n, g, L0, mass, grav, eff, &me, err, sizeof err)) return lgait_error(L, "measure: %s", err);
    lua_createtable(L, 0, 24);
    lgait_push_measures(L, &me, g);
    double pv[3], ch[3];
    int per = gait_periodicity(s, n, GAIT_PERIODIC_ALPHA, GAIT_PERIODIC_REL_TOL, pv, ch);
    lua_pushboolean(L, per == 1);
    lua_setfield(L, -2, "periodic");
    lua_createtable(L, 0, 3);
    setnum(L, "height", pv[0]); setnum(L, "speed", pv[1]); setnum(L, "pitch", pv[2]);
    lua_setfield(L, -2, "p_values");
    return 1;
}

/* gait.classify_gallop(strides, {duty_max=, flight_min=, gap_min=, lag_min=})
 * -> the verdict of gait_classify_gallop, the rule's defaults where absent */
static int l_classify_gallop(lua_State *L)
{
    if (!lua_istable(L, 1)) lgait_field_error(L, "gait.classify_gallop", "strides", "a list of stride records", 1);
    gait_gallop_rule rule;
    gait_gallop_rule_defaults(&rule);
    if (!lua_isnoneornil(L, 2)) {
        if (!lua_istable(L, 2))
            lgait_field_error(L, "gait.classify_gallop", "rule", "a table {duty_max=, flight_min=, gap_min=, lag_min=}", 2);
        rule.duty_max = lgait_number_field(L, 2, "rule", "duty_max", 0, rule.duty_max);
        rule.flight_min = lgait_number_field(L, 2, "rule", "flight_min", 0, rule.flight_min);
        rule.gap_min = lgait_number_field(L, 2, "rule", "gap_min", 0, rule.gap_min);
        rule.lag_min = lgait_number_field(L, 2, "rule", "lag_min", 0, rule.lag_min);
    }
    int n;
    gait_stride *s = read_strides(L, 1, &n);
    if (n < 1) return lgait_error(L, "classify_gallop: strides: expected at least 1, got %d", n);
    gait_gallop_class gc;
    gait_classify_gallop(s, n, &rule, &gc);
    push_gallop_class(L, &gc);
    return 1;
}

/* gait.cot_taylor(mass, speed) -> J/(kg m), Taylor, Heglund & Maloiy (1982) */
static int l_cot_taylor(lua_State *L)
{
    if (lua_type(L, 1) != LUA_TNUMBER) lgait_field_error(L, "gait.cot_taylor", "mass", "a mass in kg", 1);
    if (lua_type(L, 2) != LUA_TNUMBER) lgait_field_error(L, "gait.cot_taylor", "speed", "a speed in m/s", 2);
    double cot;
    char err[160];
    if (gait_cot_taylor(lua_tonumber(L, 1), lua_tonumber(L, 2), &cot, err, sizeof err))
        return lgait_error(L, "gait.cot_taylor: %s", err);
    lua_pushnumber(L, cot);
    return 1;
}

/* gait.core._positive_work(t, p) -> the integral of max(p, 0) over the
 * samples p[i] at times t[i], the rule a run applies between step ends
 * (gait_positive_work_step); for tests of that rule. */
static int l_positive_work(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_Integer n = luaL_len(L, 1);
    if (luaL_len(L, 2) != n) return lgait_error(L, "_positive_work: p: expected %lld samples, got %lld",
                                               (long long)n, (long long)luaL_len(L, 2));
    double w = 0, t0 = 0, p0 = 0;
    for (lua_Integer i = 1; i <= n; i++) {
        lua_geti(L, 1, i);
        lua_geti(L, 2, i);
        double t = luaL_checknumber(L, -2), p = luaL_checknumber(L, -1);
        lua_pop(L, 2);
        if (i > 1) w += gait_positive_work_step(p0, p, t - t0);
        t0 = t;
        p0 = p;
    }
    lua_pushnumber(L, w);
    return 1;
}

void lgait_open_run(lua_State *L)
{
    lua_pushcfunction(L, l_positive_work);
    lua_setfield(L, -2, "_positive_work");
    lua_pushcfunction(L, l_cot_taylor);
    lua_setfield(L, -2, "cot_taylor");
    lua_pushcfunction(L, l_classify_gallop);
    lua_setfield(L, -2, "classify_gallop");
    lua_pushcfunction(L, l_run);
    lua_setfield(L, -2, "_run");
    lua_pushcfunction(L, l_measure);
    lua_setfield(L, -2, "measure");
    lua_pushnumber(L, GAIT_ENERGY_TOLERANCE);
    lua_setfield(L, -2, "energy_tolerance");
}
