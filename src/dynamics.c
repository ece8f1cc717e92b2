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

/* Force cross product v x* f (planar). */
static inline void crf(const double v[3], const double f[3], double out[3])
{
    out[0] = v[1] * f[2] - v[2] * f[1];
    out[1] = -v[0] * f[2];
    out[2] = v[0] * f[1];
}

/* cos and sin of a body's world angle q, without a call to sin and cos for
 * most evaluations: the body keeps those of q0, the multiple of 1/16 rad
 * nearest to q (a body turns far less than that between evaluations, so
 * q0 seldom changes), and the rest d = q - q0 (exact: |d| <= 1/32) enters
 * through the addition formulas, with Taylor series of sin d and cos d - 1
 * (the first terms left out are under 1e-17).  The result depends on q
 * alone, not on the angles seen before, and is within 1.2e-16 of libm's:
 * an absolute bound, as composing rotations gave (near a zero of sin or
 * cos the relative error grows, which no position or velocity feels). */
static inline void angle_sincos(gait__bodywork *bw, double q, double *c, double *s)
{
    if (!(fabs(q) < 1e6)) {  /* also NaN and inf: let libm decide */
        *c = cos(q);
        *s = sin(q);
        return;
    }
    /* q * 16 to the nearest integer (in the current rounding mode; an
     * -ffast-math build would fold the two additions away) */
    const double k = (q * 16.0 + 0x1.8p52) - 0x1.8p52;
    if (k != bw->jk) {
        bw->jk = k;
        bw->jc = cos(k * 0.0625);
        bw->js = sin(k * 0.0625);
    }
    const double d = q - k * 0.0625, z = d * d;
    const double sd = d + d * z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040)));
    const double cm = z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320))));
    const double c0 = bw->jc, s0 = bw->js;
    *c = c0 + (c0 * cm - s0 * sd);
    *s = s0 + (s0 * cm + c0 * sd);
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

/* Inverse of a symmetric positive definite 3x3 A by cofactors: one
 * division, and no chain of square roots in the way of the outward pass. */
static inline void sym_inverse(const gait__sym3 A, gait__sym3 X)
{
    const double c00 = A[3] * A[5] - A[4] * A[4];
    const double c01 = A[2] * A[4] - A[1] * A[5];
    const double c02 = A[1] * A[4] - A[2] * A[3];
    const double r = 1.0 / (A[0] * c00 + A[1] * c01 + A[2] * c02);
    X[0] = c00 * r;
    X[1] = c01 * r;
    X[2] = c02 * r;
    X[3] = (A[0] * A[5] - A[2] * A[2]) * r;
    X[4] = (A[1] * A[2] - A[0] * A[4]) * r;
    X[5] = (A[0] * A[3] - A[1] * A[1]) * r;
}

/* Every value a body needs from its parent is read into locals before the
 * body's own results are stored, so the compiler need not reload them
 * after each store (the workspace, q and qd could alias, as far as it
 * knows); a parent listed just before its child (a chain, a leg) hands
 * them over in registers, keeping the store-to-load round trip off the
 * path from the root to the tip. */
