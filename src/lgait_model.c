/*
 * lgait_model.c: gait.model{...}, model methods and m:simulate{...}.
 *
 * A model userdata owns its gait_model and one scratch gait_data used by the
 * diagnostics (m:energy(s) and friends), so asking for an energy allocates
 * nothing.  m:simulate runs on a fresh data and returns a result table.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lgait.h"

typedef struct {
    gait_model *m;
    gait_data *scratch;
    int busy;   /* calls running on the model: it cannot be closed under them */
} lmodel;

static lmodel *checkmodel(lua_State *L, int idx)
{
    lmodel *lm = luaL_testudata(L, idx, LGAIT_MODEL);
    if (!lm) lgait_field_error(L, "gait.model", idx == 1 ? "self" : "model",
                               "a gait.model (methods take a colon: m:simulate{...})", idx);
    if (!lm->m) luaL_error(L, "gait.model: self: expected a live model, got one that has been closed");
    return lm;
}

static int release_hold(lua_State *L)
{
    lmodel **held = lua_touserdata(L, 1);
    if (*held) (*held)->busy--;
    *held = NULL;
    return 0;
}

/* The model at idx, held for the rest of the calling C function: a guard
 * on the stack, closed as the function returns or raises, keeps the model
 * referenced and busy, so Lua code the function calls back (an __index on
 * its arguments) cannot close it and leave a dangling pointer.  The stack
 * is first filled to HOLD_ARGS slots, so the guard is never read as an
 * argument; an absent argument then reads as nil. */
#define HOLD_ARGS 9   /* more than any method's parameters */

static lmodel *holdmodel(lua_State *L, int idx)
{
    lmodel *lm = checkmodel(L, idx);
    idx = lua_absindex(L, idx);
    /* the guard goes above every parameter: missing ones read as nil */
    if (lua_gettop(L) < HOLD_ARGS) lua_settop(L, HOLD_ARGS);
    lmodel **held = lua_newuserdatauv(L, sizeof *held, 1);
    *held = NULL;
    if (luaL_newmetatable(L, "gait.model_hold")) {
        lua_pushcfunction(L, release_hold);
        lua_setfield(L, -2, "__close");
    }
    lua_setmetatable(L, -2);
    lua_pushvalue(L, idx);
    lua_setiuservalue(L, -2, 1);
    *held = lm;
    lm->busy++;
    lua_toclose(L, -1);
    return lm;
}

const gait_model *lgait_checkmodel(lua_State *L, int idx)
{
    return holdmodel(L, idx)->m;
}

/* ---- reading a description ------------------------------------------- */

static const char *const joint_names[] = {"free", "pin", "slide", "fixed", NULL};

/* Rejects fields a description does not know, so typos are caught. */
static void check_keys(lua_State *L, int t, const char *where, const char *const *known)
{
    lua_pushnil(L);
    while (lua_next(L, t)) {
        lua_pop(L, 1);
        int ok = 0;
        if (lua_type(L, -1) == LUA_TSTRING) {
            const char *k = lua_tostring(L, -1);
            for (int i = 0; known[i]; i++)
                if (strcmp(k, known[i]) == 0) { ok = 1; break; }
            if (!ok) luaL_error(L, "%s: unknown field '%s'", where, k);
        } else {
            luaL_error(L, "%s: unknown field [%s]", where, luaL_typename(L, -1));
        }
    }
}

