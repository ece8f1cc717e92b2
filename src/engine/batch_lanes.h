/*
 * batch_lanes.h: the batched step's arithmetic over BW lanes, included by
 * batch.c once per lane width, with
 *   BW       lanes per vector,
 *   BN(x)    x with the width's suffix,
 *   BATTR    the instruction set (a target attribute, or nothing),
 *   BPLAIN   1 where the code outside the hot clones (ground.c, the power
 *            sum of gait__forward_at) rounds each product on its own while
 *            this instruction set would fuse it.
 *
 * Each lane repeats the scalar step's operations in its order: the same
 * expressions as kinematics, aba_core and rk4 in dynamics.c and
 * integrate.c, written on vectors, so the compiler contracts them where it
 * contracts the scalar clone (batch.c runs a width only when that clone
 * fuses as this one does).  A change there must be made here too; the
 * test (tests/batch.lua) compares the two bit for bit.  Sines and cosines
 * are taken per lane by angle_sincos's own steps.
 */

#include "engine/lanes_ops.h"

/* A body's workspace over the lanes (gait__bodywork, less what a passive
 * step never reads). */
typedef struct {
    VD th, c, s, px, py, cx, cy, S1, S2, v0, v1, v2, c1, c2, fe0, fe1, fe2;
    VD Ia[6], pa[3], sc, rsc, U[3][3], D[6], u[3], a[3];
    VD jk, jc, js;   /* angle_sincos's cache, per lane */
} BN(lbody);

typedef struct {
    BN(lbody) *b;
    VD *x0, *x1, *xt, *ka, *k2, *k3, *k4, *tau, *act, *stiff, *fp, *fv, *o, *pw, *F;
} BN(lwork);

static size_t BN(ws_bytes)(const gait_model *m, int nspring)
{
    const size_t nq = (size_t)m->nq, nf = (size_t)m->nfoot;
    return (size_t)m->nbody * sizeof(BN(lbody)) +
           (2 * nq * 6 + nq * 3 + (size_t)nspring + 6 * nf + 2 + 4) * sizeof(VD);
}

static void BN(ws_carve)(const gait_model *m, int nspring, void *ws, BN(lwork) *w)
{
    const int nq = m->nq, nf = m->nfoot;
    w->b = ws;
    VD *p = (VD *)(w->b + m->nbody);
    w->x0 = p; p += 2 * nq;
    w->x1 = p; p += 2 * nq;
    w->xt = p; p += nq;
    w->ka = p; p += nq;
    w->k2 = p; p += 2 * nq;
    w->k3 = p; p += 2 * nq;
    w->k4 = p; p += 2 * nq;
    w->tau = p; p += nq;
    w->act = p; p += nq;
    w->stiff = p; p += nspring;
    w->fp = p; p += 2 * nf;
    w->fv = p; p += 2 * nf;
    w->o = p; p += 2;
    w->pw = p; p += 4;
    w->F = p;
}

/* angle_sincos (dynamics.c): the cached grid points tested on the whole
 * vector, a lane that misses taken to its own point by the scalar steps,
 * then the series on the vector. */
BIN void BN(sincos)(BN(lbody) *lb, VD q, VD *cs, VD *sn)
{
    VD d = q - lb->jk * 0.0625, c0 = lb->jc, s0 = lb->js;
    const BN(vm) hit = (VD)((BN(vm))d & 0x7fffffffffffffffLL) < 0.03125;
    unsigned special = 0;  /* lanes whose angle libm takes whole */
    const BN(vm) miss = ~hit;
    if (BN(any)(&miss)) {
        for (int l = 0; l < BW; l++) {
            if (hit[l]) continue;
            const double ql = q[l];
            if (!(fabs(ql) < 1e6)) {
                special |= 1u << l;
                c0[l] = s0[l] = d[l] = 0;
                continue;
            }
            const double k = (ql * 16.0 + 0x1.8p52) - 0x1.8p52;
            const double cl = cos(k * 0.0625), sl = sin(k * 0.0625);
            c0[l] = cl;
            s0[l] = sl;
            d[l] = ql - k * 0.0625;
            if (fabs(ql) < 0x1p19) {
                lb->jk[l] = k;
                lb->jc[l] = cl;
                lb->js[l] = sl;
            }
        }
    }
    const VD z = d * d, z2 = z * z;
    const VD sd = d + (d * z) * ((-1.0 / 6 + z * (1.0 / 120)) + z2 * (-1.0 / 5040));
    const VD cm = z * -0.5 + z2 * (1.0 / 24 + z * (-1.0 / 720));
    VD c = c0 + (c0 * cm - s0 * sd);
    VD s = s0 + (s0 * cm + c0 * sd);
    if (special)
        for (int l = 0; l < BW; l++)
            if (special & (1u << l)) {
                c[l] = cos(q[l]);
                s[l] = sin(q[l]);
            }
    *cs = c;
    *sn = s;
}