void gait__kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    gait__work *w = GAIT__W(d);
    w->kin_valid = 0;
    const gait_body *b0 = &m->body[0];
    double o0, o1;
    if (b0->joint == GAIT_JOINT_FREE) {
        o0 = q[b0->qadr];
        o1 = q[b0->qadr + 1];
    } else {
        o0 = b0->at[0];
        o1 = b0->at[1];
    }
    w->o[0] = o0;
    w->o[1] = o1;
    gait__bodywork *wb = w->b;
    /* the previous body's results */
    double lt = 0, lc = 1, ls = 0, lx = 0, ly = 0, ljx = 0, ljy = 0, lv0 = 0, lv1 = 0, lv2 = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &wb[i];
        const int par = b->parent;
        /* The world: at rest, so where its j lies does not matter (a root
         * takes its own j). */
        double pt = 0, pc = 1, ps = 0, px = -o0, py = -o1, pjx = -o0, pjy = -o1;
        double vp0 = 0, vp1 = 0, vp2 = 0;
        if (par >= 0 && par == i - 1) {
            pt = lt; pc = lc; ps = ls; px = lx; py = ly; pjx = ljx; pjy = ljy;
            vp0 = lv0; vp1 = lv1; vp2 = lv2;
        } else if (par >= 0) {
            const gait__bodywork *pw = &wb[par];
            pt = pw->th;
            pc = pw->cs[0]; ps = pw->cs[1];
            px = pw->p[0]; py = pw->p[1];
            pjx = pw->j[0]; pjy = pw->j[1];
            vp0 = pw->v[0]; vp1 = pw->v[1]; vp2 = pw->v[2];
        }
        const int a = b->qadr;
        const double at0 = b->at[0], at1 = b->at[1];
        double th, ca, sa, x, y, jx, jy, rx = 0, ry = 0, v0, v1, v2, c1 = 0, c2 = 0;
        switch (b->joint) {
        case GAIT_JOINT_FREE: {
            /* j is the origin, so the columns for x, y and the angle are
             * (0, 1, 0), (0, 0, 1) and (1, 0, 0) there; the angle column
             * turns about o as the origin moves, which is c. */
            const double w0 = qd[a + 2], vx = qd[a], vy = qd[a + 1];
            th = q[a + 2];
            angle_sincos(bw, th, &ca, &sa);
            x = jx = q[a] - o0;
            y = jy = q[a + 1] - o1;
            v0 = w0;
            v1 = vx;
            v2 = vy;
            c1 = w0 * vy;
            c2 = -w0 * vx;
            break;
        }
        case GAIT_JOINT_PIN: {
            /* The world angle is summed, and its sine and cosine taken,
             * rather than rotations composed: fewer operations, and no
             * drift of cos^2 + sin^2 from 1 down a long chain. */
            const double w0 = qd[a];
            th = pt + q[a];
            angle_sincos(bw, th, &ca, &sa);
            const double dx = pc * at0 - ps * at1, dy = ps * at0 + pc * at1;
            x = jx = px + dx;
            y = jy = py + dy;
            rx = (px - pjx) + dx;
            ry = (py - pjy) + dy;
            /* The joint point moves with the parent; c = v x S qd. */
            v1 = vp1 - vp0 * ry;
            v2 = vp2 + vp0 * rx;
            v0 = vp0 + w0;
            c1 = w0 * v2;
            c2 = -w0 * v1;
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double ax = b->axis[0], ay = b->axis[1], qa = q[a], w0 = qd[a];
            th = pt; ca = pc; sa = ps;
            const double lx0 = at0 + qa * ax, ly0 = at1 + qa * ay;
            x = px + (pc * lx0 - ps * ly0);
            y = py + (ps * lx0 + pc * ly0);
            jx = par >= 0 ? pjx : x;
            jy = par >= 0 ? pjy : y;
            const double e1 = pc * ax - ps * ay, e2 = ps * ax + pc * ay;
            bw->e[0] = e1; bw->e[1] = e2;
            const double s1 = e1 * w0, s2 = e2 * w0;
            v0 = vp0;
            v1 = vp1 + s1;
            v2 = vp2 + s2;
            c1 = -vp0 * s2;
            c2 = vp0 * s1;
            break;
        }
        case GAIT_JOINT_FIXED:
        default:
            th = pt; ca = pc; sa = ps;
            x = px + (pc * at0 - ps * at1);
            y = py + (ps * at0 + pc * at1);
            jx = par >= 0 ? pjx : x;
            jy = par >= 0 ? pjy : y;
            v0 = vp0; v1 = vp1; v2 = vp2;
            break;
        }
        const double cx = b->com[0], cy = b->com[1];
        const double rcx = ca * cx - sa * cy, rcy = sa * cx + ca * cy;
        bw->th = th;
        bw->cs[0] = ca; bw->cs[1] = sa;
        bw->p[0] = x; bw->p[1] = y;
        bw->j[0] = jx; bw->j[1] = jy;
        bw->r[0] = rx; bw->r[1] = ry;
        bw->cw[0] = x + rcx;
        bw->cw[1] = y + rcy;
        bw->cj[0] = (x - jx) + rcx;
        bw->cj[1] = (y - jy) + rcy;
        bw->v[0] = v0; bw->v[1] = v1; bw->v[2] = v2;
        /* c[0] is 0 for every joint type and never written (see data.c) */
        bw->c[1] = c1; bw->c[2] = c2;
        lt = th; lc = ca; ls = sa; lx = x; ly = y; ljx = jx; ljy = jy;
        lv0 = v0; lv1 = v1; lv2 = v2;
    }
    for (int f = 0; f < m->nfoot; f++) {
        const gait_foot *ft = &m->foot[f];
        const gait__bodywork *bw = &wb[ft->body];
        const double ca = bw->cs[0], sa = bw->cs[1], v0 = bw->v[0];
        const double dx = ca * ft->at[0] - sa * ft->at[1], dy = sa * ft->at[0] + ca * ft->at[1];
        const double rx = bw->p[0] + dx, ry = bw->p[1] + dy;
        w->footp[2 * f] = rx + o0;
        w->footp[2 * f + 1] = ry + o1;
        /* the foot's velocity from the twist at j */
        const double fx = (bw->p[0] - bw->j[0]) + dx, fy = (bw->p[1] - bw->j[1]) + dy;
        w->footv[2 * f] = bw->v[1] - v0 * fy;
        w->footv[2 * f + 1] = bw->v[2] + v0 * fx;
    }
}

