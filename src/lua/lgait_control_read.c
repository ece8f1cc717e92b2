/*
 * lgait_control_read.c: what a Lua controller's callback returns, read and
 * checked into the held-action controller (lgait_control.c calls these
 * inside its protected call): per joint one action, phases, per-leg
 * numbers, scheduled times and angle crossings, or a step's torques.  Any
 * NaN, wrong shape or unknown key raises, naming the callback and the
 * path of the offending value.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lua/lgait_control.h"

const char *const lgait_ctl_joint_names[4] = {"hip", "length", "back", "neck"};

static double finite_num(lua_State *L, int idx, const char *what)
{
    int isnum;
    double v = lua_tonumberx(L, idx, &isnum);
    if (!isnum) lgait_error(L, "%s: expected a number, got %s", what, luaL_typename(L, idx));
    if (!isfinite(v)) lgait_error(L, "%s: expected a finite number, got %f", what, v);
    return v;
}

static double field_num(lua_State *L, int t, const char *k, const char *what)
{
    lua_getfield(L, t, k);
    char w[160];
    SAY(w, "%s.%s", what, k);
    double v = finite_num(L, -1, w);
    lua_pop(L, 1);
    return v;
}

/* Only the keys in allowed[] (NULL-terminated) in table t. */
static void only_keys(lua_State *L, int t, const char *const *allowed, const char *what)
{
    lua_pushnil(L);
    while (lua_next(L, t)) {
        int ok = 0;
        if (lua_type(L, -2) == LUA_TSTRING)
            for (int k = 0; allowed[k]; k++) ok |= strcmp(allowed[k], lua_tostring(L, -2)) == 0;
        if (!ok) {
            char list[200];
            size_t used = 0;
            list[0] = 0;
            for (int k = 0; allowed[k] && used < sizeof list; k++)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", allowed[k]);
            lgait_error(L, "%s: unknown field '%s' (expected %s)", what,
                       lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : luaL_typename(L, -2), list);
        }
        lua_pop(L, 1);
    }
}

/* One action at idx (a table with one law, or false for none) into a. */
static void read_action(lua_State *L, int idx, int joint, gait_action *a, const char *what)
{
    idx = lua_absindex(L, idx);
    if (lua_isboolean(L, idx) && !lua_toboolean(L, idx)) { memset(a, 0, sizeof *a); return; }
    if (!lua_istable(L, idx))
        lgait_error(L, "%s: expected an action ({torque=}, {pd=}, {spring=}, {speed=}) or false, got %s", what,
                   luaL_typename(L, idx));
    static const char *const laws[] = {"torque", "pd", "spring", "speed", NULL};
    only_keys(L, idx, laws, what);
    int n = 0;
    char w[160];
    gait_action x = {GAIT_ACT_PASSIVE, 0, 0, 0};
    lua_getfield(L, idx, "torque");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s.torque", what);
        x.kind = GAIT_ACT_TORQUE;
        x.a = finite_num(L, -1, w);
        n++;
    }
    lua_pop(L, 1);
    static const struct { const char *law; gait_action_kind kind; const char *a, *b; } two[] = {
        {"pd", GAIT_ACT_PD, "angle", "omega_n"}, {"spring", GAIT_ACT_SPRING, "k", "rest"},
    };
    for (int k = 0; k < 2; k++) {
        lua_getfield(L, idx, two[k].law);
        if (!lua_isnil(L, -1)) {
            SAY(w, "%s.%s", what, two[k].law);
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {%s =, %s =}", w, two[k].a, two[k].b);
            const char *const keys[] = {two[k].a, two[k].b, NULL};
            only_keys(L, lua_gettop(L), keys, w);
            x.kind = two[k].kind;
            x.a = field_num(L, -1, two[k].a, w);
            x.b = field_num(L, -1, two[k].b, w);
            if (x.kind == GAIT_ACT_PD && !(x.b > 0)) lgait_error(L, "%s.omega_n: expected a positive rate, got %g", w, x.b);
            n++;
        }
        lua_pop(L, 1);
    }
    lua_getfield(L, idx, "speed");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s.speed", what);
        if (joint >= GAIT_AJ_LENGTH) lgait_error(L, "%s: a speed law drives a hip, not this joint", w);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {target =, gain = | omega_n =, radius =}", w);
        static const char *const keys[] = {"target", "gain", "omega_n", "radius", NULL};
        int t = lua_gettop(L);
        only_keys(L, t, keys, w);
        x.a = field_num(L, t, "target", w);
        lua_getfield(L, t, "gain");
        int has_gain = !lua_isnil(L, -1);
        lua_pop(L, 1);
        x.kind = has_gain ? GAIT_ACT_SPEED : GAIT_ACT_SPEED_AIR;
        x.b = field_num(L, t, has_gain ? "gain" : "omega_n", w);
        lua_getfield(L, t, "radius");
        const char *r = lua_isnil(L, -1) ? "current" : lua_tostring(L, -1);
        if (!r || (strcmp(r, "current") && strcmp(r, "rest")))
            lgait_error(L, "%s.radius: expected \"current\" or \"rest\"", w);
        x.rest = strcmp(r, "rest") == 0;
        lua_pop(L, 1);
        n++;
    }
    lua_pop(L, 1);
    if (n != 1) lgait_error(L, "%s: expected exactly one law (torque, pd, spring or speed), got %d", what, n);
    *a = x;
}

