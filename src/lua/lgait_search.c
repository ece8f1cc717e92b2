/*
 * lgait_search.c: gait._search (the genetic algorithm over a quadruped's
 * parameters, driven by lua/gait/search.lua), gait._refine (the simplex
 * from a given set, lua/gait/refine.lua), and gait._ga_test and
 * gait._refine_test (the same algorithms on known test functions, for
 * their own tests).
 */
#include <limits.h>
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lua/lgait.h"

static double opt_num(lua_State *L, int t, const char *key, double dflt)
{
    return lgait_number_field(L, t, "search", key, 0, dflt);
}

static int opt_int(lua_State *L, int t, const char *key, int dflt, int lo, int hi)
{
    double v = opt_num(L, t, key, dflt);
    if (v != floor(v) || v < lo || v > hi)
        return lgait_error(L, "search: %s: expected a whole number from %d to %d, got %g", key, lo, hi, v);
    return (int)v;
}

static void read_vector(lua_State *L, int idx, const char *name, double *v, int n)
{
    luaL_checktype(L, idx, LUA_TTABLE);
    if ((int)luaL_len(L, idx) != n) lgait_error(L, "search: %s: expected %d numbers, got %d", name, n, (int)luaL_len(L, idx));
    for (int i = 0; i < n; i++) {
        lua_geti(L, idx, i + 1);
        int ok;
        v[i] = lua_tonumberx(L, -1, &ok);
        if (!ok || !isfinite(v[i])) lgait_error(L, "search: %s[%d]: expected a finite number", name, i + 1);
        lua_pop(L, 1);
    }
}

/* A whole number that fits an int; its range is the core's to check. */
static int opt_whole(lua_State *L, int t, const char *where, const char *key, int dflt)
{
    double v = lgait_number_field(L, t, where, key, 0, dflt);
    if (v != floor(v) || v < INT_MIN || v > INT_MAX)
        return lgait_error(L, "%s: %s: expected a whole number, got %g", where, key, v);
    return (int)v;
}

/* The GA options of the table at t, read and not judged: gait_ga_validate
 * (the core's) judges them once the ranges are in. */
static void read_ga(lua_State *L, int t, const char *where, gait_ga_opts *o)
{
    gait_ga_defaults(o);
    o->population = opt_whole(L, t, where, "population", o->population);
    o->generations = opt_whole(L, t, where, "generations", o->generations);
    o->elite = opt_whole(L, t, where, "elite", o->elite);
    o->tournament = opt_whole(L, t, where, "tournament", o->tournament);
    o->crossover = lgait_number_field(L, t, where, "crossover", 0, o->crossover);
    o->mutation = lgait_number_field(L, t, where, "mutation", 0, o->mutation);
    o->sigma = lgait_number_field(L, t, where, "sigma", 0, o->sigma);
    /* The seed is an unsigned long to the core: a negative one has no
     * value there to judge. */
    const int seed = opt_whole(L, t, where, "seed", 1);
    if (seed < 0) lgait_error(L, "%s: seed: expected a whole number from 0 to %d, got %d", where, INT_MAX, seed);
    o->seed = (unsigned long)seed;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    o->threads = opt_whole(L, t, where, "threads",
                           cores < 1 ? 1 : cores > GAIT_GA_MAX_THREADS ? GAIT_GA_MAX_THREADS : (int)cores);
    o->target = lgait_number_field(L, t, where, "target", 0, -INFINITY);
    o->stall = opt_whole(L, t, where, "stall", 0);
    o->stop_after = opt_whole(L, t, where, "stop_after", 0);
    lua_getfield(L, t, "checkpoint");
    o->checkpoint = lua_isstring(L, -1) ? lua_tostring(L, -1) : NULL;  /* kept by the table */
    lua_pop(L, 1);
    lua_getfield(L, t, "resume");
    o->resume = lua_toboolean(L, -1);
    lua_pop(L, 1);
}

/* Judges the options read, ranges included, before anything is sized by
 * them. */
static void check_ga(lua_State *L, const char *where, const gait_ga_opts *o)
{
    char err[256];
    if (gait_ga_validate(o, err, sizeof err) != GAIT_OK) lgait_error(L, "%s: %s", where, err);
}

