/*
 * shooting.c: limit cycles of a return map by Newton's method, and their
 * Floquet multipliers.
 *
 * The shooting core knows nothing of quadrupeds: it solves x = P(x) for any
 * return map given as a callback with one context per worker, the
 * Jacobian's columns spread over the workers, and takes the eigenvalues of
 * DP at the fixed point (GSL's nonsymmetric solver).  The quadruped's map
 * is in return_map.c, on the snapshots of snapshot.c.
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

#include "analysis/gait_analysis.h"
#include "engine/internal.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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
    /* map_many's: its context, and room for a worker's maps at once */
    gait_map_many_fn many;
    void *mctx;
    double *mx, *mpx;
    int *mfail;
    char *mreason;
} jac_worker;

#define MAP_REASON 200

/* The worker's columns as jac_run takes them, their maps in one call of
 * map_many: evaluated, counted and failed as map by map (a worker stops at
 * its first failing map, with that map's reason). */
static void jac_run_many(jac_worker *w)
{
    const int n = w->n;
    int cnt = 0;
    for (int j = w->first; j < n; j += w->stride) {
        const double hj = w->h * w->scale[j];
        for (int s = 0; s < (w->central ? 2 : 1); s++) {
            double *xp = w->mx + (size_t)cnt * (size_t)n;
            memcpy(xp, w->x, (size_t)n * sizeof *xp);
            xp[j] = s == 0 ? w->x[j] + hj : w->x[j] - hj;
            cnt++;
        }
    }
    if (w->many(w->mctx, cnt, w->mx, w->mpx, w->mfail, w->mreason, MAP_REASON) != 0) {
        w->failed = 1;
        snprintf(w->reason, sizeof w->reason, "the maps could not run (out of memory)");
        return;
    }
    int q = 0;
    for (int j = w->first; j < n; j += w->stride) {
        const double hj = w->h * w->scale[j];
        const double *pp = w->mpx + (size_t)q * (size_t)n, *pm = NULL;
        int rc = w->mfail[q], at = q;
        w->evaluations++;
        if (!rc && w->central) {
            pm = pp + n;
            rc = w->mfail[q + 1];
            at = q + 1;
            w->evaluations++;
        }
        q += w->central ? 2 : 1;
        if (rc) {
            w->failed = 1;
            snprintf(w->reason, sizeof w->reason, "%s", w->mreason + (size_t)at * MAP_REASON);
            break;
        }
        if (w->central)
            for (int i = 0; i < n; i++) w->J[i * n + j] = (pp[i] - pm[i]) / (2 * hj);
        else
            for (int i = 0; i < n; i++) w->J[i * n + j] = (pp[i] - w->px[i]) / hj;
    }
}

static void *jac_run(void *arg)
{
    jac_worker *w = arg;
    const int n = w->n;
    if (w->many) {
        jac_run_many(w);
        return NULL;
    }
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
        else { P->w[k].ctx = P->w[0].ctx; P->w[k].mctx = P->w[0].mctx; jac_run(&P->w[k]); }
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
    /* A worker's maps at once: 2 per column (central differences). */
    const size_t mcap = o->map_many ? 2 * (nn + (size_t)P.nthreads - 1) / (size_t)P.nthreads : 0;
    char *mbuf = NULL;
    if (mcap) {
        /* each worker's block starts aligned for its doubles */
        const size_t per = (2 * mcap * nn * sizeof(double) + mcap * sizeof(int) + mcap * MAP_REASON + 15) / 16 * 16;
        mbuf = malloc((size_t)P.nthreads * per);
        if (!mbuf) { free(buf); return gait__fail(err, errlen, "cycle: out of memory"); }
        for (int k = 0; k < P.nthreads; k++) {
            jac_worker *w = &P.w[k];
            char *b0 = mbuf + (size_t)k * per;
            w->many = o->map_many;
            w->mctx = o->many_ctx[k];
            w->mx = (double *)b0;
            w->mpx = w->mx + mcap * nn;
            w->mfail = (int *)(w->mpx + mcap * nn);
            w->mreason = (char *)(w->mfail + mcap);
        }
    }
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
    free(mbuf);
    out->wall = now() - t0;
    return GAIT_OK;
}

