/*
 * dynamics.c: forward dynamics of a planar tree by the articulated-body
 * algorithm, and the kinematics it starts from: the hot path of every
 * simulation step, with the positions it leaves for the controller and the
 * measures (gait_eval_*).  Inverse dynamics and the mass matrix, which no
 * step needs, are in inverse_dynamics.c.
 *
 * Every spatial quantity is in world axes at the evaluation's reference
 * point (see internal.h), so no coordinate transforms are needed between a
 * body and its parent: the articulated inertias simply add.  Gravity enters
 * as an upward acceleration of the world (Featherstone, RBDA, sec. 5.3).
 * Reference: R. Featherstone, Rigid Body Dynamics Algorithms, Springer 2008,
 * ch. 7 (ABA), and sec. 2.16 for planar vectors.
 */
#include <math.h>
#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

/* cos and sin of a body's world angle q, without a call to sin and cos for
 * most evaluations: the body keeps those of q0, the multiple of 1/16 rad
 * nearest to q (a body turns far less than that between evaluations, so
 * q0 seldom changes), and the rest d = q - q0 (exact: |d| <= 1/32) enters
 * through the addition formulas, with Taylor series of sin d and cos d - 1
 * (the first terms left out are under 2.2e-17).  The result depends on q
 * alone, not on the angles seen before, and is within 1.2e-16 of libm's:
 * an absolute bound, as composing rotations gave (near a zero of sin or
 * cos the relative error grows, which no position or velocity feels). */