/* What the progress line remembers between generations. */
typedef struct {
    int generation;           /* the last one shown (0: none yet) */
    double elapsed;           /* s at it */
    double per_generation;    /* s: a running mean that weighs recent generations */
} search_progress;

/* Progress on stderr, one updating line, when stderr is a terminal.  The
 * time left comes from the generations' recent durations: the mean over
 * all of them (elapsed / generation) lagged behind a search whose
 * generations slow down as more of the population survives to run every
 * stride (it stayed at 16 s from generation 3 to 5), and counted the
 * generations of a resumed checkpoint as if this process had run them. */
static void progress_line(void *ctx, const gait_ga_progress *p)
{
    search_progress *sp = ctx;
    double rate = p->elapsed > 0 ? p->evaluations / p->elapsed : 0;
    if (sp->generation > 0 && p->generation > sp->generation) {
        double g = (p->elapsed - sp->elapsed) / (p->generation - sp->generation);
        sp->per_generation = sp->per_generation > 0 ? 0.5 * sp->per_generation + 0.5 * g : g;
    }
    sp->generation = p->generation;
    sp->elapsed = p->elapsed;
    char left[40] = "time left unknown";
    double s = sp->per_generation * (p->generations - p->generation);
    if (sp->per_generation > 0)
        snprintf(left, sizeof left, s < 1 ? "under 1 s left" : "about %.0f s left", s);
    fprintf(stderr, "\rsearch: generation %d/%d  best %.6g  mean %.4g  %.1f eval/s  %s   ",
            p->generation, p->generations, p->best, p->mean, rate, left);
    if (p->generation == p->generations) fputc('\n', stderr);
    fflush(stderr);
}

static void push_history(lua_State *L, const gait_ga_result *r)
{
    static const char *const names[3] = {"best", "mean", "spread"};
    lua_createtable(L, 0, 3);
    for (int k = 0; k < 3; k++) {
        lua_createtable(L, r->history_len, 0);
        for (int g = 0; g < r->history_len; g++) {
            lua_pushnumber(L, r->history[3 * g + k]);
            lua_rawseti(L, -2, g + 1);
        }
        lua_setfield(L, -2, names[k]);
    }
}

static const char *const status_names[] = {"done", "target", "stalled", "interrupted", "paused"};

static void push_result(lua_State *L, const gait_ga_result *r, int n)
{
    lua_createtable(L, 0, 10);
    lua_pushstring(L, status_names[r->status]); lua_setfield(L, -2, "status");
    lua_pushnumber(L, r->best_cost); lua_setfield(L, -2, "cost");
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; k++) { lua_pushnumber(L, r->best[k]); lua_rawseti(L, -2, k + 1); }
    lua_setfield(L, -2, "best");
    lua_pushinteger(L, r->generations); lua_setfield(L, -2, "generations");
    lua_pushinteger(L, r->resumed_from); lua_setfield(L, -2, "resumed_from");
    lua_pushinteger(L, r->evaluations); lua_setfield(L, -2, "evaluations");
    lua_pushnumber(L, r->wall); lua_setfield(L, -2, "wall_time");
    lua_pushnumber(L, r->cpu); lua_setfield(L, -2, "cpu_time");
    push_history(L, r);
    lua_setfield(L, -2, "history");
}

/* Scratch owned by a userdata, so an error anywhere frees it. */
typedef struct {
    gait_evaluator *ev[GAIT_GA_MAX_THREADS];
    gait_evaluator_group *grp[GAIT_GA_MAX_THREADS];
    int nev, ngrp;
    double *buf, *hist;
} search_scratch;

static void free_evaluators(search_scratch *s)
{
    for (int i = 0; i < s->nev; i++) gait_evaluator_free(s->ev[i]);
    for (int i = 0; i < s->ngrp; i++) gait_evaluator_group_free(s->grp[i]);
    s->nev = s->ngrp = 0;
}

static int scratch_gc(lua_State *L)
{
    search_scratch *s = luaL_checkudata(L, 1, "gait.searchbuf");
    free_evaluators(s);
    free(s->buf);
    free(s->hist);
    s->buf = s->hist = NULL;
    return 0;
}