static int leg_index(lua_State *L, int idx, const char *what)
{
    int isnum;
    lua_Integer l = lua_tointegerx(L, idx, &isnum);
    if (!isnum || l < 1 || l > GAIT_NLEG) lgait_error(L, "%s: expected a leg 1 to 4 as key", what);
    return (int)l - 1;
}

static int slot_index(lua_State *L, int idx, const char *what)
{
    int isnum;
    lua_Integer k = lua_tointegerx(L, idx, &isnum);
    if (!isnum || k < 1 || k > GAIT_ACT_NSLOT) lgait_error(L, "%s: expected a slot 1 to %d as key", what, GAIT_ACT_NSLOT);
    return (int)k - 1;
}

static int joint_of(lua_State *L, int t, int *leg, const char *what)
{
    lua_getfield(L, t, "joint");
    const char *j = lua_tostring(L, -1);
    int k = -1;
    for (int i = 0; j && i < 4; i++)
        if (strcmp(j, lgait_ctl_joint_names[i]) == 0) k = i;
    if (k < 0) lgait_error(L, "%s.joint: expected \"hip\", \"length\", \"back\" or \"neck\"", what);
    lua_pop(L, 1);
    *leg = 0;
    if (k < 2) {
        lua_getfield(L, t, "leg");
        char w[160];
        SAY(w, "%s.leg", what);
        int isnum;
        lua_Integer l = lua_tointegerx(L, -1, &isnum);
        if (!isnum || l < 1 || l > GAIT_NLEG) lgait_error(L, "%s: expected a leg 1 to 4", w);
        *leg = (int)l - 1;
        lua_pop(L, 1);
    }
    return k == 0 ? GAIT_AJ_HIP + *leg : k == 1 ? GAIT_AJ_LENGTH + *leg : k == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK;
}