static inline void angle_sincos(gait__bodywork *bw, double q, double *c, double *s)
{
    /* The cached grid point serves while q is strictly nearer to it than
     * to any other: it is then the point rounding q * 16 would give, so
     * the result still depends on q alone, and d is one step from q where
     * rounding first took three (3 % on the chain).  NaN (nothing cached
     * yet) fails the test.  Only angles well inside the range of the grid
     * (|q| < 2^19) are cached, so a cached point never serves an angle
     * outside it (|q| >= 1e6): the test of that range is needed only when
     * the cache misses (5 instructions per angle fewer). */
    double k = bw->jk, d = q - k * 0.0625, c0, s0;
    if (fabs(d) < 0.03125) {
        c0 = bw->jc;
        s0 = bw->js;
    } else {
        if (!(fabs(q) < 1e6)) {  /* also NaN and inf: let libm decide */
            *c = cos(q);
            *s = sin(q);
            return;
        }
        /* q * 16 to the nearest integer (in the current rounding mode; an
         * -ffast-math build would fold the two additions away) */
        k = (q * 16.0 + 0x1.8p52) - 0x1.8p52;
        c0 = cos(k * 0.0625);
        s0 = sin(k * 0.0625);
        d = q - k * 0.0625;
        if (fabs(q) < 0x1p19) {
            bw->jk = k;
            bw->jc = c0;
            bw->js = s0;
        }
    }
    /* Estrin's scheme rather than Horner's: the pair is on the path from
     * one body to the next, and this takes two dependent steps off it
     * (a chain of 11 pins evaluates 3-4 % faster).  cos's d^8 term, under
     * 2.2e-17, is left out with the rest. */
    const double z = d * d, z2 = z * z;
    const double sd = d + (d * z) * ((-1.0 / 6 + z * (1.0 / 120)) + z2 * (-1.0 / 5040));
    const double cm = z * -0.5 + z2 * (1.0 / 24 + z * (-1.0 / 720));
    *c = c0 + (c0 * cm - s0 * sd);
    *s = s0 + (s0 * cm + c0 * sd);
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
GAIT__HOT static void kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd,
                                 const int all_feet)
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
    double lt = 0, lc = 1, ls = 0, lx = 0, ly = 0, lv0 = 0, lv1 = 0, lv2 = 0;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &wb[i];
        const int par = b->parent;
        double pt = 0, pc = 1, ps = 0, px = -o0, py = -o1, vp0 = 0, vp1 = 0, vp2 = 0;
        if (par >= 0 && par == i - 1) {
            pt = lt; pc = lc; ps = ls; px = lx; py = ly; vp0 = lv0; vp1 = lv1; vp2 = lv2;
        } else if (par >= 0) {
            const gait__bodywork *pw = &wb[par];
            pt = pw->th;
            pc = pw->cs[0]; ps = pw->cs[1];
            px = pw->p[0]; py = pw->p[1];
            vp0 = pw->v[0]; vp1 = pw->v[1]; vp2 = pw->v[2];
        }
        const int a = b->qadr;
        const double at0 = b->at[0], at1 = b->at[1];
        double th, ca, sa, x, y, v0, v1, v2, c1 = 0, c2 = 0;
        switch (b->joint) {
        case GAIT_JOINT_FREE: {
            const double qx = q[a], qy = q[a + 1], w0 = qd[a + 2], vx = qd[a], vy = qd[a + 1];
            th = q[a + 2];
            angle_sincos(bw, th, &ca, &sa);
            x = qx - o0;
            y = qy - o1;
            /* Columns for x, y, angle; the angle column turns about the origin. */
            /* The constant entries are set once (data.c). */
            bw->S[2][1] = y; bw->S[2][2] = -x;
            v0 = w0;
            v1 = vx + y * w0;
            v2 = vy - x * w0;
            /* d/dt of the angle column, times the angle rate. */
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
            x = px + (pc * at0 - ps * at1);
            y = py + (ps * at0 + pc * at1);
            /* S = (1, y, -x); the joint's twist S qd and its product with
             * the parent's twist (c = vp x S qd, whose moment part is 0). */
            bw->S[0][1] = y; bw->S[0][2] = -x;  /* S[0][0] = 1 (data.c) */
            const double s1 = y * w0, s2 = -x * w0;
            v0 = vp0 + w0;
            v1 = vp1 + s1;
            v2 = vp2 + s2;
            c1 = w0 * (vp2 + vp0 * x);
            c2 = w0 * (vp0 * y - vp1);
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double ax = b->axis[0], ay = b->axis[1], qa = q[a], w0 = qd[a];
            th = pt; ca = pc; sa = ps;
            const double rx = at0 + qa * ax, ry = at1 + qa * ay;
            x = px + (pc * rx - ps * ry);
            y = py + (ps * rx + pc * ry);
            const double e1 = pc * ax - ps * ay, e2 = ps * ax + pc * ay;
            bw->S[0][1] = e1; bw->S[0][2] = e2;  /* S[0][0] = 0 (data.c) */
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
            v0 = vp0; v1 = vp1; v2 = vp2;
            break;
        }
        const double cx = b->com[0], cy = b->com[1];
        bw->th = th;
        bw->cs[0] = ca; bw->cs[1] = sa;
        bw->p[0] = x; bw->p[1] = y;
        bw->cw[0] = x + (ca * cx - sa * cy);
        bw->cw[1] = y + (sa * cx + ca * cy);
        bw->v[0] = v0; bw->v[1] = v1; bw->v[2] = v2;
        /* c[0] is 0 for every joint type and never written (see data.c) */
        bw->c[1] = c1; bw->c[2] = c2;
        lt = th; lc = ca; ls = sa; lx = x; ly = y; lv0 = v0; lv1 = v1; lv2 = v2;
    }
    /* An RK4 stage without a controller needs only the feet in contact
     * (the ground forces); the others are read after the step, when the
     * guards' pass has computed them all. */
    for (int f = 0; f < m->nfoot; f++) {
        if (!all_feet && !d->contact[f].active) continue;
        const gait_foot *ft = &m->foot[f];
        const gait__bodywork *bw = &wb[ft->body];
        const double ca = bw->cs[0], sa = bw->cs[1], v0 = bw->v[0];
        double rx = bw->p[0] + (ca * ft->at[0] - sa * ft->at[1]);
        double ry = bw->p[1] + (sa * ft->at[0] + ca * ft->at[1]);
        w->footp[2 * f] = rx + o0;
        w->footp[2 * f + 1] = ry + o1;
        w->footv[2 * f] = bw->v[1] - v0 * ry;
        w->footv[2 * f + 1] = bw->v[2] + v0 * rx;
    }
}