static search_scratch *new_scratch(lua_State *L)
{
    return lgait_new_owned(L, sizeof(search_scratch), "gait.searchbuf", scratch_gc);
}

/* opts.controller (the gait table's, found by lua/gait/problem.lua): a
 * controller written in Lua, its added parameters read from the gait table
 * (argument 3), and a Lua state of its own for each evaluator, loading the
 * file opts.controller_path.  What this pushes stays on the stack for the
 * call. */
static void read_controller(lua_State *L, const char *fn, const char *gname, int O, gait_objective *obj)
{
    lua_getfield(L, O, "controller");
    if (lua_isnil(L, -1)) { lua_pop(L, 1); return; }
    if (!lua_istable(L, -1)) lgait_field_error(L, fn, "controller", "a controller (gait.controller)", -1);
    lua_getfield(L, O, "controller_path");
    const char *path = lua_tostring(L, -1);
    if (!path)
        lgait_error(L, "%s: %s.controller: a search loads its controller in each thread's own Lua state, "
                       "so it must be the path of a .lua file, not a name registered in this state", fn, gname);
    const gait_action_host *host = lgait_lua_controller(L, -2, 3, &obj->impl);   /* pushes its host */
    lgait_read_added_params(L, 3, gname, obj->impl, host, &obj->base);
    obj->hosts = lgait_host_factory(L, path, 3, obj->impl);
}

/* The objective of gait._search, gait._refine and gait._evaluate from their
 * arguments: (model, gait, params, names, ..., opts), opts at index O.
 * Returns the number of parameters. */
static int read_objective(lua_State *L, const char *fn, int O, gait_objective *obj)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname = luaL_checkstring(L, 2);
    if (strcmp(gname, "trot") && strcmp(gname, "gallop"))
        return luaL_error(L, "%s: gait: expected \"trot\" or \"gallop\", got '%s'", fn, gname);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 4, LUA_TTABLE);
    luaL_checktype(L, O, LUA_TTABLE);
    int n = (int)luaL_len(L, 4);
    if (n < 1 || n > GAIT_MAX_PARAMS)
        return lgait_error(L, "%s: params: expected 1 to %d parameters, got %d", fn, GAIT_MAX_PARAMS, n);

    memset(obj, 0, sizeof *obj);
    obj->m = m;
    lgait_read_ctrl_params(L, 3, gname, &obj->base);
    lgait_read_start(L, 3, gname, &obj->start);
    read_controller(L, fn, gname, O, obj);
    for (int k = 0; k < n; k++) {
        lua_geti(L, 4, k + 1);
        const char *name = lua_tostring(L, -1);
        if (!name || gait_param_lookup_impl(name, obj->impl, &obj->ref[k]) != GAIT_OK)
            return lgait_error(L, "%s: params: unknown parameter '%s'%s", fn, name ? name : "?",
                               name && strncmp(name, "controller_params.", 18) == 0
                                   ? (obj->impl ? " (not one the controller declares)" : " (the gait names no controller)")
                                   : "");
        lua_pop(L, 1);
    }
    obj->n = n;
    gait_measured_defaults(&obj->measure);
    obj->measure.run.strides = opt_int(L, O, "strides", GAIT_DEFAULT_STRIDES, 3, 100000);
    obj->measure.run.settle = opt_int(L, O, "settle", GAIT_DEFAULT_SETTLE, 0, 100000);
    obj->measure.run.pitch_limit = opt_num(L, O, "pitch_limit", GAIT_DEFAULT_PITCH_LIMIT);
    obj->measure.dt = opt_num(L, O, "dt", GAIT_DEFAULT_DT);
    char err[200];
    if (gait_measured_validate(&obj->measure, err, sizeof err)) return lgait_error(L, "%s: %s", fn, err);
    obj->fore_stiffness = lgait_number_field(L, O, fn, "fore_stiffness", 1, 0);
    obj->hind_stiffness = lgait_number_field(L, O, fn, "hind_stiffness", 1, 0);
    obj->target_speed = opt_num(L, O, "target_speed", 0);
    obj->target_k_leg = opt_num(L, O, "target_k_leg", 0);
    obj->w_speed = opt_num(L, O, "w_speed", 10);
    obj->w_k_leg = opt_num(L, O, "w_k_leg", 1);
    obj->interrupt = &lgait_interrupted;
    lua_getfield(L, O, "stability");
    obj->stability = lua_toboolean(L, -1);
    lua_pop(L, 1);
    lua_getfield(L, O, "strict");
    obj->strict = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return n;
}

