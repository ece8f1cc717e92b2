/*
 * lgait_cycle.c: limit cycles from Lua (gait._cycle and gait._cycle_hopper,
 * used by gait.cycle in lua/gait/cycle.lua), and the run state: a
 * snapshot at a section as a plain Lua table that gait.run can start from.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lua/lgait.h"

static double num(lua_State *L, int t, const char *where, const char *key, int required, double dflt)
{
    return lgait_number_field(L, t, where, key, required, dflt);
}

static int whole(lua_State *L, int t, const char *where, const char *key, int dflt, int lo, int hi)
{
    double v = num(L, t, where, key, 0, dflt);
    if (v != floor(v) || v < lo || v > hi)
        return lgait_error(L, "%s: %s: expected a whole number from %d to %d, got %g", where, key, lo, hi, v);
    return (int)v;
}

static void setnum(lua_State *L, const char *k, double v)
{
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
}

static void setbool(lua_State *L, const char *k, int v)
{
    lua_pushboolean(L, v);
    lua_setfield(L, -2, k);
}

static void push_numbers(lua_State *L, const double *v, int n)
{
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, v[i]);
        lua_rawseti(L, -2, i + 1);
    }
}

/* ---- run states ---------------------------------------------------------------- */

static const char *const leg_names[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};
static const char *const phase_names[] = {"stance", "swing", "retract"};
static const char *const section_names[] = {"default", "touchdown", "aerial", "clock"};

static void push_held(lua_State *L, const gait_controller *c);
static int sub_table(lua_State *L, int t, const char *where, const char *key, int i);

/* The snapshot as a table: gait, section, period, t, q, qd, contacts (per
 * foot: active, ghost, anchor, touchdown, liftoff), legs (phase,
 * lengthening, liftoff_angle), clock (retract per leg or false, next,
 * armed, next_pair, aerial_start). */
static void push_run_state(lua_State *L, const gait_model *m, const gait_snapshot *s)
{
    lua_createtable(L, 0, 12);
    lua_pushstring(L, s->c.p.gait == GAIT_TROT ? "trot" : "gallop");
    lua_setfield(L, -2, "gait");
    lua_pushstring(L, section_names[s->section]);
    lua_setfield(L, -2, "section");
    setnum(L, "period", s->period);
    setnum(L, "t", s->t);
    push_numbers(L, s->q, m->nq);
    lua_setfield(L, -2, "q");
    push_numbers(L, s->qd, m->nq);
    lua_setfield(L, -2, "qd");
    lua_createtable(L, GAIT_NLEG, 0);
    for (int f = 0; f < GAIT_NLEG; f++) {
        const gait_contact *c = &s->contact[f];
        lua_createtable(L, 0, 5);
        setbool(L, "active", c->active);
        setbool(L, "ghost", c->ghost);
        setnum(L, "anchor", c->anchor);
        setnum(L, "touchdown", c->touchdown_time);
        setnum(L, "liftoff", c->liftoff_time);
        lua_rawseti(L, -2, f + 1);
    }
    lua_setfield(L, -2, "contacts");
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_state *g = &s->c.leg[l];
        lua_createtable(L, 0, 4);
        lua_pushstring(L, leg_names[l]);
        lua_setfield(L, -2, "name");
        lua_pushstring(L, phase_names[g->phase]);
        lua_setfield(L, -2, "phase");
        setbool(L, "lengthening", g->lengthening);
        setnum(L, "liftoff_angle", g->liftoff_angle);
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "legs");
    lua_createtable(L, 0, 5);
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        if (s->c.t_retract[l] >= 0) lua_pushnumber(L, s->c.t_retract[l]);
        else lua_pushboolean(L, 0);
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "retract");
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        lua_pushboolean(L, s->c.armed[l]);
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "armed");
    setnum(L, "next", s->c.t_clock);
    lua_pushinteger(L, s->c.next_pair + 1);
    lua_setfield(L, -2, "next_pair");
    setnum(L, "aerial_start", s->c.aerial_start);
    lua_setfield(L, -2, "clock");
    if (s->c.host) push_held(L, &s->c);
}

/* A held-action controller's part (a Lua controller's): its per-leg
 * numbers, held actions ({kind, a, b, rest} per joint), scheduled times
 * (-1: none) and crossings ({joint, dir, at}), as held.  A run or a cycle
 * from the state goes on with them, as from the snapshot itself. */