void gait_kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    gait__kinematics(m, d, q, qd);
}

/* The articulated-body passes, given the workspace kinematics, external
 * forces and the joint forces tau.
 *
 * Inward: each body starts from its rigid inertia and velocity-product
 * force at its j (written out for a planar body: I = [ic + m|c|^2, -m cy,
 * m cx; m, 0; m], and v x* I v, whose moment is m w (cx vx + cy vy)), adds
 * what its children hand it, and projects through its joint.  At its j a
 * pin's S is (1, 0, 0): D is the first entry, U the first column, and what
 * passes through the pin is a translational 2x2 block (no moment but tau),
 * moved to the parent's j by r in a few multiply-adds.  A slide's S is
 * (0, e), with the parent's j as its own, so nothing moves.  What the
 * outward pass needs of a one-coordinate joint is folded into W = U / D
 * and u = (tau - S^T pA - U.c) / D, so that there qdd = u - W.a_parent:
 * one dot product per joint on the path from the root to the tip, where,
 * as in the kinematics, a parent listed just before its child hands over
 * in registers.  (Inward, the same hand-over spilled to the stack and
 * measured no faster.) */
static void aba(const gait_model *m, gait__work *w, const double *tau, double g, double *qdd)
{
    gait__bodywork *wb = w->b;
    const int nb = m->nbody;
    const int *child = w->child, *sibling = w->child + nb;
    const unsigned char *footed = w->footed;
    for (int i = nb - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &wb[i];
        const double mass = b->mass, cx = bw->cj[0], cy = bw->cj[1];
        const double v0 = bw->v[0], v1 = bw->v[1], v2 = bw->v[2], mw = mass * v0;
        double I0 = b->inertia + mass * (cx * cx + cy * cy), I1 = -mass * cy, I2 = mass * cx;
        double I3 = mass, I4 = 0, I5 = mass;
        double p0 = mw * (cx * v1 + cy * v2);
        double p1 = -mw * (v2 + cx * v0);
        double p2 = mw * (v1 - cy * v0);
        if (footed[i]) {
            p0 -= bw->fext[0]; p1 -= bw->fext[1]; p2 -= bw->fext[2];
        }
        for (int k = child[i]; k >= 0; k = sibling[k]) {
            const gait__bodywork *cw = &wb[k];
            I0 += cw->Ia[0]; I1 += cw->Ia[1]; I2 += cw->Ia[2];
            I3 += cw->Ia[3]; I4 += cw->Ia[4]; I5 += cw->Ia[5];
            p0 += cw->pa[0]; p1 += cw->pa[1]; p2 += cw->pa[2];
        }
        const int a = b->qadr;
        const double c1 = bw->c[1], c2 = bw->c[2];
        switch (b->joint) {
        case GAIT_JOINT_PIN: {
            const double r = 1.0 / I0, u = tau[a] - p0;
            const double W1 = I1 * r, W2 = I2 * r;
            bw->W[1] = W1; bw->W[2] = W2;
            bw->u = u * r - (W1 * c1 + W2 * c2);
            if (b->parent < 0) continue;
            /* Ia = IA - U U^T / D, pa = pA + Ia c + U u / D at j, whose
             * moment row is (0, 0, 0) and tau; then at the parent's j. */
            const double M11 = I3 - W1 * I1, M12 = I4 - W1 * I2, M22 = I5 - W2 * I2;
            const double f1 = p1 + (M11 * c1 + M12 * c2) + W1 * u;
            const double f2 = p2 + (M12 * c1 + M22 * c2) + W2 * u;
            const double rx = bw->r[0], ry = bw->r[1];
            const double h1 = rx * M12 - ry * M11, h2 = rx * M22 - ry * M12;
            bw->Ia[0] = rx * h2 - ry * h1; bw->Ia[1] = h1; bw->Ia[2] = h2;
            bw->Ia[3] = M11; bw->Ia[4] = M12; bw->Ia[5] = M22;
            bw->pa[0] = tau[a] + (rx * f2 - ry * f1);
            bw->pa[1] = f1;
            bw->pa[2] = f2;
            continue;
        }
        case GAIT_JOINT_SLIDE: {
            const double s1 = bw->e[0], s2 = bw->e[1];
            const double U0 = I1 * s1 + I2 * s2;
            const double U1 = I3 * s1 + I4 * s2;
            const double U2 = I4 * s1 + I5 * s2;
            const double r = 1.0 / (U1 * s1 + U2 * s2);
            const double ur = (tau[a] - (p1 * s1 + p2 * s2)) * r;
            const double W0 = U0 * r, W1 = U1 * r, W2 = U2 * r;
            bw->W[0] = W0; bw->W[1] = W1; bw->W[2] = W2;
            bw->u = ur - (W1 * c1 + W2 * c2);
            if (b->parent < 0) continue;
            /* Ia = IA - U U^T / D, pa = pA + Ia c + U u / D, with c = (0, c1, c2). */
            const double J0 = I0 - W0 * U0, J1 = I1 - W0 * U1, J2 = I2 - W0 * U2;
            const double J3 = I3 - W1 * U1, J4 = I4 - W1 * U2, J5 = I5 - W2 * U2;
            bw->Ia[0] = J0; bw->Ia[1] = J1; bw->Ia[2] = J2;
            bw->Ia[3] = J3; bw->Ia[4] = J4; bw->Ia[5] = J5;
            bw->pa[0] = p0 + (J1 * c1 + J2 * c2) + U0 * ur;
            bw->pa[1] = p1 + (J3 * c1 + J4 * c2) + U1 * ur;
            bw->pa[2] = p2 + (J4 * c1 + J5 * c2) + U2 * ur;
            continue;
        }
        case GAIT_JOINT_FREE: {
            /* A root whose S at j is a permutation: IA a = f - pA with the
             * joint force f = (tau_angle, tau_x, tau_y) gives a directly,
             * and qdd = S^T (a - a_world - c). */
            const gait__sym3 IA = {I0, I1, I2, I3, I4, I5};
            gait__sym3 X;
            sym_inverse(IA, X);
            const double f[3] = {tau[a + 2] - p0, tau[a] - p1, tau[a + 1] - p2};
            double acc[3];
            sym_mul(X, f, acc);
            bw->a[0] = acc[0]; bw->a[1] = acc[1]; bw->a[2] = acc[2];
            qdd[a] = acc[1] - c1;
            qdd[a + 1] = (acc[2] - g) - c2;
            qdd[a + 2] = acc[0];
            continue;
        }
        case GAIT_JOINT_FIXED:
        default:
            if (b->parent < 0) continue;
            bw->Ia[0] = I0; bw->Ia[1] = I1; bw->Ia[2] = I2;
            bw->Ia[3] = I3; bw->Ia[4] = I4; bw->Ia[5] = I5;
            bw->pa[0] = p0; bw->pa[1] = p1; bw->pa[2] = p2;
            continue;
        }
    }
    /* body i - 1's acceleration */
    double la0 = 0, la1 = 0, la2 = 0;
    for (int i = 0; i < nb; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &wb[i];
        const int par = b->parent;
        double a0 = 0, a1 = 0, a2 = g;
        if (par >= 0 && par == i - 1) {
            a0 = la0; a1 = la1; a2 = la2;
        } else if (par >= 0) {
            const gait__bodywork *pw = &wb[par];
            a0 = pw->a[0]; a1 = pw->a[1]; a2 = pw->a[2];
        }
        const int qa = b->qadr;
        switch (b->joint) {
        case GAIT_JOINT_PIN: {
            /* the parent's acceleration at this j, then this body's */
            a1 -= a0 * bw->r[1];
            a2 += a0 * bw->r[0];
            const double x = bw->u - (a0 + bw->W[1] * a1 + bw->W[2] * a2);
            qdd[qa] = x;
            a0 += x;
            a1 += bw->c[1];
            a2 += bw->c[2];
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double x = bw->u - (bw->W[0] * a0 + bw->W[1] * a1 + bw->W[2] * a2);
            qdd[qa] = x;
            a1 = (a1 + bw->c[1]) + bw->e[0] * x;
            a2 = (a2 + bw->c[2]) + bw->e[1] * x;
            break;
        }
        case GAIT_JOINT_FREE:
            a0 = bw->a[0]; a1 = bw->a[1]; a2 = bw->a[2];
            break;
        case GAIT_JOINT_FIXED:
        default:
            break;
        }
        bw->a[0] = la0 = a0; bw->a[1] = la1 = a1; bw->a[2] = la2 = a2;
    }
}