/* The clones are static: clang 14 names the dispatcher of an external
 * one apart from the function, so other files' calls would not link. */
void gait__kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    kinematics(m, d, q, qd, 1);
}

void gait_kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd)
{
    kinematics(m, d, q, qd, 1);
}

/* The articulated-body passes, given the workspace kinematics, external
 * forces and the joint forces tau.
 *
 * Inward: each body starts from its rigid inertia and velocity-product
 * force (written out for a planar body: I = [ic + m|c|^2, -m cy, m cx;
 * m, 0; m], and v x* I v, whose moment is m w (cx vx + cy vy)), adds what
 * its children hand it, and projects through its joint.  A pin's S is
 * (1, y, -x) and a slide's (0, e), so the projections are written out
 * rather than multiplied by the zeros and ones.
 *
 * The inertias and biases travel up the tree scaled: a body holds N and P
 * with its articulated inertia N / s and bias P / s, and the projection
 * (D = S^T N S, U = N S, e = s tau - S^T P) hands on
 *     N' = D N - U U^T,  P' = D P + N' c + e U,  s' = s D,
 * which is Featherstone's IA - U U^T / D and pA + Ia c + U u / D times
 * s' (the factors cancel: W = U / D, and the outward pass's
 * (e - U.c) / D, are the unscaled ones).  So no division stands on the
 * path from the tip to the root (1 / D is taken beside it, for the outward
 * pass): on an 11-rod chain each pin's division had been on it, and an
 * evaluation was latency-bound.  A body takes over the scale of its first
 * child (data.c lists the one with the deepest subtree first); other
 * children are brought to it by s_first / s_k, whose reciprocal is
 * carried as 1 / s = (1 / D) (1 / s_child).  The scale is a product of
 * D's down the path: if it ever leaves 2^+-400 the body sets it back to 1.
 * A free root takes the scaled values as they are: its 3x3 solve has the
 * same factor in D and in u = s tau - S^T P.
 *
 * What the outward pass needs of a one-coordinate joint is folded into
 * W = U / D and ue = (e - U.c) / D, so that there qdd = ue - W.a_parent:
 * one dot product per joint on the path from the root to the tip, where,
 * as in the kinematics, a parent listed just before its child hands over
 * in registers. */
