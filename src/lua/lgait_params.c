/*
 * lgait_params.c: the controller's parameter list (gait.h's
 * GAIT_CTRL_PARAMS) in Lua: gait.parameters, the descriptors the schema,
 * the search ranges and the starting sets read; gait.defaults, the named
 * defaults of a run; and the reader of a gait table, driven by the same
 * descriptors.
 */
#include <stdio.h>
#include <string.h>

#include "lua/lgait.h"

static const char *const dimension_names[] = {"none", "speed", "time", "rate", "gain", "angle", "fraction"};
static const char *const domain_names[] = {"positive", "nonneg", "fraction1", "angle", "switch"};
static const char *const range_names[] = {"none", "scale", "shift", "upto"};

/* The group of a dotted name ("pd" of "pd.hip") into buf, and its key. */
static const char *split_name(const char *name, char *group, size_t n)
{
    const char *dot = strchr(name, '.');
    group[0] = 0;
    if (!dot) return name;
    size_t len = (size_t)(dot - name) < n - 1 ? (size_t)(dot - name) : n - 1;
    memcpy(group, name, len);
    group[len] = 0;
    return dot + 1;
}

/* "a table {hip=, shoulder=, ...}": the members of a group, for messages. */
static void group_expect(const char *group, char *buf, size_t n)
{
    size_t used = (size_t)snprintf(buf, n, "a table {");
    const char *sep = "";
    for (int k = 0; k < gait_ctrl_nparams() && used < n; k++) {
        char g[32];
        const char *key = split_name(gait_ctrl_param(k)->name, g, sizeof g);
        if (strcmp(g, group) != 0) continue;
        used += (size_t)snprintf(buf + used, n - used, "%s%s=", sep, key);
        sep = ", ";
    }
    if (used < n) snprintf(buf + used, n - used, "}");
}

/* A switch written as one of its two words: 1 for the second. */
static int read_switch(lua_State *L, int t, const char *where, const char *key, const gait_param_desc *d)
{
    lua_getfield(L, t, key);
    const char *v = lua_isnil(L, -1) && !d->required ? (d->dflt >= 0.5 ? d->on : d->off)
                                                     : lua_tostring(L, -1);
    if (!v || (strcmp(v, d->off) && strcmp(v, d->on))) {
        char expected[64];
        snprintf(expected, sizeof expected, "\"%s\" or \"%s\"", d->off, d->on);
        lgait_field_error(L, where, key, expected, -1);
    }
    int on = strcmp(v, d->on) == 0;
    lua_pop(L, 1);
    return on;
}

void lgait_read_ctrl_params(lua_State *L, int t, const char *gname, gait_ctrl_params *p)
{
    const gait_gait g = strcmp(gname, "gallop") == 0 ? GAIT_GALLOP : GAIT_TROT;
    const int mask = g == GAIT_GALLOP ? GAIT_FOR_GALLOP : GAIT_FOR_TROT;
    gait_ctrl_params_defaults(p, g);
    for (int k = 0; k < gait_ctrl_nparams(); k++) {
        const gait_param_desc *d = gait_ctrl_param(k);
        if (!(d->gaits & mask)) continue;
        char group[32], where[64];
        const char *key = split_name(d->name, group, sizeof group);
        int tt = t;
        snprintf(where, sizeof where, "%s", gname);
        if (group[0]) {
            char expected[160];
            group_expect(group, expected, sizeof expected);
            tt = lgait_table_field(L, t, gname, group, expected);
            snprintf(where, sizeof where, "%s.%s", gname, group);
        }
        if (d->is_switch) gait_ctrl_param_set(p, d, read_switch(L, tt, where, key, d));
        else gait_ctrl_param_set(p, d, lgait_number_field(L, tt, where, key, d->required, d->dflt));
        if (group[0]) lua_pop(L, 1);
    }
}

static void set_number(lua_State *L, const char *k, double v)
{
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
}

static void set_string(lua_State *L, const char *k, const char *v)
{
    lua_pushstring(L, v);
    lua_setfield(L, -2, k);
}

