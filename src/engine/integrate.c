/*
 * integrate.c: time stepping with events located inside the step.
 *
 * The state x = (q, qd) is advanced by fixed-step RK4 (the hot path) or by
 * GSL's adaptive rk8pd.  Contacts and controller phases switch on events:
 * scalar guards that fire when they go from negative to non-negative.  When
 * a step crosses a guard, the crossing instant is found by Brent's method on
 * the length of a single step from the step's start, the step is cut there,
 * the event applied, and stepping goes on.  Inside every step the right-hand
 * side is then smooth, which keeps RK4 at its order, makes measures
 * independent of the step and the stride map differentiable
 * (doc/design/control-notes.md, second experiment).
 */
#include <math.h>
#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"

int gait__ensure_guards(gait_data *d);
int gait__ensure_adaptive(gait_data *d);

/* Events are located to this fraction of the step length. */
#define EVENT_TOL 1e-9
#define EVENT_ITER 100
/* Interrupt flag polled every this many steps. */
#define POLL_STEPS 256

/* y = x + h k and z = v + h l over n values, four at a time, which the
 * compiler turns into four-wide FMA in the x86-64-v3 clone (two-wide
 * operations elsewhere; at -O2 it leaves loops of unknown length
 * scalar). */
GAIT__INLINE void axpy2(int n, double h, const double *restrict x, const double *restrict k,
                        const double *restrict v, const double *restrict l,
                        double *restrict y, double *restrict z)
{
    int i;
    for (i = 0; i + 3 < n; i += 4) {
        y[i] = x[i] + h * k[i];
        y[i + 1] = x[i + 1] + h * k[i + 1];
        y[i + 2] = x[i + 2] + h * k[i + 2];
        y[i + 3] = x[i + 3] + h * k[i + 3];
        z[i] = v[i] + h * l[i];
        z[i + 1] = v[i + 1] + h * l[i + 1];
        z[i + 2] = v[i + 2] + h * l[i + 2];
        z[i + 3] = v[i + 3] + h * l[i + 3];
    }
    for (; i < n; i++) {
        y[i] = x[i] + h * k[i];
        z[i] = v[i] + h * l[i];
    }
}

/* y = x + h6 (a + 2 (b + c) + e) over n values, four at a time. */
GAIT__INLINE void rk4_sum(int n, double h6, const double *restrict x, const double *restrict a,
                          const double *restrict b, const double *restrict c,
                          const double *restrict e, double *restrict y)
{
    int i;
    for (i = 0; i + 3 < n; i += 4) {
        y[i] = x[i] + h6 * (a[i] + 2.0 * (b[i] + c[i]) + e[i]);
        y[i + 1] = x[i + 1] + h6 * (a[i + 1] + 2.0 * (b[i + 1] + c[i + 1]) + e[i + 1]);
        y[i + 2] = x[i + 2] + h6 * (a[i + 2] + 2.0 * (b[i + 2] + c[i + 2]) + e[i + 2]);
        y[i + 3] = x[i + 3] + h6 * (a[i + 3] + 2.0 * (b[i + 3] + c[i + 3]) + e[i + 3]);
    }
    for (; i < n; i++) y[i] = x[i] + h6 * (a[i] + 2.0 * (b[i] + c[i]) + e[i]);
}

/* One RK4 step of length h from (t, x0), with k1 = f(t, x0) given: its
 * first half (the velocities) is kv, the second (the accelerations) ka.
 * A stage's velocities are the next stage's position derivatives, so each
 * stage writes them straight into the first half of its k (and its
 * positions into xt) and evaluates there, instead of copying them over
 * after the evaluation.  Compiled twice, as the evaluation's passes are
 * (internal.h): FMA and four-wide vectors where the processor has them
 * (the stage combinations were 5 % of a step's instructions). */
