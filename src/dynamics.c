/*
 * dynamics.c: forward dynamics of a planar tree by the articulated-body
 * algorithm, inverse dynamics by recursive Newton-Euler, the mass matrix by
 * composite rigid bodies.
 *
 * Every spatial quantity is in world axes at the evaluation's reference
 * point (see internal.h), so no coordinate transforms are needed between a
 * body and its parent: the articulated inertias simply add.  Gravity enters
 * as an upward acceleration of the world (Featherstone, RBDA, sec. 5.3).
 * Reference: R. Featherstone, Rigid Body Dynamics Algorithms, Springer 2008,
 * ch. 5 (RNEA), 6 (CRBA), 7 (ABA), and sec. 2.16 for planar vectors.
 */
#include <math.h>
#include <string.h>

#include "gait.h"
#include "internal.h"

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

/* Motion cross product v x m (planar). */
static inline void crm(const double v[3], const double m[3], double out[3])
{
    out[0] = 0;
    out[1] = v[2] * m[0] - v[0] * m[2];
    out[2] = v[0] * m[1] - v[1] * m[0];
}

/* Force cross product v x* f (planar). */
static inline void crf(const double v[3], const double f[3], double out[3])
{
    out[0] = v[1] * f[2] - v[2] * f[1];
    out[1] = -v[0] * f[2];
    out[2] = v[0] * f[1];
}

/* cos and sin of a joint angle, from the body's one-entry cache. */
static inline void joint_sincos(gait__bodywork *bw, double q, double *c, double *s)
{
    if (q != bw->jq) {
        bw->jq = q;
        bw->jc = cos(q);
        bw->js = sin(q);
    }
    *c = bw->jc;
    *s = bw->js;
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

/* Solves A x = b for a symmetric positive definite 3x3 A (Cholesky). */
static void sym_solve(const gait__sym3 A, const double b[3], double x[3])
{
    double l00 = sqrt(A[0]);
    double l10 = A[1] / l00, l20 = A[2] / l00;
    double l11 = sqrt(A[3] - l10 * l10);
    double l21 = (A[4] - l20 * l10) / l11;
    double l22 = sqrt(A[5] - l20 * l20 - l21 * l21);
    double y0 = b[0] / l00;
    double y1 = (b[1] - l10 * y0) / l11;
    double y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
    x[2] = y2 / l22;
    x[1] = (y1 - l21 * x[2]) / l11;
    x[0] = (y0 - l10 * x[1] - l20 * x[2]) / l00;
}

void gait__kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    gait__work *w = GAIT__W(d);
    w->kin_valid = 0;
    const gait_body *b0 = &m->body[0];
    if (b0->joint == GAIT_JOINT_FREE) {
        w->o[0] = q[b0->qadr];
        w->o[1] = q[b0->qadr + 1];
    } else {
        w->o[0] = b0->at[0];
        w->o[1] = b0->at[1];
    }
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        double pc = 1, ps = 0, px = -w->o[0], py = -w->o[1];
        static const double zero[3] = {0, 0, 0};
        const double *vp = zero;
        if (b->parent >= 0) {
            const gait__bodywork *pw = &w->b[b->parent];
            pc = pw->cs[0]; ps = pw->cs[1];
            px = pw->p[0]; py = pw->p[1];
            vp = pw->v;
        }
        const int a = b->qadr;
        switch (b->joint) {
        case GAIT_JOINT_FREE: {
            joint_sincos(bw, q[a + 2], &bw->cs[0], &bw->cs[1]);
            bw->p[0] = q[a] - w->o[0];
            bw->p[1] = q[a + 1] - w->o[1];
            /* Columns for x, y, angle; the angle column turns about the origin. */
            double (*S)[3] = bw->S;
            S[0][0] = 0; S[0][1] = 1; S[0][2] = 0;
            S[1][0] = 0; S[1][1] = 0; S[1][2] = 1;
            S[2][0] = 1; S[2][1] = bw->p[1]; S[2][2] = -bw->p[0];
            for (int k = 0; k < 3; k++)
                bw->v[k] = S[0][k] * qd[a] + S[1][k] * qd[a + 1] + S[2][k] * qd[a + 2];
            /* d/dt of the angle column, times the angle rate. */
            bw->c[0] = 0;
            bw->c[1] = qd[a + 2] * qd[a + 1];
            bw->c[2] = -qd[a + 2] * qd[a];
            break;
        }
        case GAIT_JOINT_PIN: {
            double cq, sq;
            joint_sincos(bw, q[a], &cq, &sq);
            bw->cs[0] = pc * cq - ps * sq;
            bw->cs[1] = ps * cq + pc * sq;
            bw->p[0] = px + pc * b->at[0] - ps * b->at[1];
            bw->p[1] = py + ps * b->at[0] + pc * b->at[1];
            double *S = bw->S[0];
            S[0] = 1; S[1] = bw->p[1]; S[2] = -bw->p[0];
            double sv[3] = {S[0] * qd[a], S[1] * qd[a], S[2] * qd[a]};
            bw->v[0] = vp[0] + sv[0]; bw->v[1] = vp[1] + sv[1]; bw->v[2] = vp[2] + sv[2];
            crm(vp, sv, bw->c);
            break;
        }
        case GAIT_JOINT_SLIDE: {
            bw->cs[0] = pc; bw->cs[1] = ps;
            double rx = b->at[0] + q[a] * b->axis[0], ry = b->at[1] + q[a] * b->axis[1];
            bw->p[0] = px + pc * rx - ps * ry;
            bw->p[1] = py + ps * rx + pc * ry;
            double *S = bw->S[0];
            S[0] = 0;
            S[1] = pc * b->axis[0] - ps * b->axis[1];
            S[2] = ps * b->axis[0] + pc * b->axis[1];
            double sv[3] = {0, S[1] * qd[a], S[2] * qd[a]};
            bw->v[0] = vp[0]; bw->v[1] = vp[1] + sv[1]; bw->v[2] = vp[2] + sv[2];
            crm(vp, sv, bw->c);
            break;
        }
        case GAIT_JOINT_FIXED:
            bw->cs[0] = pc; bw->cs[1] = ps;
            bw->p[0] = px + pc * b->at[0] - ps * b->at[1];
            bw->p[1] = py + ps * b->at[0] + pc * b->at[1];
            memcpy(bw->v, vp, sizeof bw->v);
            bw->c[0] = bw->c[1] = bw->c[2] = 0;
            break;
        }
        bw->cw[0] = bw->p[0] + bw->cs[0] * b->com[0] - bw->cs[1] * b->com[1];
        bw->cw[1] = bw->p[1] + bw->cs[1] * b->com[0] + bw->cs[0] * b->com[1];
        bw->fext[0] = bw->fext[1] = bw->fext[2] = 0;
    }
    for (int f = 0; f < m->nfoot; f++) {
        const gait_foot *ft = &m->foot[f];
        const gait__bodywork *bw = &w->b[ft->body];
        double rx = bw->p[0] + bw->cs[0] * ft->at[0] - bw->cs[1] * ft->at[1];
        double ry = bw->p[1] + bw->cs[1] * ft->at[0] + bw->cs[0] * ft->at[1];
        w->footp[2 * f] = rx + w->o[0];
        w->footp[2 * f + 1] = ry + w->o[1];
        w->footv[2 * f] = bw->v[1] - bw->v[0] * ry;
        w->footv[2 * f + 1] = bw->v[2] + bw->v[0] * rx;
    }
}

