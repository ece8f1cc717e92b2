/*
 * objective.c: the cost of a quadruped parameter set, as the paper's search
 * scored it: stride-to-stride variation of maximum height, speed and pitch
 * over the measured strides, a graded penalty for falling, the speed error
 * against the gait's target speed, and, in the trot, the leg stiffness
 * k_leg against Farley et al.'s (1993) 0.715 M^0.67 kN/m.
 *
 * Cost bands, so that a candidate of a better band always wins:
 *   fell or diverged       >= 20  (less the further it got)
 *   not a valid gait        +4 .. 7 (by the checks that fail, the sized
 *                           ones graded by their size)
 *   not periodic            +2 .. 3 (by the size of the variation)
 *   with stability: an unstable or missing cycle +1 .. 2, a stable one
 *                           +0.1 max|multiplier|
 *   speed and k_leg errors  w_speed e_u^2 + w_k_leg e_k^2 (weights 10 and 1
 *                           by default; 5 % speed error: 0.025)
 * Among periodic valid gaits the one nearest the targets wins, the paper's
 * "closest agreement between the computed k_leg and experimental k_leg".
 * k_leg is the body-support one (gait_measures.k_leg), which the ground
 * damper's touchdown spike does not carry (doc/measures.md).
 *
 * strict: the search aims at the strict acceptance (gait.acceptance,
 * doc/measures.md), with margins:
 *   validity is valid_strict: the landing checks (graded by how far a leg
 *                           lands short or lengthening) and, in the gallop,
 *                           the gait's definition (graded by the duty factor
 *                           above 50 %, the flight, gaps and lags short of
 *                           theirs) join the invalid band
 *   speed beyond 3 %, trot k_leg beyond 10 %, a stable cycle's max
 *                           |multiplier| beyond 0.95: +1 (a multiplier m in
 *                           (0.95, 1) costs m, meeting the unstable band)
 *   inside a bound but beyond its aim (gait_strict_aims): 0.1 x the square
 *                           of the excess over (bound - aim), each check
 * so the acceptance's bounds are walls and the aims a gentle slope inward:
 * a gait found at a bound fails once the step or the ground changes.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/gait_analysis.h"
#include "engine/internal.h"

/* The names beyond the controller's own (gait_ctrl_param). */
static const struct { const char *name; gait_param_kind kind; size_t off; } other_params[] = {
    {"start.speed", GAIT_PARAM_START, offsetof(gait_start, speed)},
    {"start.vy", GAIT_PARAM_START, offsetof(gait_start, vy)},
    {"start.height", GAIT_PARAM_START, offsetof(gait_start, height)},
    {"fore.stiffness", GAIT_PARAM_FORE_STIFFNESS, 0},
    {"hind.stiffness", GAIT_PARAM_HIND_STIFFNESS, 0},
};
#define NOTHER ((int)(sizeof other_params / sizeof other_params[0]))

int gait_param_lookup(const char *name, gait_param_ref *ref)
{
    memset(ref, 0, sizeof *ref);
    const gait_param_desc *d = gait_ctrl_param_find(name);
    if (d) {
        ref->kind = GAIT_PARAM_CONTROL;
        ref->desc = d;
        return GAIT_OK;
    }
    for (int k = 0; k < NOTHER; k++) {
        if (strcmp(name, other_params[k].name) == 0) {
            ref->kind = other_params[k].kind;
            ref->offset = other_params[k].off;
            return GAIT_OK;
        }
    }
    return GAIT_EINVAL;
}

int gait_param_lookup_impl(const char *name, const gait_ctrl_impl *impl, gait_param_ref *ref)
{
    static const char prefix[] = "controller_params.";
    const size_t np = sizeof prefix - 1;
    if (strncmp(name, prefix, np) != 0) return gait_param_lookup(name, ref);
    memset(ref, 0, sizeof *ref);
    for (int k = 0; impl && k < impl->nparam; k++) {
        if (strcmp(impl->param[k].name, name + np) == 0) {
            ref->kind = GAIT_PARAM_CONTROL;
            ref->desc = &impl->param[k];
            return GAIT_OK;
        }
    }
    return GAIT_EINVAL;
}

