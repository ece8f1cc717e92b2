/*
 * batch.c: many simulations of one model stepped together, a lane of a
 * vector each (gait_batch, gait_engine.h).
 *
 * A lane's step is the scalar step (integrate.c) to the last bit: the
 * arithmetic over lanes (batch_lanes.h) repeats the scalar operations in
 * their order, rounded as the scalar code is (the hot clones fused where
 * they fuse, the rest not), and everything that is not arithmetic on the
 * lanes stays scalar and per lane.  A lane whose step the batch would
 * take otherwise than the scalar step goes to the scalar step itself,
 * from the state it had: one that crosses an event in the step (located
 * there, a controller's guard too), settles a contact at its start, is
 * not finite at its end, has the adaptive integrator or a controller that
 * reads the workspace (gait_control.batchable).  A controller's force is
 * called per lane at each stage, from the lane's own stage state, as the
 * scalar evaluation calls it, or, when every lane has the same force
 * over lanes (gait_control.lanes), once for all of them.  So results do
 * not depend on how simulations were batched, or whether they were.
 *
 * The widths are compiled for their instruction sets (target attributes)
 * and chosen when the batch is made, from what the processor has and how
 * the scalar clone in use rounds: one portable binary.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "engine/gait_engine.h"
#include "engine/internal.h"
#include "engine/lanes.h"

#include "engine/batch_types.h"


#define LANES_BODY "engine/batch_lanes.h"
#include "engine/lanes_each.h"
#undef LANES_BODY

typedef struct {
    int width;
    gait_lanes_isa id;
    const char *isa;
    size_t (*bytes)(const gait_model *, int);
    void (*init)(const gait_model *, int, void *);
    void (*begin)(gait__bctx *);
    void (*finish)(gait__bctx *);
} batch_impl;

static const batch_impl impls[] = {
#ifdef GAIT_LANES_X86
    {8, GAIT_LANES_AVX512_8, "avx512 (8 lanes, FMA)", ws_bytes_f8, ws_init_f8, begin_f8, finish_f8},
    {4, GAIT_LANES_AVX2_4, "avx2 (4 lanes, FMA)", ws_bytes_f4, ws_init_f4, begin_f4, finish_f4},
    {2, GAIT_LANES_AVX2_2, "avx2 (2 lanes, FMA)", ws_bytes_f2, ws_init_f2, begin_f2, finish_f2},
#endif
    {2, GAIT_LANES_PORTABLE2, "portable (2 lanes)", ws_bytes_w2, ws_init_w2, begin_w2, finish_w2},
    {1, GAIT_LANES_PORTABLE2, "scalar (1 lane)", NULL, NULL, NULL, NULL},
};
#define NIMPL ((int)(sizeof impls / sizeof impls[0]))

/* As gait__hot_contracts, for code compiled as the whole build is. */
static int plain_contracts(void)
{
    volatile double va = 1 + 0x1p-27, vb = 1 + 0x1p-26;
    const double a = va, b = vb;
    return a * a - b != 0;
}

/* Whether impls[k] runs on this processor and rounds as the scalar step. */
static int usable(int k)
{
    const batch_impl *im = &impls[k];
    if (im->width == 1) return 1;
    const int hot = gait__hot_contracts(), plain = plain_contracts();
    if (im->begin == begin_w2) return hot == plain;
#ifdef GAIT_LANES_X86
    if (!(hot && plain == GAIT_LANES_PLAIN_FUSES)) return 0;
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 0;
    if (im->width == 8)
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl");
    return 1;
#else
    return 0;
#endif
}

int gait_batch_widths(int *widths, int max)
{
    int n = 0, last = 0;
    for (int k = 0; k < NIMPL && n < max; k++)
        if (impls[k].width != last && usable(k)) widths[n++] = last = impls[k].width;
    return n;
}