static void push_held(lua_State *L, const gait_controller *c)
{
    const gait_action_state *h = &c->hold;
    lua_createtable(L, 0, 4);
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        push_numbers(L, c->state[l], c->impl->nstate);
        lua_rawseti(L, -2, l + 1);
    }
    lua_setfield(L, -2, "numbers");
    lua_createtable(L, GAIT_NAJ, 0);
    for (int j = 0; j < GAIT_NAJ; j++) {
        const double v[4] = {(double)h->act[j].kind, h->act[j].a, h->act[j].b, (double)h->act[j].rest};
        push_numbers(L, v, 4);
        lua_rawseti(L, -2, j + 1);
    }
    lua_setfield(L, -2, "actions");
    push_numbers(L, h->at, GAIT_ACT_NSLOT);
    lua_setfield(L, -2, "at");
    lua_createtable(L, GAIT_ACT_NSLOT, 0);
    for (int k = 0; k < GAIT_ACT_NSLOT; k++) {
        const double v[3] = {(double)h->cross_joint[k], (double)h->cross_dir[k], h->cross_at[k]};
        push_numbers(L, v, 3);
        lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, "cross");
    lua_setfield(L, -2, "held");
}

/* n numbers of row i of the list field key of table t. */
static void held_row(lua_State *L, int t, const char *key, int i, double *v, int n)
{
    char where[48];
    snprintf(where, sizeof where, "state.held.%s", key);
    int r = sub_table(L, t, where, key, 0);
    lua_geti(L, r, i + 1);
    snprintf(where, sizeof where, "state.held.%s[%d]", key, i + 1);
    if (!lua_istable(L, -1) || (int)lua_rawlen(L, -1) != n)
        lgait_error(L, "%s: expected a list of %d numbers", where, n);
    for (int k = 0; k < n; k++) {
        lua_geti(L, -1, k + 1);
        int ok;
        v[k] = lua_tonumberx(L, -1, &ok);
        if (!ok) lgait_error(L, "%s[%d]: expected a number", where, k + 1);
        lua_pop(L, 1);
    }
    lua_pop(L, 2);
}

static int whole_in(lua_State *L, double v, int lo, int hi, const char *what)
{
    if (v != floor(v) || v < lo || v > hi) lgait_error(L, "state.held: %s: expected a whole number from %d to %d, got %g", what, lo, hi, v);
    return (int)v;
}

/* The held part of a run state at idx into c (a held-action controller's). */
static void read_held(lua_State *L, int idx, gait_controller *c)
{
    lua_getfield(L, idx, "held");
    if (!lua_istable(L, -1))
        lgait_error(L, "state: held: expected the controller's held actions (a run state of a cycle under controller %s)",
                    c->impl->name);
    const int t = lua_gettop(L);
    gait_action_state *h = &c->hold;
    memset(h, 0, sizeof *h);
    for (int l = 0; l < GAIT_NLEG; l++) held_row(L, t, "numbers", l, c->state[l], c->impl->nstate);
    for (int j = 0; j < GAIT_NAJ; j++) {
        double v[4];
        held_row(L, t, "actions", j, v, 4);
        h->act[j].kind = (gait_action_kind)whole_in(L, v[0], GAIT_ACT_PASSIVE, GAIT_ACT_SPEED_AIR, "an action's kind");
        h->act[j].a = v[1];
        h->act[j].b = v[2];
        h->act[j].rest = whole_in(L, v[3], 0, 1, "an action's rest");
    }
    lgait_numbers_field(L, t, "state.held", "at", h->at, GAIT_ACT_NSLOT);
    for (int k = 0; k < GAIT_ACT_NSLOT; k++) {
        double v[3];
        held_row(L, t, "cross", k, v, 3);
        h->cross_joint[k] = whole_in(L, v[0], 0, GAIT_NAJ - 1, "a crossing's joint");
        h->cross_dir[k] = whole_in(L, v[1], -1, 1, "a crossing's direction");
        h->cross_at[k] = v[2];
    }
    lua_pop(L, 1);
}

static int bool_field(lua_State *L, int t, const char *where, const char *key)
{
    lua_getfield(L, t, key);
    if (!lua_isboolean(L, -1)) lgait_field_error(L, where, key, "true or false", -1);
    int v = lua_toboolean(L, -1);
    lua_pop(L, 1);
    return v;
}