/* Forward dynamics given the workspace kinematics of (q, qd). */
void gait__forward_at(const gait_model *m, gait_data *d, double t, const double *q,
                      const double *qd, double *qdd)
{
    gait__work *w = GAIT__W(d);
    gait__ground_forces(m, d);
    const double *act = NULL;  /* no controller: no actuation */
    if (d->control.force) {
        memset(w->act, 0, (size_t)m->nq * sizeof *w->act);
        d->control.force(d->control.ctx, m, d, t, q, qd, w->act);
        act = w->act;
    }
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const int a = b->qadr;
        if (b->nq == 1) {
            const double ac = act ? act[a] : 0.0;
            d->tau[a] = ac - d->stiffness[i] * (q[a] - b->rest) - b->damping * qd[a];
        } else {
            for (int k = 0; k < b->nq; k++) d->tau[a + k] = act ? act[a + k] : 0.0;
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
    gait__work *w = GAIT__W(d);
    gait__kinematics(m, d, q, qd);
    /* Without the ground: clear what gait__ground_forces may have left. */
    for (int i = 0; i < m->nbody; i++) w->b[i].fext[0] = w->b[i].fext[1] = w->b[i].fext[2] = 0;
    aba(m, w, tau, m->gravity, qdd);
}

/* Column k of body b's motion subspace at its j. */
static void joint_column(const gait_body *b, const gait__bodywork *bw, int k, double s[3])
{
    s[0] = s[1] = s[2] = 0;
    switch (b->joint) {
    case GAIT_JOINT_FREE: s[k == 2 ? 0 : k + 1] = 1; break;
    case GAIT_JOINT_PIN: s[0] = 1; break;
    case GAIT_JOINT_SLIDE: s[1] = bw->e[0]; s[2] = bw->e[1]; break;
    case GAIT_JOINT_FIXED:
    default: break;
    }
}

/* A force f at a body's j, seen at its parent's (r = j - j_parent). */
static inline void force_to_parent(const double r[2], double f[3])
{
    f[0] += r[0] * f[2] - r[1] * f[1];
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
        /* the parent's acceleration at this j */
        double a[3] = {ap[0], ap[1] - ap[0] * bw->r[1], ap[2] + ap[0] * bw->r[0]};
        for (int j = 0; j < b->nq; j++) {
            double s[3];
            joint_column(b, bw, j, s);
            for (int k = 0; k < 3; k++) a[k] += s[k] * qdd[b->qadr + j];
        }
        for (int k = 0; k < 3; k++) bw->a[k] = a[k] + bw->c[k];
        /* The body's net force, kept in pA for the backward pass. */
        gait__sym3 I;
        body_inertia(b->mass, b->inertia, bw->cj, I);
        double Ia[3], h[3], vh[3];
        sym_mul(I, bw->a, Ia);
        sym_mul(I, bw->v, h);
        crf(bw->v, h, vh);
        for (int k = 0; k < 3; k++) bw->pA[k] = Ia[k] + vh[k];
    }
    for (int i = m->nbody - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &w->b[i];
        for (int j = 0; j < b->nq; j++) {
            double s[3];
            joint_column(b, bw, j, s);
            tau[b->qadr + j] = dot3(s, bw->pA);
        }
        if (b->parent >= 0) {
            gait__bodywork *pw = &w->b[b->parent];
            double f[3] = {bw->pA[0], bw->pA[1], bw->pA[2]};
            force_to_parent(bw->r, f);
            for (int k = 0; k < 3; k++) pw->pA[k] += f[k];
        }
    }
}