GAIT__INLINE void aba_core(const gait_model *m, gait__work *w, const double *tau, double g, double *qdd)
{
    gait__bodywork *wb = w->b;
    const int nb = m->nbody;
    const int *child = w->child, *sibling = w->child + nb;
    const unsigned char *footed = w->footed;
    for (int i = nb - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        gait__bodywork *bw = &wb[i];
        const double mass = b->mass, cx = bw->cw[0], cy = bw->cw[1];
        const double v0 = bw->v[0], v1 = bw->v[1], v2 = bw->v[2], mw = mass * v0;
        double I0 = b->inertia + mass * (cx * cx + cy * cy), I1 = -mass * cy, I2 = mass * cx;
        double I3 = mass, I4 = 0, I5 = mass;
        double p0 = mw * (cx * v1 + cy * v2);
        double p1 = -mw * (v2 + cx * v0);
        double p2 = mw * (v1 - cy * v0);
        if (footed[i]) {
            p0 -= bw->fext[0]; p1 -= bw->fext[1]; p2 -= bw->fext[2];
        }
        double sg = 1, rsg = 1;   /* this body's scale and its reciprocal */
        int k = child[i];
        if (k >= 0) {
            const gait__bodywork *cw = &wb[k];
            sg = cw->sc;
            rsg = cw->rsc;
            /* I4 is 0 in a rigid inertia */
            I0 = I0 * sg + cw->Ia[0]; I1 = I1 * sg + cw->Ia[1]; I2 = I2 * sg + cw->Ia[2];
            I3 = I3 * sg + cw->Ia[3]; I4 = cw->Ia[4]; I5 = I5 * sg + cw->Ia[5];
            p0 = p0 * sg + cw->pa[0]; p1 = p1 * sg + cw->pa[1]; p2 = p2 * sg + cw->pa[2];
            for (k = sibling[k]; k >= 0; k = sibling[k]) {
                cw = &wb[k];
                const double f = sg * cw->rsc;
                I0 += f * cw->Ia[0]; I1 += f * cw->Ia[1]; I2 += f * cw->Ia[2];
                I3 += f * cw->Ia[3]; I4 += f * cw->Ia[4]; I5 += f * cw->Ia[5];
                p0 += f * cw->pa[0]; p1 += f * cw->pa[1]; p2 += f * cw->pa[2];
            }
            if (sg < 0x1p-400 || sg > 0x1p400) {
                I0 *= rsg; I1 *= rsg; I2 *= rsg; I3 *= rsg; I4 *= rsg; I5 *= rsg;
                p0 *= rsg; p1 *= rsg; p2 *= rsg;
                sg = rsg = 1;
            }
        }
        const int a = b->qadr;
        double U0, U1, U2, D, e;
        switch (b->joint) {
        case GAIT_JOINT_PIN: {
            const double s1 = bw->S[0][1], s2 = bw->S[0][2];
            U0 = I0 + I1 * s1 + I2 * s2;
            U1 = I1 + I3 * s1 + I4 * s2;
            U2 = I2 + I4 * s1 + I5 * s2;
            D = U0 + U1 * s1 + U2 * s2;
            e = tau[a] * sg - (p0 + p1 * s1 + p2 * s2);
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double s1 = bw->S[0][1], s2 = bw->S[0][2];
            U0 = I1 * s1 + I2 * s2;
            U1 = I3 * s1 + I4 * s2;
            U2 = I4 * s1 + I5 * s2;
            D = U1 * s1 + U2 * s2;
            e = tau[a] * sg - (p1 * s1 + p2 * s2);
            break;
        }
        case GAIT_JOINT_FREE: {
            /* Columns (0, 1, 0), (0, 0, 1), (1, s1, s2); free joints are roots. */
            const double s1 = bw->S[2][1], s2 = bw->S[2][2];
            double (*Uf)[3] = bw->U;
            Uf[0][0] = I1; Uf[0][1] = I3; Uf[0][2] = I4;
            Uf[1][0] = I2; Uf[1][1] = I4; Uf[1][2] = I5;
            const double W0 = I0 + I1 * s1 + I2 * s2;
            const double W1 = I1 + I3 * s1 + I4 * s2;
            const double W2 = I2 + I4 * s1 + I5 * s2;
            Uf[2][0] = W0; Uf[2][1] = W1; Uf[2][2] = W2;
            const gait__sym3 Df = {I3, I4, W1, I5, W2, W0 + W1 * s1 + W2 * s2};
            sym_inverse(Df, bw->D);
            bw->u[0] = tau[a] * sg - p1;
            bw->u[1] = tau[a + 1] * sg - p2;
            bw->u[2] = tau[a + 2] * sg - (p0 + p1 * s1 + p2 * s2);
            continue;
        }
        case GAIT_JOINT_FIXED:
        default:
            if (b->parent < 0) continue;
            bw->Ia[0] = I0; bw->Ia[1] = I1; bw->Ia[2] = I2;
            bw->Ia[3] = I3; bw->Ia[4] = I4; bw->Ia[5] = I5;
            bw->pa[0] = p0; bw->pa[1] = p1; bw->pa[2] = p2;
            bw->sc = sg;
            bw->rsc = rsg;
            continue;
        }
        const double c1 = bw->c[1], c2 = bw->c[2];
        const double r = 1.0 / D;
        bw->U[0][0] = U0 * r; bw->U[0][1] = U1 * r; bw->U[0][2] = U2 * r;
        bw->u[0] = (e - (U1 * c1 + U2 * c2)) * r;
        if (b->parent < 0) continue;
        const double J0 = I0 * D - U0 * U0, J1 = I1 * D - U0 * U1, J2 = I2 * D - U0 * U2;
        const double J3 = I3 * D - U1 * U1, J4 = I4 * D - U1 * U2, J5 = I5 * D - U2 * U2;
        bw->Ia[0] = J0; bw->Ia[1] = J1; bw->Ia[2] = J2;
        bw->Ia[3] = J3; bw->Ia[4] = J4; bw->Ia[5] = J5;
        bw->pa[0] = p0 * D + (J1 * c1 + J2 * c2) + U0 * e;
        bw->pa[1] = p1 * D + (J3 * c1 + J4 * c2) + U1 * e;
        bw->pa[2] = p2 * D + (J4 * c1 + J5 * c2) + U2 * e;
        bw->sc = sg * D;
        bw->rsc = rsg * r;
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
            /* In two halves rather than one running sum: the parent's a
             * arrives at once, and this takes a step off the path from the
             * root to the tip (3 % on the chain). */
            const double x = (bw->u[0] - bw->U[0][0] * a0) - (bw->U[0][1] * a1 + bw->U[0][2] * a2);
            qdd[qa] = x;
            a0 = a0 + x;  /* S[0][0] = 1 */
            a1 = (a1 + bw->c[1]) + bw->S[0][1] * x;
            a2 = (a2 + bw->c[2]) + bw->S[0][2] * x;
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double x = (bw->u[0] - bw->U[0][0] * a0) - (bw->U[0][1] * a1 + bw->U[0][2] * a2);
            qdd[qa] = x;
            /* S[0][0] = 0: a0 as it came */
            a1 = (a1 + bw->c[1]) + bw->S[0][1] * x;
            a2 = (a2 + bw->c[2]) + bw->S[0][2] * x;
            break;
        }
        case GAIT_JOINT_FREE: {
            const double (*U)[3] = (const double (*)[3])bw->U;
            const double *Di = bw->D;
            a1 += bw->c[1];
            a2 += bw->c[2];
            const double r0 = bw->u[0] - (U[0][0] * a0 + U[0][1] * a1 + U[0][2] * a2);
            const double r1 = bw->u[1] - (U[1][0] * a0 + U[1][1] * a1 + U[1][2] * a2);
            const double r2 = bw->u[2] - (U[2][0] * a0 + U[2][1] * a1 + U[2][2] * a2);
            const double x0 = Di[0] * r0 + Di[1] * r1 + Di[2] * r2;
            const double x1 = Di[1] * r0 + Di[3] * r1 + Di[4] * r2;
            const double x2 = Di[2] * r0 + Di[4] * r1 + Di[5] * r2;
            qdd[qa] = x0; qdd[qa + 1] = x1; qdd[qa + 2] = x2;
            a0 += x2;
            a1 += x0 + bw->S[2][1] * x2;
            a2 += x1 + bw->S[2][2] * x2;
            break;
        }
        case GAIT_JOINT_FIXED:
        default:
            break;
        }
        bw->a[0] = la0 = a0; bw->a[1] = la1 = a1; bw->a[2] = la2 = a2;
    }
}