static void set_gaits(lua_State *L, const char *k, int mask)
{
    lua_createtable(L, 0, 2);
    lua_pushboolean(L, (mask & GAIT_FOR_TROT) != 0);
    lua_setfield(L, -2, "trot");
    lua_pushboolean(L, (mask & GAIT_FOR_GALLOP) != 0);
    lua_setfield(L, -2, "gallop");
    lua_setfield(L, -2, k);
}

/* Parameter d's row of gait.parameters, named name, onto the stack. */
void lgait_push_param_row(lua_State *L, const gait_param_desc *d, const char *name)
{
    lua_createtable(L, 0, 14);
    set_string(L, "name", name);
    set_string(L, "field", d->field ? d->field : d->name);
    set_string(L, "unit", d->unit ? d->unit : "");
    set_string(L, "dimension", dimension_names[d->dimension]);
    lua_createtable(L, 0, 6);
    double lo, hi;
    int lo_open, hi_open;
    gait_domain_bounds(d->domain, &lo, &hi, &lo_open, &hi_open);
    set_string(L, "kind", domain_names[d->domain]);
    set_number(L, "lo", lo);
    set_number(L, "hi", hi);
    lua_pushboolean(L, lo_open); lua_setfield(L, -2, "lo_open");
    lua_pushboolean(L, hi_open); lua_setfield(L, -2, "hi_open");
    set_string(L, "expect", gait_domain_expect(d->domain));
    lua_setfield(L, -2, "domain");
    if (d->is_switch) {
        set_string(L, "off", d->off);
        set_string(L, "on", d->on);
    }
    set_gaits(L, "gaits", d->gaits);
    lua_pushboolean(L, d->required); lua_setfield(L, -2, "required");
    if (!d->required) {
        if (d->is_switch) set_string(L, "default", d->dflt >= 0.5 ? d->on : d->off);
        else set_number(L, "default", d->dflt);
    }
    lua_createtable(L, 0, 3);
    set_string(L, "kind", range_names[d->range]);
    set_number(L, "a", d->range_a);
    set_number(L, "b", d->range_b);
    lua_setfield(L, -2, "range");
    set_gaits(L, "searched", d->searched);
}

/* gait.parameters: one table per parameter, in the list's order. */
static void push_parameters(lua_State *L)
{
    const int n = gait_ctrl_nparams();
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; k++) {
        const gait_param_desc *d = gait_ctrl_param(k);
        lgait_push_param_row(L, d, d->name);
        lua_rawseti(L, -2, k + 1);
    }
}

/* gait.defaults: the named defaults of gait.h, by name. */
static const struct { const char *name; double value; } named_defaults[] = {
    {"dt", GAIT_DEFAULT_DT}, {"min_dt", GAIT_MIN_DT}, {"max_dt", GAIT_MAX_DT},
    {"max_steps", GAIT_MAX_STEPS}, {"tolerance", GAIT_DEFAULT_TOLERANCE},
    {"strides", GAIT_DEFAULT_STRIDES}, {"settle", GAIT_DEFAULT_SETTLE},
    {"pitch_limit", GAIT_DEFAULT_PITCH_LIMIT}, {"periodic_alpha", GAIT_PERIODIC_ALPHA},
    {"periodic_rel_tol", GAIT_PERIODIC_REL_TOL}, {"gravity", GAIT_DEFAULT_GRAVITY},
    {"energy_tolerance", GAIT_ENERGY_TOLERANCE}, {"efficiency", GAIT_DEFAULT_EFFICIENCY},
};

static void push_defaults(lua_State *L)
{
    const int n = (int)(sizeof named_defaults / sizeof named_defaults[0]);
    lua_createtable(L, 0, n);
    for (int k = 0; k < n; k++) set_number(L, named_defaults[k].name, named_defaults[k].value);
}

void lgait_open_params(lua_State *L)
{
    push_parameters(L);
    lua_setfield(L, -2, "parameters");
    push_defaults(L);
    lua_setfield(L, -2, "defaults");
}