static int opt_quiet(lua_State *L, int t)
{
    lua_getfield(L, t, "quiet");
    int quiet = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return quiet;
}

/* gait._search(model, gait, params, names, lo, hi, opts) */
static int l_search(lua_State *L)
{
    gait_objective obj;
    const int n = read_objective(L, "gait.search", 7, &obj), O = 7;
    gait_ga_opts o;
    read_ga(L, O, "gait.search", &o);
    search_scratch *sc = new_scratch(L);
    sc->buf = malloc((size_t)(4 * n) * sizeof *sc->buf);
    if (!sc->buf) return luaL_error(L, "search: out of memory");
    double *lo = sc->buf, *hi = lo + n, *start = hi + n, *best = start + n;
    read_vector(L, 5, "lo", lo, n);
    read_vector(L, 6, "hi", hi, n);
    lua_getfield(L, O, "start");
    if (lua_istable(L, -1)) { read_vector(L, lua_gettop(L), "start", start, n); o.start = start; }
    lua_pop(L, 1);
    o.n = n;
    o.lo = lo;
    o.hi = hi;
    lua_getfield(L, O, "tag");
    o.tag = lua_isstring(L, -1) ? lua_tostring(L, -1) : "";
    lua_pop(L, 1);
    lua_getfield(L, O, "force");
    o.force = lua_toboolean(L, -1);
    lua_pop(L, 1);
    /* The test hook (lgait_files.c): every checkpoint write of this
     * search fails half-way through a kilobyte, as on a full disk. */
    o.fail_after = lgait_take_write_failure(L, 1024);
    search_progress sp = {0, 0, 0};
    if (!opt_quiet(L, O) && isatty(STDERR_FILENO)) { o.progress = progress_line; o.progress_ctx = &sp; }
    o.interrupt = &lgait_interrupted;
    lgait_mpi_split(&o);
    check_ga(L, "gait.search", &o);
    sc->hist = malloc((size_t)(3 * o.generations) * sizeof *sc->hist);
    if (!sc->hist) return luaL_error(L, "search: out of memory");

    /* opts.batch (default true): each thread's candidates run in lanes of
     * one batch, a group of up to three batch widths at a time (a run that
     * ends early leaves its lane to the next; the fewer groups, the fewer
     * ends of groups with lanes idle: 5 % faster than two widths in the
     * bench's generation of 24).  A Lua controller's runs go one
     * by one: its host decides on its own state. */
    lua_getfield(L, O, "batch");
    const int batch = (lua_isnil(L, -1) || lua_toboolean(L, -1)) && !obj.hosts;
    lua_pop(L, 1);
    int widths[8];
    const int group = batch && gait_batch_widths(widths, 8) > 1 ? 3 * widths[0] : 0;
    for (int t = 0; t < o.threads; t++) {
        char why[600];
        if (group) {
            sc->grp[t] = gait_evaluator_group_new(&obj, group, 0, why, sizeof why);
            if (!sc->grp[t]) return lgait_error(L, "gait.search: %s", why);
            sc->ngrp = t + 1;
        } else {
            sc->ev[t] = gait_evaluator_new(&obj, why, sizeof why);
            if (!sc->ev[t]) return lgait_error(L, "gait.search: %s", why);
            sc->nev = t + 1;
        }
    }
    if (group) {
        o.cost_many = gait_objective_costs;
        o.group = group;
    }
    gait_ga_result r;
    memset(&r, 0, sizeof r);
    r.best = best;
    r.history = sc->hist;
    char err[1024];
    lgait_interrupted = 0;
    int rc = gait_ga_run(&o, gait_objective_cost, group ? (void **)sc->grp : (void **)sc->ev, &r, err, sizeof err);
    if (r.status == GAIT_GA_INTERRUPTED) lgait_consume_interrupt(L);
    /* The evaluators' own Lua states (a Lua controller's) go now, not at
     * the next collection. */
    free_evaluators(sc);
    if (rc != GAIT_OK) return lgait_error(L, "gait.search: %s", err);
    push_result(L, &r, n);
    return 1;
}