struct gait_batch {
    const gait_model *m;
    const batch_impl *im;          /* the batch's width */
    /* the lane sets a group may take, widest (im) first, each with its
     * workspace: a batch of the widest width steps a group of few lanes
     * (a search's last runs) in the narrowest set that holds them, whose
     * every lane is the scalar step's as well */
    const batch_impl *set[NIMPL];
    void *ws[NIMPL];
    int nset;
    const batch_impl *cur;         /* the set whose workspace c.ws is */
    gait_data *proto;              /* holds the model's lists */
    gait__bctx c;
    /* one call's lanes, steps and stops, the group's results (rk) and
     * each lane's in the caller's list (r) */
    gait_data **todo, **seen;      /* seen: the last list bad_lanes passed */
    int nseen;
    double *hs, *stops, *rep, *en; /* rep (1), en (GAIT__BATCH_EN) each: gait_batch_report's, gait__batch_energy's, */
    unsigned char *repok, *enok;   /* per caller's lane */
    int *rk, *r;
    int cap;
    double *g0, *g1;               /* nfoot + gcap: a lane's guards */
    int gcap;
    size_t lawcap;                 /* bytes of c.law_block */
    step_limit lim[GAIT__BATCH_MAX];
    long batched, scalar, mixed, groups;
};

void gait_batch_free(gait_batch *b)
{
    if (!b) return;
    for (int s = 0; s < b->nset; s++) free(b->ws[s]);
    free(b->c.down);
    free(b->c.fp0);
    free(b->todo);
    free(b->seen);
    free(b->hs);
    free(b->rk);
    free(b->repok);
    free(b->enok);
    free(b->g0);
    free(b->c.sq);
    free(b->c.law_block);
    free(b->c.anchor);
    free(b->c.on);
    gait_data_free(b->proto);
    free(b);
}

gait_batch *gait_batch_new(const gait_model *m, int width, char *err, size_t errlen)
{
    int k = 0;
    while (k < NIMPL && !(usable(k) && (width == 0 || impls[k].width == width))) k++;
    if (k == NIMPL) {
        gait__fail(err, errlen, "batch: width %d: this processor and build run widths", width);
        int ws[NIMPL], n = gait_batch_widths(ws, NIMPL);
        for (int i = 0; err && errlen && i < n; i++) {
            size_t len = strlen(err);
            if (len + 8 < errlen) snprintf(err + len, errlen - len, "%s %d", i ? "," : "", ws[i]);
        }
        return NULL;
    }
    gait_batch *b = calloc(1, sizeof *b);
    if (!b) { gait__fail(err, errlen, "batch: out of memory"); return NULL; }
    b->m = m;
    b->im = &impls[k];
    b->c.isa = impls[k].id;
    b->proto = gait_data_new(m);
    const size_t nq = (size_t)m->nq, nf = (size_t)(m->nfoot ? m->nfoot : 1), L = GAIT__BATCH_MAX;
    b->c.m = m;
    b->c.down = calloc(nf, 1);
    b->c.fp0 = malloc((L * (8 * nf + 2 + 3 * nq)) * sizeof(double));
    b->g0 = malloc(2 * nf * sizeof *b->g0);
    b->g1 = b->g0 ? b->g0 + nf : NULL;
    b->c.sq = malloc(L * 2 * nq * sizeof *b->c.sq);
    b->c.anchor = malloc(L * nf * sizeof *b->c.anchor);
    b->c.on = malloc(L * nf * sizeof *b->c.on);
    int ok = b->proto && b->c.down && b->c.fp0 && b->g0 && b->c.sq && b->c.anchor && b->c.on;
    if (ok) {
        gait__bctx *c = &b->c;
        c->pw = GAIT__W(b->proto);
        c->fp1 = c->fp0 + L * 2 * nf;
        c->fv1 = c->fp1 + L * 2 * nf;
        c->o1 = c->fv1 + L * 2 * nf;
        c->x1 = c->o1 + L * 2;
        c->tau = c->x1 + L * 2 * nq;
        c->fend = c->tau + L * nq;
    }
    /* width 0 (the widest): the narrower sets for small groups too */
    for (int j = k; ok && j < NIMPL && b->im->bytes; j++) {
        const batch_impl *im = &impls[j];
        if (!im->bytes || !usable(j) || (j > k && (width != 0 || im->width >= b->set[b->nset - 1]->width)))
            continue;
        size_t sz = im->bytes(m, b->c.pw->nspring);
        sz = (sz + 63) / 64 * 64;
        void *ws = aligned_alloc(64, sz);
        if (!(ok = ws != NULL)) break;
        memset(ws, 0, sz);
        im->init(m, b->c.pw->nspring, ws);
        b->set[b->nset] = im;
        b->ws[b->nset++] = ws;
    }
    if (ok && b->nset) {
        b->cur = b->set[0];
        b->c.ws = b->ws[0];
    }
    if (!ok) {
        gait_batch_free(b);
        gait__fail(err, errlen, "batch: out of memory");
        return NULL;
    }
    return b;
}

