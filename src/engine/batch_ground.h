/*
 * batch_ground.h: the ground's force and the motion energy over lanes,
 * part of batch_lanes.h (included there, once per lane width, with its
 * macros).  Each lane repeats ground.c's and energy.c's arithmetic, every
 * product rounded on its own as the build rounds them there: batch.c
 * takes these only where that holds (GAIT_LANES_GROUND).
 */

BIN VD BN(ld)(const double *a)
{
    VD v;
    memcpy(&v, a, sizeof v);
    return v;
}

BIN BN(vm) BN(ldm)(const long long *a)
{
    BN(vm) v;
    memcpy(&v, a, sizeof v);
    return v;
}

/* gait__ground_force_one (ground.c) of foot f on the lanes where it is
 * down: contact_force, the friction bound, the spatial force at o added
 * into its body's; its force (before the power reads it) into w->F. */
BIN void BN(ground)(const gait__bctx *c, BN(lwork) *w, int f)
{
    const VD zero = {0};
    const VD k = BN(ld)(c->gnd[0]), dmp = BN(ld)(c->gnd[1]), kx = BN(ld)(c->gnd[3]), dx = BN(ld)(c->gnd[4]);
    const VD px = w->fp[2 * f], py = w->fp[2 * f + 1], vx = w->fv[2 * f], vy = w->fv[2 * f + 1];
    VD fy = BN(plain)(-k * py) - BN(plain)(dmp * vy);
    if (c->anyhunt) {
        const VD pen = BN(pick)(py < 0.0, -py, zero);
        const VD diss = BN(ld)(c->gnd[2]);
        const VD fh = BN(plain)(BN(plain)(k * pen) * (1.0 - BN(plain)(BN(plain)(1.5 * diss) * vy)));
        fy = BN(pick)(BN(ldm)(c->hunt), fh, fy);
    }
    const VD F1 = BN(pick)(fy > 0.0, fy, zero);
    VD F0 = BN(plain)(-kx * (px - BN(ld)(c->anchor + f * GAIT__BATCH_MAX))) - BN(plain)(dx * vx);
    if (c->anybounded) {
        const VD lim = BN(plain)(BN(ld)(c->gnd[5]) * F1);
        const BN(vm) hi = F0 > lim, lo = ~hi & (F0 < -lim);
        const VD b = BN(pick)(hi, lim, BN(pick)(lo, -lim, F0));
        F0 = BN(pick)(BN(ldm)(c->bounded), b, F0);
    }
    w->F[2 * f] = F0;
    w->F[2 * f + 1] = F1;
    const BN(vm) on = BN(ldm)(c->on + f * GAIT__BATCH_MAX);
    BN(lbody) *bw = &w->b[c->m->foot[f].body];
    const VD rx = px - w->o[0], ry = py - w->o[1];
    bw->fe0 = BN(pick)(on, bw->fe0 + (BN(plain)(rx * F1) - BN(plain)(ry * F0)), bw->fe0);
    bw->fe1 = BN(pick)(on, bw->fe1 + F0, bw->fe1);
    bw->fe2 = BN(pick)(on, bw->fe2 + F1, bw->fe2);
}

/* gait__motion_energy (energy.c) of the lanes' kinematics in w, into e,
 * and gait_eval_com's centre of mass (dynamics.c, outside the hot clones)
 * into cx, cy (products unfused: where those fuse, none is taken here). */
BIN void BN(energy)(const gait_model *m, const BN(lwork) *w, double *e, double *cx, double *cy)
{
    VD s = {0}, x = {0}, y = {0};
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        const BN(lbody) *lb = &w->b[i];
        const VD vx = lb->v1 - BN(plain)(lb->v0 * lb->cy);
        const VD vy = lb->v2 + BN(plain)(lb->v0 * lb->cx);
        const double mg = BN(plain1)(b->mass * m->gravity);
        s += BN(plain)(0.5 * (BN(plain)(b->mass * (BN(plain)(vx * vx) + BN(plain)(vy * vy))) +
                              BN(plain)(BN(plain)(b->inertia * lb->v0) * lb->v0))) +
             BN(plain)(mg * (lb->cy + w->o[1]));
        x += BN(plain)(b->mass * lb->cx);
        y += BN(plain)(b->mass * lb->cy);
    }
    memcpy(e, &s, sizeof s);
    x = x / m->total_mass + w->o[0];
    y = y / m->total_mass + w->o[1];
    memcpy(cx, &x, sizeof x);
    memcpy(cy, &y, sizeof y);
}