/* Local-refinement options from the table at t. */
static void read_refine(lua_State *L, int t, gait_refine_opts *o)
{
    gait_refine_defaults(o);
    o->step = lgait_number_field(L, t, "refine", "step", 0, o->step);
    o->tolerance = lgait_number_field(L, t, "refine", "tolerance", 0, o->tolerance);
    o->target = lgait_number_field(L, t, "refine", "target", 0, o->target);
    double e = lgait_number_field(L, t, "refine", "evaluations", 0, o->max_evaluations);
    if (e != floor(e) || e < 1 || e > 1e7)
        lgait_error(L, "refine: evaluations: expected a whole number from 1 to 10000000, got %g", e);
    o->max_evaluations = (int)e;
}

static void push_refine_result(lua_State *L, const gait_refine_result *r, int n)
{
    static const char *const names[] = {"done", "target", "converged", "interrupted"};
    lua_createtable(L, 0, 8);
    lua_pushstring(L, names[r->status]); lua_setfield(L, -2, "status");
    lua_pushnumber(L, r->best_cost); lua_setfield(L, -2, "cost");
    lua_pushnumber(L, r->start_cost); lua_setfield(L, -2, "start_cost");
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; k++) { lua_pushnumber(L, r->best[k]); lua_rawseti(L, -2, k + 1); }
    lua_setfield(L, -2, "best");
    lua_pushinteger(L, r->iterations); lua_setfield(L, -2, "iterations");
    lua_pushinteger(L, r->evaluations); lua_setfield(L, -2, "evaluations");
    lua_pushnumber(L, r->wall); lua_setfield(L, -2, "wall_time");
}

/* lo, hi, start and the optional steps of a refinement, n each, into buf
 * (5 n); returns the steps or NULL. */
static const double *read_box(lua_State *L, int lo_idx, int hi_idx, int opts, double *buf, int n)
{
    read_vector(L, lo_idx, "lo", buf, n);
    read_vector(L, hi_idx, "hi", buf + n, n);
    lua_getfield(L, opts, "start");
    read_vector(L, lua_gettop(L), "start", buf + 2 * n, n);
    lua_pop(L, 1);
    lua_getfield(L, opts, "steps");
    const double *steps = NULL;
    if (!lua_isnil(L, -1)) { read_vector(L, lua_gettop(L), "steps", buf + 3 * n, n); steps = buf + 3 * n; }
    lua_pop(L, 1);
    return steps;
}

/* gait._refine(model, gait, params, names, lo, hi, opts): opts.start is
 * required; opts.threads are the certificate's (the evaluations run one
 * at a time). */
static int l_refine(lua_State *L)
{
    gait_objective obj;
    const int n = read_objective(L, "refine", 7, &obj), O = 7;
    gait_refine_opts o;
    read_refine(L, O, &o);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    obj.cycle_threads = opt_int(L, O, "threads", cores > 0 ? (int)cores : 1, 1, 16);
    search_scratch *sc = new_scratch(L);
    sc->buf = malloc((size_t)(5 * n) * sizeof *sc->buf);
    if (!sc->buf) return luaL_error(L, "refine: out of memory");
    o.steps = read_box(L, 5, 6, O, sc->buf, n);
    o.n = n;
    o.lo = sc->buf;
    o.hi = sc->buf + n;
    o.start = sc->buf + 2 * n;
    o.interrupt = &lgait_interrupted;
    char why[600];
    sc->ev[0] = gait_evaluator_new(&obj, why, sizeof why);
    if (!sc->ev[0]) return lgait_error(L, "refine: %s", why);
    sc->nev = 1;
    gait_refine_result r;
    memset(&r, 0, sizeof r);
    r.best = sc->buf + 4 * n;
    char err[256];
    lgait_interrupted = 0;
    int rc = gait_refine_run(&o, gait_objective_cost, sc->ev[0], &r, err, sizeof err);
    if (r.status == GAIT_REFINE_INTERRUPTED) lgait_consume_interrupt(L);
    if (rc != GAIT_OK) return lgait_error(L, "refine: %s", err);
    push_refine_result(L, &r, n);
    return 1;
}