GAIT__HOT_VEC static void rk4(const gait_model *m, gait_data *d, double t, const double *restrict x0,
                              const double *restrict kv, const double *restrict ka, double h,
                              double *restrict out)
{
    gait__work *w = GAIT__W(d);
    const int n = m->nq;
    /* Separate buffers (data.c), so the loops may be vectorised. */
    double *restrict xt = w->xt, *restrict k2 = w->k2, *restrict k3 = w->k3, *restrict k4 = w->k4;
    const double *restrict v0 = x0 + n;
    const double h2 = 0.5 * h;
    axpy2(n, h2, x0, kv, v0, ka, xt, k2);
    gait__forward_stage(m, d, t + h2, xt, k2, k2 + n);
    w->stage_power[1] = w->power;
    axpy2(n, h2, x0, k2, v0, k2 + n, xt, k3);
    gait__forward_stage(m, d, t + h2, xt, k3, k3 + n);
    w->stage_power[2] = w->power;
    axpy2(n, h, x0, k3, v0, k3 + n, xt, k4);
    gait__forward_stage(m, d, t + h, xt, k4, k4 + n);
    w->stage_power[3] = w->power;
    const double h6 = h / 6.0;
    /* The work integral as one more state component, dW/dt = power. */
    const double *p = w->stage_power;
    w->trial_work = h6 * (p[0] + 2.0 * (p[1] + p[2]) + p[3]);
    /* x0, k2, k3, k4 are stored as (q, qd), k1 as kv and ka. */
    rk4_sum(n, h6, x0, kv, k2, k3, k4, out);
    rk4_sum(n, h6, v0, ka, k2 + n, k3 + n, k4 + n, out + n);
}

/* A single step of length h from (t, x0) with the chosen integrator. */
static void trial_step(const gait_model *m, gait_data *d, double t, const double *x0,
                       double h, double *out)
{
    gait__work *w = GAIT__W(d);
    if (d->integrator == GAIT_RK4) {
        rk4(m, d, t, x0, x0 + m->nq, w->k1 + m->nq, h, out);
    } else {
        memcpy(out, x0, 2 * (size_t)m->nq * sizeof *out);
        gsl_odeiv2_step_apply(w->ode_step, t, h, out, w->k2, w->k1, NULL, &w->sys);
    }
}

/* All guards at state x (ground first, then the controller's), from the
 * workspace kinematics, which must be those of x. */
static void guards_at(const gait_model *m, gait_data *d, double t, const double *x, double *g)
{
    gait__ground_guards(m, d, g);
    if (d->control.guard && d->control.nguard > 0)
        d->control.guard(d->control.ctx, m, d, t, x, x + m->nq, g + m->nfoot);
}

/* All guards at state x, its kinematics computed first. */
static void guards(const gait_model *m, gait_data *d, double t, const double *x, double *g)
{
    gait__kinematics(m, d, x, x + m->nq);
    guards_at(m, d, t, x, g);
}

typedef struct {
    const gait_model *m;
    gait_data *d;
    double t;
    const double *x0;
    int which;
} locate_ctx;

/* A step's event location starts with no trial kept. */
static void trials_begin(gait__work *w)
{
    w->ntrial = w->trial_next = 0;
    w->trial_kin = -1;
}

static void trial_keep(const gait_model *m, gait__work *w, double s, const double *x, const double *g)
{
    const size_t n2 = 2 * (size_t)m->nq, ng = (size_t)w->nguard;
    const int i = w->trial_next;
    double *e = w->trial_xg + (size_t)i * (n2 + ng);
    memcpy(e, x, n2 * sizeof *x);
    memcpy(e + n2, g, ng * sizeof *g);
    w->trial_s[i] = s;
    w->trial_w[i] = w->trial_work;
    w->trial_kin = i;
    w->trial_next = (i + 1) % GAIT__TRIALS;
    if (w->ntrial < GAIT__TRIALS) w->ntrial++;
}

