/*
 * model.c: building and validating a planar tree model.
 *
 * The description is checked field by field before anything is allocated
 * for it, so a bad description costs nothing and names its fault.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

int gait__fail(char *err, size_t errlen, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return GAIT_EINVAL;
}

static const char *joint_name(gait_joint j)
{
    switch (j) {
    case GAIT_JOINT_FREE: return "free";
    case GAIT_JOINT_PIN: return "pin";
    case GAIT_JOINT_SLIDE: return "slide";
    case GAIT_JOINT_FIXED: return "fixed";
    }
    return "?";
}

/* Messages name the body by index (from 1, as a user counts) and name. */
static int body_fail(char *err, size_t errlen, int i, const gait_body_def *b,
                     const char *field, const char *fmt, ...)
{
    char what[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return gait__fail(err, errlen, "bodies[%d] (%s): %s: %s", i + 1, b->name ? b->name : "?", field, what);
}
#define BODY_FAIL(i, def, field, ...) body_fail(err, errlen, (i), (def), field, __VA_ARGS__)

static int check_finite(const double *v, int n)
{
    for (int k = 0; k < n; k++)
        if (!isfinite(v[k])) return 0;
    return 1;
}

static int find_body(const gait_body_def *defs, int upto, const char *name)
{
    for (int k = 0; k < upto; k++)
        if (defs[k].name && strcmp(defs[k].name, name) == 0) return k;
    return -1;
}

static int check_body(const gait_body_def *defs, int nbody, int i, char *err, size_t errlen)
{
    const gait_body_def *b = &defs[i];
    if (!b->name || !b->name[0])
        return gait__fail(err, errlen, "bodies[%d]: name: expected a non-empty string, got none", i + 1);
    if (strlen(b->name) >= GAIT_NAME_MAX)
        return BODY_FAIL(i, b, "name", "expected at most %d characters, got %zu",
                         GAIT_NAME_MAX - 1, strlen(b->name));
    if (find_body(defs, i, b->name) >= 0)
        return BODY_FAIL(i, b, "name", "expected a unique name, got a second '%s'", b->name);
    if ((unsigned)b->joint > GAIT_JOINT_FIXED)
        return BODY_FAIL(i, b, "joint", "expected free, pin, slide or fixed, got %d", (int)b->joint);
    if (b->parent) {
        int p = find_body(defs, i, b->parent);
        if (p < 0) {
            int later = find_body(defs, nbody, b->parent);
            if (later == i)
                return BODY_FAIL(i, b, "parent", "expected another body listed earlier, got '%s' (the body itself)",
                                 b->parent);
            if (later >= 0)
                return BODY_FAIL(i, b, "parent", "expected a body listed earlier, got '%s' (listed later, as bodies[%d])",
                                 b->parent, later + 1);
            return BODY_FAIL(i, b, "parent", "expected the name of a body, got '%s' (no such body)", b->parent);
        }
        if (b->joint == GAIT_JOINT_FREE)
            return BODY_FAIL(i, b, "joint", "expected pin, slide or fixed below another body, got free (free joints attach to the world only)");
    }
    if (!(isfinite(b->mass) && b->mass > 0))
        return BODY_FAIL(i, b, "mass", "expected a positive finite number, got %g", b->mass);
    if (!(isfinite(b->inertia) && b->inertia > 0))
        return BODY_FAIL(i, b, "inertia", "expected a positive finite number, got %g", b->inertia);
    if (!check_finite(b->at, 2))
        return BODY_FAIL(i, b, "at", "expected finite numbers, got {%g, %g}", b->at[0], b->at[1]);
    if (!check_finite(b->com, 2))
        return BODY_FAIL(i, b, "com", "expected finite numbers, got {%g, %g}", b->com[0], b->com[1]);
    if (b->joint == GAIT_JOINT_SLIDE) {
        if (!check_finite(b->axis, 2))
            return BODY_FAIL(i, b, "axis", "expected finite numbers, got {%g, %g}", b->axis[0], b->axis[1]);
        if (hypot(b->axis[0], b->axis[1]) < 1e-12)
            return BODY_FAIL(i, b, "axis", "expected a nonzero vector, got {%g, %g}", b->axis[0], b->axis[1]);
    }
    if (!(isfinite(b->stiffness) && b->stiffness >= 0))
        return BODY_FAIL(i, b, "spring.stiffness", "expected a finite number >= 0, got %g", b->stiffness);
    if (!(isfinite(b->damping) && b->damping >= 0))
        return BODY_FAIL(i, b, "spring.damping", "expected a finite number >= 0, got %g", b->damping);
    if (!isfinite(b->rest))
        return BODY_FAIL(i, b, "spring.rest", "expected a finite number, got %g", b->rest);
    if ((b->joint == GAIT_JOINT_FREE || b->joint == GAIT_JOINT_FIXED) && (b->stiffness > 0 || b->damping > 0))
        return BODY_FAIL(i, b, "spring", "expected none on a %s joint, got stiffness %g, damping %g",
                         joint_name(b->joint), b->stiffness, b->damping);
    return GAIT_OK;
}

static int check_ground(const gait_ground *g, char *err, size_t errlen)
{
    if (!g->enabled) return GAIT_OK;
    const struct { const char *name; double v; } f[] = {
        {"stiffness", g->stiffness}, {"damping", g->damping},
        {"stiffness_x", g->stiffness_x}, {"damping_x", g->damping_x},
        {"release", g->release}, {"dissipation", g->dissipation},
    };
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
        if (!(isfinite(f[k].v) && f[k].v >= 0))
            return gait__fail(err, errlen, "ground.%s: expected a finite number >= 0, got %g", f[k].name, f[k].v);
    if (!(g->stiffness > 0))
        return gait__fail(err, errlen, "ground.stiffness: expected a positive number, got %g", g->stiffness);
    if (g->model != GAIT_GROUND_LINEAR && g->model != GAIT_GROUND_HUNT_CROSSLEY)
        return gait__fail(err, errlen, "ground.model: expected linear or hunt-crossley, got %d", (int)g->model);
    if (!(g->friction >= 0))
        return gait__fail(err, errlen, "ground.friction: expected a number >= 0 or none, got %g", g->friction);
    return GAIT_OK;
}

gait_model *gait_model_new(const gait_model_def *def, char *err, size_t errlen)
{
    if (!def) { gait__fail(err, errlen, "model: expected a description, got none"); return NULL; }
    if (!(isfinite(def->gravity) && def->gravity >= 0)) {
        gait__fail(err, errlen, "gravity: expected a finite number >= 0, got %g", def->gravity);
        return NULL;
    }
    if (def->nbody < 1 || !def->bodies) {
        gait__fail(err, errlen, "bodies: expected at least one body, got %d", def->nbody);
        return NULL;
    }
    if (def->nfoot < 0 || (def->nfoot > 0 && !def->feet)) {
        gait__fail(err, errlen, "feet: expected a list, got %d entries", def->nfoot);
        return NULL;
    }
    for (int i = 0; i < def->nbody; i++)
        if (check_body(def->bodies, def->nbody, i, err, errlen)) return NULL;
    for (int f = 0; f < def->nfoot; f++) {
        const gait_foot_def *fd = &def->feet[f];
        if (!fd->body || find_body(def->bodies, def->nbody, fd->body) < 0) {
            gait__fail(err, errlen, "feet[%d]: body: expected the name of a body, got '%s'",
                       f + 1, fd->body ? fd->body : "(none)");
            return NULL;
        }
        if (!check_finite(fd->at, 2)) {
            gait__fail(err, errlen, "feet[%d]: at: expected finite numbers, got {%g, %g}", f + 1, fd->at[0], fd->at[1]);
            return NULL;
        }
    }
    if (check_ground(&def->ground, err, errlen)) return NULL;

    gait_model *m = calloc(1, sizeof *m);
    if (!m) goto nomem;
    m->nbody = def->nbody;
    m->nfoot = def->nfoot;
    m->gravity = def->gravity;
    m->ground = def->ground;
    m->body = calloc((size_t)m->nbody, sizeof *m->body);
    m->foot = calloc((size_t)(m->nfoot ? m->nfoot : 1), sizeof *m->foot);
    if (!m->body || !m->foot) goto nomem;

    int nq = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body_def *bd = &def->bodies[i];
        gait_body *b = &m->body[i];
        snprintf(b->name, sizeof b->name, "%s", bd->name);
        b->parent = bd->parent ? find_body(def->bodies, i, bd->parent) : -1;
        b->joint = bd->joint;
        b->nq = bd->joint == GAIT_JOINT_FREE ? 3 : bd->joint == GAIT_JOINT_FIXED ? 0 : 1;
        b->qadr = nq;
        nq += b->nq;
        b->at[0] = bd->at[0]; b->at[1] = bd->at[1];
        if (bd->joint == GAIT_JOINT_SLIDE) {
            double n = hypot(bd->axis[0], bd->axis[1]);
            b->axis[0] = bd->axis[0] / n; b->axis[1] = bd->axis[1] / n;
        }
        b->mass = bd->mass;
        b->inertia = bd->inertia;
        b->com[0] = bd->com[0]; b->com[1] = bd->com[1];
        b->stiffness = bd->stiffness;
        b->rest = bd->rest;
        b->damping = bd->damping;
        m->total_mass += bd->mass;
    }
    m->nq = nq;
    m->qname = calloc((size_t)(nq ? nq : 1), sizeof *m->qname);
    m->qangle = calloc((size_t)(nq ? nq : 1), 1);
    if (!m->qname || !m->qangle) goto nomem;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        static const char *const freeq[3] = {"x", "y", "angle"};
        for (int k = 0; k < b->nq; k++) {
            snprintf(m->qname[b->qadr + k], sizeof m->qname[0], "%s.%s", b->name,
                     b->joint == GAIT_JOINT_FREE ? freeq[k] : b->joint == GAIT_JOINT_PIN ? "angle" : "slide");
            m->qangle[b->qadr + k] = b->joint == GAIT_JOINT_PIN || (b->joint == GAIT_JOINT_FREE && k == 2);
        }
    }
    for (int f = 0; f < m->nfoot; f++) {
        m->foot[f].body = find_body(def->bodies, def->nbody, def->feet[f].body);
        m->foot[f].at[0] = def->feet[f].at[0];
        m->foot[f].at[1] = def->feet[f].at[1];
    }
    return m;

