/*
 * energy.c: diagnostics of a state: energies, momentum, centre of mass.
 *
 * These are what the conservation tests measure, so they are computed from
 * the body velocities directly (1/2 v^T I v per body), independently of the
 * articulated-body recursion they check.
 */
#include "gait.h"
#include "internal.h"

void gait_energy_of(const gait_model *m, gait_data *d, gait_energy *e)
{
    gait__work *w = GAIT__W(d);
    gait__kinematics(m, d, d->q, d->qd);
    double kin = 0, pot = 0, spr = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const gait__bodywork *bw = &w->b[i];
        /* Velocity of the centre of mass from the twist at o. */
        double vx = bw->v[1] - bw->v[0] * bw->cw[1];
        double vy = bw->v[2] + bw->v[0] * bw->cw[0];
        kin += 0.5 * (b->mass * (vx * vx + vy * vy) + b->inertia * bw->v[0] * bw->v[0]);
        pot += b->mass * m->gravity * (bw->cw[1] + w->o[1]);
        if (b->nq == 1 && d->stiffness[i] > 0) {
            double x = d->q[b->qadr] - b->rest;
            spr += 0.5 * d->stiffness[i] * x * x;
        }
    }
    e->kinetic = kin;
    e->gravity = pot;
    e->springs = spr;
    e->ground = gait__ground_energy(m, d);
    e->total = kin + pot + spr + e->ground;
}

double gait__motion_energy(const gait_model *m, const gait_data *d)
{
    const gait__work *w = GAIT__W(d);
    double e = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const gait__bodywork *bw = &w->b[i];
        double vx = bw->v[1] - bw->v[0] * bw->cw[1];
        double vy = bw->v[2] + bw->v[0] * bw->cw[0];
        e += 0.5 * (b->mass * (vx * vx + vy * vy) + b->inertia * bw->v[0] * bw->v[0]) +
             b->mass * m->gravity * (bw->cw[1] + w->o[1]);
    }
    return e;
}

void gait_momentum(const gait_model *m, gait_data *d, double p[3])
{
    gait__work *w = GAIT__W(d);
    gait__kinematics(m, d, d->q, d->qd);
    p[0] = p[1] = p[2] = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const gait__bodywork *bw = &w->b[i];
        double vx = bw->v[1] - bw->v[0] * bw->cw[1];
        double vy = bw->v[2] + bw->v[0] * bw->cw[0];
        double cx = bw->cw[0] + w->o[0], cy = bw->cw[1] + w->o[1];
        p[0] += b->mass * vx;
        p[1] += b->mass * vy;
        p[2] += b->inertia * bw->v[0] + b->mass * (cx * vy - cy * vx);
    }
}

void gait_com(const gait_model *m, gait_data *d, double pos[2], double vel[2])
{
    gait__work *w = GAIT__W(d);
    gait__kinematics(m, d, d->q, d->qd);
    double x = 0, y = 0, vx = 0, vy = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const gait__bodywork *bw = &w->b[i];
        x += b->mass * bw->cw[0];
        y += b->mass * bw->cw[1];
        vx += b->mass * (bw->v[1] - bw->v[0] * bw->cw[1]);
        vy += b->mass * (bw->v[2] + bw->v[0] * bw->cw[0]);
    }
    pos[0] = x / m->total_mass + w->o[0];
    pos[1] = y / m->total_mass + w->o[1];
    if (vel) {
        vel[0] = vx / m->total_mass;
        vel[1] = vy / m->total_mass;
    }
}
