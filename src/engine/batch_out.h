/*
 * batch_out.h: what the batched step hands its lanes' runs besides the
 * state, part of batch_lanes.h (included there, once per lane width, with
 * its macros): a lane's end kinematics into its data's workspace and the
 * largest speeds the runaway check reads.
 */

/* Lane l's kinematics in w (of its end state) into its data's workspace,
 * as kinematics (dynamics.c) leaves them: what a controlled run reads
 * after the step (gait_eval_*, the energy); with poses, the bodies' poses
 * alone (gait__batch_poses_only). */
BIN void BN(kin_out)(const gait_model *m, const BN(lwork) *w, int l, gait_data *d, const unsigned char *poses)
{
    gait__work *dw = GAIT__W(d);
    dw->kin_valid = 0;
    dw->o[0] = w->o[0][l];
    dw->o[1] = w->o[1][l];
    for (int i = 0; i < m->nbody; i++) {
        if (poses && !poses[i]) continue;
        const BN(lbody) *lb = &w->b[i];
        gait__bodywork *bw = &dw->b[i];
        const gait_joint j = m->body[i].joint;
        bw->th = lb->th[l];
        bw->cs[0] = lb->c[l]; bw->cs[1] = lb->s[l];
        bw->p[0] = lb->px[l]; bw->p[1] = lb->py[l];
        bw->cw[0] = lb->cx[l]; bw->cw[1] = lb->cy[l];
        if (poses) continue;
        bw->v[0] = lb->v0[l]; bw->v[1] = lb->v1[l]; bw->v[2] = lb->v2[l];
        bw->c[1] = lb->c1[l]; bw->c[2] = lb->c2[l];
        if (j != GAIT_JOINT_FIXED) {
            const int r = j == GAIT_JOINT_FREE ? 2 : 0;
            bw->S[r][1] = lb->S1[l]; bw->S[r][2] = lb->S2[l];
        }
    }
}

/* gait__runaway_speeds (quadruped/policy.c) of each lane's end velocities
 * qd (nq vectors) into c->top: the largest |qd| of a length and of an
 * angle coordinate.  A lane whose state is not finite goes scalar, so no
 * NaN is compared here. */
BIN void BN(speeds)(gait__bctx *c, const VD *qd)
{
    const gait_model *m = c->m;
    BN(vm) top[2] = {{0}, {0}};
    for (int i = 0; i < m->nq; i++) {
        const BN(vm) a = (BN(vm))qd[i] & INT64_MAX, was = top[m->qangle[i]];
        const BN(vm) up = (VD)a > (VD)was;
        top[m->qangle[i]] = (a & up) | (was & ~up);
    }
    for (int l = 0; l < c->nl; l++) {
        c->top[0][l] = ((VD)top[0])[l];
        c->top[1][l] = ((VD)top[1])[l];
    }
}
