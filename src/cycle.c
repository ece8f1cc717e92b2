/*
 * cycle.c: limit cycles of the stride return map and their stability.
 *
 * The shooting core (gait_shoot) knows nothing of quadrupeds: it solves
 * x = P(x) by Newton's method for any return map given as a callback with
 * one context per worker, and takes the eigenvalues of DP at the fixed
 * point.  The quadruped's map is built on snapshots: the whole state of a
 * run (data and controller) at a Poincare section.  The discrete state at
 * the section (leg phases, contacts, the clock's schedule) is held fixed
 * from a snapshot of a settled run; the section state x is every coordinate
 * and velocity but the forward position (the ground is flat: P does not
 * depend on it) plus the horizontal ground-spring stretch of each foot that
 * is on the ground at the section and did not land there (the landing
 * foot's stretch is zero by construction), plus the time left on each of
 * the controller's pending timers (scheduled retractions, the gallop's
 * clock).  The timers are state like any other: at a touchdown section
 * the gallop's clock phase varies from stride to stride, and leaving it out
 * would give the map of another system, whose fixed point drifts against
 * the clock.  A timer the section itself sets (the clock at a clock tick)
 * has a constant row in DP, which adds a zero multiplier and leaves the
 * others as they are.
 *
 * Time: a map evaluation always starts at the snapshot's time, so the
 * controller's scheduled times (absolute) stay consistent with it; a
 * snapshot handed out as a starting state is shifted to t = 0.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>

#include "gait.h"
#include "internal.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the shooting core ------------------------------------------------------ */

void gait_shoot_defaults(gait_shoot_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_iter = 30;
    o->tol = 1e-10;
    o->fd_step = 1e-6;
    o->threads = 2;
    o->multipliers = GAIT_MULTIPLIERS_CENTRAL;
}

/* One worker of a Jacobian: columns j = first, first + stride, ... */
typedef struct {
    gait_map_fn map;
    void *ctx;
    int n, first, stride;
    const double *x, *px, *scale;   /* px: P(x), for one-sided differences */
    double h;
    int central;
    double *J;                /* shared n x n; each worker writes its own columns */
    double *xp, *pp, *pm;     /* n each, this worker's */
    long evaluations;
    int failed;
    char reason[200];
} jac_worker;

static void *jac_run(void *arg)
{
    jac_worker *w = arg;
    const int n = w->n;
    for (int j = w->first; j < n && !w->failed; j += w->stride) {
        const double hj = w->h * w->scale[j];
        double per;
        memcpy(w->xp, w->x, (size_t)n * sizeof *w->xp);
        w->xp[j] = w->x[j] + hj;
        int rc = w->map(w->ctx, w->xp, w->pp, &per, w->reason, sizeof w->reason);
        w->evaluations++;
        if (!rc && w->central) {
            w->xp[j] = w->x[j] - hj;
            rc = w->map(w->ctx, w->xp, w->pm, &per, w->reason, sizeof w->reason);
            w->evaluations++;
        }
        if (rc) { w->failed = 1; break; }
        if (w->central)
            for (int i = 0; i < n; i++) w->J[i * n + j] = (w->pp[i] - w->pm[i]) / (2 * hj);
        else
            for (int i = 0; i < n; i++) w->J[i * n + j] = (w->pp[i] - w->px[i]) / hj;
    }
    return NULL;
}

typedef struct {
    int n, nthreads;
    jac_worker w[16];
    pthread_t th[16];
    double *bufs;
} jac_pool;

/* Finite differences, columns spread over the workers: central (2n maps)
 * for the multipliers, one-sided from px = P(x) (n maps) for Newton's
 * iterations, which need a Jacobian only good enough to contract.  Returns
 * 0, or 1 with the failing worker's reason in reason. */
static int jacobian(jac_pool *P, const double *x, const double *px, double *J,
                    char *reason, size_t rn, long *evals)
{
    int started[16] = {0};
    for (int k = 0; k < P->nthreads; k++) {
        jac_worker *w = &P->w[k];
        w->x = x;
        w->px = px;
        w->central = px == NULL;
        w->J = J;
        w->failed = 0;
        w->evaluations = 0;
        w->reason[0] = 0;
    }
    for (int k = 1; k < P->nthreads; k++)
        started[k] = pthread_create(&P->th[k], NULL, jac_run, &P->w[k]) == 0;
    /* The calling thread is worker 0; a thread that could not start has
     * its columns done here too. */
    jac_run(&P->w[0]);
    for (int k = 1; k < P->nthreads; k++) {
        if (started[k]) pthread_join(P->th[k], NULL);
        else { P->w[k].ctx = P->w[0].ctx; jac_run(&P->w[k]); }
    }
    int failed = 0;
    for (int k = 0; k < P->nthreads; k++) {
        *evals += P->w[k].evaluations;
        if (P->w[k].failed && !failed) {
            failed = 1;
            snprintf(reason, rn, "%s", P->w[k].reason);
        }
    }
    return failed;
}

static double wnorm(int n, const double *v, const double *scale)
{
    double s = 0;
    for (int i = 0; i < n; i++) { double a = v[i] / scale[i]; s += a * a; }
    return sqrt(s);
}

static double rel_residual(int n, const double *x, const double *px, const double *scale, double *tmp)
{
    for (int i = 0; i < n; i++) tmp[i] = px[i] - x[i];
    double nx = wnorm(n, x, scale);
    return wnorm(n, tmp, scale) / (nx > 1 ? nx : 1);
}