/* ---- known test functions -------------------------------------------------- */

typedef struct { int fn; const double *shift; atomic_long calls; } testfn;

static double test_cost(void *ctx, const double *x, int n)
{
    testfn *f = ctx;
    atomic_fetch_add(&f->calls, 1);
    double c = 0;
    if (f->fn == 0) {
        for (int k = 0; k < n; k++) c += (x[k] - f->shift[k]) * (x[k] - f->shift[k]);
    } else {
        for (int k = 0; k + 1 < n; k++) {
            double a = x[k] - f->shift[k] + 1, b = x[k + 1] - f->shift[k + 1] + 1;
            c += 100 * (b - a * a) * (b - a * a) + (1 - a) * (1 - a);
        }
    }
    return c;
}

/* The known function of a test call (the table at 1): its index in
 * test_cost, and its dimension n, the length of `shift`, which is left on
 * the stack. */
static int read_test_fn(lua_State *L, const char *where, int max_n, int *n)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    lua_getfield(L, 1, "fn");
    const char *fn = luaL_checkstring(L, -1);
    int which = strcmp(fn, "sphere") == 0 ? 0 : strcmp(fn, "rosenbrock") == 0 ? 1 : -1;
    if (which < 0) return luaL_error(L, "%s: fn: expected \"sphere\" or \"rosenbrock\", got '%s'", where, fn);
    lua_pop(L, 1);
    lua_getfield(L, 1, "shift");
    *n = lua_istable(L, -1) ? (int)luaL_len(L, -1) : 0;
    if (*n < 1 || *n > max_n) return luaL_error(L, "%s: shift: expected 1 to %d numbers", where, max_n);
    return which;
}

/* gait._ga_test{fn = "sphere"|"rosenbrock", shift = {...}, lo = {...}, hi = {...}, ...}:
 * minimum 0 at x = shift. */
static int l_ga_test(lua_State *L)
{
    int n;
    const int which = read_test_fn(L, "ga_test", 64, &n), sh = lua_gettop(L);
    gait_ga_opts o;
    read_ga(L, 1, "ga_test", &o);
    search_scratch *sc = new_scratch(L);
    sc->buf = malloc((size_t)(4 * n) * sizeof *sc->buf);
    if (!sc->buf) return luaL_error(L, "ga_test: out of memory");
    double *shift = sc->buf, *lo = shift + n, *hi = lo + n, *best = hi + n;
    read_vector(L, sh, "shift", shift, n);
    lua_getfield(L, 1, "lo"); read_vector(L, lua_gettop(L), "lo", lo, n); lua_pop(L, 1);
    lua_getfield(L, 1, "hi"); read_vector(L, lua_gettop(L), "hi", hi, n); lua_pop(L, 1);
    lua_getfield(L, 1, "tag");
    o.tag = lua_isstring(L, -1) ? lua_tostring(L, -1) : which ? "rosenbrock" : "sphere";
    lua_pop(L, 1);
    o.n = n;
    o.lo = lo;
    o.hi = hi;
    lgait_mpi_split(&o);
    check_ga(L, "ga_test", &o);
    sc->hist = malloc((size_t)(3 * o.generations) * sizeof *sc->hist);
    if (!sc->hist) return luaL_error(L, "ga_test: out of memory");
    testfn f = {which, shift, 0};
    void *ctx[GAIT_GA_MAX_THREADS];
    for (int t = 0; t < GAIT_GA_MAX_THREADS; t++) ctx[t] = &f;
    gait_ga_result r;
    memset(&r, 0, sizeof r);
    r.best = best;
    r.history = sc->hist;
    char err[256];
    if (gait_ga_run(&o, test_cost, ctx, &r, err, sizeof err) != GAIT_OK) return lgait_error(L, "ga_test: %s", err);
    push_result(L, &r, n);
    lua_pushinteger(L, o.parts); /* the ranks that shared the generations */
    lua_setfield(L, -2, "ranks");
    lua_pushinteger(L, (lua_Integer)atomic_load(&f.calls)); /* the cost's calls, this rank's */
    lua_setfield(L, -2, "calls");
    return 1;
}

/* gait._refine_test{fn = "sphere"|"rosenbrock", shift, lo, hi, start, step,
 * steps, evaluations, tolerance, target}: the simplex on the same known
 * functions. */
