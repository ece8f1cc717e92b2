/*
 * ground.c: foot contact with a compliant ground at y = 0.
 *
 * Each foot in contact feels a vertical spring-damper that never pulls and a
 * horizontal spring-damper anchored where the foot touched down, optionally
 * bounded by Coulomb friction (the anchor slides along when the bound is
 * reached).  Touchdown and lift-off are events the integrator locates within
 * the step, so the force law is smooth inside every step.
 */
#include <math.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

/* Ground force of foot f at the workspace state, before the friction bound. */
static void contact_force(const gait_ground *g, const gait_contact *c, const double p[2],
                          const double v[2], double F[2])
{
    double fy;
    if (g->model == GAIT_GROUND_HUNT_CROSSLEY) {
        /* Penetration -y, its rate -vy; above the ground (inside the
         * release band) the spring and with it the force are 0. */
        double pen = p[1] < 0 ? -p[1] : 0;
        fy = g->stiffness * pen * (1 - 1.5 * g->dissipation * v[1]);
    } else {
        fy = -g->stiffness * p[1] - g->damping * v[1];
    }
    F[1] = fy > 0 ? fy : 0;
    F[0] = -g->stiffness_x * (p[0] - c->anchor) - g->damping_x * v[0];
}

void gait__ground_forces(const gait_model *m, gait_data *d)
{
    gait__work *w = GAIT__W(d);
    const gait_ground *g = &d->ground;
    /* Ground forces are the only external forces: start from none, so
     * evaluating twice at one state never counts them twice.  Only bodies
     * with feet ever get one (the rest stay 0 from the allocation), and
     * theirs only need clearing when the last call gave one (fext_set):
     * in the air that skips 4 loads and 12 stores per evaluation. */
    int down = 0;
    for (int f = 0; f < m->nfoot; f++) {
        gait_contact *c = &d->contact[f];
        c->force[0] = c->force[1] = 0;
        down |= c->active;
    }
    down = down && g->enabled;
    if (w->fext_set) {
        for (int f = 0; f < m->nfoot; f++) {
            double *fe = w->b[m->foot[f].body].fext;
            fe[0] = fe[1] = fe[2] = 0;
        }
        w->fext_set = 0;
    }
    if (!down) return;
    w->fext_set = 1;
    for (int f = 0; f < m->nfoot; f++) {
        gait_contact *c = &d->contact[f];
        if (!c->active) continue;
        gait__ground_force_one(g, c, &w->footp[2 * f], &w->footv[2 * f], w->o,
                               w->b[m->foot[f].body].fext);
    }
}

/* One foot in contact: its force into c->force, and added to fe as a
 * spatial force at o.  Out of line, and so compiled as the rest of this
 * file, also when the batched step (batch.c) calls it for one lane: the
 * two then round alike. */
void gait__ground_force_one(const gait_ground *g, gait_contact *c, const double p[2],
                            const double v[2], const double o[2], double fe[3])
{
    double F[2];
    contact_force(g, c, p, v, F);
    if (isfinite(g->friction)) {
        double lim = g->friction * F[1];
        if (F[0] > lim) F[0] = lim;
        else if (F[0] < -lim) F[0] = -lim;
    }
    c->force[0] = F[0];
    c->force[1] = F[1];
    /* As a spatial force at o: moment of F about o, then F. */
    double rx = p[0] - o[0], ry = p[1] - o[1];
    fe[0] += rx * F[1] - ry * F[0];
    fe[1] += F[0];
    fe[2] += F[1];
}

void gait__ground_guards(const gait_model *m, const gait_data *d, double *g)
{
    const gait__work *w = GAIT__W(d);
    for (int f = 0; f < m->nfoot; f++) {
        double y = w->footp[2 * f + 1];
        if (!d->ground.enabled || (d->contact[f].ghost && !d->contact[f].active))
            g[f] = -1;
        else if (d->contact[f].active)
            g[f] = y - d->ground.release;  /* lift-off once clear by the hysteresis */
        else
            g[f] = -y;                      /* touchdown at ground level */
    }
}