/* The state x and guards g at t + s after a trial step of s from the
 * step's start x0 (which is w->x0), with its work, and the workspace
 * kinematics of x: from the kept trials where s is one of them (compared
 * bit for bit), else stepped and kept. */
static void trial_guards(const gait_model *m, gait_data *d, double t, double s, double *x, double *g)
{
    gait__work *w = GAIT__W(d);
    const size_t n2 = 2 * (size_t)m->nq, ng = (size_t)w->nguard;
    for (int i = 0; i < w->ntrial; i++) {
        if (memcmp(&w->trial_s[i], &s, sizeof s) != 0) continue;
        const double *e = w->trial_xg + (size_t)i * (n2 + ng);
        memcpy(x, e, n2 * sizeof *x);
        memcpy(g, e + n2, ng * sizeof *g);
        w->trial_work = w->trial_w[i];
        if (i != w->trial_kin) {
            gait__kinematics(m, d, x, x + m->nq);
            w->trial_kin = i;
        }
        return;
    }
    trial_step(m, d, t, w->x0, s, x);
    guards(m, d, t + s, x, g);
    if (d->integrator == GAIT_RK4) trial_keep(m, w, s, x, g);
}

static double guard_after(double s, void *p)
{
    locate_ctx *c = p;
    gait__work *w = GAIT__W(c->d);
    trial_guards(c->m, c->d, c->t, s, w->x1, w->gs);
    return w->gs[c->which];
}

/* Smallest s in (0, hi] at which guard `which` is non-negative, given it is
 * negative at 0 and non-negative at hi.  *lo_out gets the bracket's lower
 * end (where the guard is still negative). */
static double locate(locate_ctx *c, double hi, double *lo_out)
{
    gait__work *w = GAIT__W(c->d);
    gsl_function F = {guard_after, c};
    double lo = 0;
    if (gsl_root_fsolver_set(w->root, &F, 0.0, hi) != GSL_SUCCESS) {
        *lo_out = 0;
        return hi;
    }
    const double tol = EVENT_TOL * hi;
    for (int it = 0; it < EVENT_ITER; it++) {
        if (gsl_root_fsolver_iterate(w->root) != GSL_SUCCESS) break;
        lo = gsl_root_fsolver_x_lower(w->root);
        hi = gsl_root_fsolver_x_upper(w->root);
        if (hi - lo < tol) break;
    }
    /* Brent keeps a bracket; report its end where the guard has fired. */
    if (guard_after(hi, c) < 0) {
        double t = lo; lo = hi; hi = t;
    }
    *lo_out = lo < hi ? lo : 0;
    return hi;
}

/* Feet found below ground with no contact (a start inside the ground, or
 * the ground switched on) touch down at once; contacts end if the ground
 * is switched off. */
static void settle_contacts(const gait_model *m, gait_data *d)
{
    gait__work *w = GAIT__W(d);
    for (int f = 0; f < m->nfoot; f++) {
        gait_contact *c = &d->contact[f];
        if (!d->ground.enabled) {
            if (c->active) gait__ground_event(m, d, f);
        } else if (!c->active && !c->ghost && w->footp[2 * f + 1] < 0) {
            gait__ground_event(m, d, f);
            d->events++;
        }
    }
}

static int finite_state(const double *x, int n)
{
    double s0 = 0, s1 = 0;  /* n is even; two sums halve the chain of adds */
    for (int i = 0; i < n; i += 2) {
        s0 += x[i] * 0.0;
        s1 += x[i + 1] * 0.0;
    }
    return s0 + s1 == 0.0;  /* 0 * inf and 0 * nan are nan */
}

static void fire(const gait_model *m, gait_data *d, const double *g0, const double *g1)
{
    gait__work *w = GAIT__W(d);
    for (int i = 0; i < w->nguard; i++) {
        if (!(g0[i] < 0 && g1[i] >= 0)) continue;
        if (i < m->nfoot) gait__ground_event(m, d, i);
        else d->control.event(d->control.ctx, m, d, i - m->nfoot);
        d->events++;
    }
}