int gait_cycle_multipliers(int n, const double *J, gait_cycle_result *out)
{
    gsl_matrix *A = gsl_matrix_alloc((size_t)n, (size_t)n);
    gsl_vector_complex *ev = gsl_vector_complex_alloc((size_t)n);
    gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc((size_t)n);
    int rc = GAIT_ENOMEM;
    if (A && ev && ws) {
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) gsl_matrix_set(A, (size_t)i, (size_t)j, J[i * n + j]);
        /* Balancing: the state mixes metres, radians and their rates. */
        gsl_eigen_nonsymm_params(0, 1, ws);
        rc = gsl_eigen_nonsymm(A, ev, ws) == GSL_SUCCESS ? GAIT_OK : GAIT_EDIVERGED;
    }
    if (rc == GAIT_OK) {
        int idx[GAIT_CYCLE_NMAX];
        double re[GAIT_CYCLE_NMAX], im[GAIT_CYCLE_NMAX], ab[GAIT_CYCLE_NMAX];
        for (int i = 0; i < n; i++) {
            gsl_complex z = gsl_vector_complex_get(ev, (size_t)i);
            re[i] = GSL_REAL(z);
            im[i] = GSL_IMAG(z);
            ab[i] = hypot(re[i], im[i]);
            idx[i] = i;
        }
        for (int i = 1; i < n; i++)
            for (int j = i; j > 0 && ab[idx[j]] > ab[idx[j - 1]]; j--) {
                int t = idx[j]; idx[j] = idx[j - 1]; idx[j - 1] = t;
            }
        out->stable = 1;
        for (int i = 0; i < n; i++) {
            out->mult_re[i] = re[idx[i]];
            out->mult_im[i] = im[idx[i]];
            out->mult_abs[i] = ab[idx[i]];
            if (!(ab[idx[i]] < 1)) out->stable = 0;
        }
        out->max_multiplier = n > 0 ? out->mult_abs[0] : 0;
        out->have_multipliers = 1;
    }
    if (ws) gsl_eigen_nonsymm_free(ws);
    if (ev) gsl_vector_complex_free(ev);
    if (A) gsl_matrix_free(A);
    return rc;
}

/* Solves (I - J) dx = px - x in scaled units.  Returns 0, or 1 if I - J is
 * singular (a multiplier at 1: the fixed point is not isolated). */
static int newton_step(int n, const double *J, const double *x, const double *px,
                       const double *scale, double *dx)
{
    double a[GAIT_CYCLE_NMAX * GAIT_CYCLE_NMAX], b[GAIT_CYCLE_NMAX];
    for (int i = 0; i < n; i++) {
        b[i] = (px[i] - x[i]) / scale[i];
        for (int j = 0; j < n; j++)
            a[i * n + j] = (i == j) - J[i * n + j] * scale[j] / scale[i];
    }
    gsl_matrix_view A = gsl_matrix_view_array(a, (size_t)n, (size_t)n);
    gsl_vector_view B = gsl_vector_view_array(b, (size_t)n);
    gsl_vector_view X = gsl_vector_view_array(dx, (size_t)n);
    gsl_permutation *perm = gsl_permutation_alloc((size_t)n);
    if (!perm) return 1;
    int sign, bad = gsl_linalg_LU_decomp(&A.matrix, perm, &sign) != GSL_SUCCESS;
    if (!bad) {
        double dmax = 0, dmin = INFINITY;
        for (int i = 0; i < n; i++) {
            double d = fabs(a[i * n + i]);
            if (d > dmax) dmax = d;
            if (d < dmin) dmin = d;
        }
        bad = !(dmin > 1e-14 * dmax);
    }
    if (!bad) bad = gsl_linalg_LU_solve(&A.matrix, perm, &B.vector, &X.vector) != GSL_SUCCESS;
    gsl_permutation_free(perm);
    if (bad) return 1;
    for (int i = 0; i < n; i++) dx[i] *= scale[i];
    return 0;
}

int gait_shoot_validate(const gait_shoot_opts *o, char *err, size_t errlen)
{
    if (o->max_iter < 0) return gait__fail(err, errlen, "max_iter: expected a whole number >= 0, got %d", o->max_iter);
    if (!(o->tol > 0 && o->tol < 1)) return gait__fail(err, errlen, "tolerance: expected a number in (0, 1), got %g", o->tol);
    if (!(o->fd_step > 0 && o->fd_step < 0.1))
        return gait__fail(err, errlen, "fd_step: expected a number in (0, 0.1), got %g", o->fd_step);
    if (o->threads < 1 || o->threads > 16)
        return gait__fail(err, errlen, "threads: expected a whole number from 1 to 16, got %d", o->threads);
    if (o->multipliers != GAIT_MULTIPLIERS_CENTRAL && o->multipliers != GAIT_MULTIPLIERS_ONE_SIDED)
        return gait__fail(err, errlen, "multipliers: expected central or one-sided, got %d", (int)o->multipliers);
    return GAIT_OK;
}