int gait_batch_width(const gait_batch *b) { return b->im->width; }
const char *gait_batch_isa(const gait_batch *b) { return b->im->isa; }
gait_lanes_isa gait_batch_lane_set(const gait_batch *b) { return b->im->id; }

void gait_batch_counts(const gait_batch *b, long *batched, long *scalar, long *mixed, long *groups)
{
    if (batched) *batched = b->batched;
    if (scalar) *scalar = b->scalar;
    if (mixed) *mixed = b->mixed;
    if (groups) *groups = b->groups;
}

static int guarded(const gait_data *d) { return d->control.guard && d->control.nguard > 0; }

/* The lanes the arithmetic may take: the scalar step would do nothing
 * else than what it repeats. */
static int passive(const gait_batch *b, const gait_data *d)
{
    return d->m == b->m && d->integrator == GAIT_RK4 &&
           (d->control.batchable || (!d->control.force && !guarded(d)));
}

/* The contact guards of ground.c at the feet fp (2 nfoot). */
static void ground_guards(const gait_model *m, const gait_data *d, const double *fp, double *g)
{
    for (int f = 0; f < m->nfoot; f++) {
        const double y = fp[2 * f + 1];
        if (!d->ground.enabled || (d->contact[f].ghost && !d->contact[f].active)) g[f] = -1;
        else if (d->contact[f].active) g[f] = y - d->ground.release;
        else g[f] = -y;
    }
}

/* One step of each of the n (<= width) passive lanes d, of at most h[l],
 * as gait__step(m, d[l], h[l], stop[l]) takes it. */