static void read_body(lua_State *L, int t, int i, gait_body_def *b, char *where, size_t wlen)
{
    static const char *const known[] = {"name", "parent", "joint", "at", "axis", "mass",
                                        "inertia", "com", "spring", NULL};
    lua_getfield(L, t, "name");
    if (lua_type(L, -1) != LUA_TSTRING) {
        snprintf(where, wlen, "bodies[%d]", i);
        lgait_field_error(L, where, "name", "a string", -1);
    }
    b->name = lua_tostring(L, -1);  /* kept alive by the description table */
    lua_pop(L, 1);
    snprintf(where, wlen, "bodies[%d] (%s)", i, b->name);
    check_keys(L, t, where, known);

    lua_getfield(L, t, "parent");
    if (lua_isnil(L, -1)) b->parent = NULL;
    else if (lua_type(L, -1) == LUA_TSTRING) b->parent = lua_tostring(L, -1);
    else lgait_field_error(L, where, "parent", "the name of a body", -1);
    lua_pop(L, 1);

    lua_getfield(L, t, "joint");
    if (lua_type(L, -1) != LUA_TSTRING) lgait_field_error(L, where, "joint", "free, pin, slide or fixed", -1);
    const char *j = lua_tostring(L, -1);
    int ji = -1;
    for (int k = 0; joint_names[k]; k++)
        if (strcmp(j, joint_names[k]) == 0) ji = k;
    if (ji < 0) lgait_field_error(L, where, "joint", "free, pin, slide or fixed", -1);
    b->joint = (gait_joint)ji;
    lua_pop(L, 1);

    double zero[2] = {0, 0};
    lgait_vec2_field(L, t, where, "at", 0, zero);
    b->at[0] = zero[0]; b->at[1] = zero[1];
    double ax[2] = {0, 0};
    lgait_vec2_field(L, t, where, "axis", b->joint == GAIT_JOINT_SLIDE, ax);
    b->axis[0] = ax[0]; b->axis[1] = ax[1];
    double com[2] = {0, 0};
    lgait_vec2_field(L, t, where, "com", 0, com);
    b->com[0] = com[0]; b->com[1] = com[1];
    b->mass = lgait_number_field(L, t, where, "mass", 1, 0);
    b->inertia = lgait_number_field(L, t, where, "inertia", 1, 0);

    b->stiffness = b->rest = b->damping = 0;
    lua_getfield(L, t, "spring");
    if (lua_istable(L, -1)) {
        static const char *const sk[] = {"stiffness", "rest", "damping", NULL};
        char sw[200];
        snprintf(sw, sizeof sw, "%s: spring", where);
        int s = lua_gettop(L);
        check_keys(L, s, sw, sk);
        b->stiffness = lgait_number_field(L, s, sw, "stiffness", 0, 0);
        b->rest = lgait_number_field(L, s, sw, "rest", 0, 0);
        b->damping = lgait_number_field(L, s, sw, "damping", 0, 0);
    } else if (!lua_isnil(L, -1) && !(lua_isboolean(L, -1) && !lua_toboolean(L, -1))) {
        lgait_field_error(L, where, "spring", "a table {stiffness=, rest=, damping=}", -1);
    }
    lua_pop(L, 1);
}

void lgait_read_ground(lua_State *L, int t, gait_ground *g)
{
    static const char *const known[] = {"stiffness", "damping", "stiffness_x", "damping_x",
                                        "friction", "release", NULL};
    check_keys(L, t, "ground", known);
    g->enabled = 1;
    g->stiffness = lgait_number_field(L, t, "ground", "stiffness", 1, 0);
    g->damping = lgait_number_field(L, t, "ground", "damping", 0, 0);
    g->stiffness_x = lgait_number_field(L, t, "ground", "stiffness_x", 0, g->stiffness);
    g->damping_x = lgait_number_field(L, t, "ground", "damping_x", 0, g->damping);
    g->release = lgait_number_field(L, t, "ground", "release", 0, 0);
    lua_getfield(L, t, "friction");
    if (lua_isnil(L, -1) || (lua_isboolean(L, -1) && !lua_toboolean(L, -1))) g->friction = INFINITY;
    else g->friction = lgait_number_field(L, t, "ground", "friction", 1, 0);
    lua_pop(L, 1);
}