int gait_shoot(int n, gait_map_fn map, void *const *ctx, int nctx, const double *x0,
               const double *scale, const gait_shoot_opts *o, gait_cycle_result *out,
               char *err, size_t errlen)
{
    const double t0 = now();
    memset(out, 0, sizeof *out);
    if (n < 1 || n > GAIT_CYCLE_NMAX)
        return gait__fail(err, errlen, "cycle: section state: expected 1 to %d numbers, got %d", GAIT_CYCLE_NMAX, n);
    if (!map || !ctx || nctx < 1) return gait__fail(err, errlen, "cycle: expected a map and at least one context");
    int vrc = gait_shoot_validate(o, err, errlen);
    if (vrc) return vrc;
    for (int i = 0; i < n; i++) {
        if (!(scale[i] > 0 && isfinite(scale[i])))
            return gait__fail(err, errlen, "scale[%d]: expected a positive number, got %g", i + 1, scale[i]);
        if (!isfinite(x0[i])) return gait__fail(err, errlen, "x0[%d]: expected a finite number, got %g", i + 1, x0[i]);
    }
    out->n = n;
    memcpy(out->scale, scale, (size_t)n * sizeof *scale);

    /* All buffers once, before any map evaluation. */
    jac_pool P;
    memset(&P, 0, sizeof P);
    P.n = n;
    P.nthreads = o->threads < nctx ? o->threads : nctx;
    if (P.nthreads > n) P.nthreads = n;
    const size_t nn = (size_t)n;
    double *buf = malloc((3 * (size_t)P.nthreads + 6) * nn * sizeof *buf + nn * nn * sizeof *buf);
    if (!buf) return gait__fail(err, errlen, "cycle: out of memory");
    for (int k = 0; k < P.nthreads; k++) {
        jac_worker *w = &P.w[k];
        w->map = map;
        w->ctx = ctx[k];
        w->n = n;
        w->first = k;
        w->stride = P.nthreads;
        w->scale = scale;
        w->h = o->fd_step;
        w->xp = buf + (3 * (size_t)k) * nn;
        w->pp = w->xp + nn;
        w->pm = w->pp + nn;
    }
    double *x = buf + 3 * (size_t)P.nthreads * nn, *px = x + nn, *xt = px + nn, *pt = xt + nn;
    double *dx = pt + nn, *tmp = dx + nn, *J = tmp + nn;

    char why[140] = "";
    double per = 0, per_t;
    int have_J = 0, fresh_J = 0;
    memcpy(x, x0, nn * sizeof *x);
    int rc = map(ctx[0], x, px, &per, why, sizeof why);
    out->evaluations++;
    if (rc) {
        snprintf(out->reason, sizeof out->reason, "the return map failed at the start: %s", why);
        goto done;
    }
    double res = rel_residual(n, x, px, scale, tmp);
    for (;;) {
        if (res <= o->tol) { out->found = 1; break; }
        if (out->iterations >= o->max_iter) {
            snprintf(out->reason, sizeof out->reason,
                     "no convergence in %d iterations (residual %.3g, tolerance %.3g)",
                     o->max_iter, res, o->tol);
            break;
        }
        if (o->interrupt && *o->interrupt) { snprintf(out->reason, sizeof out->reason, "interrupted"); break; }
        if (!have_J) {
            if (jacobian(&P, x, px, J, why, sizeof why, &out->evaluations)) {
                snprintf(out->reason, sizeof out->reason, "the return map failed near x (Jacobian): %s", why);
                break;
            }
            out->jacobians++;
            have_J = fresh_J = 1;
        }
        out->iterations++;
        if (newton_step(n, J, x, px, scale, dx)) {
            snprintf(out->reason, sizeof out->reason,
                     "I - DP is singular: a multiplier at 1, the fixed point is not isolated");
            break;
        }
        /* Damped step: halve until the residual drops.  A step with the
         * reused (chord) Jacobian that fails is retried with a fresh one. */
        double lambda = 1, res_t = INFINITY;
        int accepted = 0;
        for (int k = 0; k < 8 && !accepted; k++, lambda *= 0.5) {
            for (int i = 0; i < n; i++) xt[i] = x[i] + lambda * dx[i];
            rc = map(ctx[0], xt, pt, &per_t, why, sizeof why);
            out->evaluations++;
            if (rc) continue;
            res_t = rel_residual(n, xt, pt, scale, tmp);
            if (res_t < res) accepted = 1;
        }
        if (!accepted) {
            if (!fresh_J) { have_J = 0; continue; }
            snprintf(out->reason, sizeof out->reason, "Newton found no step that lowers the residual %.3g%s%s",
                     res, rc ? ": " : "", rc ? why : "");
            break;
        }
        /* Keep the Jacobian while it contracts well, with Broyden's rank-one
         * update from the step just taken (a Jacobian costs 2n maps, the
         * update none); a fresh one when convergence slows. */
        double ratio = res_t / res;
        {
            double ss = 0;
            for (int i = 0; i < n; i++) {
                dx[i] = xt[i] - x[i];
                ss += dx[i] * dx[i] / (scale[i] * scale[i]);
            }
            for (int i = 0; i < n && ss > 0; i++) {
                double u = pt[i] - px[i];
                for (int j = 0; j < n; j++) u -= J[i * n + j] * dx[j];
                for (int j = 0; j < n; j++) J[i * n + j] += u * dx[j] / (scale[j] * scale[j] * ss);
            }
        }
        memcpy(x, xt, nn * sizeof *x);
        memcpy(px, pt, nn * sizeof *px);
        per = per_t;
        res = res_t;
        fresh_J = 0;
        if (ratio > 0.5) have_J = 0;
    }
    out->residual = res;
    out->period = per;
    /* The multipliers, at the fixed point (or the last iterate). */
    if (!(o->interrupt && *o->interrupt)) {
        /* px = P(x) here: the last accepted map, or the first */
        if (jacobian(&P, x, o->multipliers == GAIT_MULTIPLIERS_CENTRAL ? NULL : px, J, why, sizeof why,
                     &out->evaluations) == 0) {
            out->jacobians++;
            memcpy(out->jacobian, J, nn * nn * sizeof *J);
            if (gait_cycle_multipliers(n, J, out) && out->found) {
                out->found = 0;
                snprintf(out->reason, sizeof out->reason, "the eigenvalue solver failed on DP");
            }
        } else if (out->found) {
            out->found = 0;
            snprintf(out->reason, sizeof out->reason, "the return map failed near the fixed point (Jacobian): %s", why);
        }
    }
done:
    memcpy(out->x, x, nn * sizeof *x);
    if (!out->found && !out->reason[0]) snprintf(out->reason, sizeof out->reason, "not found");
    if (out->found) out->reason[0] = 0;
    free(buf);
    out->wall = now() - t0;
    return GAIT_OK;
}