static void group_step(gait_batch *b, gait_data **d, int n, const double *h, const double *stop, int *rc,
                       double *rep, unsigned char *repok, double *en, unsigned char *enok)
{
    const gait_model *m = b->m;
    gait__bctx *c = &b->c;
    const int nq = m->nq, nf = m->nfoot;
    int s = 0;
    while (s + 1 < b->nset && b->set[s + 1]->width >= n) s++;
    const batch_impl *im = b->set[s];
    if (im != b->cur) {
        b->cur = im;
        c->ws = b->ws[s];
        c->isa = im->id;
        c->kin_x1 = 0;   /* the end kinematics are in the other set's workspace */
    }
    c->nl = n;
    b->groups++;
    c->anydown = 0;
    c->anyforce = 0;
    c->law = d[0]->control.force ? d[0]->control.lanes : NULL;
    for (int l = 0; l < n; l++) {
        c->forced[l] = d[l]->control.force != NULL;
        c->kout[l] = c->forced[l] || guarded(d[l]);
        c->anyforce |= c->forced[l];
        c->t0[l] = d[l]->t;
        if (!c->forced[l] || d[l]->control.lanes != c->law) c->law = NULL;
    }
    if (c->law && c->law->bytes > b->lawcap) c->law = NULL;  /* not grown: per lane */
    if (c->law) {
        void *ctx[GAIT__BATCH_MAX];
        for (int l = 0; l < n; l++) ctx[l] = d[l]->control.ctx;
        c->law->prepare(ctx, m, d, n, im->width, c->law_block);
    }
    for (int f = 0; f < nf; f++) {
        c->down[f] = 0;
        for (int l = 0; l < n; l++) c->down[f] |= d[l]->contact[f].active != 0;
        c->anydown |= c->down[f];
    }
    if (GAIT_LANES_GROUND && c->anydown) {
        const int W = im->width;
        c->anyhunt = c->anybounded = 0;
        for (int l = 0; l < W; l++) {
            const gait_data *dl = d[l < n ? l : 0];
            const gait_ground *g = &dl->ground;
            c->gnd[0][l] = g->stiffness;
            c->gnd[1][l] = g->damping;
            c->gnd[2][l] = g->dissipation;
            c->gnd[3][l] = g->stiffness_x;
            c->gnd[4][l] = g->damping_x;
            c->gnd[5][l] = g->friction;
            c->hunt[l] = g->model == GAIT_GROUND_HUNT_CROSSLEY ? -1 : 0;
            c->bounded[l] = isfinite(g->friction) ? -1 : 0;
            c->anyhunt |= c->hunt[l] != 0;
            c->anybounded |= c->bounded[l] != 0;
            for (int f = 0; f < nf; f++) {
                c->anchor[f * GAIT__BATCH_MAX + l] = dl->contact[f].anchor;
                c->on[f * GAIT__BATCH_MAX + l] = l < n && dl->contact[f].active ? -1 : 0;
            }
        }
    }
    for (int l = 0; l < n; l++) c->lane[l] = d[l];
    im->begin(c);
    unsigned scalar = 0;
    double hl[GAIT__BATCH_MAX], sl[GAIT__BATCH_MAX], *g0 = b->g0, *g1 = b->g1;
    for (int l = 0; l < n; l++) {
        gait_data *dl = d[l];
        const double *fp = c->fp0 + l * 2 * nf;
        /* settle_contacts (integrate.c) would change a contact */
        unsigned bits = 0;  /* the feet down */
        for (int f = 0; f < nf; f++) {
            const gait_contact *ct = &dl->contact[f];
            if (!dl->ground.enabled ? ct->active : (!ct->active && !ct->ghost && fp[2 * f + 1] < 0))
                scalar |= 1u << l;
            bits |= (unsigned)(ct->active != 0) << (f & 31);
        }
        hl[l] = h[l];
        sl[l] = stop[l];
        step_limit *lim = &b->lim[l];
        double hc;
        if (bits && nf <= 32 && dl->ground.model == GAIT_GROUND_LINEAR && lim->d == dl && lim->down == bits &&
            lim->dt == dl->dt && gait__same_bits(&lim->ground, &dl->ground, sizeof lim->ground / 8)) {
            hc = lim->hc;
        } else {
            hc = fmax(gait__ground_step_limit_at(m, dl, fp), GAIT__CONTACT_SUBSTEPS_MIN * dl->dt);
            *lim = (step_limit){dl, bits, dl->dt, hc, dl->ground};
        }
        if (hl[l] > hc) { hl[l] = hc; sl[l] = -1; }
        c->h[l] = hl[l];
    }
    im->finish(c);
    int nscalar = 0;
    for (int l = 0; l < n; l++) {
        gait_data *dl = d[l];
        gait__work *w = GAIT__W(dl);
        const double *x1 = c->x1 + l * 2 * nq;
        /* A guard fired where it is negative at the step's start and not
         * at its end (the controller's as guards_at takes them): the
         * start is looked at only where some guard ends non-negative,
         * which few steps see. */
        ground_guards(m, dl, c->fp1 + l * 2 * nf, g1);
        const int ng = nf + (guarded(dl) ? dl->control.nguard : 0);
        if (ng > nf) dl->control.guard(dl->control.ctx, m, dl, dl->t + hl[l], x1, x1 + nq, g1 + nf);
        int fired = 0, ends = 0;
        for (int f = 0; f < ng; f++) ends |= g1[f] >= 0;
        if (ends) {
            ground_guards(m, dl, c->fp0 + l * 2 * nf, g0);
            if (ng > nf) dl->control.guard(dl->control.ctx, m, dl, dl->t, dl->q, dl->qd, g0 + nf);
            for (int f = 0; f < ng; f++) fired |= g0[f] < 0 && g1[f] >= 0;
        }
        repok[l] = enok[l] = 0;
        if ((scalar >> l & 1) || fired || !c->finite[l]) {
            rc[l] = gait__step(m, dl, h[l], stop[l]);
            b->scalar++;
            nscalar++;
            continue;
        }
        if (c->law) {
            rep[l] = c->report[l];
            repok[l] = 1;
        }
        if (c->energy_ok && c->kout[l]) {
            en[GAIT__BATCH_EN * l] = c->energy[l];
            en[GAIT__BATCH_EN * l + 1] = c->com[0][l];
            en[GAIT__BATCH_EN * l + 2] = c->com[1][l];
            en[GAIT__BATCH_EN * l + 3] = c->top[0][l];
            en[GAIT__BATCH_EN * l + 4] = c->top[1][l];
            enok[l] = 1;
        }
        gait__copy(dl->q, x1, nq);
        gait__copy(dl->qd, x1 + nq, nq);
        dl->t = sl[l] >= 0 ? sl[l] : dl->t + hl[l];
        dl->steps++;
        dl->evaluations += 4;
        dl->work_done = dl->work_done + c->work[l];
        gait__copy(dl->tau, c->tau + l * nq, nq);
        /* The feet of the end, so that slip and the contact forces are
         * judged there, as the scalar step does; the bodies' kinematics
         * are not written back: the next scalar step computes them. */
        w->o[0] = c->o1[2 * l];
        w->o[1] = c->o1[2 * l + 1];
        gait__copy(w->footp, c->fp1 + l * 2 * nf, 2 * nf);
        gait__copy(w->footv, c->fv1 + l * 2 * nf, 2 * nf);
        if (c->fend_ok && !isfinite(dl->ground.friction)) {
            /* gait__ground_forces at the end from the lanes' forces: no
             * Coulomb bound, no slip to move an anchor first; the
             * workspace's body forces are left for the next evaluation,
             * which takes them again (gait__forward_at) */
            const double *F = c->fend + l * 2 * nf;
            for (int f = 0; f < nf; f++) {
                gait_contact *ct = &dl->contact[f];
                ct->force[0] = ct->active ? F[2 * f] : 0;
                ct->force[1] = ct->active ? F[2 * f + 1] : 0;
            }
        } else {
            gait__ground_slip(m, dl);
            gait__ground_forces(m, dl);
        }
        /* finish wrote a controlled lane's kinematics (of x1), whole
         * unless poses only */
        const int whole = c->kout[l] && !(c->poses_only && c->energy_ok);
        if (whole) gait__copy(w->kq, x1, 2 * nq);
        w->kin_valid = whole;
        rc[l] = GAIT_OK;
        b->batched++;
    }
    b->mixed += nscalar > 0 && nscalar < n;
}

