/*
 * inverse_dynamics.c: the two sides of the equation of motion
 * tau = M(q) qdd + h(q, qd) that forward dynamics (dynamics.c) never forms:
 * the joint forces for given accelerations by recursive Newton-Euler
 * (gait_inverse), and the mass matrix M by composite rigid bodies
 * (gait_mass_matrix).  They are independent checks of the articulated-body
 * passes (m:inverse, m:mass_matrix in tests/engine_*.lua); no simulation
 * step calls them, so they stay plain loops over the bodies, off the hot
 * path.
 *
 * Spatial quantities are in world axes at the evaluation's reference point,
 * as in dynamics.c, whose kinematics they start from.  Reference:
 * R. Featherstone, Rigid Body Dynamics Algorithms, Springer 2008, ch. 5
 * (RNEA) and 6 (CRBA).
 */
#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

/* y = A x for a symmetric 3x3 A. */
static inline void sym_mul(const gait__sym3 A, const double x[3], double y[3])
{
    y[0] = A[0] * x[0] + A[1] * x[1] + A[2] * x[2];
    y[1] = A[1] * x[0] + A[3] * x[1] + A[4] * x[2];
    y[2] = A[2] * x[0] + A[4] * x[1] + A[5] * x[2];
}

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Force cross product v x* f (planar). */
static inline void crf(const double v[3], const double f[3], double out[3])
{
    out[0] = v[1] * f[2] - v[2] * f[1];
    out[1] = -v[0] * f[2];
    out[2] = v[0] * f[1];
}

/* Rigid-body inertia at o of a body of mass m, centre c (relative to o) and
 * rotational inertia ic about the centre. */
static inline void body_inertia(double m, double ic, const double c[2], gait__sym3 I)
{
    I[0] = ic + m * (c[0] * c[0] + c[1] * c[1]);
    I[1] = -m * c[1];
    I[2] = m * c[0];
    I[3] = m;
    I[4] = 0;
    I[5] = m;
}

void gait_inverse(const gait_model *m, gait_data *d, const double *q,
                  const double *qd, const double *qdd, double *tau)
{
    gait__work *w = GAIT__W(d);
    gait__kinematics(m, d, q, qd);
    const double a0[3] = {0, 0, m->gravity};
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        const double *ap = b->parent >= 0 ? w->b[b->parent].a : a0;
        for (int k = 0; k < 3; k++) {
            double sa = 0;
            for (int j = 0; j < b->nq; j++) sa += bw->S[j][k] * qdd[b->qadr + j];
            bw->a[k] = ap[k] + bw->c[k] + sa;
        }
        /* The body's net force, kept in pA for the backward pass. */
        gait__sym3 I;
        body_inertia(b->mass, b->inertia, bw->cw, I);
        double Ia[3], h[3], vh[3];
        sym_mul(I, bw->a, Ia);
        sym_mul(I, bw->v, h);
        crf(bw->v, h, vh);
        for (int k = 0; k < 3; k++) bw->pA[k] = Ia[k] + vh[k];
    }
    for (int i = m->nbody - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        for (int j = 0; j < b->nq; j++) tau[b->qadr + j] = dot3(bw->S[j], bw->pA);
        if (b->parent >= 0) {
            gait__bodywork *pw = &w->b[b->parent];
            for (int k = 0; k < 3; k++) pw->pA[k] += bw->pA[k];
        }
    }
}

void gait_mass_matrix(const gait_model *m, gait_data *d, const double *q, double *M)
{
    gait__work *w = GAIT__W(d);
    const int n = m->nq;
    memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
    /* Velocities do not enter M; kinematics with qd = 0 gives S and centres. */
    memset(w->xt, 0, (size_t)n * sizeof *w->xt);
    gait__kinematics(m, d, q, w->xt);
    for (int i = 0; i < m->nbody; i++)
        body_inertia(m->body[i].mass, m->body[i].inertia, w->b[i].cw, w->b[i].IA);
    for (int i = m->nbody - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        if (b->parent >= 0)
            for (int k = 0; k < 6; k++) w->b[b->parent].IA[k] += w->b[i].IA[k];
    }
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        for (int c = 0; c < b->nq; c++) {
            double F[3];
            sym_mul(w->b[i].IA, w->b[i].S[c], F);
            const int row = b->qadr + c;
            for (int c2 = 0; c2 < b->nq; c2++)
                M[row * n + b->qadr + c2] = dot3(w->b[i].S[c2], F);
            for (int j = b->parent; j >= 0; j = m->body[j].parent) {
                const gait_body *bj = &m->body[j];
                for (int c2 = 0; c2 < bj->nq; c2++) {
                    double v = dot3(w->b[j].S[c2], F);
                    M[row * n + bj->qadr + c2] = v;
                    M[(bj->qadr + c2) * n + row] = v;
                }
            }
        }
    }
}