static int sub_table(lua_State *L, int t, const char *where, const char *key, int i)
{
    lgait_table_field(L, t, where, key, "a table");
    if (i > 0) {
        lua_geti(L, -1, i);
        lua_remove(L, -2);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: %s[%d]: expected a table", where, key, i);
    }
    return lua_gettop(L);
}

/* Reads a run state at idx into s, on top of c (initialised with the run's
 * parameters: they are kept, the state's discrete part replaces c's). */
static void read_run_state(lua_State *L, int idx, const gait_model *m, const gait_controller *c, gait_snapshot *s)
{
    const char *W = "state";
    idx = lua_absindex(L, idx);
    if (!lua_istable(L, idx)) lgait_field_error(L, "run", "state", "a run state (c.run_state of gait.cycle)", idx);
    memset(s, 0, sizeof *s);
    s->c = *c;
    lua_getfield(L, idx, "gait");
    const char *g = lua_tostring(L, -1);
    const char *want = c->p.gait == GAIT_TROT ? "trot" : "gallop";
    if (!g || strcmp(g, want)) lgait_error(L, "state: gait: expected a %s state, got %s", want, g ? g : "none");
    lua_pop(L, 1);
    lua_getfield(L, idx, "section");
    const char *sec = lua_tostring(L, -1);
    int found = 0;
    for (int k = 1; k < 4 && sec; k++)
        if (strcmp(sec, section_names[k]) == 0) { s->section = (gait_section)k; found = 1; }
    if (!found) lgait_error(L, "state: section: expected \"touchdown\", \"aerial\" or \"clock\", got %s", sec ? sec : "none");
    lua_pop(L, 1);
    if (m->nq > GAIT_SNAP_NQ || m->nfoot != GAIT_NLEG) lgait_error(L, "state: the model is not a quadruped of gait.quadruped");
    s->nq = m->nq;
    s->t = num(L, idx, W, "t", 1, 0);
    s->period = num(L, idx, W, "period", 0, 0);
    lgait_numbers_field(L, idx, W, "q", s->q, m->nq);
    lgait_numbers_field(L, idx, W, "qd", s->qd, m->nq);
    s->ground = m->ground;
    for (int f = 0; f < GAIT_NLEG; f++) {
        int t = sub_table(L, idx, W, "contacts", f + 1);
        char where[48];
        snprintf(where, sizeof where, "state.contacts[%d]", f + 1);
        gait_contact *k = &s->contact[f];
        k->active = bool_field(L, t, where, "active");
        k->ghost = bool_field(L, t, where, "ghost");
        k->anchor = num(L, t, where, "anchor", 1, 0);
        k->touchdown_time = num(L, t, where, "touchdown", 0, 0);
        k->liftoff_time = num(L, t, where, "liftoff", 0, 0);
        lua_pop(L, 1);
        t = sub_table(L, idx, W, "legs", f + 1);
        snprintf(where, sizeof where, "state.legs[%d]", f + 1);
        gait_leg_state *ls = &s->c.leg[f];
        lua_getfield(L, t, "phase");
        const char *ph = lua_tostring(L, -1);
        int p = -1;
        for (int k2 = 0; k2 < 3 && ph; k2++) if (strcmp(ph, phase_names[k2]) == 0) p = k2;
        if (p < 0) lgait_field_error(L, where, "phase", "\"stance\", \"swing\" or \"retract\"", -1);
        lua_pop(L, 1);
        ls->phase = (gait_leg_phase)p;
        ls->lengthening = bool_field(L, t, where, "lengthening");
        ls->liftoff_angle = num(L, t, where, "liftoff_angle", 0, 0);
        ls->touchdowns = ls->bounces = 0;
        lua_pop(L, 1);
    }
    int ck = sub_table(L, idx, W, "clock", 0);
    int rt = sub_table(L, ck, "state.clock", "retract", 0);
    int at = sub_table(L, ck, "state.clock", "armed", 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        lua_geti(L, rt, l + 1);
        s->c.t_retract[l] = lua_isnumber(L, -1) ? lua_tonumber(L, -1) : -1;
        lua_pop(L, 1);
        lua_geti(L, at, l + 1);
        s->c.armed[l] = lua_toboolean(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 2);
    s->c.t_clock = num(L, ck, "state.clock", "next", 1, 0);
    int np = whole(L, ck, "state.clock", "next_pair", 1, 1, 2);
    s->c.next_pair = np - 1;
    s->c.aerial_start = num(L, ck, "state.clock", "aerial_start", 0, 0);
    s->c.stride_events = 0;
    lua_pop(L, 1);
    if (s->c.host) read_held(L, idx, &s->c);
    for (int f = 0; f < GAIT_NLEG; f++) {
        s->stretch[f] = s->contact[f].active && s->contact[f].touchdown_time != s->t;
    }
}

void lgait_apply_run_state(lua_State *L, int idx, const gait_model *m, gait_controller *c, gait_data *d)
{
    gait_snapshot *s = lua_newuserdatauv(L, sizeof *s, 0);
    read_run_state(L, idx, m, c, s);
    const double dt = d->dt;
    gait_snapshot_restore(s, m, d, c);
    d->dt = dt;
    lua_pop(L, 1);
}

/* ---- results ------------------------------------------------------------------- */

static void push_result(lua_State *L, const gait_cycle_result *r)
{
    setbool(L, "found", r->found);
    if (r->reason[0]) { lua_pushstring(L, r->reason); lua_setfield(L, -2, "reason"); }
    lua_pushinteger(L, r->n); lua_setfield(L, -2, "n");
    lua_pushinteger(L, r->iterations); lua_setfield(L, -2, "iterations");
    lua_pushinteger(L, r->jacobians); lua_setfield(L, -2, "jacobians");
    lua_pushinteger(L, r->evaluations); lua_setfield(L, -2, "evaluations");
    setnum(L, "residual", r->residual);
    setnum(L, "period", r->period);
    setnum(L, "wall_time", r->wall);
    push_numbers(L, r->x, r->n);
    lua_setfield(L, -2, "x");
    push_numbers(L, r->scale, r->n);
    lua_setfield(L, -2, "scale");
    if (r->have_multipliers) {
        lua_createtable(L, r->n, 0);
        for (int i = 0; i < r->n; i++) {
            lua_createtable(L, 0, 3);
            setnum(L, "re", r->mult_re[i]);
            setnum(L, "im", r->mult_im[i]);
            setnum(L, "modulus", r->mult_abs[i]);
            lua_rawseti(L, -2, i + 1);
        }
        lua_setfield(L, -2, "multipliers");
        setnum(L, "max_multiplier", r->max_multiplier);
        setbool(L, "stable", r->stable);
        lua_createtable(L, r->n, 0);
        for (int i = 0; i < r->n; i++) {
            push_numbers(L, r->jacobian + (size_t)i * (size_t)r->n, r->n);
            lua_rawseti(L, -2, i + 1);
        }
        lua_setfield(L, -2, "jacobian");
    } else {
        setbool(L, "stable", 0);
    }
}

static void read_shoot(lua_State *L, int O, gait_shoot_opts *s)
{
    gait_shoot_defaults(s);
    s->max_iter = whole(L, O, "cycle", "max_iter", s->max_iter, 0, 1000);
    s->tol = num(L, O, "cycle", "tolerance", 0, s->tol);
    s->fd_step = num(L, O, "cycle", "fd_step", 0, s->fd_step);
    s->threads = whole(L, O, "cycle", "threads", s->threads, 1, 16);
    lua_getfield(L, O, "multipliers");
    if (!lua_isnil(L, -1)) {
        const char *v = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
        if (v && strcmp(v, "central") == 0) s->multipliers = GAIT_MULTIPLIERS_CENTRAL;
        else if (v && strcmp(v, "one-sided") == 0) s->multipliers = GAIT_MULTIPLIERS_ONE_SIDED;
        else
            lgait_error(L, "cycle: opts.multipliers: expected \"central\" or \"one-sided\", got %s",
                        v ? v : luaL_typename(L, -1));
    }
    lua_pop(L, 1);
    s->interrupt = &lgait_interrupted;
}

/* gait._cycle(model, "trot"|"gallop", params, opts) -> result table */
static int l_cycle(lua_State *L)
{
    const gait_model *m = lgait_checkmodel(L, 1);
    const char *gname;
    gait_ctrl_params p;
    gait_controller *c = lgait_controller_args(L, "cycle", m, &gname, &p);
    const int P = 3, O = 4;
    char err[200];

    gait_cycle_opts o;
    gait_cycle_defaults(&o);
    read_shoot(L, O, &o.shoot);
    lua_getfield(L, O, "state");
    int has_state = !lua_isnil(L, -1);
    lua_pop(L, 1);
    o.settle = whole(L, O, "cycle", "settle", has_state ? 0 : 10, has_state ? 0 : 1, 100000);
    o.returns = whole(L, O, "cycle", "returns", 1, 1, 8);
    o.check_strides = whole(L, O, "cycle", "check_strides", o.check_strides, 0, 1000);
    lua_getfield(L, O, "batch");
    o.no_batch = !lua_isnil(L, -1) && !lua_toboolean(L, -1);
    lua_pop(L, 1);
    o.dt = num(L, O, "cycle", "dt", 0, o.dt);
    o.pitch_limit = num(L, O, "cycle", "pitch_limit", 0, o.pitch_limit);
    lua_getfield(L, O, "section");
    if (!lua_isnil(L, -1)) {
        const char *sec = lua_tostring(L, -1);
        int found = 0;
        for (int k = 1; k < 4 && sec; k++)
            if (strcmp(sec, section_names[k]) == 0) { o.section = (gait_section)k; found = 1; }
        if (!found) lgait_field_error(L, "cycle", "section", "\"touchdown\", \"aerial\" or \"clock\"", -1);
    }
    lua_pop(L, 1);

    gait_start st = {0, 0, 0};
    lua_getfield(L, P, "start");
    if (lua_istable(L, -1)) {
        int t = lua_gettop(L);
        char where[64];
        snprintf(where, sizeof where, "%s.start", gname);
        st.speed = num(L, t, where, "speed", 1, 0);
        st.vy = num(L, t, where, "vy", 0, 0);
        st.height = num(L, t, where, "height", 1, 0);
    } else if (!has_state) {
        lgait_field_error(L, gname, "start", "a table {speed=, vy=, height=}", -1);
    }
    lua_pop(L, 1);
    st.speed = num(L, O, "cycle", "start_speed", 0, st.speed);

    /* Big structs live in userdata: the Lua stack keeps them while C runs. */
    gait_snapshot *start = NULL;
    if (has_state) {
        start = lua_newuserdatauv(L, sizeof *start, 0);
        lua_getfield(L, O, "state");
        read_run_state(L, -1, m, c, start);
        lua_pop(L, 1);
        if (o.section == GAIT_SECTION_DEFAULT) o.section = start->section;
    }
    gait_cycle_result *r = lua_newuserdatauv(L, sizeof *r, 0);
    gait_cycle_orbit *orb = lua_newuserdatauv(L, sizeof *orb, 0);
    o.impl = c->impl;
    o.host = c->host;
    int rc = gait_cycle_find(m, &p, &st, start, &o, r, orb, err, sizeof err);
    if (rc) return lgait_error(L, "cycle: %s", err);
    if (lgait_interrupted) lgait_consume_interrupt(L);

    lua_createtable(L, 0, 32);
    push_result(L, r);
    lua_pushstring(L, gname); lua_setfield(L, -2, "gait");
    lua_pushstring(L, c->impl->name); lua_setfield(L, -2, "controller");
    gait_section sec = gait_section_resolve(has_state ? start->section : o.section, p.gait);
    lua_pushstring(L, section_names[sec]); lua_setfield(L, -2, "section");
    lua_pushinteger(L, o.returns); lua_setfield(L, -2, "returns");
    lua_pushinteger(L, o.settle); lua_setfield(L, -2, "settle");
    setnum(L, "dt", o.dt);
    setnum(L, "fd_step", o.shoot.fd_step);
    setnum(L, "tolerance", o.shoot.tol);
    lua_pushinteger(L, o.shoot.threads); lua_setfield(L, -2, "threads");
    if (r->n > 0) {
        lua_createtable(L, r->n, 0);
        for (int i = 0; i < r->n; i++) {
            char lab[96];
            gait_snapshot_label(&orb->fixed, m, i, lab, sizeof lab);
            lua_pushstring(L, lab);
            lua_rawseti(L, -2, i + 1);
        }
        lua_setfield(L, -2, "labels");
        /* The state: as a section state, and as the full model state. */
        lua_createtable(L, 0, 3);
        push_numbers(L, r->x, r->n);
        lua_setfield(L, -2, "section");
        push_numbers(L, orb->fixed.q, m->nq);
        lua_setfield(L, -2, "q");
        push_numbers(L, orb->fixed.qd, m->nq);
        lua_setfield(L, -2, "qd");
        lua_setfield(L, -2, "state");
        push_run_state(L, m, &orb->fixed);
        lua_setfield(L, -2, "run_state");
    }
    if (orb->run_reason[0]) { lua_pushstring(L, orb->run_reason); lua_setfield(L, -2, "check_reason"); }
    lua_pushinteger(L, orb->measured); lua_setfield(L, -2, "measured");
    if (orb->measured > 0) {
        const gait_measures *me = &orb->measures;
        setnum(L, "speed", me->speed);
        setnum(L, "stride_frequency", me->stride_frequency);
        setnum(L, "contact_time", me->contact_time);
        setnum(L, "peak_force", me->peak_force);
        setnum(L, "duty_factor", 0.25 * (me->duty_factor[0] + me->duty_factor[1] + me->duty_factor[2] + me->duty_factor[3]));
        /* What a run reports of the same strides, for gait.family's points. */
        lua_createtable(L, GAIT_NLEG, 0);
        for (int i = 0; i < GAIT_NLEG; i++) { lua_pushnumber(L, me->duty_factor[i]); lua_rawseti(L, -2, i + 1); }
        lua_setfield(L, -2, "duty_factors");
        setnum(L, "cot", me->cot);
        setnum(L, "cot_work", me->cot_work);
        if (p.gait == GAIT_TROT) { setnum(L, "k_leg", me->k_leg); setnum(L, "k_vert", me->k_vert); }
        lua_createtable(L, 0, 8);
        setbool(L, "touchdowns_retracting", me->touchdowns_retracting);
        setbool(L, "full_length", me->full_length);
        setbool(L, "clearance", me->clearance);
        setnum(L, "swing_depth", me->swing_depth);
        setnum(L, "touchdown_depth", me->touchdown_depth);
        if (p.gait == GAIT_TROT) setnum(L, "pair_phase", me->pair_phase);
        else { setbool(L, "distinct_footfalls", me->distinct_footfalls); setbool(L, "gallop_order", me->gallop_order); }
        /* Period 2 is no fault when it was asked for (returns = 2). */
        setbool(L, "period2", me->period2);
        lua_createtable(L, 0, 3);
        setnum(L, "height", me->alternation[0]); setnum(L, "speed", me->alternation[1]);
        setnum(L, "pitch", me->alternation[2]);
        lua_setfield(L, -2, "alternation");
        setbool(L, "valid", o.returns == 2 ? me->valid_period2 : me->valid);
        lua_setfield(L, -2, "validity");
    }
    return 1;
}

/* gait._cycle_hopper{restitution=, lift=, lift_gain=, gravity=, dt=, height=, ...} */
static int l_cycle_hopper(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    gait_shoot_opts o;
    read_shoot(L, 1, &o);
    double e = num(L, 1, "hopper", "restitution", 1, 0);
    double c = num(L, 1, "hopper", "lift", 1, 0);
    double gain = num(L, 1, "hopper", "lift_gain", 0, 0);
    double g = num(L, 1, "hopper", "gravity", 0, GAIT_DEFAULT_GRAVITY);
    double dt = num(L, 1, "hopper", "dt", 0, 1e-3);
    double h0 = num(L, 1, "hopper", "height", 1, 0);
    gait_cycle_result *r = lua_newuserdatauv(L, sizeof *r, 0);
    char err[200];
    if (gait_cycle_hopper(e, c, gain, g, dt, h0, &o, r, err, sizeof err)) return lgait_error(L, "hopper: %s", err);
    lua_createtable(L, 0, 20);
    push_result(L, r);
    lua_createtable(L, 2, 0);
    lua_pushstring(L, "hopper.y"); lua_rawseti(L, -2, 1);
    lua_pushstring(L, "rate hopper.y"); lua_rawseti(L, -2, 2);
    lua_setfield(L, -2, "labels");
    lua_pushstring(L, "hopper"); lua_setfield(L, -2, "gait");
    lua_pushstring(L, "apex"); lua_setfield(L, -2, "section");
    return 1;
}

void lgait_open_cycle(lua_State *L)
{
    lua_pushcfunction(L, l_cycle);
    lua_setfield(L, -2, "_cycle");
    lua_pushcfunction(L, l_cycle_hopper);
    lua_setfield(L, -2, "_cycle_hopper");
}