/* Steps the lanes d[0..n-1] by h[i] (stop[i]), passive ones in groups. */
static void round_step(gait_batch *b, gait_data **d, int n, const double *h, const double *stop, int *rc)
{
    const int W = b->im->width;
    gait_data *g[GAIT__BATCH_MAX];
    double gh[GAIT__BATCH_MAX], gs[GAIT__BATCH_MAX], grep[GAIT__BATCH_MAX], gen[GAIT__BATCH_EN * GAIT__BATCH_MAX];
    int gi[GAIT__BATCH_MAX], grc[GAIT__BATCH_MAX], k = 0;
    unsigned char gok[GAIT__BATCH_MAX], genok[GAIT__BATCH_MAX];
    for (int i = 0; i <= n; i++) {
        if (i < n && W > 1 && passive(b, d[i])) {
            g[k] = d[i]; gh[k] = h[i]; gs[k] = stop[i]; gi[k] = i; k++;
        } else if (i < n) {
            rc[i] = gait__step(b->m, d[i], h[i], stop[i]);
            b->repok[i] = b->enok[i] = 0;
            b->scalar++;
        }
        if (k == W || (i == n && k > 0)) {
            group_step(b, g, k, gh, gs, grc, grep, gok, gen, genok);
            for (int j = 0; j < k; j++) {
                rc[gi[j]] = grc[j];
                b->repok[gi[j]] = gok[j];
                b->rep[gi[j]] = grep[j];
                b->enok[gi[j]] = genok[j];
                memcpy(b->en + GAIT__BATCH_EN * gi[j], gen + GAIT__BATCH_EN * j, GAIT__BATCH_EN * sizeof *gen);
            }
            k = 0;
        }
    }
}

