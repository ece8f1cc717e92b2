/*
 * data.c: allocation and reset of the mutable state of one run.
 *
 * Everything a step needs is allocated here, once, so that stepping never
 * allocates.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

static int ode_rhs(double t, const double x[], double dxdt[], void *params);

gait_data *gait_data_new(const gait_model *m)
{
    gait_data *d = calloc(1, sizeof *d);
    gait__work *w = calloc(1, sizeof *w);
    if (!d || !w) { free(d); free(w); return NULL; }
    d->m = m;
    d->work = w;
    const size_t nq = (size_t)(m->nq ? m->nq : 1), nf = (size_t)(m->nfoot ? m->nfoot : 1);
    d->q = calloc(nq, sizeof *d->q);
    d->qd = calloc(nq, sizeof *d->qd);
    d->qdd = calloc(nq, sizeof *d->qdd);
    d->tau = calloc(nq, sizeof *d->tau);
    d->contact = calloc(nf, sizeof *d->contact);
    d->stiffness = calloc((size_t)m->nbody, sizeof *d->stiffness);
    /* Zeroed: the kinematics never write the moment part c[0] of the
     * velocity-product accelerations, which is 0 for every joint. */
    w->b = calloc((size_t)m->nbody, sizeof *w->b);
    w->child = malloc(2 * (size_t)(m->nbody ? m->nbody : 1) * sizeof *w->child);
    w->footed = calloc((size_t)(m->nbody ? m->nbody : 1), sizeof *w->footed);
    w->spring = calloc((size_t)(m->nbody ? m->nbody : 1), sizeof *w->spring);
    w->freeq = calloc(nq, sizeof *w->freeq);
    w->footp = calloc(2 * nf, sizeof *w->footp);
    w->footv = calloc(2 * nf, sizeof *w->footv);
    w->act = calloc(nq, sizeof *w->act);
    double **bufs[] = {&w->x0, &w->x1, &w->xt, &w->k1, &w->k2, &w->k3, &w->k4, &w->kq};
    int ok = d->q && d->qd && d->qdd && d->tau && d->contact && d->stiffness && w->b && w->child && w->footed && w->spring && w->freeq && w->footp && w->footv && w->act;
    for (size_t k = 0; k < sizeof bufs / sizeof bufs[0]; k++) {
        *bufs[k] = calloc(2 * nq, sizeof **bufs[k]);
        ok = ok && *bufs[k];
    }
    for (int i = 0; ok && i < m->nbody; i++) w->b[i].jk = NAN;  /* no angle cached yet */
    /* The motion subspaces' constant entries, which the kinematics do not
     * write (the rest of S is zero from the allocation): a pin's moment
     * part, and a free joint's x and y columns and its angle's. */
    for (int i = 0; ok && i < m->nbody; i++) {
        double (*S)[3] = w->b[i].S;
        if (m->body[i].joint == GAIT_JOINT_PIN) {
            S[0][0] = 1;
        } else if (m->body[i].joint == GAIT_JOINT_FREE) {
            S[0][1] = 1;
            S[1][2] = 1;
            S[2][0] = 1;
        }
    }
    if (ok) {
        /* Children listed in descending order, as the inward pass meets them. */
        for (int i = 0; i < 2 * m->nbody; i++) w->child[i] = -1;
        for (int k = 0; k < m->nbody; k++) {
            int p = m->body[k].parent;
            if (p < 0) continue;
            w->child[m->nbody + k] = w->child[p];
            w->child[p] = k;
        }
        /* Each body's child with the deepest subtree first (the first of
         * them on a tie): the inward pass adopts the first child's scale,
         * so the longest path carries no division (see aba).  height[i]:
         * bodies on the longest path from i down to a leaf; children come
         * after their parents, so one backward sweep finds them all. */
        int *height = calloc((size_t)m->nbody + 1, sizeof *height);
        ok = height != NULL;
        for (int i = m->nbody - 1; ok && i >= 0; i--) {
            int best = -1, bh = 0, prev = -1, bprev = -1;
            for (int k = w->child[i]; k >= 0; prev = k, k = w->child[m->nbody + k])
                if (height[k] > bh) { bh = height[k]; best = k; bprev = prev; }
            height[i] = bh + 1;
            if (best >= 0 && bprev >= 0) {
                w->child[m->nbody + bprev] = w->child[m->nbody + best];
                w->child[m->nbody + best] = w->child[i];
                w->child[i] = best;
            }
        }
        free(height);
        for (int f = 0; f < m->nfoot; f++) w->footed[m->foot[f].body] = 1;
        for (int i = 0; i < m->nbody; i++) {
            const gait_body *b = &m->body[i];
            if (b->nq == 1) {
                gait__spring *sp = &w->spring[w->nspring++];
                sp->body = i;
                sp->qadr = b->qadr;
                sp->rest = b->rest;
                sp->damping = b->damping;
            } else {
                for (int k = 0; k < b->nq; k++) w->freeq[w->nfreeq++] = b->qadr + k;
            }
        }
    }
    w->root = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    ok = ok && w->root;
    if (!ok) { gait_data_free(d); return NULL; }
    w->sys.function = ode_rhs;
    w->sys.jacobian = NULL;
    w->sys.dimension = 2 * (size_t)m->nq;
    w->sys.params = d;
    gait_data_reset(d);
    return d;
}