static int l_model(lua_State *L)
{
    if (!lua_istable(L, 1))
        lgait_field_error(L, "gait.model", "description", "a table {gravity=, ground=, bodies=, feet=}", 1);
    static const char *const known[] = {"gravity", "ground", "bodies", "feet", NULL};
    check_keys(L, 1, "model", known);
    gait_model_def def;
    memset(&def, 0, sizeof def);
    def.gravity = lgait_number_field(L, 1, "model", "gravity", 0, 9.81);

    lua_getfield(L, 1, "ground");
    if (lua_istable(L, -1)) lgait_read_ground(L, lua_gettop(L), &def.ground);
    else if (!lua_isnil(L, -1) && !(lua_isboolean(L, -1) && !lua_toboolean(L, -1)))
        lgait_field_error(L, "model", "ground", "a table or false", -1);
    lua_pop(L, 1);

    lua_getfield(L, 1, "bodies");
    if (!lua_istable(L, -1)) lgait_field_error(L, "model", "bodies", "a list of bodies", -1);
    int bt = lua_gettop(L);
    int nbody = (int)luaL_len(L, bt);
    if (nbody < 1) return luaL_error(L, "model: bodies: expected at least one body, got none");
    /* Scratch arrays live in userdata so an error mid-way leaks nothing. */
    gait_body_def *bodies = lua_newuserdatauv(L, (size_t)nbody * sizeof *bodies, 0);
    memset(bodies, 0, (size_t)nbody * sizeof *bodies);
    char where[160];
    for (int i = 1; i <= nbody; i++) {
        lua_geti(L, bt, i);
        if (!lua_istable(L, -1)) {
            snprintf(where, sizeof where, "bodies[%d]", i);
            return luaL_error(L, "%s: expected a table, got %s", where, luaL_typename(L, -1));
        }
        read_body(L, lua_gettop(L), i, &bodies[i - 1], where, sizeof where);
        lua_pop(L, 1);
    }
    def.nbody = nbody;
    def.bodies = bodies;

    lua_getfield(L, 1, "feet");
    int nfoot = 0;
    gait_foot_def *feet = NULL;
    if (lua_istable(L, -1)) {
        int ft = lua_gettop(L);
        nfoot = (int)luaL_len(L, ft);
        feet = lua_newuserdatauv(L, (size_t)(nfoot ? nfoot : 1) * sizeof *feet, 0);
        for (int f = 1; f <= nfoot; f++) {
            lua_geti(L, ft, f);
            snprintf(where, sizeof where, "feet[%d]", f);
            if (!lua_istable(L, -1)) return luaL_error(L, "%s: expected a table, got %s", where, luaL_typename(L, -1));
            int t = lua_gettop(L);
            static const char *const fk[] = {"body", "at", NULL};
            check_keys(L, t, where, fk);
            lua_getfield(L, t, "body");
            if (lua_type(L, -1) != LUA_TSTRING) lgait_field_error(L, where, "body", "the name of a body", -1);
            feet[f - 1].body = lua_tostring(L, -1);
            lua_pop(L, 1);
            double at[2] = {0, 0};
            lgait_vec2_field(L, t, where, "at", 0, at);
            feet[f - 1].at[0] = at[0]; feet[f - 1].at[1] = at[1];
            lua_pop(L, 1);
        }
    } else if (!lua_isnil(L, -1)) {
        lgait_field_error(L, "model", "feet", "a list of feet", -1);
    }
    def.nfoot = nfoot;
    def.feet = feet;

    lmodel *lm = lua_newuserdatauv(L, sizeof *lm, 1);
    lm->m = NULL;
    lm->scratch = NULL;
    lm->busy = 0;
    luaL_setmetatable(L, LGAIT_MODEL);
    char err[256];
    lm->m = gait_model_new(&def, err, sizeof err);
    if (!lm->m) return luaL_error(L, "%s", err);
    lm->scratch = gait_data_new(lm->m);
    if (!lm->scratch) return luaL_error(L, "model: out of memory");
    /* Keep the description: builders and printers read it back. */
    lua_pushvalue(L, 1);
    lua_setiuservalue(L, -2, 1);
    return 1;
}

static int m_close(lua_State *L)
{
    lmodel *lm = luaL_checkudata(L, 1, LGAIT_MODEL);
    if (lm->busy > 0)
        return luaL_error(L, "gait.model: cannot close a model while a call on it runs "
                          "(closed from Lua code that the call ran, such as an __index of its arguments)");
    gait_data_free(lm->scratch);
    gait_model_free(lm->m);
    lm->scratch = NULL;
    lm->m = NULL;
    return 0;
}

/* Collection needs no check: a held model is referenced by its guard. */
static int m_gc(lua_State *L)
{
    lmodel *lm = luaL_checkudata(L, 1, LGAIT_MODEL);
    gait_data_free(lm->scratch);
    gait_model_free(lm->m);
    lm->scratch = NULL;
    lm->m = NULL;
    return 0;
}

static int m_tostring(lua_State *L)
{
    lmodel *lm = luaL_checkudata(L, 1, LGAIT_MODEL);
    if (!lm->m) { lua_pushliteral(L, "gait.model (freed)"); return 1; }
    const gait_model *m = lm->m;
    char buf[256];
    snprintf(buf, sizeof buf, "gait.model: %d bodies, %d coordinates, %d feet, %.4g kg, g = %.4g m/s^2, %s",
             m->nbody, m->nq, m->nfoot, m->total_mass, m->gravity,
             m->ground.enabled ? "ground on" : "no ground");
    lua_pushstring(L, buf);
    return 1;
}

/* ---- states ------------------------------------------------------------ */

static void push_array(lua_State *L, const double *v, int n)
{
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, v[i]);
        lua_rawseti(L, -2, i + 1);
    }
}