const char *gait_param_name(int k)
{
    const int nc = gait_ctrl_nparams();
    if (k >= 0 && k < nc) return gait_ctrl_param(k)->name;
    return k >= nc && k < nc + NOTHER ? other_params[k - nc].name : NULL;
}

void gait_objective_apply(const gait_objective *o, const double *x, gait_ctrl_params *p,
                          gait_start *s, double *fore_k, double *hind_k)
{
    *p = o->base;
    *s = o->start;
    *fore_k = o->fore_stiffness;
    *hind_k = o->hind_stiffness;
    for (int k = 0; k < o->n; k++) {
        switch (o->ref[k].kind) {
        case GAIT_PARAM_CONTROL: gait_ctrl_param_set(p, o->ref[k].desc, x[k]); break;
        case GAIT_PARAM_START: *(double *)((char *)s + o->ref[k].offset) = x[k]; break;
        case GAIT_PARAM_FORE_STIFFNESS: *fore_k = x[k]; break;
        case GAIT_PARAM_HIND_STIFFNESS: *hind_k = x[k]; break;
        }
    }
}

void gait_strict_aims_defaults(gait_strict_aims *a)
{
    a->speed = 0.02;
    a->k_leg = 0.07;
    a->length = 0.8 * GAIT_LANDING_LENGTH_TOL;
    a->rate = 0.8 * GAIT_LANDING_RATE_TOL;
    gait_gallop_rule r;
    gait_gallop_rule_defaults(&r);
    /* The variants move a gallop's footfalls by up to about 1 % of a
     * stride (a gallop with 5.5 % flight kept 4.9 % at ground damping x 2:
     * doc/research-log.md, 2026-12-24), so the gallop's aims lie further in. */
    a->flight = r.flight_min + 0.03;
    a->duty = r.duty_max - 0.03;
    a->gap = r.gap_min + 0.02;
    a->lag = 1.5 * r.lag_min;
    a->multiplier = 0.9;
}

/* The strict acceptance's bounds (lua/gait/acceptance.lua's A.bounds). */
#define STRICT_SPEED 0.03
#define STRICT_K_LEG 0.10
#define STRICT_MULTIPLIER 0.95
#define MARGIN_WEIGHT 0.1

/* The margin cost of a quantity x whose bound is `bound` and aim `aim`
 * (x above the aim is worse when bound > aim, below it when bound < aim):
 * 0 inside the aim, MARGIN_WEIGHT at the bound. */
static double margin(double x, double aim, double bound)
{
    double t = (x - aim) / (bound - aim);
    if (!(t > 0)) return isnan(t) ? MARGIN_WEIGHT : 0;
    t = fmin(t, 1);
    return MARGIN_WEIGHT * t * t;
}

struct gait_evaluator {
    const gait_objective *o;
    gait_data *d;
    gait_controller c;
    const gait_action_host *host;  /* this evaluator's own (o->hosts), or NULL */
    void (*drop)(const gait_action_host *host);   /* gives it back */
    gait_stride *strides;
    int cap;
    gait_measured last;          /* the candidate's run, measured and judged */
    gait_cycle_result cycle;     /* scratch of the stability check (large: kept off the stack) */
    gait_cycle_orbit orbit;
    gait_snapshot from;          /* where the candidate's run left it, at the section */
    gait_ctrl_params p;          /* the candidate's parameters, start and springs */
    gait_start s;
    double fk, hk;
};

gait_evaluator *gait_evaluator_new(const gait_objective *o, char *err, size_t errlen)
{
    gait_evaluator *e = calloc(1, sizeof *e);
    if (!e) { gait__fail(err, errlen, "out of memory"); return NULL; }
    e->o = o;
    e->d = gait_data_new(o->m);
    e->cap = o->measure.run.settle + o->measure.run.strides + 1;
    e->strides = calloc((size_t)e->cap, sizeof *e->strides);
    if (!e->d || !e->strides) {
        gait_evaluator_free(e);
        gait__fail(err, errlen, "out of memory");
        return NULL;
    }
    if (o->hosts) {
        e->drop = o->hosts->drop;
        if (!(e->host = o->hosts->make(o->hosts->ctx, err, errlen))) {
            gait_evaluator_free(e);
            return NULL;
        }
    }
    return e;
}