/* The guard buffers and the lane law's block for the lanes d[0..n-1],
 * grown once. */
static int grow_guards(gait_batch *b, gait_data *const *d, int n)
{
    int need = 0;
    size_t law = 0;
    for (int i = 0; i < n; i++) {
        if (guarded(d[i]) && d[i]->control.nguard > need) need = d[i]->control.nguard;
        if (d[i]->control.lanes && d[i]->control.lanes->bytes > law) law = d[i]->control.lanes->bytes;
    }
    if (law > b->lawcap) {
        const size_t sz = (law + 63) / 64 * 64;
        void *p = aligned_alloc(64, sz);
        if (!p) return GAIT_ENOMEM;
        memset(p, 0, sz);   /* a law may keep what it wrote there (control_lanes.c) */
        free(b->c.law_block);
        b->c.law_block = p;
        b->lawcap = sz;
    }
    if (need <= b->gcap) return GAIT_OK;
    const int nf = b->m->nfoot;
    double *g = malloc(2 * (size_t)(nf + need) * sizeof *g);
    if (!g) return GAIT_ENOMEM;
    free(b->g0);
    b->g0 = g;
    b->g1 = g + nf + need;
    b->gcap = need;
    return GAIT_OK;
}

/* The buffers of a call on n lanes, grown once, never in the loop. */
static int grow(gait_batch *b, int n)
{
    if (n <= b->cap) return GAIT_OK;
    free(b->todo);
    free(b->seen);
    free(b->hs);
    free(b->rk);
    free(b->repok);
    free(b->enok);
    const size_t k = (size_t)(n ? n : 1);
    b->todo = malloc(k * sizeof *b->todo);
    b->seen = malloc(k * sizeof *b->seen);
    b->nseen = 0;
    b->hs = malloc((3 + GAIT__BATCH_EN) * k * sizeof *b->hs);
    b->rk = malloc(2 * k * sizeof *b->rk);
    b->repok = calloc(k, 1);
    b->enok = calloc(k, 1);
    if (!b->todo || !b->seen || !b->hs || !b->rk || !b->repok || !b->enok) {
        free(b->todo); free(b->seen); free(b->hs); free(b->rk); free(b->repok); free(b->enok);
        b->todo = NULL; b->seen = NULL; b->hs = NULL; b->rk = NULL; b->repok = NULL; b->enok = NULL; b->cap = 0;
        return GAIT_ENOMEM;
    }
    b->rep = b->hs + 2 * k;
    b->en = b->hs + 3 * k;
    b->stops = b->hs + k;
    b->r = b->rk + k;
    b->cap = n;
    return GAIT_OK;
}

static int by_address(const void *a, const void *b)
{
    const uintptr_t x = (uintptr_t)*(gait_data *const *)a, y = (uintptr_t)*(gait_data *const *)b;
    return (x > y) - (x < y);
}

/* Data of another model, or one data twice (two lanes would write it);
 * b->todo (n long) is the scratch of the sort.  A run steps the same
 * list step after step: the list last found distinct is not sorted again. */
static int bad_lanes(gait_batch *b, gait_data *const *d, int n)
{
    for (int i = 0; i < n; i++) {
        if (!d[i] || d[i]->m != b->m) return 1;
        b->todo[i] = d[i];
    }
    if (n == b->nseen && memcmp(d, b->seen, (size_t)n * sizeof *d) == 0) return 0;
    qsort(b->todo, (size_t)n, sizeof *b->todo, by_address);
    for (int i = 1; i < n; i++)
        if (b->todo[i] == b->todo[i - 1]) return 1;
    memcpy(b->seen, d, (size_t)n * sizeof *d);
    b->nseen = n;
    return 0;
}

static int first_error(const int *rc, int n)
{
    for (int i = 0; i < n; i++)
        if (rc[i] != GAIT_OK) return rc[i];
    return GAIT_OK;
}