void gait__ground_event(const gait_model *m, gait_data *d, int f)
{
    const gait__work *w = GAIT__W(d);
    gait_contact *c = &d->contact[f];
    if (c->active) {
        c->active = 0;
        c->force[0] = c->force[1] = 0;
        c->liftoff_time = d->t;
    } else {
        c->active = 1;
        c->anchor = w->footp[2 * f];
        c->touchdown_time = d->t;
        c->events++;
    }
    if (d->control.contact) d->control.contact(d->control.ctx, m, d, f, c->active);
}

void gait__ground_slip(const gait_model *m, gait_data *d)
{
    const gait_ground *g = &d->ground;
    if (!g->enabled || !isfinite(g->friction) || !(g->stiffness_x > 0)) return;
    const gait__work *w = GAIT__W(d);
    for (int f = 0; f < m->nfoot; f++) {
        gait_contact *c = &d->contact[f];
        if (!c->active) continue;
        const double *p = &w->footp[2 * f], *v = &w->footv[2 * f];
        double F[2];
        contact_force(g, c, p, v, F);
        double lim = g->friction * F[1];
        if (fabs(F[0]) > lim) {
            /* Move the anchor so the horizontal force sits on the bound. */
            double target = F[0] > 0 ? lim : -lim;
            c->anchor = p[0] + (target + g->damping_x * v[0]) / g->stiffness_x;
        }
    }
}

double gait__ground_energy(const gait_model *m, const gait_data *d)
{
    const gait__work *w = GAIT__W(d);
    const gait_ground *g = &d->ground;
    double e = 0;
    if (!g->enabled) return 0;
    for (int f = 0; f < m->nfoot; f++) {
        const gait_contact *c = &d->contact[f];
        if (!c->active) continue;
        double y = w->footp[2 * f + 1], dx = w->footp[2 * f] - c->anchor;
        if (y < 0) e += 0.5 * g->stiffness * y * y;
        e += 0.5 * g->stiffness_x * dx * dx;
    }
    return e;
}

/* RK4 carries a contact whose fastest rate times the step stays below
 * this: the linear law's damper on the foot's body (c / m) or its spring
 * (sqrt(k / m)).  The stored gaits' base grounds sit at 0.57 of it at most
 * and run unchanged; with the damping doubled, runs diverged from 0.85 on
 * (doc/contact.md). */
#define CONTACT_RATE_STEP 0.6

double gait__ground_step_limit(const gait_model *m, const gait_data *d)
{
    return gait__ground_step_limit_at(m, d, GAIT__W(d)->footp);
}

double gait__ground_step_limit_at(const gait_model *m, const gait_data *d, const double *footp)
{
    const gait_ground *g = &d->ground;
    if (!g->enabled) return INFINITY;
    double rate = 0;
    for (int f = 0; f < m->nfoot; f++) {
        if (!d->contact[f].active) continue;
        /* The foot's own body bounds its effective mass along the ground
         * normal from above for a foot on a light segment (the lower leg
         * slides on the upper one): the estimate errs towards more steps. */
        double inv_m = 1 / m->body[m->foot[f].body].mass;
        double c = g->damping;
        if (g->model == GAIT_GROUND_HUNT_CROSSLEY) {
            double y = footp[2 * f + 1];
            c = 1.5 * g->dissipation * g->stiffness * (y < 0 ? -y : 0);
        }
        double r = fmax(c * inv_m, sqrt(g->stiffness * inv_m));
        double cx = fmax(g->damping_x * inv_m, sqrt(g->stiffness_x * inv_m));
        r = fmax(r, cx);
        if (r > rate) rate = r;
    }
    return rate > 0 ? CONTACT_RATE_STEP / rate : INFINITY;
}