/* The decisions of the table at idx into the controller. */
void lgait_ctl_read_decisions(lua_State *L, int idx, lua_host *h)
{
    gait_controller *c = h->c;
    gait_action_state *hs = &c->hold;
    const char *fn = h->fname;
    char w[160];
    if (lua_isnil(L, idx)) return;
    if (!lua_istable(L, idx)) lgait_error(L, "%s: expected a table of decisions or nothing, got %s", fn, luaL_typename(L, idx));
    static const char *const keys[] = {"hip", "length", "back", "neck", "phase", "state", "at", "cross", NULL};
    SAY(w, "%s's return", fn);
    only_keys(L, idx, keys, w);
    for (int jn = 0; jn < 2; jn++) {
        lua_getfield(L, idx, lgait_ctl_joint_names[jn]);
        if (!lua_isnil(L, -1)) {
            SAY(w, "%s: %s", fn, lgait_ctl_joint_names[jn]);
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of actions by leg", w);
            int t = lua_gettop(L);
            lua_pushnil(L);
            while (lua_next(L, t)) {
                int l = leg_index(L, -2, w);
                char wl[180];
                SAY(wl, "%s[%d]", w, l + 1);
                int j = (jn == 0 ? GAIT_AJ_HIP : GAIT_AJ_LENGTH) + l;
                read_action(L, -1, j, &hs->act[j], wl);
                lua_pop(L, 1);
            }
        }
        lua_pop(L, 1);
    }
    for (int jn = 2; jn < 4; jn++) {
        lua_getfield(L, idx, lgait_ctl_joint_names[jn]);
        SAY(w, "%s: %s", fn, lgait_ctl_joint_names[jn]);
        int j = jn == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK;
        if (!lua_isnil(L, -1)) read_action(L, -1, j, &hs->act[j], w);
        lua_pop(L, 1);
    }
    lua_getfield(L, idx, "state");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: state", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of per-leg tables", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int l = leg_index(L, -2, w);
            if (!lua_istable(L, -1)) lgait_error(L, "%s[%d]: expected a table of numbers", w, l + 1);
            int lt = lua_gettop(L);
            lua_pushnil(L);
            while (lua_next(L, lt)) {
                int k = -1;
                for (int i = 0; lua_type(L, -2) == LUA_TSTRING && i < h->li->impl.nstate; i++)
                    if (strcmp(h->li->sname[i], lua_tostring(L, -2)) == 0) k = i;
                if (k < 0)
                    lgait_error(L, "%s[%d]: '%s' is not one of the controller's declared state names", w, l + 1,
                               lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : luaL_typename(L, -2));
                char ws[200];
                SAY(ws, "%s[%d].%s", w, l + 1, h->li->sname[k]);
                double v = lua_isboolean(L, -1) ? lua_toboolean(L, -1) : finite_num(L, -1, ws);
                c->state[l][k] = v;
                lua_pop(L, 1);
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    lua_getfield(L, idx, "at");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: at", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[slot] = time or false}", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int k = slot_index(L, -2, w);
            if (lua_isboolean(L, -1) && !lua_toboolean(L, -1)) {
                hs->at[k] = -1;
            } else {
                char ws[180];
                SAY(ws, "%s[%d]", w, k + 1);
                double v = finite_num(L, -1, ws);
                /* A time not after now could never be crossed. */
                if (!(v > h->d->t)) lgait_error(L, "%s: expected a time after now (t = %.17g s), got %.17g", ws, h->d->t, v);
                hs->at[k] = v;
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    lua_getfield(L, idx, "cross");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: cross", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[slot] = {joint =, leg =, above = | below =} or false}", w);
        int t = lua_gettop(L);
        lua_pushnil(L);
        while (lua_next(L, t)) {
            int k = slot_index(L, -2, w);
            char ws[180];
            SAY(ws, "%s[%d]", w, k + 1);
            if (lua_isboolean(L, -1) && !lua_toboolean(L, -1)) {
                hs->cross_dir[k] = 0;
            } else {
                if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {joint =, leg =, above = | below =} or false", ws);
                int ct = lua_gettop(L);
                static const char *const ck[] = {"joint", "leg", "above", "below", NULL};
                only_keys(L, ct, ck, ws);
                int leg;
                hs->cross_joint[k] = joint_of(L, ct, &leg, ws);
                lua_getfield(L, ct, "above");
                int above = !lua_isnil(L, -1);
                lua_pop(L, 1);
                hs->cross_at[k] = field_num(L, ct, above ? "above" : "below", ws);
                hs->cross_dir[k] = above ? 1 : -1;
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
    /* Phases last: setting one changes the contacts' ghosts. */
    lua_getfield(L, idx, "phase");
    if (!lua_isnil(L, -1)) {
        SAY(w, "%s: phase", fn);
        if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table {[leg] = \"stance\" | \"swing\" | \"retract\"}", w);
        int t = lua_gettop(L);
        for (int l = 0; l < GAIT_NLEG; l++) {
            lua_geti(L, t, l + 1);
            if (!lua_isnil(L, -1)) {
                const char *s = lua_tostring(L, -1);
                gait_leg_phase ph = GAIT_LEG_SWING;
                if (s && strcmp(s, "stance") == 0) ph = GAIT_LEG_STANCE;
                else if (s && strcmp(s, "swing") == 0) ph = GAIT_LEG_SWING;
                else if (s && strcmp(s, "retract") == 0) ph = GAIT_LEG_RETRACT;
                else lgait_error(L, "%s[%d]: expected \"stance\", \"swing\" or \"retract\"", w, l + 1);
                gait_action_set_phase(c, h->d, l, ph);
            }
            lua_pop(L, 1);
        }
    }
    lua_pop(L, 1);
}

void lgait_ctl_read_step(lua_State *L, int idx, lua_host *h)
{
    gait_action_state *hs = &h->c->hold;
    memset(hs->step_tau, 0, sizeof hs->step_tau);
    if (lua_isnil(L, idx)) return;
    if (!lua_istable(L, idx)) lgait_error(L, "step: expected a table of torques or nothing, got %s", luaL_typename(L, idx));
    static const char *const keys[] = {"hip", "length", "back", "neck", NULL};
    only_keys(L, idx, keys, "step's return");
    for (int jn = 0; jn < 4; jn++) {
        lua_getfield(L, idx, lgait_ctl_joint_names[jn]);
        char w[80];
        SAY(w, "step: %s", lgait_ctl_joint_names[jn]);
        if (jn < 2 && !lua_isnil(L, -1)) {
            if (!lua_istable(L, -1)) lgait_error(L, "%s: expected a table of torques by leg", w);
            for (int l = 0; l < GAIT_NLEG; l++) {
                lua_geti(L, -1, l + 1);
                char wl[100];
                SAY(wl, "%s[%d]", w, l + 1);
                if (!lua_isnil(L, -1)) hs->step_tau[(jn == 0 ? GAIT_AJ_HIP : GAIT_AJ_LENGTH) + l] = finite_num(L, -1, wl);
                lua_pop(L, 1);
            }
        } else if (!lua_isnil(L, -1)) {
            hs->step_tau[jn == 2 ? GAIT_AJ_BACK : GAIT_AJ_NECK] = finite_num(L, -1, w);
        }
        lua_pop(L, 1);
    }
}