void gait_kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    gait__kinematics(m, d, q, qd);
}

/* The articulated-body passes, given the workspace kinematics, external
 * forces and the joint forces tau. */
static void aba(const gait_model *m, gait__work *w, const double *tau, double g, double *qdd)
{
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        body_inertia(b->mass, b->inertia, bw->cw, bw->IA);
        double h[3];
        sym_mul(bw->IA, bw->v, h);
        crf(bw->v, h, bw->pA);
        bw->pA[0] -= bw->fext[0]; bw->pA[1] -= bw->fext[1]; bw->pA[2] -= bw->fext[2];
    }
    for (int i = m->nbody - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        double Ia[6], pa[3];
        switch (b->joint) {
        case GAIT_JOINT_PIN:
        case GAIT_JOINT_SLIDE: {
            double *U = bw->U[0];
            sym_mul(bw->IA, bw->S[0], U);
            double D = dot3(bw->S[0], U);
            bw->D[0] = D;
            bw->u[0] = tau[b->qadr] - dot3(bw->S[0], bw->pA);
            if (b->parent < 0) continue;
            double inv = 1.0 / D;
            Ia[0] = bw->IA[0] - U[0] * U[0] * inv;
            Ia[1] = bw->IA[1] - U[0] * U[1] * inv;
            Ia[2] = bw->IA[2] - U[0] * U[2] * inv;
            Ia[3] = bw->IA[3] - U[1] * U[1] * inv;
            Ia[4] = bw->IA[4] - U[1] * U[2] * inv;
            Ia[5] = bw->IA[5] - U[2] * U[2] * inv;
            double Iac[3];
            sym_mul(Ia, bw->c, Iac);
            double s = bw->u[0] * inv;
            pa[0] = bw->pA[0] + Iac[0] + U[0] * s;
            pa[1] = bw->pA[1] + Iac[1] + U[1] * s;
            pa[2] = bw->pA[2] + Iac[2] + U[2] * s;
            break;
        }
        case GAIT_JOINT_FREE:
            for (int k = 0; k < 3; k++) {
                sym_mul(bw->IA, bw->S[k], bw->U[k]);
                bw->u[k] = tau[b->qadr + k] - dot3(bw->S[k], bw->pA);
            }
            bw->D[0] = dot3(bw->S[0], bw->U[0]);
            bw->D[1] = dot3(bw->S[0], bw->U[1]);
            bw->D[2] = dot3(bw->S[0], bw->U[2]);
            bw->D[3] = dot3(bw->S[1], bw->U[1]);
            bw->D[4] = dot3(bw->S[1], bw->U[2]);
            bw->D[5] = dot3(bw->S[2], bw->U[2]);
            continue;  /* free joints are roots */
        case GAIT_JOINT_FIXED:
        default:
            if (b->parent < 0) continue;
            memcpy(Ia, bw->IA, sizeof Ia);
            memcpy(pa, bw->pA, sizeof pa);
            break;
        }
        gait__bodywork *pw = &w->b[b->parent];
        for (int k = 0; k < 6; k++) pw->IA[k] += Ia[k];
        pw->pA[0] += pa[0]; pw->pA[1] += pa[1]; pw->pA[2] += pa[2];
    }
    const double a0[3] = {0, 0, g};
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        const double *ap = b->parent >= 0 ? w->b[b->parent].a : a0;
        double a1[3] = {ap[0] + bw->c[0], ap[1] + bw->c[1], ap[2] + bw->c[2]};
        switch (b->joint) {
        case GAIT_JOINT_PIN:
        case GAIT_JOINT_SLIDE: {
            double x = (bw->u[0] - dot3(bw->U[0], a1)) / bw->D[0];
            qdd[b->qadr] = x;
            for (int k = 0; k < 3; k++) bw->a[k] = a1[k] + bw->S[0][k] * x;
            break;
        }
        case GAIT_JOINT_FREE: {
            double r[3], x[3];
            for (int k = 0; k < 3; k++) r[k] = bw->u[k] - dot3(bw->U[k], a1);
            sym_solve(bw->D, r, x);
            for (int k = 0; k < 3; k++) {
                qdd[b->qadr + k] = x[k];
                bw->a[k] = a1[k] + bw->S[0][k] * x[0] + bw->S[1][k] * x[1] + bw->S[2][k] * x[2];
            }
            break;
        }
        case GAIT_JOINT_FIXED:
        default:
            memcpy(bw->a, ap, sizeof bw->a);
            break;
        }
    }
}