/* Finds where the first of the guards that fired between x0 (at t) and the
 * end of a step of length h crosses, and cuts the step there: returns the
 * cut length, leaving the state in w->x1 and its guards in w->g1. */
static double cut_at_event(const gait_model *m, gait_data *d, double t, double h)
{
    gait__work *w = GAIT__W(d);
    locate_ctx c = {m, d, t, w->x0, -1};
    double hi = h;
    for (;;) {
        /* Locate the crossing that a linear guess puts first.  A guard
         * that starts at -inf (an absurd state, but a finite-step one)
         * has no linear guess, inf / inf: it fired all the same, so it
         * is guessed at the bracket's end rather than never chosen. */
        double best = INFINITY;
        c.which = -1;
        for (int i = 0; i < w->nguard; i++) {
            if (!(w->g0[i] < 0 && w->g1[i] >= 0)) continue;
            double est = hi * (-w->g0[i]) / (w->g1[i] - w->g0[i]);
            if (!(est <= hi)) est = hi;
            if (c.which < 0 || est < best) { best = est; c.which = i; }
        }
        double lo;
        hi = locate(&c, hi, &lo);
        trial_guards(m, d, t, hi, w->x1, w->g1);
        /* Any other guard already non-negative at lo crossed earlier:
         * go back and locate that one (the bracket shrinks each time). */
        int earlier = -1;
        for (int i = 0; lo > 0 && i < w->nguard && earlier < 0; i++) {
            if (i == c.which || !(w->g0[i] < 0 && w->g1[i] >= 0)) continue;
            locate_ctx ci = {m, d, t, w->x0, i};
            if (guard_after(lo, &ci) >= 0) earlier = i;
        }
        if (earlier < 0) break;
        hi = lo;
        trial_guards(m, d, t, hi, w->x1, w->g1);
    }
    /* A crossing is located only to EVENT_TOL of the step: one found
     * closer to the step's start than that (a guard within rounding of 0,
     * as a foot at the ground with no release band) is taken at that
     * distance, and no shorter than moves time on.  A cut at t + hi == t
     * would apply the event without moving, and two such guards (a
     * touchdown and its lift-off) could then toggle for ever.  The guards
     * fire only if still non-negative there (fire). */
    double least = fmin(h, fmax(EVENT_TOL * h, nextafter(t, INFINITY) - t));
    if (hi < least) hi = least;
    trial_guards(m, d, t, hi, w->x1, w->g1);
    return hi;
}

/* One step of at most h from d's state.  When the whole h is taken and
 * t_stop is given (>= 0), time lands on t_stop exactly. */