/* kinematics (dynamics.c) on the lanes; feet: all, or those down in some lane. */
BOUT void BN(kin)(const gait_model *m, BN(lwork) *w, const VD *q, const VD *qd, int all_feet,
                 const unsigned char *down)
{
    const gait_body *b0 = &m->body[0];
    VD o0, o1;
    if (b0->joint == GAIT_JOINT_FREE) {
        o0 = q[b0->qadr];
        o1 = q[b0->qadr + 1];
    } else {
        o0 = (VD){0} + b0->at[0];
        o1 = (VD){0} + b0->at[1];
    }
    w->o[0] = o0;
    w->o[1] = o1;
    const VD zero = {0};
    /* the previous body's results: a parent listed just before its child
     * hands over in registers, not through a store and a load on the
     * path from the root to the tip (as kinematics does) */
    VD lt = zero, lc = zero, ls = zero, lx = zero, ly = zero, lv0 = zero, lv1 = zero, lv2 = zero;
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        BN(lbody) *bw = &w->b[i];
        const int par = b->parent;
        VD pt = zero, pc = zero + 1, ps = zero, px = -o0, py = -o1, vp0 = zero, vp1 = zero, vp2 = zero;
        if (par >= 0 && par == i - 1) {
            pt = lt; pc = lc; ps = ls; px = lx; py = ly; vp0 = lv0; vp1 = lv1; vp2 = lv2;
        } else if (par >= 0) {
            const BN(lbody) *pw = &w->b[par];
            pt = pw->th; pc = pw->c; ps = pw->s; px = pw->px; py = pw->py;
            vp0 = pw->v0; vp1 = pw->v1; vp2 = pw->v2;
        }
        const int a = b->qadr;
        const double at0 = b->at[0], at1 = b->at[1];
        VD th, ca, sa, x, y, v0, v1, v2, c1 = zero, c2 = zero;
        switch (b->joint) {
        case GAIT_JOINT_FREE: {
            const VD qx = q[a], qy = q[a + 1], w0 = qd[a + 2], vx = qd[a], vy = qd[a + 1];
            th = q[a + 2];
            BN(sincos)(bw, th, &ca, &sa);
            x = qx - o0;
            y = qy - o1;
            bw->S1 = y; bw->S2 = -x;
            v0 = w0;
            v1 = vx + y * w0;
            v2 = vy - x * w0;
            c1 = w0 * vy;
            c2 = -w0 * vx;
            break;
        }
        case GAIT_JOINT_PIN: {
            const VD w0 = qd[a];
            th = pt + q[a];
            BN(sincos)(bw, th, &ca, &sa);
            x = px + (pc * at0 - ps * at1);
            y = py + (ps * at0 + pc * at1);
            bw->S1 = y; bw->S2 = -x;
            const VD s1 = y * w0, s2 = -x * w0;
            v0 = vp0 + w0;
            v1 = vp1 + s1;
            v2 = vp2 + s2;
            c1 = w0 * (vp2 + vp0 * x);
            c2 = w0 * (vp0 * y - vp1);
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const double ax = b->axis[0], ay = b->axis[1];
            const VD qa = q[a], w0 = qd[a];
            th = pt; ca = pc; sa = ps;
            const VD rx = at0 + qa * ax, ry = at1 + qa * ay;
            x = px + (pc * rx - ps * ry);
            y = py + (ps * rx + pc * ry);
            const VD e1 = pc * ax - ps * ay, e2 = ps * ax + pc * ay;
            bw->S1 = e1; bw->S2 = e2;
            const VD s1 = e1 * w0, s2 = e2 * w0;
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
        bw->c = ca; bw->s = sa;
        bw->px = x; bw->py = y;
        bw->cx = x + (ca * cx - sa * cy);
        bw->cy = y + (sa * cx + ca * cy);
        bw->v0 = v0; bw->v1 = v1; bw->v2 = v2;
        bw->c1 = c1; bw->c2 = c2;
        lt = th; lc = ca; ls = sa; lx = x; ly = y; lv0 = v0; lv1 = v1; lv2 = v2;
    }
    for (int f = 0; f < m->nfoot; f++) {
        if (!all_feet && !down[f]) continue;
        const gait_foot *ft = &m->foot[f];
        const BN(lbody) *bw = &w->b[ft->body];
        const VD ca = bw->c, sa = bw->s, v0 = bw->v0;
        VD rx = bw->px + (ca * ft->at[0] - sa * ft->at[1]);
        VD ry = bw->py + (sa * ft->at[0] + ca * ft->at[1]);
        w->fp[2 * f] = rx + o0;
        w->fp[2 * f + 1] = ry + o1;
        w->fv[2 * f] = bw->v1 - v0 * ry;
        w->fv[2 * f + 1] = bw->v2 + v0 * rx;
    }
}

/* aba_core (dynamics.c) on the lanes. */
BIN void BN(aba)(const gait_model *m, const gait__work *pw, BN(lwork) *w, const VD *tau, double g,
                 VD *qdd, int fext)
{
    BN(lbody) *wb = w->b;
    const int nb = m->nbody;
    const int *child = pw->child, *sibling = pw->child + nb;
    const unsigned char *footed = pw->footed;
    for (int i = nb - 1; i >= 0; i--) {
        const gait_body *b = &m->body[i];
        BN(lbody) *bw = &wb[i];
        const double mass = b->mass;
        const VD cx = bw->cx, cy = bw->cy;
        const VD v0 = bw->v0, v1 = bw->v1, v2 = bw->v2, mw = mass * v0;
        VD I0 = b->inertia + mass * (cx * cx + cy * cy), I1 = -mass * cy, I2 = mass * cx;
        VD I3 = (VD){0} + mass, I4 = {0}, I5 = (VD){0} + mass;
        VD p0 = mw * (cx * v1 + cy * v2);
        VD p1 = -mw * (v2 + cx * v0);
        VD p2 = mw * (v1 - cy * v0);
        if (fext && footed[i]) {
            p0 -= bw->fe0; p1 -= bw->fe1; p2 -= bw->fe2;
        }
        VD sg = (VD){0} + 1, rsg = (VD){0} + 1;
        int k = child[i];
        if (k >= 0) {
            const BN(lbody) *cw = &wb[k];
            sg = cw->sc;
            rsg = cw->rsc;
            I0 = I0 * sg + cw->Ia[0]; I1 = I1 * sg + cw->Ia[1]; I2 = I2 * sg + cw->Ia[2];
            I3 = I3 * sg + cw->Ia[3]; I4 = cw->Ia[4]; I5 = I5 * sg + cw->Ia[5];
            p0 = p0 * sg + cw->pa[0]; p1 = p1 * sg + cw->pa[1]; p2 = p2 * sg + cw->pa[2];
            for (k = sibling[k]; k >= 0; k = sibling[k]) {
                cw = &wb[k];
                const VD f = sg * cw->rsc;
                I0 += f * cw->Ia[0]; I1 += f * cw->Ia[1]; I2 += f * cw->Ia[2];
                I3 += f * cw->Ia[3]; I4 += f * cw->Ia[4]; I5 += f * cw->Ia[5];
                p0 += f * cw->pa[0]; p1 += f * cw->pa[1]; p2 += f * cw->pa[2];
            }
            const BN(vm) far = (sg < 0x1p-400) | (sg > 0x1p400);
            for (int l = 0; l < BW && BN(any)(&far); l++) {
                if (!(sg[l] < 0x1p-400 || sg[l] > 0x1p400)) continue;
                const double r = rsg[l];
                I0[l] *= r; I1[l] *= r; I2[l] *= r; I3[l] *= r; I4[l] *= r; I5[l] *= r;
                p0[l] *= r; p1[l] *= r; p2[l] *= r;
                sg[l] = rsg[l] = 1;
            }
        }
        const int a = b->qadr;
        VD U0, U1, U2, D, e;
        switch (b->joint) {
        case GAIT_JOINT_PIN: {
            const VD s1 = bw->S1, s2 = bw->S2;
            U0 = I0 + I1 * s1 + I2 * s2;
            U1 = I1 + I3 * s1 + I4 * s2;
            U2 = I2 + I4 * s1 + I5 * s2;
            D = U0 + U1 * s1 + U2 * s2;
            e = tau[a] * sg - (p0 + p1 * s1 + p2 * s2);
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const VD s1 = bw->S1, s2 = bw->S2;
            U0 = I1 * s1 + I2 * s2;
            U1 = I3 * s1 + I4 * s2;
            U2 = I4 * s1 + I5 * s2;
            D = U1 * s1 + U2 * s2;
            e = tau[a] * sg - (p1 * s1 + p2 * s2);
            break;
        }
        case GAIT_JOINT_FREE: {
            const VD s1 = bw->S1, s2 = bw->S2;
            bw->U[0][0] = I1; bw->U[0][1] = I3; bw->U[0][2] = I4;
            bw->U[1][0] = I2; bw->U[1][1] = I4; bw->U[1][2] = I5;
            const VD W0 = I0 + I1 * s1 + I2 * s2;
            const VD W1 = I1 + I3 * s1 + I4 * s2;
            const VD W2 = I2 + I4 * s1 + I5 * s2;
            bw->U[2][0] = W0; bw->U[2][1] = W1; bw->U[2][2] = W2;
            /* sym_inverse of {I3, I4, W1, I5, W2, W0 + W1 s1 + W2 s2} */
            const VD A0 = I3, A1 = I4, A2 = W1, A3 = I5, A4 = W2, A5 = W0 + W1 * s1 + W2 * s2;
            const VD c00 = A3 * A5 - A4 * A4;
            const VD c01 = A2 * A4 - A1 * A5;
            const VD c02 = A1 * A4 - A2 * A3;
            const VD r = 1.0 / (A0 * c00 + A1 * c01 + A2 * c02);
            bw->D[0] = c00 * r;
            bw->D[1] = c01 * r;
            bw->D[2] = c02 * r;
            bw->D[3] = (A0 * A5 - A2 * A2) * r;
            bw->D[4] = (A1 * A2 - A0 * A4) * r;
            bw->D[5] = (A0 * A3 - A1 * A1) * r;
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
        const VD c1 = bw->c1, c2 = bw->c2;
        const VD r = 1.0 / D;
        bw->U[0][0] = U0 * r; bw->U[0][1] = U1 * r; bw->U[0][2] = U2 * r;
        bw->u[0] = (e - (U1 * c1 + U2 * c2)) * r;
        if (b->parent < 0) continue;
        const VD J0 = I0 * D - U0 * U0, J1 = I1 * D - U0 * U1, J2 = I2 * D - U0 * U2;
        const VD J3 = I3 * D - U1 * U1, J4 = I4 * D - U1 * U2, J5 = I5 * D - U2 * U2;
        bw->Ia[0] = J0; bw->Ia[1] = J1; bw->Ia[2] = J2;
        bw->Ia[3] = J3; bw->Ia[4] = J4; bw->Ia[5] = J5;
        bw->pa[0] = p0 * D + (J1 * c1 + J2 * c2) + U0 * e;
        bw->pa[1] = p1 * D + (J3 * c1 + J4 * c2) + U1 * e;
        bw->pa[2] = p2 * D + (J4 * c1 + J5 * c2) + U2 * e;
        bw->sc = sg * D;
        bw->rsc = rsg * r;
    }
    VD la0 = {0}, la1 = {0}, la2 = {0};   /* body i - 1's acceleration, as above */
    for (int i = 0; i < nb; i++) {
        const gait_body *b = &m->body[i];
        BN(lbody) *bw = &wb[i];
        const int par = b->parent;
        VD a0 = {0}, a1 = {0}, a2 = (VD){0} + g;
        if (par >= 0 && par == i - 1) {
            a0 = la0; a1 = la1; a2 = la2;
        } else if (par >= 0) {
            const BN(lbody) *pb = &wb[par];
            a0 = pb->a[0]; a1 = pb->a[1]; a2 = pb->a[2];
        }
        const int qa = b->qadr;
        switch (b->joint) {
        case GAIT_JOINT_PIN: {
            const VD x = (bw->u[0] - bw->U[0][0] * a0) - (bw->U[0][1] * a1 + bw->U[0][2] * a2);
            qdd[qa] = x;
            a0 = a0 + x;
            a1 = (a1 + bw->c1) + bw->S1 * x;
            a2 = (a2 + bw->c2) + bw->S2 * x;
            break;
        }
        case GAIT_JOINT_SLIDE: {
            const VD x = (bw->u[0] - bw->U[0][0] * a0) - (bw->U[0][1] * a1 + bw->U[0][2] * a2);
            qdd[qa] = x;
            a1 = (a1 + bw->c1) + bw->S1 * x;
            a2 = (a2 + bw->c2) + bw->S2 * x;
            break;
        }
        case GAIT_JOINT_FREE: {
            const VD *Di = bw->D;
            a1 += bw->c1;
            a2 += bw->c2;
            const VD r0 = bw->u[0] - (bw->U[0][0] * a0 + bw->U[0][1] * a1 + bw->U[0][2] * a2);
            const VD r1 = bw->u[1] - (bw->U[1][0] * a0 + bw->U[1][1] * a1 + bw->U[1][2] * a2);
            const VD r2 = bw->u[2] - (bw->U[2][0] * a0 + bw->U[2][1] * a1 + bw->U[2][2] * a2);
            const VD x0 = Di[0] * r0 + Di[1] * r1 + Di[2] * r2;
            const VD x1 = Di[1] * r0 + Di[3] * r1 + Di[4] * r2;
            const VD x2 = Di[2] * r0 + Di[4] * r1 + Di[5] * r2;
            qdd[qa] = x0; qdd[qa + 1] = x1; qdd[qa + 2] = x2;
            a0 += x2;
            a1 += x0 + bw->S1 * x2;
            a2 += x1 + bw->S2 * x2;
            break;
        }
        case GAIT_JOINT_FIXED:
        default:
            break;
        }
        bw->a[0] = a0; bw->a[1] = a1; bw->a[2] = a2;
        la0 = a0; la1 = a1; la2 = a2;
    }
}

/* The controllers' joint forces at RK4 stage `stage`, as gait__forward_at
 * takes them: per lane, at the lane's own stage state and time, into its
 * act (zeroed first), then onto the vectors (lanes with none: 0). */
BIN void BN(actuate)(const gait__bctx *c, BN(lwork) *w, int stage, const VD *q, const VD *qd)
{
    const gait_model *m = c->m;
    const int nq = m->nq;
    if (c->law) {
        c->law->force(c->isa, m, c->law_block, (const double *)q, (const double *)qd, (double *)w->act, NULL);
        return;
    }
    for (int l = 0; l < c->nl; l++) {
        if (!c->forced[l]) continue;
        gait_data *d = c->lane[l];
        double *x = c->sq + l * 2 * nq, *act = GAIT__W(d)->act;
        for (int i = 0; i < nq; i++) { x[i] = q[i][l]; x[nq + i] = qd[i][l]; }
        const double t = c->t0[l], h = c->h[l], h2 = 0.5 * h;
        memset(act, 0, (size_t)nq * sizeof *act);
        d->control.force(d->control.ctx, m, d, stage == 0 ? t : stage == 3 ? t + h : t + h2, x, x + nq, act);
    }
    for (int l = 0; l < BW; l++) {
        const int k = l < c->nl ? l : 0;
        const double *act = c->forced[k] ? GAIT__W(c->lane[k])->act : NULL;
        for (int i = 0; i < nq; i++) w->act[i][l] = act ? act[i] : 0.0;
    }
}

#include "engine/batch_ground.h"

/* gait__forward_at on the lanes: ground forces (per lane, by ground.c's
 * own function), the controllers' forces, joint springs and dampers, the
 * passes, and the power of every force but gravity into *power. */
BOUT void BN(eval)(const gait__bctx *c, BN(lwork) *w, int stage, const VD *q, const VD *qd, VD *qdd, VD *power)
{
    const gait_model *m = c->m;
    const gait__work *pw = c->pw;
    const int nq = m->nq;
    if (c->anydown) {
        for (int f = 0; f < m->nfoot; f++) {
            BN(lbody) *bw = &w->b[m->foot[f].body];
            bw->fe0 = bw->fe1 = bw->fe2 = (VD){0};
        }
        for (int f = 0; f < m->nfoot && GAIT_LANES_GROUND; f++)
            if (c->down[f]) BN(ground)(c, w, f);
        for (int f = 0; f < m->nfoot && !GAIT_LANES_GROUND; f++) {
            if (!c->down[f]) continue;
            BN(lbody) *bw = &w->b[m->foot[f].body];
            for (int l = 0; l < c->nl; l++) {
                gait_data *d = c->lane[l];
                if (!d->contact[f].active) continue;
                const double p[2] = {w->fp[2 * f][l], w->fp[2 * f + 1][l]};
                const double v[2] = {w->fv[2 * f][l], w->fv[2 * f + 1][l]};
                const double o[2] = {w->o[0][l], w->o[1][l]};
                double fe[3] = {bw->fe0[l], bw->fe1[l], bw->fe2[l]};
                gait__ground_force_one(&d->ground, &d->contact[f], p, v, o, fe);
                bw->fe0[l] = fe[0]; bw->fe1[l] = fe[1]; bw->fe2[l] = fe[2];
            }
        }
    }
    VD *tau = w->tau;
    const gait__spring *sp = pw->spring;
    if (c->anyforce) {
        BN(actuate)(c, w, stage, q, qd);
        const VD *act = w->act;
        for (int j = 0; j < pw->nspring; j++) {
            const int a = sp[j].qadr;
            tau[a] = act[a] - w->stiff[j] * (q[a] - sp[j].rest) - sp[j].damping * qd[a];
        }
        for (int j = 0; j < pw->nfreeq; j++) tau[pw->freeq[j]] = act[pw->freeq[j]];
    } else {
        for (int j = 0; j < pw->nspring; j++) {
            const int a = sp[j].qadr;
            tau[a] = 0.0 - w->stiff[j] * (q[a] - sp[j].rest) - sp[j].damping * qd[a];
        }
        for (int j = 0; j < pw->nfreeq; j++) tau[pw->freeq[j]] = (VD){0};
    }
    BN(aba)(m, pw, w, tau, m->gravity, qdd, c->anydown);
    VD p = {0};
    for (int i = 0; i < nq; i++) p += BN(plain)(tau[i] * qd[i]);
    for (int f = 0; f < m->nfoot && c->anydown && GAIT_LANES_GROUND; f++) {
        if (!c->down[f]) continue;
        const VD *F = w->F + 2 * f;
        p = BN(pick)(BN(ldm)(c->on + f * GAIT__BATCH_MAX),
                     p + (BN(plain)(F[0] * w->fv[2 * f]) + BN(plain)(F[1] * w->fv[2 * f + 1])), p);
    }
    if (c->anydown && !GAIT_LANES_GROUND) {
        for (int f = 0; f < m->nfoot; f++) {
            if (!c->down[f]) continue;
            for (int l = 0; l < c->nl; l++) {
                const gait_contact *ct = &c->lane[l]->contact[f];
                if (!ct->active) continue;
                p[l] += BN(plain1)(ct->force[0] * w->fv[2 * f][l]) + BN(plain1)(ct->force[1] * w->fv[2 * f + 1][l]);
            }
        }
    }
    *power = p;
}

#include "engine/batch_out.h"

/* The lanes' states, stiffnesses and contacts in; the kinematics of x0
 * with every foot; each lane's foot positions out into c->fp0. */
BFN void BN(begin)(gait__bctx *c)
{
    const gait_model *m = c->m;
    const int nq = m->nq, nf = m->nfoot;
    BN(lwork) w;
    BN(ws_carve)(m, c->pw->nspring, c->ws, &w);
    /* The workspace still holds the kinematics of the last end state (all
     * feet): when every lane starts from it bit for bit (lanes that went
     * on from the last group step), they serve, as the scalar step's do,
     * and the state need not be gathered lane by lane either. */
    int same = c->kin_x1 && c->nl == c->kin_nl;
    for (int l = 0; same && l < c->nl; l++) {
        const double *x1 = c->x1 + l * 2 * nq;
        same = memcmp(c->lane[l]->q, x1, (size_t)nq * sizeof *x1) == 0 &&
               memcmp(c->lane[l]->qd, x1 + nq, (size_t)nq * sizeof *x1) == 0;
    }
    if (same) {
        for (int i = 0; i < 2 * nq; i++) w.x0[i] = w.x1[i];
    } else {
        for (int l = 0; l < BW; l++) {
            const gait_data *d = c->lane[l < c->nl ? l : 0];
            for (int i = 0; i < nq; i++) {
                w.x0[i][l] = d->q[i];
                w.x0[nq + i][l] = d->qd[i];
            }
        }
        BN(kin)(m, &w, w.x0, w.x0 + nq, 1, c->down);
    }
    for (int l = 0; l < BW; l++) {
        const gait_data *d = c->lane[l < c->nl ? l : 0];
        /* stored only when changed: a lane stored into a vector about to
         * be read whole stalls the read */
        for (int j = 0; j < c->pw->nspring; j++) {
            const double k = d->stiffness[c->pw->spring[j].body], was = w.stiff[j][l];
            if (memcmp(&was, &k, sizeof k) != 0) w.stiff[j][l] = k;
        }
    }
    c->kin_x1 = 0;
    for (int l = 0; l < c->nl; l++)
        for (int k = 0; k < 2 * nf; k++) c->fp0[l * 2 * nf + k] = w.fp[k][l];
}

/* From begin's kinematics, one RK4 step of each lane's c->h: the state,
 * the work of the step, the last stage's joint forces and the kinematics
 * of the end (every foot) out into c. */
BFN void BN(finish)(gait__bctx *c)
{
    const gait_model *m = c->m;
    const int n = m->nq, nf = m->nfoot;
    BN(lwork) w;
    BN(ws_carve)(m, c->pw->nspring, c->ws, &w);
    VD h = {0};
    for (int l = 0; l < BW; l++) h[l] = c->h[l < c->nl ? l : 0];
    const VD *x0 = w.x0, *v0 = w.x0 + n, *kv = v0;
    VD *xt = w.xt, *ka = w.ka, *k2 = w.k2, *k3 = w.k3, *k4 = w.k4, *out = w.x1, *pw = w.pw;
    BN(eval)(c, &w, 0, x0, v0, ka, &pw[0]);
    const VD h2 = 0.5 * h;
    for (int i = 0; i < n; i++) { xt[i] = x0[i] + h2 * kv[i]; k2[i] = v0[i] + h2 * ka[i]; }
    BN(kin)(m, &w, xt, k2, 0, c->down);
    BN(eval)(c, &w, 1, xt, k2, k2 + n, &pw[1]);
    for (int i = 0; i < n; i++) { xt[i] = x0[i] + h2 * k2[i]; k3[i] = v0[i] + h2 * k2[n + i]; }
    BN(kin)(m, &w, xt, k3, 0, c->down);
    BN(eval)(c, &w, 2, xt, k3, k3 + n, &pw[2]);
    for (int i = 0; i < n; i++) { xt[i] = x0[i] + h * k3[i]; k4[i] = v0[i] + h * k3[n + i]; }
    BN(kin)(m, &w, xt, k4, 0, c->down);
    BN(eval)(c, &w, 3, xt, k4, k4 + n, &pw[3]);
    const VD h6 = h / 6.0;
    const VD work = h6 * (pw[0] + 2.0 * (pw[1] + pw[2]) + pw[3]);
    for (int i = 0; i < n; i++) out[i] = x0[i] + h6 * (kv[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    for (int i = 0; i < n; i++)
        out[n + i] = v0[i] + h6 * (ka[i] + 2.0 * (k2[n + i] + k3[n + i]) + k4[n + i]);
    for (int l = 0; l < c->nl; l++) {
        c->work[l] = work[l];
        for (int i = 0; i < n; i++) c->tau[l * n + i] = w.tau[i][l];
    }
    BN(kin)(m, &w, out, out + n, 1, c->down);
    c->kin_x1 = 1;
    /* the feet's forces at the end, as the scalar step leaves them in the
     * contacts (its body forces go into the workspace, which the next
     * evaluation clears before it adds its own) */
    c->fend_ok = GAIT_LANES_GROUND;
    for (int f = 0; f < nf && c->fend_ok; f++) {
        if (c->anydown && c->down[f]) BN(ground)(c, &w, f);
        for (int l = 0; l < c->nl; l++) {
            c->fend[l * 2 * nf + 2 * f] = c->anydown && c->down[f] ? w.F[2 * f][l] : 0;
            c->fend[l * 2 * nf + 2 * f + 1] = c->anydown && c->down[f] ? w.F[2 * f + 1][l] : 0;
        }
    }
    c->energy_ok = GAIT_LANES_GROUND && c->anyforce;
    if (c->energy_ok) {
        BN(energy)(m, &w, c->energy, c->com[0], c->com[1]);
        BN(speeds)(c, out + n);
    }
    if (c->law) {
        /* the law's report at the end state (tau is out, act free) */
        double *rep = (double *)w.pw;
        c->law->force(c->isa, m, c->law_block, (const double *)out, (const double *)(out + n), (double *)w.act,
                      rep);
        for (int l = 0; l < c->nl; l++) c->report[l] = rep[l];
    }
    c->kin_nl = c->nl;
    /* finite_state (integrate.c): 0 * inf and 0 * nan are nan */
    VD fin = {0};
    for (int i = 0; i < 2 * n; i++) fin += out[i] * 0.0;
    for (int l = 0; l < c->nl; l++) {
        c->finite[l] = fin[l] == 0.0;
        for (int i = 0; i < 2 * n; i++) c->x1[l * 2 * n + i] = out[i][l];
        for (int k = 0; k < 2 * nf; k++) {
            c->fp1[l * 2 * nf + k] = w.fp[k][l];
            c->fv1[l * 2 * nf + k] = w.fv[k][l];
        }
        c->o1[2 * l] = w.o[0][l];
        c->o1[2 * l + 1] = w.o[1][l];
        if (c->kout[l]) BN(kin_out)(m, &w, l, c->lane[l], c->energy_ok ? c->poses_only : NULL);
    }
}

static void BN(ws_init)(const gait_model *m, int nspring, void *ws)
{
    BN(lwork) w;
    BN(ws_carve)(m, nspring, ws, &w);
    for (int i = 0; i < m->nbody; i++)
        for (int l = 0; l < BW; l++) w.b[i].jk[l] = NAN;
}

#undef VD
#undef BFN
#undef BIN
#undef BOUT