static int l_refine_test(lua_State *L)
{
    int n;
    const int which = read_test_fn(L, "refine_test", GAIT_MAX_PARAMS, &n), sh = lua_gettop(L);
    gait_refine_opts o;
    read_refine(L, 1, &o);
    search_scratch *sc = new_scratch(L);
    sc->buf = malloc((size_t)(6 * n) * sizeof *sc->buf);
    if (!sc->buf) return luaL_error(L, "refine_test: out of memory");
    double *shift = sc->buf + 5 * n;
    read_vector(L, sh, "shift", shift, n);
    lua_getfield(L, 1, "lo");
    int lo_idx = lua_gettop(L);
    lua_getfield(L, 1, "hi");
    o.steps = read_box(L, lo_idx, lo_idx + 1, 1, sc->buf, n);
    o.n = n;
    o.lo = sc->buf;
    o.hi = sc->buf + n;
    o.start = sc->buf + 2 * n;
    testfn f = {which, shift, 0};
    gait_refine_result r;
    memset(&r, 0, sizeof r);
    r.best = sc->buf + 4 * n;
    char err[256];
    if (gait_refine_run(&o, test_cost, &f, &r, err, sizeof err) != GAIT_OK) return lgait_error(L, "refine_test: %s", err);
    push_refine_result(L, &r, n);
    return 1;
}

/* gait._evaluate(model, gait, params, names, x, opts) -> the objective's
 * evaluation of the one candidate x: cost, status, reason, measures, ...
 * (the search's view of a candidate, for comparing it with gait.run). */
static int l_evaluate(lua_State *L)
{
    gait_objective obj;
    const int n = read_objective(L, "evaluate", 6, &obj);
    search_scratch *sc = new_scratch(L);
    sc->buf = malloc((size_t)n * sizeof *sc->buf);
    if (!sc->buf) return luaL_error(L, "evaluate: out of memory");
    read_vector(L, 5, "x", sc->buf, n);
    char why[600];
    sc->ev[0] = gait_evaluator_new(&obj, why, sizeof why);
    if (!sc->ev[0]) return lgait_error(L, "evaluate: %s", why);
    sc->nev = 1;
    gait_evaluation ev;
    int rc = gait_evaluate(sc->ev[0], sc->buf, &ev);
    if (rc == GAIT_ENOMEM) return luaL_error(L, "evaluate: out of memory");
    lua_createtable(L, 0, 40);
    lua_pushnumber(L, ev.cost); lua_setfield(L, -2, "cost");
    lua_pushboolean(L, rc == GAIT_OK); lua_setfield(L, -2, "in_domain");
    lua_pushstring(L, gait_run_status_name(ev.status)); lua_setfield(L, -2, "status");
    if (ev.reason[0]) { lua_pushstring(L, ev.reason); lua_setfield(L, -2, "reason"); }
    lua_pushinteger(L, ev.strides); lua_setfield(L, -2, "strides");
    if (ev.have_measures) lgait_push_measures(L, &ev.measures, obj.base.gait);
    lua_pushboolean(L, ev.periodic); lua_setfield(L, -2, "periodic");
    lua_pushnumber(L, ev.variation); lua_setfield(L, -2, "variation");
    lua_pushboolean(L, ev.valid); lua_setfield(L, -2, "judged_valid");
    lua_pushnumber(L, ev.margin_cost); lua_setfield(L, -2, "margin_cost");
    if (obj.stability && !isnan(ev.max_multiplier)) { lua_pushnumber(L, ev.max_multiplier); lua_setfield(L, -2, "max_multiplier"); }
    return 1;
}

void lgait_open_search(lua_State *L)
{
    lua_pushcfunction(L, l_search);
    lua_setfield(L, -2, "_search");
    lua_pushcfunction(L, l_evaluate);
    lua_setfield(L, -2, "_evaluate");
    lua_pushcfunction(L, l_ga_test);
    lua_setfield(L, -2, "_ga_test");
    lua_pushcfunction(L, l_refine);
    lua_setfield(L, -2, "_refine");
    lua_pushcfunction(L, l_refine_test);
    lua_setfield(L, -2, "_refine_test");
}