/* ---- sections and snapshots of the quadruped ---------------------------------- */

/* Both gaits default to the reference leg's touchdown, the stride boundary
 * of a run: one return is one stride whatever the gait's clock does (the
 * small horse's gallop clock ticks twice a stride, and every other tick
 * falls while the first hind leg stands). */
gait_section gait_section_resolve(gait_section s, gait_gait g)
{
    (void)g;
    return s != GAIT_SECTION_DEFAULT ? s : GAIT_SECTION_TOUCHDOWN;
}

const char *gait_section_name(gait_section s)
{
    switch (s) {
    case GAIT_SECTION_TOUCHDOWN: return "touchdown";
    case GAIT_SECTION_AERIAL: return "aerial";
    case GAIT_SECTION_CLOCK: return "clock";
    default: return "default";
    }
}

/* Coordinate of the forward position: the free root's x. */
static int forward_q(const gait_controller *c, const gait_model *m)
{
    return m->body[c->lay.trunk].qadr;
}

/* Counters that tell a section crossing from one step to the next. */
typedef struct { long strides; double clock, aerial; } section_marks;

static void marks_of(const gait_controller *c, section_marks *k)
{
    k->strides = c->stride_events;
    k->clock = c->t_clock;
    k->aerial = c->aerial_start;
}

/* 1 if the step just taken ended on the section.  The integrator cuts a step
 * at every event, so the state is then exactly at the crossing. */
static int crossed(gait_section s, const gait_controller *c, section_marks *k)
{
    int hit = 0;
    switch (s) {
    case GAIT_SECTION_TOUCHDOWN: hit = c->stride_events != k->strides; break;
    case GAIT_SECTION_CLOCK: hit = c->t_clock != k->clock; break;
    /* The aerial phase after the reference pair's stance: the other pair
     * (1) is the one the clock retracts next. */
    case GAIT_SECTION_AERIAL: hit = c->aerial_start != k->aerial && c->next_pair == 1; break;
    default: break;
    }
    marks_of(c, k);
    return hit;
}

int gait_snapshot_take(gait_snapshot *s, const gait_model *m, const gait_data *d,
                       const gait_controller *c, gait_section section, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (m->nq > GAIT_SNAP_NQ || m->nfoot != GAIT_NLEG)
        return gait__fail(err, errlen, "cycle: model: expected a quadruped with at most %d coordinates", GAIT_SNAP_NQ);
    section = gait_section_resolve(section, c->p.gait);
    if (section == GAIT_SECTION_CLOCK && c->p.gait != GAIT_GALLOP)
        return gait__fail(err, errlen, "section: the clock section is the gallop's (the trot's clock follows the aerial phase)");
    if (section == GAIT_SECTION_AERIAL && c->p.gait != GAIT_TROT)
        return gait__fail(err, errlen, "section: the aerial section is the trot's");
    s->section = section;
    s->t = d->t;
    s->nq = m->nq;
    memcpy(s->q, d->q, (size_t)m->nq * sizeof *s->q);
    memcpy(s->qd, d->qd, (size_t)m->nq * sizeof *s->qd);
    memcpy(s->contact, d->contact, GAIT_NLEG * sizeof *s->contact);
    s->ground = d->ground;
    s->c = *c;
    int n = 2 * m->nq - 1;
    for (int f = 0; f < GAIT_NLEG; f++) {
        /* A foot that lands at the section has no stretch yet. */
        s->stretch[f] = s->contact[f].active && s->contact[f].touchdown_time != d->t;
        n += s->stretch[f];
    }
    for (int l = 0; l < GAIT_NLEG; l++) n += s->timer[l] = c->t_retract[l] >= 0;
    n += s->timer[GAIT_NLEG] = c->p.gait == GAIT_GALLOP;
    s->n = n;
    if (n > GAIT_CYCLE_NMAX) return gait__fail(err, errlen, "cycle: section state of %d numbers is too large", n);
    return GAIT_OK;
}

void gait_snapshot_restore(const gait_snapshot *s, const gait_model *m, gait_data *d, gait_controller *c)
{
    d->t = s->t;
    memcpy(d->q, s->q, (size_t)m->nq * sizeof *d->q);
    memcpy(d->qd, s->qd, (size_t)m->nq * sizeof *d->qd);
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    d->ground = s->ground;
    *c = s->c;
    gait_controller_hook(c, d);
}

/* The controller's pending timer i (see gait_snapshot.timer). */
static double *timer_slot(gait_controller *c, int i)
{
    return i < GAIT_NLEG ? &c->t_retract[i] : &c->t_clock;
}

/* The timers' part of a section state, as time left after t. */
static void pack_timers(const gait_snapshot *s, const gait_controller *c, double t, double *x)
{
    for (int i = 0; i <= GAIT_NLEG; i++)
        if (s->timer[i]) *x++ = (i < GAIT_NLEG ? c->t_retract[i] : c->t_clock) - t;
}

static void unpack_timers(const gait_snapshot *s, gait_controller *c, double t, const double *x)
{
    for (int i = 0; i <= GAIT_NLEG; i++)
        if (s->timer[i]) *timer_slot(c, i) = t + *x++;
}

static int ntimers(const gait_snapshot *s)
{
    int n = 0;
    for (int i = 0; i <= GAIT_NLEG; i++) n += s->timer[i];
    return n;
}