/* Forward dynamics given the workspace kinematics of (q, qd). */
void gait__forward_at(const gait_model *m, gait_data *d, double t, const double *q,
                      const double *qd, double *qdd)
{
    gait__work *w = GAIT__W(d);
    gait__ground_forces(m, d);
    memset(w->act, 0, (size_t)m->nq * sizeof *w->act);
    if (d->control.force)
        d->control.force(d->control.ctx, m, d, t, q, qd, w->act);
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        if (b->nq == 1) {
            const int a = b->qadr;
            d->tau[a] = w->act[a] - d->stiffness[i] * (q[a] - b->rest) - b->damping * qd[a];
        } else {
            for (int k = 0; k < b->nq; k++) d->tau[b->qadr + k] = w->act[b->qadr + k];
        }
    }
    aba(m, w, d->tau, m->gravity, qdd);
    d->evaluations++;
}

void gait_forward(const gait_model *m, gait_data *d, double t, const double *q,
                  const double *qd, double *qdd)
{
    gait__kinematics(m, d, q, qd);
    gait__forward_at(m, d, t, q, qd, qdd);
}

void gait_forward_tau(const gait_model *m, gait_data *d, const double *q,
                      const double *qd, const double *tau, double *qdd)
{
    gait__kinematics(m, d, q, qd);
    aba(m, GAIT__W(d), tau, m->gravity, qdd);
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

void gait_eval_body(const gait_data *d, int b, double pos[2], double *cosa, double *sina)
{
    const gait__work *w = GAIT__W(d);
    pos[0] = w->b[b].p[0] + w->o[0];
    pos[1] = w->b[b].p[1] + w->o[1];
    if (cosa) *cosa = w->b[b].cs[0];
    if (sina) *sina = w->b[b].cs[1];
}

void gait_eval_foot(const gait_data *d, int f, double pos[2], double vel[2])
{
    const gait__work *w = GAIT__W(d);
    if (pos) { pos[0] = w->footp[2 * f]; pos[1] = w->footp[2 * f + 1]; }
    if (vel) { vel[0] = w->footv[2 * f]; vel[1] = w->footv[2 * f + 1]; }
}
