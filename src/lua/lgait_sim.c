/*
 * lgait_sim.c: m:simulate{...}, a passive (uncontrolled) run of a model,
 * sampled into a trace of states, energies, momenta and foot forces.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lua/lgait.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Columns of one trace row, in order. */
enum { C_T, C_KIN, C_POT, C_ELA, C_E, C_PX, C_PY, C_L, C_CX, C_CY, C_FIXED };

static int ncols(const gait_model *m) { return C_FIXED + 2 * m->nq + 2 * m->nfoot; }

static void record(const gait_model *m, gait_data *d, double *row)
{
    gait_energy e;
    double p[3], c[2];
    gait_energy_of(m, d, &e);
    gait_momentum(m, d, p);
    gait_com(m, d, c, NULL);
    row[C_T] = d->t;
    row[C_KIN] = e.kinetic;
    row[C_POT] = e.gravity;
    row[C_ELA] = e.springs + e.ground;
    row[C_E] = e.total;
    row[C_PX] = p[0]; row[C_PY] = p[1]; row[C_L] = p[2];
    row[C_CX] = c[0]; row[C_CY] = c[1];
    double *r = row + C_FIXED;
    memcpy(r, d->q, (size_t)m->nq * sizeof *r);
    memcpy(r + m->nq, d->qd, (size_t)m->nq * sizeof *r);
    /* Forces of the state just recorded, not of the last trial stage. */
    gait_forward(m, d, d->t, d->q, d->qd, d->qdd);
    for (int f = 0; f < m->nfoot; f++) {
        r[2 * m->nq + 2 * f] = d->contact[f].force[0];
        r[2 * m->nq + 2 * f + 1] = d->contact[f].force[1];
    }
}

static void push_trace(lua_State *L, const gait_model *m, const double *buf, int nrow)
{
    const int nc = ncols(m);
    static const struct { const char *name; int col; } fixed[] = {
        {"t", C_T}, {"kinetic", C_KIN}, {"potential", C_POT}, {"elastic", C_ELA},
        {"energy", C_E}, {"momentum_x", C_PX}, {"momentum_y", C_PY},
        {"angular_momentum", C_L}, {"com_x", C_CX}, {"com_y", C_CY},
    };
    lua_createtable(L, 0, 16);
    for (size_t k = 0; k < sizeof fixed / sizeof fixed[0]; k++) {
        lgait_push_column(L, buf, (size_t)nrow, (size_t)nc, (size_t)fixed[k].col);
        lua_setfield(L, -2, fixed[k].name);
    }
    lgait_set_state_columns(L, m, buf, (size_t)nrow, (size_t)nc, C_FIXED, C_FIXED + 2 * (size_t)m->nq);
}

/* The data of a run, freed by __gc even when the run raises. */
typedef struct { gait_data *d; } ldata;

static int ldata_gc(lua_State *L)
{
    ldata *ld = luaL_checkudata(L, 1, "gait.data");
    gait_data_free(ld->d);
    ld->d = NULL;
    return 0;
}

