/*
 * policy.c: the run -> measure -> judge policy, in one place.
 *
 * gait.run, the search objective and the limit-cycle code once each
 * rebuilt this sequence, and their copies drifted apart (a zero-gravity
 * model fell to the search and ran for gait.run; the return map kept its
 * own pitch limit and missed the head and leg checks).  They now all stop
 * a run for the reasons below and judge it by gait_run_measured.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/internal.h"

const char *gait_run_status_name(gait_run_status s)
{
    static const char *const names[] = {"ok", "fell", "diverged", "interrupted", "error"};
    return (unsigned)s < sizeof names / sizeof names[0] ? names[s] : "?";
}

double gait_scale_gravity(const gait_model *m)
{
    return m->gravity > 0 ? m->gravity : GAIT_DEFAULT_GRAVITY;
}

double gait_time_unit(const gait_model *m, const gait_controller *c)
{
    return sqrt(c->lay.leg_length / gait_scale_gravity(m));
}

const char *gait_fall_reason(const gait_model *m, const gait_data *d, const gait_controller *c,
                             double pitch_limit, char *buf, size_t n)
{
    return gait__fall_reason_at(m, d, c, pitch_limit, gait_time_unit(m, c), buf, n);
}

const char *gait__fall_reason_at(const gait_model *m, const gait_data *d, const gait_controller *c,
                                 double pitch_limit, double tscale, char *buf, size_t n)
{
    const gait_quad_layout *L = &c->lay;
    const double L0 = L->leg_length;
    double p[2], cs, sn;
    gait__eval_body(d, L->trunk, p, &cs, &sn);
    if (p[1] < 0) return "the hip touched the ground";
    gait__eval_body(d, L->front, p, &cs, &sn);
    if (p[1] < 0) return "the back touched the ground";
    if (p[1] + sn * L->hip_at[GAIT_FORE_LEFT][0] + cs * L->hip_at[GAIT_FORE_LEFT][1] < 0)
        return "the shoulder touched the ground";
    gait__eval_body_com(d, L->head, p);
    if (p[1] < 0) return "the head touched the ground";
    for (int l = 0; l < GAIT_NLEG; l++) {
        /* A telescoping leg has no stop: one squeezed below half its length
         * has collapsed under the animal. */
        if (d->q[L->slide_q[l]] < -0.5 * L0) {
            snprintf(buf, n, "leg %d collapsed to %.2g of its length", l + 1, 1 + d->q[L->slide_q[l]] / L0);
            return buf;
        }
    }
    double pitch = d->q[m->body[L->trunk].qadr + 2];
    if (fabs(pitch) > pitch_limit) {
        snprintf(buf, n, "the trunk pitched to %.3g rad (limit %.3g)", pitch, pitch_limit);
        return buf;
    }
    /* A stance that never ends: judged from the contact's own touchdown
     * time, which a snapshot carries, so that a run to a section sees it
     * at the step gait_run does. */
    for (int l = 0; l < GAIT_NLEG; l++) {
        const double on = d->t - d->contact[l].touchdown_time;
        if (d->contact[l].active && on > 10 * tscale) {
            snprintf(buf, n, "foot %d stayed on the ground for %.3g s", l + 1, on);
            return buf;
        }
    }
    return NULL;
}

void gait__runaway_limits(const gait_model *m, const gait_controller *c, double *v, double *w)
{
    const double g = gait_scale_gravity(m), L0 = c->lay.leg_length;
    *v = 100 * sqrt(g * L0);
    *w = 1000 * sqrt(g / L0);
}

const char *gait_runaway_reason(const gait_model *m, const gait_data *d, const gait_controller *c,
                                int step_rc)
{
    double v, w;
    gait__runaway_limits(m, c, &v, &w);
    return gait__runaway_reason_at(m, d, step_rc, v, w);
}