/* a a - b for a = 1 + 2^-27, b = 1 + 2^-26 is 2^-54 when a a is not
 * rounded before the subtraction, else 0: whether this clone fuses, as its
 * siblings above do (the batched step must round as they do). */
GAIT__HOT static int hot_contracts(void)
{
    volatile double va = 1 + 0x1p-27, vb = 1 + 0x1p-26;
    const double a = va, b = vb;
    return a * a - b != 0;
}

int gait__hot_contracts(void)
{
    return hot_contracts();
}

/* The passes for given joint forces (gait_forward_tau). */
GAIT__HOT static void aba(const gait_model *m, gait__work *w, const double *tau, double g, double *qdd)
{
    aba_core(m, w, tau, g, qdd);
}

/* The joint forces, actuation (act, or none if NULL) plus the springs and
 * dampers, into d->tau, then the passes: in one clone, so that the
 * forces' multiply-adds are FMAs where the processor has them.  They come
 * from the lists data.c made: the same sums, in the same order, as a walk
 * over the bodies, without its tests per body. */
GAIT__HOT static void aba_passive(const gait_model *m, gait_data *d, const double *q,
                                  const double *qd, const double *act, double *qdd)
{
    gait__work *w = GAIT__W(d);
    double *restrict tau = d->tau;
    const double *stiff = d->stiffness;
    const gait__spring *sp = w->spring;
    const int ns = w->nspring, nf = w->nfreeq;
    if (act) {
        for (int j = 0; j < ns; j++) {
            const int a = sp[j].qadr;
            tau[a] = act[a] - stiff[sp[j].body] * (q[a] - sp[j].rest) - sp[j].damping * qd[a];
        }
        for (int j = 0; j < nf; j++) tau[w->freeq[j]] = act[w->freeq[j]];
    } else {
        for (int j = 0; j < ns; j++) {
            const int a = sp[j].qadr;
            tau[a] = 0.0 - stiff[sp[j].body] * (q[a] - sp[j].rest) - sp[j].damping * qd[a];
        }
        for (int j = 0; j < nf; j++) tau[w->freeq[j]] = 0.0;
    }
    aba_core(m, w, tau, m->gravity, qdd);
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
    aba_passive(m, d, q, qd, act, qdd);
    /* The power of every force but gravity: joint forces times joint
     * rates, ground forces times foot velocities (the energy balance of
     * gait_run). */
    double p = 0;
    for (int i = 0; i < m->nq; i++) p += d->tau[i] * qd[i];
    for (int f = 0; f < m->nfoot; f++)
        if (d->contact[f].active)
            p += d->contact[f].force[0] * w->footv[2 * f] + d->contact[f].force[1] * w->footv[2 * f + 1];
    w->power = p;
    d->evaluations++;
}

