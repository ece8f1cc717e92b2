/*
 * refine.c: local refinement of a parameter set by the Nelder-Mead simplex
 * (GSL's nmsimplex2), inside box bounds.
 *
 * Why beside the genetic algorithm: near a gait that nearly passes, the
 * region that passes can be a few per cent wide in a few directions at
 * once (the goat's trot that ran 6.6 % fast passes at a 10 % lower hind
 * target alone, while 5 % lower targets on both legs lose periodicity), so
 * a population drawn over the ranges mostly lands outside it and keeps
 * its start.  A simplex walks downhill from the start along whatever
 * direction the cost falls.
 *
 * The simplex lives in coordinates normalised to the ranges ([0, 1] each),
 * so one step and one tolerance serve parameters of any unit.  A vertex
 * outside the box costs the cost at its nearest point inside plus a
 * penalty growing with the distance, so the walk stays inside without a
 * wall of infinite cost that the simplex could not reflect off.
 * Deterministic: the same start and options give the same result.
 */
#include <math.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_vector.h>

#include "analysis/gait_analysis.h"

#include "engine/internal.h"

void gait_refine_defaults(gait_refine_opts *o)
{
    memset(o, 0, sizeof *o);
    o->step = 0.05;
    o->max_evaluations = 100;
    o->tolerance = 1e-3;
    o->target = -INFINITY;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    const gait_refine_opts *o;
    gait_cost_fn cost;
    void *ctx;
    double *x;              /* physical point being evaluated */
    gait_refine_result *res;
    int stop;               /* interrupted: no more real evaluations */
} refine_job;

/* Out-of-box penalty per unit of normalised distance: above any cost of a
 * run that completes (fell: under 30), so the best point is always inside. */
#define OUTSIDE_PENALTY 100.0

static double normalised_cost(const gsl_vector *u, void *params)
{
    refine_job *j = params;
    const gait_refine_opts *o = j->o;
    double outside = 0;
    for (int k = 0; k < o->n; k++) {
        double v = gsl_vector_get(u, (size_t)k);
        double c = v < 0 ? 0 : v > 1 ? 1 : v;
        outside += fabs(v - c);
        j->x[k] = o->lo[k] + c * (o->hi[k] - o->lo[k]);
    }
    if (j->stop || (o->interrupt && *o->interrupt)) {
        j->stop = 1;
        return 1e6;  /* the simplex is abandoned after this iteration */
    }
    double c = j->cost(j->ctx, j->x, o->n);
    if (o->interrupt && *o->interrupt) {
        j->stop = 1;  /* that run was cut short: its cost is not the point's */
        return 1e6;
    }
    j->res->evaluations++;
    if (!isfinite(c)) c = 1e6;
    if (outside == 0 && c < j->res->best_cost) {
        j->res->best_cost = c;
        memcpy(j->res->best, j->x, (size_t)o->n * sizeof *j->x);
    }
    return c + OUTSIDE_PENALTY * outside;
}

int gait_refine_validate(const gait_refine_opts *o, char *err, size_t errlen)
{
    if (o->n < 1 || o->n > GAIT_MAX_PARAMS)
        return gait__fail(err, errlen, "params: expected 1 to %d parameters, got %d", GAIT_MAX_PARAMS, o->n);
    if (!o->lo || !o->hi || !o->start) return gait__fail(err, errlen, "refine: missing ranges or start");
    for (int k = 0; k < o->n; k++) {
        if (!(o->lo[k] < o->hi[k]))
            return gait__fail(err, errlen, "params[%d]: expected lo < hi, got [%g, %g]", k + 1, o->lo[k], o->hi[k]);
        if (!(o->start[k] >= o->lo[k] && o->start[k] <= o->hi[k]))
            return gait__fail(err, errlen, "start[%d]: expected a value in [%g, %g], got %g", k + 1, o->lo[k],
                              o->hi[k], o->start[k]);
    }
    if (!(o->step > 0 && o->step <= 0.5))
        return gait__fail(err, errlen, "step: expected a fraction of the range in (0, 0.5], got %g", o->step);
    if (o->steps)
        for (int k = 0; k < o->n; k++)
            if (!(o->steps[k] > 0 && o->steps[k] <= 0.5))
                return gait__fail(err, errlen, "step[%d]: expected a fraction of the range in (0, 0.5], got %g", k + 1,
                                  o->steps[k]);
    if (o->max_evaluations < o->n + 1)
        return gait__fail(err, errlen, "evaluations: expected at least %d (the simplex's %d vertices), got %d",
                          o->n + 1, o->n + 1, o->max_evaluations);
    if (!(o->tolerance > 0)) return gait__fail(err, errlen, "tolerance: expected a positive size, got %g", o->tolerance);
    return GAIT_OK;
}

int gait_refine_run(const gait_refine_opts *o, gait_cost_fn cost, void *ctx, gait_refine_result *res,
                    char *err, size_t errlen)
{
    const double t0 = now();
    double *best = res->best;
    memset(res, 0, sizeof *res);
    res->best = best;
    res->best_cost = INFINITY;
    if (!best) return gait__fail(err, errlen, "refine: missing the result's buffer");
    int rc = gait_refine_validate(o, err, errlen);
    if (rc) return rc;

    memcpy(best, o->start, (size_t)o->n * sizeof *best);  /* the start, until an evaluation beats it */
    double x[GAIT_MAX_PARAMS];
    refine_job job = {o, cost, ctx, x, res, 0};
    gsl_multimin_function f = {normalised_cost, (size_t)o->n, &job};
    gsl_multimin_fminimizer *s = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, (size_t)o->n);
    gsl_vector *u = gsl_vector_alloc((size_t)o->n), *step = gsl_vector_alloc((size_t)o->n);
    rc = GAIT_OK;
    if (!s || !u || !step) {
        rc = gait__fail(err, errlen, "refine: out of memory");
        goto out;
    }
    for (int k = 0; k < o->n; k++) {
        double uk = (o->start[k] - o->lo[k]) / (o->hi[k] - o->lo[k]);
        gsl_vector_set(u, (size_t)k, uk);
        /* The first simplex's edges point into the box: a start on a bound
         * would otherwise spend a vertex outside it. */
        double h = o->steps ? o->steps[k] : o->step;
        gsl_vector_set(step, (size_t)k, uk + h > 1 ? -h : h);
    }
    res->status = GAIT_REFINE_DONE;
    /* The start's own cost, for the caller to tell whether the walk moved
     * (one evaluation more: GSL's set evaluates it again). */
    res->start_cost = normalised_cost(u, &job);
    if (gsl_multimin_fminimizer_set(s, &f, u, step) != GSL_SUCCESS) {
        rc = gait__fail(err, errlen, "refine: the first simplex could not be set up");
        goto out;
    }
    while (!job.stop) {
        if (res->best_cost <= o->target) { res->status = GAIT_REFINE_TARGET; break; }
        if (gsl_multimin_fminimizer_size(s) < o->tolerance) { res->status = GAIT_REFINE_CONVERGED; break; }
        if (res->evaluations >= o->max_evaluations) break;
        res->iterations++;
        /* GSL_ENOPROG: a shrink made no progress, i.e. converged as far as
         * the cost resolves. */
        if (gsl_multimin_fminimizer_iterate(s) != GSL_SUCCESS) { res->status = GAIT_REFINE_CONVERGED; break; }
    }
    if (job.stop) res->status = GAIT_REFINE_INTERRUPTED;
out:
    if (s) gsl_multimin_fminimizer_free(s);
    gsl_vector_free(u);
    gsl_vector_free(step);
    res->wall = now() - t0;
    return rc;
}
