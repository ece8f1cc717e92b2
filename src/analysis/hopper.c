/*
 * hopper.c: a reference system whose return map is known in closed form
 * (gait_cycle_hopper): the check of the shooting core against theory,
 * used by tests/cycle.lua through gait.cycle_hopper.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/gait_analysis.h"
#include "engine/internal.h"

typedef struct {
    double e, lift, gain, g;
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
    /* The bounce: restitution e, then the lift's energy added back, less
     * the lift gain k times the height fallen (v^2 / 2g), so the apex map
     * is h' = (e^2 - k) h + c: a multiplier e^2 - k that a gain past
     * 1 + e^2 carries through -1 while the fixed point c / (1 - e^2 + k)
     * lives on.  A map that would rise below the ground stays on it. */
    const double v = d->qd[0];
    d->qd[0] = sqrt(fmax((h->e * h->e - h->gain) * v * v + 2 * h->g * h->lift, 0));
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

int gait_cycle_hopper(double e, double c, double gain, double g, double dt, double h0,
                      const gait_shoot_opts *o, gait_cycle_result *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!(e >= 0 && e < 1)) return gait__fail(err, errlen, "restitution: expected a number in [0, 1), got %g", e);
    if (!(c > 0 && isfinite(c))) return gait__fail(err, errlen, "lift: expected a positive height, got %g", c);
    if (!(gain >= 0 && gain < 16)) return gait__fail(err, errlen, "lift_gain: expected a number in [0, 16), got %g", gain);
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
        w[k].h = (hop_ctl){e, c, gain, g, 0, 0};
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