/* x into d's state (forward position from s), anchors from the stretches,
 * and c's timers. */
static void unpack_into(const gait_snapshot *s, const gait_model *m, const double *x, gait_data *d,
                        gait_controller *c)
{
    const int fx = forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++) d->q[i] = i == fx ? s->q[i] : x[k++];
    for (int i = 0; i < m->nq; i++) d->qd[i] = x[k++];
    gait_kinematics(m, d, d->q, d->qd);
    for (int f = 0; f < GAIT_NLEG; f++) {
        if (!d->contact[f].active) continue;
        double p[2];
        gait_eval_foot(d, f, p, NULL);
        d->contact[f].anchor = p[0] - (s->stretch[f] ? x[k++] : 0);
    }
    unpack_timers(s, c, s->t, x + k);
}

/* The section state of d and c (at the section). */
static void pack_from(const gait_snapshot *s, const gait_model *m, gait_data *d, const gait_controller *c, double *x)
{
    const int fx = forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++)
        if (i != fx) x[k++] = d->q[i];
    for (int i = 0; i < m->nq; i++) x[k++] = d->qd[i];
    pack_timers(s, c, d->t, x + s->n - ntimers(s));
    if (k == s->n - ntimers(s)) return;
    gait_kinematics(m, d, d->q, d->qd);
    for (int f = 0; f < GAIT_NLEG; f++) {
        if (!s->stretch[f]) continue;
        double p[2];
        gait_eval_foot(d, f, p, NULL);
        x[k++] = p[0] - d->contact[f].anchor;
    }
}

void gait_snapshot_pack(const gait_snapshot *s, const gait_model *m, double *x)
{
    /* Stretches need the feet's positions: a data in the snapshot's state. */
    gait_data *d = gait_data_new(m);
    if (!d) return;
    d->t = s->t;
    memcpy(d->q, s->q, (size_t)m->nq * sizeof *d->q);
    memcpy(d->qd, s->qd, (size_t)m->nq * sizeof *d->qd);
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    pack_from(s, m, d, &s->c, x);
    gait_data_free(d);
}

void gait_snapshot_unpack(gait_snapshot *s, const gait_model *m, const double *x)
{
    gait_data *d = gait_data_new(m);
    if (!d) return;
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    unpack_into(s, m, x, d, &s->c);
    memcpy(s->q, d->q, (size_t)m->nq * sizeof *s->q);
    memcpy(s->qd, d->qd, (size_t)m->nq * sizeof *s->qd);
    memcpy(s->contact, d->contact, GAIT_NLEG * sizeof *s->contact);
    gait_data_free(d);
}

static int is_angular(const gait_model *m, int qi)
{
    for (int b = 0; b < m->nbody; b++) {
        const gait_body *bd = &m->body[b];
        if (qi < bd->qadr || qi >= bd->qadr + bd->nq) continue;
        return bd->joint == GAIT_JOINT_PIN || (bd->joint == GAIT_JOINT_FREE && qi - bd->qadr == 2);
    }
    return 0;
}

void gait_snapshot_scale(const gait_snapshot *s, const gait_model *m, double *scale)
{
    const double L0 = s->c.lay.leg_length, g = gait_scale_gravity(m);
    const double v = sqrt(g * L0), w = sqrt(g / L0);
    const int fx = forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++)
        if (i != fx) scale[k++] = is_angular(m, i) ? 1 : L0;
    for (int i = 0; i < m->nq; i++) scale[k++] = is_angular(m, i) ? w : v;
    for (; k < s->n - ntimers(s); k++) scale[k] = L0;
    for (; k < s->n; k++) scale[k] = 1 / w;
}

void gait_snapshot_label(const gait_snapshot *s, const gait_model *m, int i, char *buf, size_t n)
{
    static const char *const legs[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};
    const int fx = forward_q(&s->c, m);
    if (i < m->nq - 1) {
        snprintf(buf, n, "%s", m->qname[i < fx ? i : i + 1]);
    } else if (i < 2 * m->nq - 1) {
        snprintf(buf, n, "rate %s", m->qname[i - (m->nq - 1)]);
    } else {
        int k = 2 * m->nq - 1;
        for (int f = 0; f < GAIT_NLEG; f++) {
            if (!s->stretch[f]) continue;
            if (k++ == i) { snprintf(buf, n, "stretch %s", legs[f]); return; }
        }
        for (int t = 0; t <= GAIT_NLEG; t++) {
            if (!s->timer[t]) continue;
            if (k++ != i) continue;
            if (t < GAIT_NLEG) snprintf(buf, n, "time to retraction %s", legs[t]);
            else snprintf(buf, n, "time to clock tick");
            return;
        }
        snprintf(buf, n, "?");
    }
}

void gait_snapshot_shift(gait_snapshot *s, const gait_model *m, double dt, double dx)
{
    s->t += dt;
    s->q[forward_q(&s->c, m)] += dx;
    for (int f = 0; f < GAIT_NLEG; f++) {
        gait_contact *k = &s->contact[f];
        k->anchor += dx;
        k->touchdown_time += dt;
        k->liftoff_time += dt;
    }
    gait_controller *c = &s->c;
    /* Scheduled times are either pending (>= 0) or -1 (none). */
    for (int l = 0; l < GAIT_NLEG; l++)
        if (c->t_retract[l] >= 0) c->t_retract[l] += dt;
    c->t_clock += dt;
    c->aerial_start += dt;
}

/* ---- the quadruped's return map ---------------------------------------------- */

