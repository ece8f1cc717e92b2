/*
 * lgait_measure.c: a run's records as Lua tables (strides, the paper's
 * measures, the gallop's verdict), and the functions that measure stride
 * records given from Lua: gait.measure, gait.classify_gallop (both also take
 * strides constructed by hand), gait.cot_taylor, gait.core._positive_work.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lua/lgait.h"

/* ---- pushing results ------------------------------------------------------- */

void lgait_setnum(lua_State *L, const char *k, double v)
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

void lgait_push_stride(lua_State *L, const gait_stride *s)
{
    lua_createtable(L, 0, 10);
    lgait_setnum(L, "t0", s->t0); lgait_setnum(L, "t1", s->t1);
    lgait_setnum(L, "x0", s->x0); lgait_setnum(L, "x1", s->x1);
    lgait_setnum(L, "speed", s->speed); lgait_setnum(L, "height", s->height);
    lgait_setnum(L, "pitch", s->pitch); lgait_setnum(L, "peak_force", s->peak_force);
    lgait_setnum(L, "peak_force_ground", s->peak_force_ground);
    lgait_setnum(L, "aerial_time", s->aerial_time);
    lgait_setnum(L, "positive_work", s->positive_work);
    lgait_setnum(L, "aerial_fraction", s->t1 > s->t0 ? s->aerial_time / (s->t1 - s->t0) : NAN);
    lgait_setnum(L, "slide_rate", s->slide_rate);
    lua_createtable(L, GAIT_NLEG, 0);
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_record *r = &s->leg[l];
        lua_createtable(L, 0, 10);
        lua_pushboolean(L, r->landed); lua_setfield(L, -2, "landed");
        lgait_setnum(L, "touchdown", r->touchdown);
        if (r->liftoff >= 0) lgait_setnum(L, "liftoff", r->liftoff);
        lgait_setnum(L, "contact_time", r->contact_time);
        lgait_setnum(L, "peak_force", r->peak_force);
        lgait_setnum(L, "peak_force_ground", r->peak_force_ground);
        lgait_setnum(L, "dy", r->dy);
        lgait_setnum(L, "angle_touchdown", r->angle_touchdown);
        lgait_setnum(L, "excursion", r->excursion);
        lgait_setnum(L, "length_touchdown", r->length_touchdown);
        lgait_setnum(L, "length_rate_touchdown", r->length_rate_touchdown);
        lgait_setnum(L, "swing_depth", r->swing_depth);
        lgait_setnum(L, "touchdown_depth", r->touchdown_depth);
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
    lgait_setnum(L, "duty_max", gc->duty_max);
    lgait_setnum(L, "flight_min", gc->flight_min);
    lgait_setnum(L, "gap_min", gc->gap_min);
    lgait_setnum(L, "lag_min", gc->lag_min);
}

/* Measures into the table on top; gait-specific ones only for their gait. */
void lgait_push_measures(lua_State *L, const gait_measures *me, gait_gait g)
{
    lgait_setnum(L, "speed", me->speed);
    lgait_setnum(L, "stride_time", me->stride_time);
    lgait_setnum(L, "stride_frequency", me->stride_frequency);
    lgait_setnum(L, "contact_time", me->contact_time);
    lgait_setnum(L, "peak_force", me->peak_force);
    lgait_setnum(L, "peak_force_ground", me->peak_force_ground);
    lgait_setnum(L, "cot", me->cot);
    lgait_setnum(L, "cot_work", me->cot_work);
    lgait_setnum(L, "positive_work", me->positive_work);
    lgait_setnum(L, "aerial_fraction", me->aerial_fraction);
    lgait_setnum(L, "slide_rate_max", me->slide_rate_max);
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
        lgait_setnum(L, "k_leg", me->k_leg);
        lgait_setnum(L, "k_vert", me->k_vert);
        lgait_setnum(L, "k_leg_ground", me->k_leg_ground);
        lgait_setnum(L, "k_vert_ground", me->k_vert_ground);
        lgait_setnum(L, "touchdown_angle", me->theta);
        lgait_setnum(L, "dy", me->dy);
        lgait_setnum(L, "dl", me->dl);
    } else {
        lgait_setnum(L, "hind_excursion", me->hind_excursion);
        lgait_setnum(L, "fore_duty_factor", me->fore_duty_factor);
        lgait_setnum(L, "force_per_weight", me->force_per_weight);
        lgait_setnum(L, "force_per_weight_ground", me->force_per_weight_ground);
    }
    lua_createtable(L, 0, 5);
    lua_pushboolean(L, me->valid); lua_setfield(L, -2, "valid");
    lua_pushboolean(L, me->touchdowns_retracting); lua_setfield(L, -2, "touchdowns_retracting");
    lua_pushboolean(L, me->period2); lua_setfield(L, -2, "period2");
    lua_createtable(L, 0, 3);
    lgait_setnum(L, "height", me->alternation[0]); lgait_setnum(L, "speed", me->alternation[1]);
    lgait_setnum(L, "pitch", me->alternation[2]);
    lua_setfield(L, -2, "alternation");
    lua_pushboolean(L, me->full_length); lua_setfield(L, -2, "full_length");
    lgait_setnum(L, "length_error", me->length_error);
    lua_pushboolean(L, me->clearance); lua_setfield(L, -2, "clearance");
    lgait_setnum(L, "swing_depth", me->swing_depth);
    lgait_setnum(L, "touchdown_depth", me->touchdown_depth);
    if (g == GAIT_TROT) lgait_setnum(L, "pair_phase", me->pair_phase);
    else {
        lua_pushboolean(L, me->distinct_footfalls); lua_setfield(L, -2, "distinct_footfalls");
        lua_pushboolean(L, me->gallop_order); lua_setfield(L, -2, "gallop_order");
        push_gallop_class(L, &me->gallop);
        lua_setfield(L, -2, "gallop");
    }
    lua_pushboolean(L, me->landing); lua_setfield(L, -2, "landing");
    lgait_setnum(L, "length_rate_max", me->length_rate_max);
    lua_pushboolean(L, me->valid_strict); lua_setfield(L, -2, "valid_strict");
    lua_setfield(L, -2, "validity");
    lua_pushboolean(L, me->valid);
    lua_setfield(L, -2, "valid");
    lua_pushboolean(L, me->valid_strict);
    lua_setfield(L, -2, "valid_strict");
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
    lgait_setnum(L, "height", pv[0]); lgait_setnum(L, "speed", pv[1]); lgait_setnum(L, "pitch", pv[2]);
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

void lgait_open_measure(lua_State *L)
{
    lua_pushcfunction(L, l_positive_work);
    lua_setfield(L, -2, "_positive_work");
    lua_pushcfunction(L, l_cot_taylor);
    lua_setfield(L, -2, "cot_taylor");
    lua_pushcfunction(L, l_classify_gallop);
    lua_setfield(L, -2, "classify_gallop");
    lua_pushcfunction(L, l_measure);
    lua_setfield(L, -2, "measure");
}