void gait_evaluator_free(gait_evaluator *e)
{
    if (!e) return;
    if (e->host) e->drop(e->host);
    gait_data_free(e->d);
    free(e->strides);
    free(e);
}

/* Sets the legs' spring stiffness in d (fore legs: bodies fore_*_lower). */
static void set_limb_stiffness(const gait_controller *c, gait_data *d, double fore_k, double hind_k)
{
    for (int l = 0; l < GAIT_NLEG; l++)
        d->stiffness[c->lay.lower[l]] = l >= GAIT_FORE_LEFT ? fore_k : hind_k;
}

/* A failed check of size x, a whole check from `whole` up. */
static double grade(double x, double whole)
{
    return 0.05 + 0.95 * sqrt(fmin(1, fmax(x, 0) / whole));
}

/* Candidate x readied in e for its run: its controller started, its
 * springs set, the run's buffers.  Else (a parameter outside its domain,
 * bad options) out holds its cost and the result is returned. */
static int prepare(gait_evaluator *e, const double *x, gait_evaluation *out)
{
    const gait_objective *o = e->o;
    memset(out, 0, sizeof *out);
    gait_objective_apply(o, x, &e->p, &e->s, &e->fk, &e->hk);
    char err[160];
    if (gait_controller_init_impl(&e->c, o->m, &e->p, o->impl, e->host, err, sizeof err) != GAIT_OK ||
        !(e->fk > 0) || !(e->hk > 0)) {
        out->cost = 1e6;  /* a parameter outside its domain: the worst finite cost */
        return GAIT_EINVAL;
    }
    gait_controller_start(&e->c, o->m, e->d, &e->s);
    set_limb_stiffness(&e->c, e->d, e->fk, e->hk);
    e->d->interrupt = o->interrupt;
    if (gait_run_measured_begin(e->d, &o->measure, e->strides, e->cap, &e->last, err, sizeof err) != GAIT_OK) {
        out->cost = 1e6;
        return GAIT_ENOMEM;   /* as gait_run_measured's failure always was */
    }
    return GAIT_OK;
}

static int score(gait_evaluator *e, gait_evaluation *out);

int gait_evaluate(gait_evaluator *e, const double *x, gait_evaluation *out)
{
    int rc = prepare(e, x, out);
    if (rc) return rc;
    if (gait_run(e->o->m, e->d, &e->c, &e->o->measure.run, &e->last.run) != GAIT_OK) {
        out->cost = 1e6;
        return GAIT_ENOMEM;
    }
    return score(e, out);
}