int gait_batch_step(gait_batch *b, gait_data *const *d, int n, int *rc)
{
    if (n <= 0) return n == 0 ? GAIT_OK : GAIT_EINVAL;
    if (grow(b, n)) return GAIT_ENOMEM;
    if (bad_lanes(b, d, n)) return GAIT_EINVAL;
    if (grow_guards(b, d, n)) return GAIT_ENOMEM;
    int *r = b->r;
    for (int i = 0; i < n; i++) {
        b->todo[i] = d[i];
        b->hs[i] = d[i]->dt;
        b->stops[i] = -1;
    }
    round_step(b, b->todo, n, b->hs, b->stops, r);
    if (rc) memcpy(rc, r, (size_t)n * sizeof *rc);
    return first_error(r, n);
}

int gait_batch_report(const gait_batch *b, int i, double *v)
{
    if (i < 0 || i >= b->cap || !b->repok || !b->repok[i]) return 0;
    *v = b->rep[i];
    return 1;
}

const unsigned char *gait__batch_poses_only(gait_batch *b, const unsigned char *bodies)
{
    const unsigned char *was = b->c.poses_only;
    b->c.poses_only = bodies;
    return was;
}

int gait__batch_energy(const gait_batch *b, int i, double *e, double com[2], double top[2])
{
    if (i < 0 || i >= b->cap || !b->enok || !b->enok[i]) return 0;
    const double *en = b->en + GAIT__BATCH_EN * i;
    *e = en[0];
    com[0] = en[1];
    com[1] = en[2];
    if (top) { top[0] = en[3]; top[1] = en[4]; }
    return 1;
}

/* gait_advance's step length and stop for d towards t_end: land on t_end
 * exactly, no sliver step. */
static void advance_step(const gait_data *d, double t_end, double *h, double *stop)
{
    *h = t_end - d->t;
    *stop = t_end;
    if (*h > d->dt * (1 + 1e-9)) { *h = d->dt; *stop = -1; }
}

/* The passive lanes share the lanes by the plan (batch_plan.c), a group
 * stepped together so that its workspace stays in the cache and its end
 * kinematics serve its next step; the others are advanced alone. */
int gait_batch_advance(gait_batch *b, gait_data *const *d, int n, double t_end, int *rc)
{
    if (n <= 0) return n == 0 ? GAIT_OK : GAIT_EINVAL;
    if (grow(b, n)) return GAIT_ENOMEM;
    if (bad_lanes(b, d, n)) return GAIT_EINVAL;
    if (grow_guards(b, d, n)) return GAIT_ENOMEM;
    gait__batch_plan plan;
    const int W = b->im->width;
    if (gait__plan_init(&plan, n, W)) return GAIT_ENOMEM;
    int *r = b->r, *rk = b->rk;
    gait__plan_start(&plan);
    for (int i = 0; i < n; i++) {
        r[i] = GAIT_OK;
        if (W == 1 || !passive(b, d[i])) r[i] = gait_advance(b->m, d[i], t_end);
        else if (d[i]->t < t_end) gait__plan_add(&plan, i, d[i]);
    }
    long steps = 0;
    for (int k; (k = gait__plan_group(&plan)) > 0;) {
        for (int j = 0; j < k; j++) {
            b->todo[j] = d[plan.slot[j]];
            advance_step(b->todo[j], t_end, &b->hs[j], &b->stops[j]);
        }
        unsigned char ok[GAIT__BATCH_MAX], eok[GAIT__BATCH_MAX];
        double rep[GAIT__BATCH_MAX], en[GAIT__BATCH_EN * GAIT__BATCH_MAX];
        group_step(b, b->todo, k, b->hs, b->stops, rk, rep, ok, en, eok);
        for (int j = 0; j < k; j++) {
            const int i = plan.slot[j];
            r[i] = rk[j];
            if (r[i] != GAIT_OK || d[i]->t >= t_end) gait__plan_end(&plan, j);
        }
        /* every lane under way whose flag is raised, waiting ones too */
        if (++steps % 256 == 0)
            for (int i = 0; i < n; i++)
                if (gait__plan_under_way(&plan, i) && d[i]->interrupt && *d[i]->interrupt) {
                    r[i] = GAIT_EINTERRUPTED;
                    gait__plan_stop(&plan, i);
                }
    }
    gait__plan_free(&plan);
    if (rc) memcpy(rc, r, (size_t)n * sizeof *rc);
    return first_error(r, n);
}