int gait_run_to_section(const gait_model *m, gait_data *d, gait_controller *c, gait_section s,
                        int returns, double max_time, double pitch_limit,
                        char *reason, size_t reasonlen)
{
    s = gait_section_resolve(s, c->p.gait);
    section_marks k;
    marks_of(c, &k);
    const double t0 = d->t;
    int hits = 0;
    long steps = 0;
    char buf[120];
    while (hits < returns) {
        int rc = gait_step(m, d);
        const char *runaway = rc == GAIT_ENOMEM ? "out of memory" : gait_runaway_reason(m, d, c, rc);
        if (runaway) {
            snprintf(reason, reasonlen, "%s at t = %.6g s", runaway, d->t);
            return 1;
        }
        hits += crossed(s, c, &k);
        /* The step's kinematics are current: gait_step ends with them.  A
         * fall is judged as in any run (gait_fall_reason). */
        const char *why = gait_fall_reason(m, d, c, pitch_limit, buf, sizeof buf);
        if (why) { snprintf(reason, reasonlen, "%s at t = %.4g s", why, d->t); return 1; }
        if (d->t - t0 > max_time) {
            snprintf(reason, reasonlen, "no return to the %s section within %.3g s", gait_section_name(s), max_time);
            return 1;
        }
        if (++steps % 256 == 0 && d->interrupt && *d->interrupt) {
            snprintf(reason, reasonlen, "interrupted at t = %.4g s", d->t);
            return 1;
        }
    }
    return 0;
}

static const char *const leg_name[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};
static const char *const phase_name[] = {"stance", "swing", "retraction"};

/* The discrete state that a periodic gait repeats at its section: leg
 * phases and lengthening, contacts and swing ghosts, the clock's pending
 * schedule.  Counters (touchdowns, bounces, strides) only grow. */
static int same_discrete(const gait_snapshot *s, const gait_data *d, const gait_controller *c,
                         char *why, size_t n)
{
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_state *a = &s->c.leg[l], *b = &c->leg[l];
        if (a->phase != b->phase) {
            snprintf(why, n, "the return ended in another discrete state: leg %s in %s, not %s",
                     leg_name[l], phase_name[b->phase], phase_name[a->phase]);
            return 0;
        }
        if (a->phase == GAIT_LEG_SWING && a->lengthening != b->lengthening) {
            snprintf(why, n, "the return ended in another discrete state: leg %s %s lengthening",
                     leg_name[l], b->lengthening ? "already" : "not yet");
            return 0;
        }
        if (s->contact[l].active != d->contact[l].active) {
            snprintf(why, n, "the return ended in another discrete state: foot %s %s the ground",
                     leg_name[l], d->contact[l].active ? "on" : "off");
            return 0;
        }
        if ((s->c.t_retract[l] >= 0) != (c->t_retract[l] >= 0) || s->c.armed[l] != c->armed[l]) {
            snprintf(why, n, "the return ended in another discrete state: the clock's schedule for %s", leg_name[l]);
            return 0;
        }
    }
    if (s->c.next_pair != c->next_pair) {
        snprintf(why, n, "the return ended in another discrete state: pair %d next, not %d", c->next_pair + 1, s->c.next_pair + 1);
        return 0;
    }
    return 1;
}

int gait_cycle_map(const gait_model *m, const gait_snapshot *s, int returns, double dt,
                   double pitch_limit, gait_data *d, gait_controller *c, const double *x, double *px,
                   double *period, char *reason, size_t reasonlen)
{
    gait_snapshot_restore(s, m, d, c);
    d->dt = dt;
    d->integrator = GAIT_RK4;
    unpack_into(s, m, x, d, c);
    /* A foot pushed below the ground by the perturbation touches down at
     * the next step's start as in any run. */
    double tmax = 20 * gait_time_unit(m, c) * returns;
    if (s->period > 0 && 3 * s->period * returns < tmax) tmax = 3 * s->period * returns;
    if (gait_run_to_section(m, d, c, s->section, returns, tmax, pitch_limit, reason, reasonlen)) return 1;
    *period = d->t - s->t;
    if (!same_discrete(s, d, c, reason, reasonlen)) return 1;
    pack_from(s, m, d, c, px);
    return 0;
}

typedef struct {
    const gait_model *m;
    const gait_snapshot *s;
    int returns;
    double dt, pitch_limit;
    gait_data *d;
    gait_controller c;
} quad_worker;

static int quad_map(void *ctx, const double *x, double *px, double *period, char *reason, size_t n)
{
    quad_worker *w = ctx;
    return gait_cycle_map(w->m, w->s, w->returns, w->dt, w->pitch_limit, w->d, &w->c, x, px, period, reason, n);
}

void gait_cycle_defaults(gait_cycle_opts *o)
{
    memset(o, 0, sizeof *o);
    o->section = GAIT_SECTION_DEFAULT;
    o->settle = 10;
    o->returns = 1;
    o->dt = GAIT_DEFAULT_DT;
    o->pitch_limit = GAIT_DEFAULT_PITCH_LIMIT;
    o->check_strides = 4;
    gait_shoot_defaults(&o->shoot);
}

int gait_cycle_validate(const gait_cycle_opts *o, int from_state, char *err, size_t errlen)
{
    if (!(o->dt > 0 && o->dt <= GAIT_MAX_DT))
        return gait__fail(err, errlen, "dt: expected a step in (0, %g] s, got %g", GAIT_MAX_DT, o->dt);
    if (!(o->pitch_limit > 0))
        return gait__fail(err, errlen, "pitch_limit: expected a positive angle in rad, got %g", o->pitch_limit);
    if (o->settle < (from_state ? 0 : 1) || o->settle > 100000)
        return gait__fail(err, errlen, "settle: expected a whole number of strides from %d to 100000, got %d",
                          from_state ? 0 : 1, o->settle);
    if (o->returns < 1 || o->returns > 8)
        return gait__fail(err, errlen, "returns: expected a whole number from 1 to 8, got %d", o->returns);
    if (o->check_strides < 0 || o->check_strides > 1000)
        return gait__fail(err, errlen, "check_strides: expected a whole number from 0 to 1000, got %d", o->check_strides);
    return gait_shoot_validate(&o->shoot, err, errlen);
}