/* The candidate's finished run in e measured, judged and scored. */
static int score(gait_evaluator *e, gait_evaluation *out)
{
    const gait_objective *o = e->o;
    const gait_ctrl_params p = e->p;
    const gait_start s = e->s;
    const double fk = e->fk, hk = e->hk;
    char err[160];
    gait_measured *r = &e->last;
    gait_run_measured_judge(o->m, &e->c, &o->measure, r);
    const int want = o->measure.run.settle + o->measure.run.strides;
    out->status = r->run.status;
    out->strides = r->run.nstride;
    snprintf(out->reason, sizeof out->reason, "%s", r->run.reason);
    out->have_measures = r->have_measures;
    out->measures = r->measures;
    if (!r->complete) {
        out->cost = 20 + 10 * (1 - (double)r->run.nstride / want);
        return GAIT_OK;
    }
    if (!r->have_measures) {
        out->cost = 20;
        return GAIT_OK;
    }
    const gait_stride *st = r->run.strides + r->first;
    const int n = r->n;
    const gait_measures me = r->measures;
    const double L0 = e->c.lay.leg_length;
    const int strict = o->strict;
    gait_strict_aims aim;
    gait_strict_aims_defaults(&aim);
    const int valid = strict ? me.valid_strict : me.valid;
    out->periodic = r->periodic;
    out->valid = valid;
    out->speed = me.speed;
    out->k_leg = me.k_leg;
    /* Stride-to-stride variation, each series on its own scale. */
    double var = 0;
    const double scale[3] = {L0, fabs(me.speed) > 1e-9 ? fabs(me.speed) : 1, 1};
    for (int k = 0; k < 3; k++) {
        double mean = 0, m2 = 0;
        for (int i = 0; i < n; i++) mean += (k == 0 ? st[i].height : k == 1 ? st[i].speed : st[i].pitch);
        mean /= n;
        for (int i = 0; i < n; i++) {
            double v = (k == 0 ? st[i].height : k == 1 ? st[i].speed : st[i].pitch) - mean;
            m2 += v * v;
        }
        var += m2 / (n - 1) / (scale[k] * scale[k]);
    }
    out->variation = var;
    double cost = 0, margins = 0;
    if (!valid) {
        /* Graded by the checks that fail, so a search has a slope toward
         * valid gaits; any invalid gait stays above every valid one. */
        int failed = !me.touchdowns_retracting +
                     (p.gait == GAIT_GALLOP ? !me.distinct_footfalls + !me.gallop_order : fabs(me.pair_phase - 0.5) >= 0.1);
        /* The checks with a size are graded by it, so a search has a slope
         * toward the bound, steepest near it (a square root): clearance by
         * depth (a whole check at 20 % of L0; the large dog's gallop
         * candidates lie at 6-18 %), a leg landing short by how short
         * (gallops from the starting sets land 3-10 % short), a period-2
         * run by its alternation (a whole check at 100 times the 0.1 %
         * allowed).  Each costs at least 0.05 once it fails. */
        double depth = fmax(me.swing_depth, me.touchdown_depth) / L0;
        double alt = fmax(me.alternation[0], fmax(me.alternation[1], me.alternation[2]));
        double graded = failed + (me.clearance ? 0 : grade(depth, 0.2)) +
                        (me.full_length ? 0 : grade(me.length_error, 0.2)) + (me.period2 ? grade(alt, 0.1) : 0);
        if (strict) {
            /* The strict checks by their sizes: how far beyond the landing
             * bounds (a whole check at 20 % of L0 short, or lengthening at
             * sqrt(g L0): the stored trots land at up to 1.6), and how far
             * the gallop's footfalls are from its definition. */
            if (me.full_length && me.length_error > GAIT_LANDING_LENGTH_TOL)
                graded += grade(me.length_error - GAIT_LANDING_LENGTH_TOL, 0.2);
            if (me.length_rate_max > GAIT_LANDING_RATE_TOL) graded += grade(me.length_rate_max - GAIT_LANDING_RATE_TOL, 1);
            if (p.gait == GAIT_GALLOP && !me.gallop.gallop) {
                gait_gallop_rule gr;
                gait_gallop_rule_defaults(&gr);
                const gait_gallop_class *gc = &me.gallop;
                if (!gc->running) graded += grade(gc->duty_max - gr.duty_max, 0.2);
                if (!gc->flight) graded += grade(gr.flight_min - gc->flight_min, gr.flight_min);
                if (!gc->order && me.gallop_order) graded += 1;
                if (!gc->gaps) graded += grade(gr.gap_min - gc->gap_min, gr.gap_min);
                if (!gc->lags) graded += grade(gr.lag_min - gc->lag_min, gr.lag_min);
            }
        }
        cost += 4 + 0.5 * (graded > 0 ? graded : 1);
    } else if (strict) {
        margins += margin(me.length_error, aim.length, GAIT_LANDING_LENGTH_TOL) +
                   margin(me.length_rate_max, aim.rate, GAIT_LANDING_RATE_TOL);
        if (p.gait == GAIT_GALLOP) {
            gait_gallop_rule gr;
            gait_gallop_rule_defaults(&gr);
            const gait_gallop_class *gc = &me.gallop;
            margins += margin(gc->duty_max, aim.duty, gr.duty_max) + margin(gc->flight_min, aim.flight, gr.flight_min) +
                       margin(gc->gap_min, aim.gap, gr.gap_min) + margin(gc->lag_min, aim.lag, gr.lag_min);
        }
    }
    if (!out->periodic) {
        double lv = log10(var + 1e-16) + 10;  /* 1e-10 -> 0, 1 -> 10 */
        cost += 2 + fmin(fmax(lv, 0), 10) / 10;
    }
    double eu = o->target_speed > 0 ? (me.speed - o->target_speed) / o->target_speed : 0;
    cost += o->w_speed * eu * eu;
    if (strict && o->target_speed > 0)
        margins += fabs(eu) > STRICT_SPEED ? 1 : margin(fabs(eu), aim.speed, STRICT_SPEED);
    if (p.gait == GAIT_TROT && o->target_k_leg > 0) {
        double ek = (out->k_leg - o->target_k_leg) / o->target_k_leg;
        cost += o->w_k_leg * (isfinite(ek) ? ek * ek : 1);
        if (strict) margins += !(fabs(ek) <= STRICT_K_LEG) ? 1 : margin(fabs(ek), aim.k_leg, STRICT_K_LEG);
    }
    out->max_multiplier = NAN;
    if (o->stability && out->valid && out->periodic) {
        /* Certify: a candidate that passes the 20-stride test can still be a
         * transient about an unstable orbit (doc/design/control-notes.md, pitfall 4).
         * Stable cycles stay in their band, mildly preferring the more
         * stable; unstable ones, or no fixed point, drop a band. */
        gait_cycle_opts co;
        gait_cycle_defaults(&co);
        co.dt = o->measure.dt;
        co.pitch_limit = o->measure.run.pitch_limit;
        co.check_strides = 0;
        co.fore_stiffness = fk;
        co.hind_stiffness = hk;
        /* A host decides on one thread: its evaluator's. */
        co.shoot.threads = o->cycle_threads > 1 && !e->host ? o->cycle_threads : 1;
        co.impl = o->impl;
        co.host = e->host;
        co.shoot.max_iter = 12;
        /* A ranking, not the certificate (gait.cycle gives that to the
         * result): one-sided differences, n maps where central ones take
         * 2n, move the multipliers of the stored gaits by under 2e-3. */
        co.shoot.multipliers = GAIT_MULTIPLIERS_ONE_SIDED;
        co.shoot.interrupt = o->interrupt;
        /* Newton starts where the candidate's own run left it, settled
         * over settle + strides strides, at the next section crossing:
         * nearer the fixed point than a settling run of its own would be,
         * and without repeating one. */
        co.settle = 0;
        const gait_stride *last = &r->run.strides[r->run.nstride - 1];
        const double tmax = 3 * (last->t1 - last->t0);
        const gait_section sec = gait_section_resolve(GAIT_SECTION_DEFAULT, p.gait);
        gait_cycle_result *cr = &e->cycle;
        gait_cycle_orbit *orb = &e->orbit;
        char why[140];
        int found = gait_run_to_section(o->m, e->d, &e->c, sec, 1, tmax, co.pitch_limit, why, sizeof why) == 0 &&
                    gait_snapshot_take(&e->from, o->m, e->d, &e->c, sec, err, sizeof err) == GAIT_OK;
        if (found) {
            e->from.period = last->t1 - last->t0;
            found = gait_cycle_find(o->m, &p, &s, &e->from, &co, cr, orb, err, sizeof err) == GAIT_OK &&
                    cr->found && cr->have_multipliers;
        }
        if (found) {
            const double mu = cr->max_multiplier;
            out->max_multiplier = mu;
            if (strict && mu > STRICT_MULTIPLIER && mu < 1)
                cost += mu;  /* stable but not by the acceptance's bound: toward the unstable band */
            else
                cost += mu < 1 ? 0.1 * mu : 1 + fmin(mu - 1, 1);
            if (strict && mu <= STRICT_MULTIPLIER) margins += margin(mu, aim.multiplier, STRICT_MULTIPLIER);
        } else {
            cost += 2;
        }
    }
    out->margin_cost = margins;
    out->cost = cost + margins;
    return GAIT_OK;
}