int lgait_simulate(lua_State *L)
{
    /* options first: once held, the model's stack has no "none" above it */
    if (!lua_istable(L, 2)) {
        if (!luaL_testudata(L, 1, LGAIT_MODEL)) lgait_checkmodel(L, 1);
        lgait_field_error(L, "m:simulate", "options", "a table {duration=, dt=, state=, ...}", 2);
    }
    const gait_model *m = lgait_checkmodel(L, 1);
    const int opt = 2;

    ldata *ld = lgait_new_owned(L, sizeof *ld, "gait.data", ldata_gc);
    ld->d = gait_data_new(m);
    if (!ld->d) return luaL_error(L, "simulate: out of memory");
    gait_data *d = ld->d;

    lua_getfield(L, opt, "state");
    if (!lua_isnil(L, -1)) lgait_read_state(L, -1, m, d->q, d->qd);
    lua_pop(L, 1);
    lua_getfield(L, opt, "ground");
    if (lua_istable(L, -1)) lgait_read_ground(L, lua_gettop(L), &d->ground);
    else if (lua_isboolean(L, -1) && !lua_toboolean(L, -1)) d->ground.enabled = 0;
    lua_pop(L, 1);

    double duration = lgait_number_field(L, opt, "simulate", "duration", 1, 0);
    if (!(duration > 0) || duration > 1e6)
        return lgait_error(L, "simulate: duration: expected a positive number of seconds (at most 1e6), got %g", duration);
    lua_getfield(L, opt, "integrator");
    const char *integ = luaL_optstring(L, -1, "rk4");
    if (strcmp(integ, "rk4") == 0) d->integrator = GAIT_RK4;
    else if (strcmp(integ, "adaptive") == 0) d->integrator = GAIT_ADAPTIVE;
    else return luaL_error(L, "simulate: integrator: expected \"rk4\" or \"adaptive\", got '%s'", integ);
    lua_pop(L, 1);
    double dflt_dt = d->integrator == GAIT_RK4 ? GAIT_DEFAULT_DT : fmin(0.01, duration);
    d->dt = lgait_number_field(L, opt, "simulate", "dt", 0, dflt_dt);
    if (!(d->dt > 0) || d->dt > duration)
        return lgait_error(L, "simulate: dt: expected a step in (0, duration = %g], got %g", duration, d->dt);
    if (duration / d->dt > 1e9)
        return lgait_error(L, "simulate: dt: expected at most 1e9 steps, got %g s / %g s", duration, d->dt);
    d->tolerance = lgait_number_field(L, opt, "simulate", "tolerance", 0, 1e-10);
    if (!(d->tolerance > 0) || d->tolerance >= 1)
        return lgait_error(L, "simulate: tolerance: expected a number in (0, 1), got %g", d->tolerance);
    double sample = lgait_number_field(L, opt, "simulate", "sample", 0, fmax(d->dt, duration / 1000));
    if (!(sample > 0))
        return lgait_error(L, "simulate: sample: expected a positive interval, got %g", sample);
    if (sample < d->dt) sample = d->dt;

    long nsample = (long)floor(duration / sample + 1e-9);
    if (nsample > 10000000)
        return lgait_error(L, "simulate: sample: expected at most 1e7 samples, got %ld", nsample);
    const int nc = ncols(m);
    double *buf = lua_newuserdatauv(L, (size_t)(nsample + 2) * (size_t)nc * sizeof *buf, 0);

    d->interrupt = &lgait_interrupted;
    double t0 = now();
    int nrow = 0, rc = GAIT_OK;
    record(m, d, buf + (size_t)nrow++ * (size_t)nc);
    for (long k = 1; k <= nsample + 1 && rc == GAIT_OK; k++) {
        double target = k <= nsample ? (double)k * sample : duration;
        if (target <= d->t) continue;
        rc = gait_advance(m, d, target);
        if (rc == GAIT_OK || rc == GAIT_EINTERRUPTED) {
            record(m, d, buf + (size_t)nrow++ * (size_t)nc);
            if (!isfinite(buf[(size_t)(nrow - 1) * (size_t)nc + C_E])) rc = GAIT_EDIVERGED;
        }
    }
    double wall = now() - t0;

    lua_createtable(L, 0, 12);
    const char *status = "ok";
    char reason[128] = "";
    if (rc == GAIT_EDIVERGED) {
        status = "diverged";
        snprintf(reason, sizeof reason, "state not finite at t = %.6g s", d->t);
    } else if (rc == GAIT_EINTERRUPTED) {
        status = "interrupted";
        snprintf(reason, sizeof reason, "interrupted at t = %.6g s", d->t);
        lgait_consume_interrupt(L);
    } else if (rc != GAIT_OK) {
        return luaL_error(L, "simulate: out of memory");
    }
    lua_pushstring(L, status); lua_setfield(L, -2, "status");
    if (reason[0]) { lua_pushstring(L, reason); lua_setfield(L, -2, "reason"); }
    lua_pushnumber(L, d->t); lua_setfield(L, -2, "time");
    lua_pushnumber(L, wall); lua_setfield(L, -2, "wall_time");
    lua_pushinteger(L, d->steps); lua_setfield(L, -2, "steps");
    lua_pushinteger(L, d->evaluations); lua_setfield(L, -2, "evaluations");
    lua_pushinteger(L, d->events); lua_setfield(L, -2, "events");
    lua_pushnumber(L, d->dt); lua_setfield(L, -2, "dt");
    lua_pushstring(L, integ); lua_setfield(L, -2, "integrator");
    lgait_push_state(L, m, d->q, d->qd);
    lua_setfield(L, -2, "state");
    lua_createtable(L, m->nfoot, 0);
    for (int f = 0; f < m->nfoot; f++) {
        const gait_contact *c = &d->contact[f];
        lua_createtable(L, 0, 4);
        lua_pushboolean(L, c->active); lua_setfield(L, -2, "active");
        lua_pushinteger(L, c->events); lua_setfield(L, -2, "touchdowns");
        if (c->events) { lua_pushnumber(L, c->touchdown_time); lua_setfield(L, -2, "touchdown"); }
        if (c->events && !c->active) { lua_pushnumber(L, c->liftoff_time); lua_setfield(L, -2, "liftoff"); }
        lua_rawseti(L, -2, f + 1);
    }
    lua_setfield(L, -2, "contacts");
    push_trace(L, m, buf, nrow);
    lua_setfield(L, -2, "_trace");
    luaL_setmetatable(L, LGAIT_RUN);
    gait_data_free(ld->d);
    ld->d = NULL;
    return 1;
}

static void checkrun(lua_State *L)
{
    if (!lua_getmetatable(L, 1)) luaL_typeerror(L, 1, LGAIT_RUN);
    luaL_getmetatable(L, LGAIT_RUN);
    if (!lua_rawequal(L, -1, -2)) luaL_typeerror(L, 1, LGAIT_RUN);
    lua_pop(L, 2);
}

static int r_trace(lua_State *L)
{
    checkrun(L);
    lua_getfield(L, 1, "_trace");
    return 1;
}

static int r_tostring(lua_State *L)
{
    checkrun(L);
    lua_getfield(L, 1, "status");
    lua_getfield(L, 1, "time");
    lua_getfield(L, 1, "steps");
    lua_getfield(L, 1, "wall_time");
    lua_getfield(L, 1, "integrator");
    char buf[200];
    snprintf(buf, sizeof buf, "gait.simulation: %s, %.4g s simulated in %lld steps (%s), %.3g s wall",
             lua_tostring(L, -5), lua_tonumber(L, -4), (long long)lua_tointeger(L, -3),
             lua_tostring(L, -1), lua_tonumber(L, -2));
    lua_pushstring(L, buf);
    return 1;
}

void lgait_open_sim(lua_State *L)
{
    luaL_newmetatable(L, LGAIT_RUN);
    lua_pushcfunction(L, r_tostring);
    lua_setfield(L, -2, "__tostring");
    lua_newtable(L);
    lua_pushcfunction(L, r_trace);
    lua_setfield(L, -2, "trace");
    lua_setfield(L, -2, "__index");
    lua_pop(L, 1);
}