/* Runs check_strides strides from the fixed point and judges them as
 * any run is judged (gait_run_measured): the orbit's validity
 * (touchdowns, leg length, phases, alternation). */
static int check_orbit(const gait_model *m, const gait_snapshot *fixed, const gait_cycle_opts *o,
                       gait_data *d, gait_controller *c, gait_cycle_orbit *orbit, char *err, size_t errlen)
{
    const int n = o->check_strides;
    if (n <= 0) return GAIT_OK;
    gait_stride *st = calloc((size_t)n + 1, sizeof *st);
    if (!st) return gait__fail(err, errlen, "cycle: out of memory");
    gait_snapshot_restore(fixed, m, d, c);
    gait_measured_opts mo;
    gait_measured_defaults(&mo);
    mo.run.settle = 0;
    mo.run.strides = n;
    mo.run.pitch_limit = o->pitch_limit;
    mo.dt = o->dt;
    gait_measured r;
    int rc = gait_run_measured(m, d, c, &mo, st, n + 1, &r, err, errlen);
    if (rc == GAIT_OK) {
        if (r.run.status != GAIT_RUN_OK) snprintf(orbit->run_reason, sizeof orbit->run_reason, "%s", r.run.reason);
        if (r.have_measures) {
            orbit->measures = r.measures;
            orbit->measured = r.n;
        }
    }
    free(st);
    return rc;
}

/* The limb springs a search has put in force, in place of the model's. */
static void set_limb_stiffness(const gait_cycle_opts *o, const gait_controller *c, gait_data *d)
{
    for (int l = 0; l < GAIT_NLEG; l++) {
        double k = l >= GAIT_FORE_LEFT ? o->fore_stiffness : o->hind_stiffness;
        if (k > 0) d->stiffness[c->lay.lower[l]] = k;
    }
}

int gait_cycle_find(const gait_model *m, const gait_ctrl_params *p, const gait_start *st,
                    const gait_snapshot *start, const gait_cycle_opts *o,
                    gait_cycle_result *out, gait_cycle_orbit *orbit, char *err, size_t errlen)
{
    const double t0 = now();
    memset(out, 0, sizeof *out);
    memset(orbit, 0, sizeof *orbit);
    int rc = gait_cycle_validate(o, start != NULL, err, errlen);
    if (rc) return rc;

    const int nw = o->shoot.threads;
    quad_worker w[16];
    void *ctx[16];
    memset(w, 0, sizeof w);
    for (int k = 0; k < nw; k++) {
        w[k].m = m;
        w[k].returns = o->returns;
        w[k].dt = o->dt;
        w[k].pitch_limit = o->pitch_limit;
        w[k].d = gait_data_new(m);
        ctx[k] = &w[k];
        if (!w[k].d) { rc = gait__fail(err, errlen, "cycle: out of memory"); goto out_free; }
        w[k].d->interrupt = o->shoot.interrupt;
        if (gait_controller_init(&w[k].c, m, p, err, errlen)) { rc = GAIT_EINVAL; goto out_free; }
        set_limb_stiffness(o, &w[k].c, w[k].d);
    }
    gait_snapshot *s = &orbit->fixed;
    gait_section sec = gait_section_resolve(start ? start->section : o->section, p->gait);
    if (sec == GAIT_SECTION_CLOCK && p->gait != GAIT_GALLOP) {
        rc = gait__fail(err, errlen, "section: the clock section is the gallop's (the trot's clock follows the aerial phase)");
        goto out_free;
    }
    if (sec == GAIT_SECTION_AERIAL && p->gait != GAIT_TROT) {
        rc = gait__fail(err, errlen, "section: the aerial section is the trot's");
        goto out_free;
    }
    {
        /* From the given state or the animal's start, settle, then take the
         * snapshot at the section. */
        gait_data *d = w[0].d;
        gait_controller *c = &w[0].c;
        if (start) {
            /* The state's discrete part with these parameters (which may
             * differ from those it was taken with: continuation). */
            if (start->nq != m->nq || start->c.p.gait != p->gait) {
                rc = gait__fail(err, errlen, "state: expected a %s state of this model (%d coordinates), got a %s state of %d",
                                p->gait == GAIT_TROT ? "trot" : "gallop", m->nq,
                                start->c.p.gait == GAIT_TROT ? "trot" : "gallop", start->nq);
                goto out_free;
            }
            gait_ctrl_params keep = c->p;
            gait_quad_layout lay = c->lay;
            gait_snapshot_restore(start, m, d, c);
            c->p = keep;
            c->lay = lay;
            gait_controller_hook(c, d);
        } else {
            gait_controller_start(c, m, d, st);
            set_limb_stiffness(o, c, d);  /* the start reset them to the model's */
        }
        d->dt = o->dt;
        char why[140];
        double last = d->t, tmax = 20 * gait_time_unit(m, c);
        for (int i = 0; i < o->settle; i++) {
            last = d->t;
            if (gait_run_to_section(m, d, c, sec, 1, tmax, o->pitch_limit, why, sizeof why)) {
                snprintf(out->reason, sizeof out->reason, "the animal did not settle: return %d of %d: %s",
                         i + 1, o->settle, why);
                out->wall = now() - t0;
                goto out_free;
            }
        }
        if ((rc = gait_snapshot_take(s, m, d, c, sec, err, errlen))) goto out_free;
        s->period = o->settle > 1 ? d->t - last : (start ? start->period : 0);
    }
    for (int k = 0; k < nw; k++) w[k].s = s;

    double x0[GAIT_CYCLE_NMAX], scale[GAIT_CYCLE_NMAX];
    gait_snapshot_pack(s, m, x0);
    gait_snapshot_scale(s, m, scale);
    rc = gait_shoot(s->n, quad_map, ctx, nw, x0, scale, &o->shoot, out, err, errlen);
    if (rc) goto out_free;
    /* The fixed point as a starting state: at time 0, forward position 0. */
    gait_snapshot_unpack(s, m, out->x);
    s->period = out->period;
    gait_snapshot_shift(s, m, -s->t, -s->q[forward_q(&s->c, m)]);
    if (out->found) rc = check_orbit(m, s, o, w[0].d, &w[0].c, orbit, err, errlen);
    out->wall = now() - t0;
out_free:
    for (int k = 0; k < nw; k++) gait_data_free(w[k].d);
    return rc;
}