/* The adaptive integrator's right-hand side: x = (q, qd). */
static int ode_rhs(double t, const double x[], double dxdt[], void *params)
{
    gait_data *d = params;
    const int nq = d->m->nq;
    memcpy(dxdt, x + nq, (size_t)nq * sizeof *x);
    gait_forward(d->m, d, t, x, x + nq, dxdt + nq);
    return GSL_SUCCESS;
}

static void free_guards(gait__work *w)
{
    free(w->g0); free(w->g1); free(w->gs); free(w->trial_xg);
    w->g0 = w->g1 = w->gs = w->trial_xg = NULL;
    w->nguard = 0;
    w->ntrial = 0;
}

static void free_adaptive(gait__work *w)
{
    if (w->ode_evolve) gsl_odeiv2_evolve_free(w->ode_evolve);
    if (w->ode_control) gsl_odeiv2_control_free(w->ode_control);
    if (w->ode_step) gsl_odeiv2_step_free(w->ode_step);
    w->ode_evolve = NULL; w->ode_control = NULL; w->ode_step = NULL;
}

void gait_data_free(gait_data *d)
{
    if (!d) return;
    gait__work *w = d->work;
    if (w) {
        free(w->b); free(w->child); free(w->footed); free(w->spring); free(w->freeq); free(w->footp); free(w->footv); free(w->act);
        free(w->x0); free(w->x1); free(w->xt);
        free(w->k1); free(w->k2); free(w->k3); free(w->k4); free(w->kq);
        free_guards(w);
        free_adaptive(w);
        if (w->root) gsl_root_fsolver_free(w->root);
        free(w);
    }
    free(d->q); free(d->qd); free(d->qdd); free(d->tau); free(d->contact); free(d->stiffness);
    free(d);
}

void gait_data_reset(gait_data *d)
{
    const gait_model *m = d->m;
    d->t = 0;
    gait_model_default_q(m, d->q);
    memset(d->qd, 0, (size_t)m->nq * sizeof *d->qd);
    memset(d->qdd, 0, (size_t)m->nq * sizeof *d->qdd);
    memset(d->tau, 0, (size_t)m->nq * sizeof *d->tau);
    memset(d->contact, 0, (size_t)m->nfoot * sizeof *d->contact);
    d->ground = m->ground;
    for (int i = 0; i < m->nbody; i++) d->stiffness[i] = m->body[i].stiffness;
    d->integrator = GAIT_RK4;
    d->dt = GAIT_DEFAULT_DT;
    d->tolerance = 1e-10;
    d->steps = d->evaluations = d->events = 0;
    d->work_done = 0;
    GAIT__W(d)->h_adaptive = 0;
}

void gait_data_copy_state(gait_data *dst, const gait_data *src)
{
    const gait_model *m = src->m;
    dst->t = src->t;
    memcpy(dst->q, src->q, (size_t)m->nq * sizeof *dst->q);
    memcpy(dst->qd, src->qd, (size_t)m->nq * sizeof *dst->qd);
    memcpy(dst->contact, src->contact, (size_t)m->nfoot * sizeof *dst->contact);
    dst->ground = src->ground;
    dst->work_done = src->work_done;
}

/* Sizes the guard buffers for the current controller; called by the
 * integrator when the controller's guard count changes (rarely: once). */
int gait__ensure_guards(gait_data *d)
{
    gait__work *w = GAIT__W(d);
    int n = d->m->nfoot + (d->control.guard ? d->control.nguard : 0);
    if (n == w->nguard && (n == 0 || w->g0)) return GAIT_OK;
    free_guards(w);
    size_t sz = (size_t)(n ? n : 1);
    w->g0 = calloc(sz, sizeof *w->g0);
    w->g1 = calloc(sz, sizeof *w->g1);
    w->gs = calloc(sz, sizeof *w->gs);
    w->trial_xg = calloc(GAIT__TRIALS * (2 * (size_t)d->m->nq + sz), sizeof *w->trial_xg);
    if (!w->g0 || !w->g1 || !w->gs || !w->trial_xg) { free_guards(w); return GAIT_ENOMEM; }
    w->nguard = n;
    return GAIT_OK;
}

/* Allocates (or re-tunes) the GSL adaptive stepper for d->tolerance. */
int gait__ensure_adaptive(gait_data *d)
{
    gait__work *w = GAIT__W(d);
    if (w->ode_step) {
        gsl_odeiv2_control_init(w->ode_control, d->tolerance, d->tolerance, 1.0, 1.0);
        return GAIT_OK;
    }
    const size_t n = 2 * (size_t)d->m->nq;
    w->ode_step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, n);
    w->ode_control = gsl_odeiv2_control_standard_new(d->tolerance, d->tolerance, 1.0, 1.0);
    w->ode_evolve = gsl_odeiv2_evolve_alloc(n);
    if (!w->ode_step || !w->ode_control || !w->ode_evolve) { free_adaptive(w); return GAIT_ENOMEM; }
    return GAIT_OK;
}