double gait_objective_cost(void *ctx, const double *x, int n)
{
    (void)n;
    gait_evaluation ev;
    gait_evaluate(ctx, x, &ev);
    return ev.cost;
}

/* ---- candidates in lanes --------------------------------------------------- */

struct gait_evaluator_group {
    const gait_objective *o;
    gait_batch *b;
    int size;
    gait_evaluator **e;          /* size: one per candidate of a call */
    gait_data **d;               /* the runs of a call */
    gait_controller **c;
    gait_run_result **r;
    int *slot;                   /* the evaluator of each run */
    gait_evaluation *outs;       /* size: gait_objective_costs' scratch */
};

void gait_evaluator_group_free(gait_evaluator_group *g)
{
    if (!g) return;
    for (int i = 0; g->e && i < g->size; i++) gait_evaluator_free(g->e[i]);
    free(g->e);
    free(g->d);
    free(g->c);
    free(g->r);
    free(g->slot);
    free(g->outs);
    gait_batch_free(g->b);
    free(g);
}

gait_evaluator_group *gait_evaluator_group_new(const gait_objective *o, int size, int width, char *err,
                                               size_t errlen)
{
    if (size < 1 || size > 4096) {
        gait__fail(err, errlen, "group: expected 1 to 4096 candidates, got %d", size);
        return NULL;
    }
    gait_evaluator_group *g = calloc(1, sizeof *g);
    if (!g) { gait__fail(err, errlen, "out of memory"); return NULL; }
    g->o = o;
    g->size = size;
    const size_t k = (size_t)size;
    g->e = calloc(k, sizeof *g->e);
    g->d = malloc(k * sizeof *g->d);
    g->c = malloc(k * sizeof *g->c);
    g->r = malloc(k * sizeof *g->r);
    g->slot = malloc(k * sizeof *g->slot);
    g->outs = malloc(k * sizeof *g->outs);
    if (!g->e || !g->d || !g->c || !g->r || !g->slot || !g->outs) {
        gait_evaluator_group_free(g);
        gait__fail(err, errlen, "out of memory");
        return NULL;
    }
    if (!(g->b = gait_batch_new(o->m, width, err, errlen))) {
        gait_evaluator_group_free(g);
        return NULL;
    }
    for (int i = 0; i < size; i++) {
        if (!(g->e[i] = gait_evaluator_new(o, err, errlen))) {
            gait_evaluator_group_free(g);
            return NULL;
        }
    }
    return g;
}