void gait__runaway_speeds(const gait_model *m, const double *qd, double top[2])
{
    /* every step of every run: the coordinates in one pass, not body by body */
    const unsigned char *angle = m->qangle;
    top[0] = top[1] = 0;
    for (int i = 0, n = m->nq; i < n; i++) {
        const double a = fabs(qd[i]);
        if (a > top[angle[i]]) top[angle[i]] = a;
    }
}

const char *gait__runaway_reason_of(const double top[2], double v, double w)
{
    return top[0] > v || top[1] > w ? "speeds beyond any running" : NULL;
}

const char *gait__runaway_reason_at(const gait_model *m, const gait_data *d, int step_rc, double v, double w)
{
    if (step_rc == GAIT_EDIVERGED) return "state not finite";
    double top[2];
    gait__runaway_speeds(m, d->qd, top);
    return gait__runaway_reason_of(top, v, w);
}

void gait_energy_watch_start(gait_energy_watch *ew, const gait_model *m, gait_data *d)
{
    gait_energy e;
    gait_energy_of(m, d, &e);
    ew->e0 = e.kinetic + e.gravity;
    ew->w0 = d->work_done;
    ew->peak = fabs(ew->e0);
    ew->worst = 0;
    ew->wlast = ew->w0;
    ew->gross = 0;
    ew->on = isfinite(ew->e0) && isfinite(ew->w0) && d->integrator == GAIT_RK4;
}

const char *gait_energy_reason(gait_energy_watch *ew, const gait_model *m, const gait_data *d, int step_rc,
                               double tol, char *buf, size_t n)
{
    return gait__energy_reason_at(ew, m, d, step_rc, tol, NULL, buf, n);
}

const char *gait__energy_reason_at(gait_energy_watch *ew, const gait_model *m, const gait_data *d, int step_rc,
                                   double tol, const double *given, char *buf, size_t n)
{
    if (!ew->on || step_rc != GAIT_OK) return NULL;
    double e = given ? *given : gait__motion_energy(m, d);
    if (fabs(e) > ew->peak) ew->peak = fabs(e);
    ew->gross += fabs(d->work_done - ew->wlast);
    ew->wlast = d->work_done;
    const double residual = e - ew->e0 - (d->work_done - ew->w0);
    const double rel = fabs(residual) / (ew->peak + ew->gross);
    if (!(rel <= ew->worst)) ew->worst = rel;   /* NaN too */
    if (!(tol > 0) || rel <= tol) return NULL;
    snprintf(buf, n, "energy not conserved: %.3g J beyond the work done (%.2g of the %.3g J of peak "
             "energy and work moved; bound %.2g)", residual, rel, ew->peak + ew->gross, tol);
    return buf;
}

void gait_measured_defaults(gait_measured_opts *o)
{
    memset(o, 0, sizeof *o);
    gait_run_defaults(&o->run);
    o->dt = GAIT_DEFAULT_DT;
    o->integrator = GAIT_RK4;
    o->tolerance = GAIT_DEFAULT_TOLERANCE;
    o->alpha = GAIT_PERIODIC_ALPHA;
    o->rel_tol = GAIT_PERIODIC_REL_TOL;
    o->efficiency = GAIT_DEFAULT_EFFICIENCY;
}

int gait_measured_validate(const gait_measured_opts *o, char *err, size_t errlen)
{
    int rc = gait_run_validate(&o->run, err, errlen);
    if (rc) return rc;
    if (!(o->dt >= GAIT_MIN_DT && o->dt <= GAIT_MAX_DT))
        return gait__fail(err, errlen, "dt: expected a step in [1e-6, %g] s, got %g", GAIT_MAX_DT, o->dt);
    if (o->integrator != GAIT_RK4 && o->integrator != GAIT_ADAPTIVE)
        return gait__fail(err, errlen, "integrator: expected rk4 or adaptive, got %d", (int)o->integrator);
    if (!(o->tolerance > 0 && o->tolerance < 1))
        return gait__fail(err, errlen, "tolerance: expected a number in (0, 1), got %g", o->tolerance);
    if (!(o->alpha > 0 && o->alpha < 1))
        return gait__fail(err, errlen, "alpha: expected a significance level in (0, 1), got %g", o->alpha);
    if (!(o->rel_tol >= 0 && isfinite(o->rel_tol)))
        return gait__fail(err, errlen, "rel_tol: expected a finite number >= 0, got %g", o->rel_tol);
    if (!(o->efficiency > 0 && o->efficiency <= 1))
        return gait__fail(err, errlen, "efficiency: expected a fraction in (0, 1], got %g", o->efficiency);
    return GAIT_OK;
}