void gait_mass_matrix(const gait_model *m, gait_data *d, const double *q, double *M)
{
    gait__work *w = GAIT__W(d);
    const int n = m->nq;
    memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
    /* Velocities do not enter M; kinematics with qd = 0 gives j and centres. */
    memset(w->xt, 0, (size_t)n * sizeof *w->xt);
    gait__kinematics(m, d, q, w->xt);
    for (int i = 0; i < m->nbody; i++)
        body_inertia(m->body[i].mass, m->body[i].inertia, w->b[i].cj, w->b[i].IA);
    /* Composite inertias, each moved to its parent's j: X^T I X with X the
     * shift of motion by r, (w, vx, vy) -> (w, vx - w ry, vy + w rx). */
    for (int i = m->nbody - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        if (b->parent < 0) continue;
        const double *A = w->b[i].IA, rx = w->b[i].r[0], ry = w->b[i].r[1];
        const double h0 = A[0] - ry * A[1] + rx * A[2];
        const double h1 = A[1] - ry * A[3] + rx * A[4];
        const double h2 = A[2] - ry * A[4] + rx * A[5];
        const gait__sym3 X = {h0 - ry * h1 + rx * h2, h1, h2, A[3], A[4], A[5]};
        for (int k = 0; k < 6; k++) w->b[b->parent].IA[k] += X[k];
    }
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        for (int c = 0; c < b->nq; c++) {
            double s[3], F[3];
            joint_column(b, &w->b[i], c, s);
            sym_mul(w->b[i].IA, s, F);
            const int row = b->qadr + c;
            for (int c2 = 0; c2 < b->nq; c2++) {
                joint_column(b, &w->b[i], c2, s);
                M[row * n + b->qadr + c2] = dot3(s, F);
            }
            for (int k = i, j = b->parent; j >= 0; k = j, j = m->body[j].parent) {
                const gait_body *bj = &m->body[j];
                force_to_parent(w->b[k].r, F);
                for (int c2 = 0; c2 < bj->nq; c2++) {
                    joint_column(bj, &w->b[j], c2, s);
                    double v = dot3(s, F);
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