static int step(const gait_model *m, gait_data *d, double h, double t_stop)
{
    gait__work *w = GAIT__W(d);
    const int nq = m->nq, n2 = 2 * nq;
    if (gait__ensure_guards(d)) return GAIT_ENOMEM;
    double *x0 = w->x0, *x1 = w->x1;
    memcpy(x0, d->q, (size_t)nq * sizeof *x0);
    memcpy(x0 + nq, d->qd, (size_t)nq * sizeof *x0);
    const double t = d->t;

    /* One kinematics pass serves the contacts, the guards and k1 at x0;
     * the previous step usually left it in the workspace already. */
    if (!(w->kin_valid && memcmp(w->kq, x0, (size_t)n2 * sizeof *x0) == 0))
        gait__kinematics(m, d, x0, x0 + nq);
    settle_contacts(m, d);
    /* A contact stiffer than the step can carry gets shorter steps while
     * it lasts, rather than a run that blows up; down to a thousandth of
     * the step, below which it is left to diverge (an absurd damper would
     * otherwise take steps too short to move time on). */
    if (d->integrator == GAIT_RK4) {
        double hc = fmax(gait__ground_step_limit(m, d), GAIT__CONTACT_SUBSTEPS_MIN * d->dt);
        if (h > hc) { h = hc; t_stop = -1; }
    }
    guards_at(m, d, t, x0, w->g0);

    /* k1 serves the full step and every trial step of event location; RK4
     * reads its first half (the velocities) from x0, GSL from k1. */
    if (d->integrator != GAIT_RK4) memcpy(w->k1, x0 + nq, (size_t)nq * sizeof *x0);
    gait__forward_at(m, d, t, x0, x0 + nq, w->k1 + nq);
    w->stage_power[0] = w->power;
    if (d->integrator == GAIT_RK4) {
        trial_step(m, d, t, x0, h, x1);
    } else {
        /* The adaptive controller decides how far this step may go. */
        if (w->h_adaptive <= 0 || w->h_adaptive > h) w->h_adaptive = h;
        double tt = t, hh = w->h_adaptive;
        memcpy(x1, x0, (size_t)n2 * sizeof *x1);
        gsl_odeiv2_evolve_reset(w->ode_evolve);
        if (gsl_odeiv2_evolve_apply(w->ode_evolve, w->ode_control, w->ode_step, &w->sys,
                                    &tt, t + h, &hh, x1) != GSL_SUCCESS)
            return GAIT_EDIVERGED;
        if (tt - t < h) { h = tt - t; t_stop = -1; }
        w->h_adaptive = hh;
    }
    guards(m, d, t + h, x1, w->g1);

    int nfired = 0;
    for (int i = 0; i < w->nguard; i++) nfired += w->g0[i] < 0 && w->g1[i] >= 0;
    if (nfired) {
        trials_begin(w);
        if (d->integrator == GAIT_RK4) trial_keep(m, w, h, x1, w->g1);
        double cut = cut_at_event(m, d, t, h);
        if (cut < h) t_stop = -1;
        h = cut;
    }
    if (!finite_state(x1, n2)) return GAIT_EDIVERGED;
    memcpy(d->q, x1, (size_t)nq * sizeof *x1);
    memcpy(d->qd, x1 + nq, (size_t)nq * sizeof *x1);
    d->t = t_stop >= 0 ? t_stop : t + h;
    d->steps++;
    /* The last trial step is the accepted one (cut_at_event ends on it). */
    d->work_done = d->integrator == GAIT_RK4 ? d->work_done + w->trial_work : NAN;
    if (nfired) fire(m, d, w->g0, w->g1);
    /* The workspace holds the accepted state's kinematics (from its guards).
     * Slip is judged there, and the foot forces left in d->contact are
     * those of the accepted state, not of a trial stage. */
    gait__ground_slip(m, d);
    gait__ground_forces(m, d);
    memcpy(w->kq, x1, (size_t)n2 * sizeof *x1);
    w->kin_valid = 1;
    return GAIT_OK;
}

static int prepare(gait_data *d)
{
    if (d->integrator == GAIT_ADAPTIVE) return gait__ensure_adaptive(d);
    return GAIT_OK;
}

int gait_step(const gait_model *m, gait_data *d)
{
    int rc = prepare(d);
    return rc ? rc : step(m, d, d->dt, -1);
}

int gait_advance(const gait_model *m, gait_data *d, double t_end)
{
    int rc = prepare(d);
    if (rc) return rc;
    long n = 0;
    while (d->t < t_end) {
        double h = t_end - d->t, stop = t_end;
        /* Land exactly on t_end rather than leave a sliver step. */
        if (h > d->dt * (1 + 1e-9)) { h = d->dt; stop = -1; }
        rc = step(m, d, h, stop);
        if (rc) return rc;
        if (++n % POLL_STEPS == 0 && d->interrupt && *d->interrupt) return GAIT_EINTERRUPTED;
    }
    return GAIT_OK;
}

int gait__step(const gait_model *m, gait_data *d, double h, double t_stop)
{
    int rc = prepare(d);
    return rc ? rc : step(m, d, h, t_stop);
}