nomem:
    gait_model_free(m);
    gait__fail(err, errlen, "model: out of memory");
    return NULL;
}

void gait_model_free(gait_model *m)
{
    if (!m) return;
    free(m->body);
    free(m->foot);
    free(m->qname);
    free(m->qangle);
    free(m);
}

static int same_numbers(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

static int same_ground(const gait_ground *a, const gait_ground *b)
{
    const double x[] = {a->stiffness, a->damping, a->dissipation, a->stiffness_x, a->damping_x, a->friction, a->release};
    const double y[] = {b->stiffness, b->damping, b->dissipation, b->stiffness_x, b->damping_x, b->friction, b->release};
    return a->enabled == b->enabled && a->model == b->model && same_numbers(x, y, sizeof x / sizeof x[0]);
}

int gait_model_same(const gait_model *a, const gait_model *b, int springs)
{
    if (a == b) return 1;
    if (a->nbody != b->nbody || a->nq != b->nq || a->nfoot != b->nfoot) return 0;
    if (!same_numbers(&a->gravity, &b->gravity, 1) || !same_numbers(&a->total_mass, &b->total_mass, 1) ||
        !same_ground(&a->ground, &b->ground))
        return 0;
    for (int i = 0; i < a->nbody; i++) {
        const gait_body *p = &a->body[i], *q = &b->body[i];
        const double x[] = {p->at[0], p->at[1], p->axis[0], p->axis[1], p->mass, p->inertia,
                            p->com[0], p->com[1], p->rest, p->damping, springs ? p->stiffness : 0};
        const double y[] = {q->at[0], q->at[1], q->axis[0], q->axis[1], q->mass, q->inertia,
                            q->com[0], q->com[1], q->rest, q->damping, springs ? q->stiffness : 0};
        if (p->parent != q->parent || p->joint != q->joint || p->qadr != q->qadr || p->nq != q->nq ||
            strcmp(p->name, q->name) != 0 || !same_numbers(x, y, sizeof x / sizeof x[0]))
            return 0;
    }
    for (int f = 0; f < a->nfoot; f++)
        if (a->foot[f].body != b->foot[f].body || !same_numbers(a->foot[f].at, b->foot[f].at, 2)) return 0;
    return 1;
}

int gait_model_body(const gait_model *m, const char *name)
{
    for (int i = 0; i < m->nbody; i++)
        if (strcmp(m->body[i].name, name) == 0) return i;
    return -1;
}

void gait_model_default_q(const gait_model *m, double *q)
{
    memset(q, 0, (size_t)m->nq * sizeof *q);
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        if (b->joint == GAIT_JOINT_FREE) {
            q[b->qadr] = b->at[0];
            q[b->qadr + 1] = b->at[1];
        }
    }
}