int gait_evaluator_group_size(const gait_evaluator_group *g) { return g->size; }

int gait_evaluate_group(gait_evaluator_group *g, const double *x, int count, gait_evaluation *out)
{
    if (count < 0 || count > g->size) return GAIT_EINVAL;
    const int n = g->o->n;
    int k = 0;
    for (int i = 0; i < count; i++) {
        gait_evaluator *e = g->e[i];
        if (prepare(e, x + (size_t)i * (size_t)n, &out[i]) != GAIT_OK) continue;
        g->d[k] = e->d;
        g->c[k] = &e->c;
        g->r[k] = &e->last.run;
        g->slot[k++] = i;
    }
    if (gait_run_batch(g->b, g->o->m, g->d, g->c, &g->o->measure.run, g->r, k) != GAIT_OK) {
        for (int j = 0; j < k; j++) out[g->slot[j]].cost = 1e6;
        return GAIT_ENOMEM;
    }
    int rc = GAIT_OK;
    for (int j = 0; j < k; j++) {
        const int i = g->slot[j];
        int r = score(g->e[i], &out[i]);
        if (r && !rc) rc = r;
    }
    return rc;
}

void gait_objective_costs(void *ctx, const double *x, int count, int n, double *costs)
{
    gait_evaluator_group *g = ctx;
    for (int i0 = 0; i0 < count; i0 += g->size) {
        const int k = count - i0 < g->size ? count - i0 : g->size;
        gait_evaluate_group(g, x + (size_t)i0 * (size_t)n, k, g->outs);
        for (int j = 0; j < k; j++) costs[i0 + j] = g->outs[j].cost;
    }
}