void lgait_push_state(lua_State *L, const gait_model *m, const double *q, const double *qd)
{
    lua_createtable(L, 0, 2);
    push_array(L, q, m->nq);
    lua_setfield(L, -2, "q");
    push_array(L, qd, m->nq);
    lua_setfield(L, -2, "qd");
    luaL_setmetatable(L, "gait.state");
}

void lgait_read_state(lua_State *L, int idx, const gait_model *m, double *q, double *qd)
{
    idx = lua_absindex(L, idx);
    if (!lua_istable(L, idx)) lgait_field_error(L, "state", "argument", "a table {q = {...}, qd = {...}}", idx);
    lgait_numbers_field(L, idx, "state", "q", q, m->nq);
    lgait_numbers_field(L, idx, "state", "qd", qd, m->nq);
}

static int m_state(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    gait_data_reset(lm->scratch);
    lgait_push_state(L, lm->m, lm->scratch->q, lm->scratch->qd);
    return 1;
}

static int m_coordinates(lua_State *L)
{
    const gait_model *m = holdmodel(L, 1)->m;
    lua_createtable(L, m->nq, 0);
    for (int i = 0; i < m->nq; i++) {
        lua_pushstring(L, m->qname[i]);
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* Loads state s (argument idx) into the scratch data, no contacts. */
static gait_data *scratch_at(lua_State *L, lmodel *lm, int idx)
{
    gait_data *d = lm->scratch;
    gait_data_reset(d);
    if (!lua_isnoneornil(L, idx)) lgait_read_state(L, idx, lm->m, d->q, d->qd);
    return d;
}

static int m_energy(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    gait_data *d = scratch_at(L, lm, 2);
    gait_energy e;
    gait_energy_of(lm->m, d, &e);
    lua_createtable(L, 0, 5);
    lua_pushnumber(L, e.kinetic); lua_setfield(L, -2, "kinetic");
    lua_pushnumber(L, e.gravity); lua_setfield(L, -2, "potential");
    lua_pushnumber(L, e.springs + e.ground); lua_setfield(L, -2, "elastic");
    lua_pushnumber(L, e.total); lua_setfield(L, -2, "total");
    return 1;
}

static int m_momentum(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    gait_data *d = scratch_at(L, lm, 2);
    double p[3];
    gait_momentum(lm->m, d, p);
    lua_pushnumber(L, p[0]);
    lua_pushnumber(L, p[1]);
    lua_pushnumber(L, p[2]);
    return 3;
}

static int m_com(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    gait_data *d = scratch_at(L, lm, 2);
    double c[2], v[2];
    gait_com(lm->m, d, c, v);
    lua_pushnumber(L, c[0]);
    lua_pushnumber(L, c[1]);
    lua_pushnumber(L, v[0]);
    lua_pushnumber(L, v[1]);
    return 4;
}

/* m:dynamics(s, tau) -> qdd: forward dynamics with given joint forces, no
 * ground or passive elements (for tests and analysis). */
static int m_dynamics(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    const gait_model *m = lm->m;
    gait_data *d = scratch_at(L, lm, 2);
    double *tau = d->tau;
    memset(tau, 0, (size_t)m->nq * sizeof *tau);
    if (!lua_isnoneornil(L, 3)) {
        luaL_checktype(L, 3, LUA_TTABLE);
        for (int i = 0; i < m->nq; i++) {
            lua_geti(L, 3, i + 1);
            tau[i] = luaL_checknumber(L, -1);
            lua_pop(L, 1);
        }
    }
    gait_forward_tau(m, d, d->q, d->qd, tau, d->qdd);
    push_array(L, d->qdd, m->nq);
    return 1;
}

/* m:inverse(s, qdd) -> tau. */
static int m_inverse(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    const gait_model *m = lm->m;
    gait_data *d = scratch_at(L, lm, 2);
    luaL_checktype(L, 3, LUA_TTABLE);
    for (int i = 0; i < m->nq; i++) {
        lua_geti(L, 3, i + 1);
        d->qdd[i] = luaL_checknumber(L, -1);
        lua_pop(L, 1);
    }
    gait_inverse(m, d, d->q, d->qd, d->qdd, d->tau);
    push_array(L, d->tau, m->nq);
    return 1;
}

/* m:mass_matrix(s) -> rows. */
static int m_mass_matrix(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    const gait_model *m = lm->m;
    gait_data *d = scratch_at(L, lm, 2);
    const int n = m->nq;
    double *M = lua_newuserdatauv(L, (size_t)(n > 0 ? n * n : 1) * sizeof *M, 0);
    gait_mass_matrix(m, d, d->q, M);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        push_array(L, M + i * n, n);
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* m:feet(s) -> { {x=, y=, vx=, vy=}, ... } at state s. */
static int m_feet(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    const gait_model *m = lm->m;
    gait_data *d = scratch_at(L, lm, 2);
    gait_kinematics(m, d, d->q, d->qd);
    lua_createtable(L, m->nfoot, 0);
    for (int f = 0; f < m->nfoot; f++) {
        double p[2], v[2];
        gait_eval_foot(d, f, p, v);
        lua_createtable(L, 0, 4);
        lua_pushnumber(L, p[0]); lua_setfield(L, -2, "x");
        lua_pushnumber(L, p[1]); lua_setfield(L, -2, "y");
        lua_pushnumber(L, v[0]); lua_setfield(L, -2, "vx");
        lua_pushnumber(L, v[1]); lua_setfield(L, -2, "vy");
        lua_rawseti(L, -2, f + 1);
    }
    return 1;
}

/* m:bodies(s) -> { {name=, x=, y=, angle=}, ... }: world poses at state s. */
static int m_poses(lua_State *L)
{
    lmodel *lm = holdmodel(L, 1);
    const gait_model *m = lm->m;
    gait_data *d = scratch_at(L, lm, 2);
    gait_kinematics(m, d, d->q, d->qd);
    lua_createtable(L, m->nbody, 0);
    for (int b = 0; b < m->nbody; b++) {
        double p[2], c, s;
        gait_eval_body(d, b, p, &c, &s);
        lua_createtable(L, 0, 4);
        lua_pushstring(L, m->body[b].name); lua_setfield(L, -2, "name");
        lua_pushnumber(L, p[0]); lua_setfield(L, -2, "x");
        lua_pushnumber(L, p[1]); lua_setfield(L, -2, "y");
        lua_pushnumber(L, atan2(s, c)); lua_setfield(L, -2, "angle");
        lua_rawseti(L, -2, b + 1);
    }
    return 1;
}

static int m_description(lua_State *L)
{
    holdmodel(L, 1);
    lua_getiuservalue(L, 1, 1);
    return 1;
}

int lgait_simulate(lua_State *L);

static const luaL_Reg model_methods[] = {
    {"state", m_state},
    {"coordinates", m_coordinates},
    {"energy", m_energy},
    {"momentum", m_momentum},
    {"com", m_com},
    {"dynamics", m_dynamics},
    {"inverse", m_inverse},
    {"mass_matrix", m_mass_matrix},
    {"feet", m_feet},
    {"poses", m_poses},
    {"description", m_description},
    {"simulate", lgait_simulate},
    {NULL, NULL}
};

static const luaL_Reg model_meta[] = {
    {"__gc", m_gc},
    {"__close", m_close},
    {"__tostring", m_tostring},
    {"__index", NULL},
    {NULL, NULL}
};

/* A state prints as its named coordinates. */
static int state_tostring(lua_State *L)
{
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    luaL_addstring(&b, "gait.state {");
    lua_getfield(L, 1, "q");
    lua_getfield(L, 1, "qd");
    int n = lua_istable(L, -2) ? (int)luaL_len(L, -2) : 0;
    for (int i = 1; i <= n; i++) {
        lua_geti(L, -2, i);
        lua_geti(L, -2, i);
        char buf[96];
        snprintf(buf, sizeof buf, "%sq%d = %.6g (%.6g/s)", i > 1 ? ", " : " ", i,
                 lua_tonumber(L, -2), lua_tonumber(L, -1));
        lua_pop(L, 2);
        luaL_addstring(&b, buf);
    }
    luaL_addstring(&b, " }");
    luaL_pushresult(&b);
    return 1;
}

void lgait_open_model(lua_State *L)
{
    luaL_newmetatable(L, "gait.state");
    lua_pushcfunction(L, state_tostring);
    lua_setfield(L, -2, "__tostring");
    lua_pop(L, 1);
    luaL_newmetatable(L, LGAIT_MODEL);
    luaL_setfuncs(L, model_meta, 0);
    luaL_newlib(L, model_methods);
    lua_setfield(L, -2, "__index");
    lua_pop(L, 1);
    lua_pushcfunction(L, l_model);
    lua_setfield(L, -2, "model");
}