int gait_run_measured_begin(gait_data *d, const gait_measured_opts *o, gait_stride *strides, int cap,
                            gait_measured *r, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    for (int k = 0; k < 3; k++) r->p[k] = r->change[k] = NAN;
    r->periodicity = -1;
    int rc = gait_measured_validate(o, err, errlen);
    if (rc) return rc;
    if (cap < 0 || (cap > 0 && !strides))
        return gait__fail(err, errlen, "strides: expected a buffer of cap >= 0 records, got cap %d", cap);
    d->dt = o->dt;
    d->integrator = o->integrator;
    d->tolerance = o->tolerance;
    r->run.cap = cap;
    r->run.strides = strides;
    return GAIT_OK;
}

void gait_run_measured_judge(const gait_model *m, const gait_controller *c, const gait_measured_opts *o,
                             gait_measured *r)
{
    const gait_run_result *run = &r->run;
    r->first = run->nstride > o->run.settle ? o->run.settle : 0;
    r->n = run->nstride - r->first;
    r->complete = run->status == GAIT_RUN_OK && r->n >= o->run.strides;
    const gait_stride *s = run->strides + r->first;
    if (r->n >= 1) {
        char why[160];
        r->have_measures = gait_measure(s, r->n, c->p.gait, c->lay.leg_length, m->total_mass,
                                        gait_scale_gravity(m), o->efficiency, &r->measures, why, sizeof why) == GAIT_OK;
    }
    if (r->n >= 3) r->periodicity = gait_periodicity(s, r->n, o->alpha, o->rel_tol, r->p, r->change);
    r->periodic = r->complete && r->periodicity == 1;
    r->valid = r->have_measures && r->measures.valid;
}

int gait_run_measured_batch(gait_batch *b, const gait_model *m, gait_data *const *d, gait_controller *const *c,
                            const gait_measured_opts *o, gait_stride *const *strides, int cap,
                            gait_measured *const *r, int n, char *err, size_t errlen)
{
    gait_run_result *one[64];   /* the runs' results, a chunk at a time */
    for (int i0 = 0; i0 < n; i0 += 64) {
        const int k = n - i0 < 64 ? n - i0 : 64;
        for (int j = 0; j < k; j++) {
            int rc = gait_run_measured_begin(d[i0 + j], o, strides[i0 + j], cap, r[i0 + j], err, errlen);
            if (rc) return rc;
            one[j] = &r[i0 + j]->run;
        }
        int rc = gait_run_batch(b, m, d + i0, c + i0, &o->run, one, k);
        if (rc == GAIT_EINVAL) return gait__fail(err, errlen, "runs: a data of another model, or one data twice");
        if (rc != GAIT_OK) return gait__fail(err, errlen, "run: out of memory");
        for (int j = 0; j < k; j++) gait_run_measured_judge(m, c[i0 + j], o, r[i0 + j]);
    }
    return GAIT_OK;
}

int gait_run_measured(const gait_model *m, gait_data *d, gait_controller *c,
                      const gait_measured_opts *o, gait_stride *strides, int cap,
                      gait_measured *r, char *err, size_t errlen)
{
    int rc = gait_run_measured_begin(d, o, strides, cap, r, err, errlen);
    if (rc) return rc;
    if (gait_run(m, d, c, &o->run, &r->run) != GAIT_OK) return gait__fail(err, errlen, "run: out of memory");
    gait_run_measured_judge(m, c, o, r);
    return GAIT_OK;
}