void gait_forward(const gait_model *m, gait_data *d, double t, const double *q,
                  const double *qd, double *qdd)
{
    kinematics(m, d, q, qd, 1);
    gait__forward_at(m, d, t, q, qd, qdd);
}

void gait__forward_stage(const gait_model *m, gait_data *d, double t, const double *q,
                         const double *qd, double *qdd)
{
    kinematics(m, d, q, qd, d->control.force != NULL);
    gait__forward_at(m, d, t, q, qd, qdd);
}

void gait_forward_tau(const gait_model *m, gait_data *d, const double *q,
                      const double *qd, const double *tau, double *qdd)
{
    gait__work *w = GAIT__W(d);
    kinematics(m, d, q, qd, 1);
    /* Without the ground: clear what gait__ground_forces may have left. */
    for (int i = 0; i < m->nbody; i++) w->b[i].fext[0] = w->b[i].fext[1] = w->b[i].fext[2] = 0;
    w->fext_set = 0;
    aba(m, w, tau, m->gravity, qdd);
}

void gait_eval_body(const gait_data *d, int b, double pos[2], double *cosa, double *sina)
{
    gait__eval_body(d, b, pos, cosa, sina);
}

void gait_eval_body_com(const gait_data *d, int b, double pos[2])
{
    gait__eval_body_com(d, b, pos);
}

void gait_eval_com(const gait_model *m, const gait_data *d, double pos[2])
{
    const gait__work *w = GAIT__W(d);
    double x = 0, y = 0;
    for (int i = 0; i < m->nbody; i++) {
        x += m->body[i].mass * w->b[i].cw[0];
        y += m->body[i].mass * w->b[i].cw[1];
    }
    pos[0] = x / m->total_mass + w->o[0];
    pos[1] = y / m->total_mass + w->o[1];
}

void gait_eval_foot(const gait_data *d, int f, double pos[2], double vel[2])
{
    gait__eval_foot(d, f, pos, vel);
}
