/*
 * stats.c: power-law fits and trend tests, the statistics of the paper.
 *
 * Herr, Huang & McMahon (2002) fit each measure as y = a M^b by least
 * squares on log-log axes, and call a run periodic when no per-stride
 * measure changes significantly over 20 strides (t-test on the slope of a
 * regression against stride number).  Both are straight-line fits, done by
 * GSL; this file validates inputs, transforms, and derives the statistics.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>

#include "engine/gait_engine.h"

/* Writes a message into the caller's buffer (if any) and returns code. */
static int fail(char *err, size_t errlen, int code, const char *fmt, ...)
{
    if (err && errlen > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* Checks that a[0..n-1] are finite and, if positive, > 0.  Indices in the
 * message count from 1, as users of the Lua layer number their arrays. */
static int check_array(const double *a, int n, const char *name, int positive,
                       char *err, size_t errlen)
{
    if (!a)
        return fail(err, errlen, GAIT_EINVAL, "%s: expected an array, got NULL", name);
    for (int i = 0; i < n; i++) {
        if (!isfinite(a[i]) || (positive && !(a[i] > 0)))
            return fail(err, errlen, GAIT_EINVAL, "%s[%d]: expected a %sfinite number, got %g",
                        name, i + 1, positive ? "positive " : "", a[i]);
    }
    return GAIT_OK;
}

int gait_fit_power(const double *mass, const double *y, int n, double level,
                   gait_powerfit *out, double *residuals, char *err, size_t errlen)
{
    int rc;

    /* Validate everything before touching out, so a failed call leaves
     * nothing half-written that looks like a result. */
    if (n < 3)
        return fail(err, errlen, GAIT_EINVAL,
                    "n = %d: a power-law fit needs at least 3 points (its "
                    "confidence interval has n - 2 degrees of freedom)", n);
    if (!(level > 0 && level < 1))
        return fail(err, errlen, GAIT_EINVAL,
                    "level: expected a confidence level in (0, 1), got %g", level);
    if (!out)
        return fail(err, errlen, GAIT_EINVAL, "out: expected a result struct, got NULL");
    if ((rc = check_array(mass, n, "masses", 1, err, errlen)) != GAIT_OK)
        return rc;
    if ((rc = check_array(y, n, "values", 1, err, errlen)) != GAIT_OK)
        return rc;

    double *lx = malloc(2 * (size_t)n * sizeof *lx);
    if (!lx)
        return fail(err, errlen, GAIT_ENOMEM, "out of memory fitting %d points", n);
    double *ly = lx + n;

    /* On log axes the power law is a line: ln y = ln a + b ln M. */
    int distinct = 0;
    double ymean = 0;
    for (int i = 0; i < n; i++) {
        lx[i] = log(mass[i]);
        ly[i] = log(y[i]);
        ymean += ly[i];
        if (mass[i] != mass[0])
            distinct = 1;
    }
    ymean /= n;
    if (!distinct) {
        free(lx);
        return fail(err, errlen, GAIT_EINVAL,
                    "masses: all equal (%g), so the exponent is undefined", mass[0]);
    }

    double c0, c1, cov00, cov01, cov11, sumsq;
    gsl_fit_linear(lx, 1, ly, 1, (size_t)n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);

    /* r2 = 1 - SSres / SStot; a constant y (SStot = 0) is fitted exactly by
     * b = 0, which we report as r2 = 1 rather than 0/0. */
    double sstot = 0;
    for (int i = 0; i < n; i++) {
        double d = ly[i] - ymean;
        sstot += d * d;
        if (residuals)
            residuals[i] = ly[i] - (c0 + c1 * lx[i]);
    }
    free(lx);

    out->a = exp(c0);
    out->b = c1;
    out->log_a = c0;
    out->se_b = sqrt(cov11);
    out->se_log_a = sqrt(cov00);
    out->cov_log_a_b = cov01;
    out->r2 = sstot > 0 ? 1 - sumsq / sstot : 1;
    out->sumsq = sumsq;
    out->level = level;
    /* Two-sided interval: the upper (1 + level) / 2 quantile of Student t. */
    out->t_crit = gsl_cdf_tdist_Pinv(0.5 * (1 + level), n - 2);
    out->ci_b[0] = c1 - out->t_crit * out->se_b;
    out->ci_b[1] = c1 + out->t_crit * out->se_b;
    out->n = n;
    return GAIT_OK;
}

int gait_trend_test(const double *y, int n, gait_trend *out, char *err, size_t errlen)
{
    int rc;

    if (n < 3)
        return fail(err, errlen, GAIT_EINVAL,
                    "n = %d: a trend test needs at least 3 values (the slope's "
                    "t-test has n - 2 degrees of freedom)", n);
    if (!out)
        return fail(err, errlen, GAIT_EINVAL, "out: expected a result struct, got NULL");
    if ((rc = check_array(y, n, "values", 0, err, errlen)) != GAIT_OK)
        return rc;

    double *x = malloc((size_t)n * sizeof *x);
    if (!x)
        return fail(err, errlen, GAIT_ENOMEM, "out of memory testing %d values", n);
    double mean = 0, scale = 0;
    for (int i = 0; i < n; i++) {
        x[i] = i;
        mean += y[i];
        if (fabs(y[i]) > scale)
            scale = fabs(y[i]);
    }
    mean /= n;

    double c0, c1, cov00, cov01, cov11, sumsq;
    gsl_fit_linear(x, 1, y, 1, (size_t)n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    free(x);

    out->slope = c1;
    out->intercept = c0;
    out->se = sqrt(cov11);
    out->mean = mean;
    out->change = c1 * (n - 1);
    out->n = n;
    if (out->change == 0)
        out->rel_change = 0;
    else if (mean == 0)
        out->rel_change = copysign(INFINITY, out->change);
    else
        out->rel_change = out->change / fabs(mean);

    /* A converged limit cycle repeats its measures to the last bit, or to
     * rounding: then the residual variance is zero and t = 0/0.  Variation
     * at rounding level is no measurement, so compare both the residual
     * spread and the fitted change with a floor of a few epsilons of the
     * series' magnitude: flat residuals and a flat fit are no trend (p = 1);
     * flat residuals around a real slope are an exact ramp (p = 0). */
    double floor_ = 16 * DBL_EPSILON * scale;
    double spread = sqrt(sumsq / (n - 2));
    if (spread <= floor_) {
        if (fabs(out->change) <= floor_) {
            out->t = 0;
            out->p = 1;
        } else {
            out->t = copysign(INFINITY, c1);
            out->p = 0;
        }
    } else {
        out->t = c1 / out->se;
        out->p = 2 * gsl_cdf_tdist_Q(fabs(out->t), n - 2);
    }
    return GAIT_OK;
}

int gait_periodic(const gait_trend *tr, int ntrend, double alpha, double rel_tol)
{
    for (int i = 0; i < ntrend; i++) {
        /* Written so that a NaN p or rel_change fails both tests. */
        int insignificant = tr[i].p >= alpha;
        int negligible = fabs(tr[i].rel_change) < rel_tol;
        if (!insignificant && !negligible)
            return 0;
    }
    return 1;
}