/* ---- the reference hopper ---------------------------------------------------- */

typedef struct {
    double e, lift, g;
    int bounced;              /* a bounce since the start */
    int apex;                 /* apexes after a bounce */
} hop_ctl;

/* Guards: the mass reaches the ground falling (-y), and the apex (-vy). */
static void hop_guard(void *ctx, const gait_model *m, const gait_data *d, double t,
                      const double *q, const double *qd, double *g)
{
    (void)ctx; (void)m; (void)d; (void)t;
    g[0] = qd[0] < 0 ? -q[0] : -1;
    g[1] = -qd[0];
}

static void hop_event(void *ctx, const gait_model *m, gait_data *d, int which)
{
    (void)m;
    hop_ctl *h = ctx;
    /* Only the apex after a bounce ends the return: a start rising
     * (vy > 0) passes its own apex first, so P stays smooth in vy. */
    if (which == 1) { h->apex += h->bounced; return; }
    h->bounced = 1;
    /* The bounce: restitution e, then the lift's energy added back. */
    const double v = d->qd[0];
    d->qd[0] = sqrt(h->e * h->e * v * v + 2 * h->g * h->lift);
}

typedef struct {
    const gait_model *m;
    gait_data *d;
    hop_ctl h;
    double dt;
} hop_worker;

static int hop_map(void *ctx, const double *x, double *px, double *period, char *reason, size_t n)
{
    hop_worker *w = ctx;
    gait_data *d = w->d;
    d->t = 0;
    d->q[0] = x[0];
    d->qd[0] = x[1];
    d->dt = w->dt;
    w->h.apex = w->h.bounced = 0;
    const double tmax = 100 * sqrt(fmax(x[0], w->h.lift) / w->h.g) + 10 * w->dt;
    while (w->h.apex < 1) {
        if (gait_step(w->m, d)) { snprintf(reason, n, "state not finite at t = %g s", d->t); return 1; }
        if (d->t > tmax) { snprintf(reason, n, "no apex within %g s", tmax); return 1; }
    }
    px[0] = d->q[0];
    px[1] = d->qd[0];
    *period = d->t;
    return 0;
}

int gait_cycle_hopper(double e, double c, double g, double dt, double h0,
                      const gait_shoot_opts *o, gait_cycle_result *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!(e >= 0 && e < 1)) return gait__fail(err, errlen, "restitution: expected a number in [0, 1), got %g", e);
    if (!(c > 0 && isfinite(c))) return gait__fail(err, errlen, "lift: expected a positive height, got %g", c);
    if (!(g > 0 && isfinite(g))) return gait__fail(err, errlen, "gravity: expected a positive number, got %g", g);
    if (!(dt > 0 && dt <= 0.05)) return gait__fail(err, errlen, "dt: expected a step in (0, 0.05] s, got %g", dt);
    if (!(h0 > 0 && isfinite(h0))) return gait__fail(err, errlen, "height: expected a positive number, got %g", h0);
    if (o->threads < 1 || o->threads > 16)
        return gait__fail(err, errlen, "threads: expected a whole number from 1 to 16, got %d", o->threads);
    gait_body_def body = {.name = "hopper", .parent = NULL, .joint = GAIT_JOINT_SLIDE,
                          .axis = {0, 1}, .mass = 1, .inertia = 1};
    gait_model_def def = {.gravity = g, .nbody = 1, .bodies = &body};
    gait_model *m = gait_model_new(&def, err, errlen);
    if (!m) return GAIT_EINVAL;
    hop_worker w[16];
    void *ctx[16];
    memset(w, 0, sizeof w);
    int rc = GAIT_OK;
    for (int k = 0; k < o->threads; k++) {
        w[k].m = m;
        w[k].dt = dt;
        w[k].h = (hop_ctl){e, c, g, 0, 0};
        w[k].d = gait_data_new(m);
        if (!w[k].d) { rc = gait__fail(err, errlen, "cycle: out of memory"); goto done; }
        w[k].d->control = (gait_control){.ctx = &w[k].h, .nguard = 2, .guard = hop_guard, .event = hop_event};
        ctx[k] = &w[k];
    }
    const double x0[2] = {h0, 0}, scale[2] = {c, sqrt(g * c)};
    rc = gait_shoot(2, hop_map, ctx, o->threads, x0, scale, o, out, err, errlen);
done:
    for (int k = 0; k < o->threads; k++) gait_data_free(w[k].d);
    gait_model_free(m);
    return rc;
}
