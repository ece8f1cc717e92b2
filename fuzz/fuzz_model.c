/*
 * fuzz_model.c: libFuzzer harness over the C core's model builder and
 * integrator.
 *
 * The input bytes are decoded into a gait_model_def (a tree of up to 12
 * bodies, up to 4 feet, a ground) whose numbers range from ordinary values
 * through zeros, negatives and huge magnitudes to NaN and infinity, then:
 * gait_model_new must either fail with a message or build a model; a built
 * model gets a gait_data, a fuzzed initial state and step, a few gait_step
 * calls (RK4 or adaptive) and the diagnostics.  Checked beyond the
 * sanitizers' own checks:
 *   - a failed build leaves a non-empty message of the form "where: ...";
 *   - a step that returns GAIT_OK leaves a finite state and a time that
 *     did not go back; zero-length steps (an event at the step's start)
 *     do not repeat more than twice the number of guards;
 *   - nothing in the core prints (stdout and stderr are left alone: the
 *     harness would see it in the log, not as a crash; see fuzz/README).
 *
 * Build and run: make fuzz (FUZZ_TIME seconds per harness).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "gait.h"

#define MAX_BODY 12
#define MAX_FOOT 4
#define MAX_STEPS 24

typedef struct {
    const uint8_t *p;
    size_t n;
} reader;

static uint8_t byte(reader *r)
{
    if (!r->n) return 0;
    r->n--;
    return *r->p++;
}

static uint16_t u16(reader *r)
{
    uint16_t a = byte(r);
    return (uint16_t)(a | (uint16_t)byte(r) << 8);
}

/* A number: mostly of a physical magnitude, sometimes an edge value. */
static double number(reader *r)
{
    static const double edge[] = {
        0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324,
        1.7976931348623157e308, 0.5, 1e-12, 1e12, 3.0, 0.1,
    };
    uint8_t k = byte(r);
    if (k < 160) {
        /* sign, mantissa in [0, 1) and a decimal exponent in [-6, 6] */
        double mant = u16(r) / 65536.0;
        int ex = (int)(k % 13) - 6;
        double v = mant * pow(10.0, ex);
        return (k & 0x80) ? -v : v;
    }
    if (k < 240) return edge[k % (sizeof edge / sizeof edge[0])];
    if (k < 244) return NAN;
    if (k < 248) return INFINITY;
    if (k < 252) return -INFINITY;
    double v;
    uint8_t raw[8];
    for (int i = 0; i < 8; i++) raw[i] = byte(r);
    memcpy(&v, raw, sizeof v);
    return v;
}

/* Mass-like numbers are usually positive, so that deeper code is reached. */
static double positive(reader *r)
{
    double v = number(r);
    return (byte(r) & 7) ? fabs(v) : v;
}

static int check_message(const char *err)
{
    /* A message names where, then what: "bodies[2] (x): mass: expected ..." */
    if (!err[0] || !strchr(err, ':')) {
        fprintf(stderr, "fuzz_model: build failed without a proper message: '%s'\n", err);
        abort();
    }
    return 0;
}

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    gsl_set_error_handler_off();  /* as luaopen_gait does */
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader r = {data, size};
    gait_body_def bodies[MAX_BODY];
    gait_foot_def feet[MAX_FOOT];
    char names[MAX_BODY + 1][64];
    memset(bodies, 0, sizeof bodies);
    memset(feet, 0, sizeof feet);

    gait_model_def def;
    memset(&def, 0, sizeof def);
    uint8_t flags = byte(&r);
    def.gravity = (flags & 1) ? 9.81 : number(&r);
    def.ground.enabled = (flags & 2) != 0;
    if (def.ground.enabled) {
        def.ground.stiffness = positive(&r);
        def.ground.damping = positive(&r);
        def.ground.stiffness_x = positive(&r);
        def.ground.damping_x = positive(&r);
        def.ground.friction = (flags & 4) ? INFINITY : positive(&r);
        def.ground.release = (flags & 8) ? 0 : positive(&r);
    }
    def.nbody = 1 + byte(&r) % MAX_BODY;
    for (int i = 0; i < def.nbody; i++) {
        gait_body_def *b = &bodies[i];
        uint8_t sel = byte(&r);
        /* names: mostly unique, sometimes a duplicate, an empty or a long one */
        if (sel == 255) snprintf(names[i], sizeof names[i], "%s", "");
        else if (sel == 254) memset(names[i], 'n', 60), names[i][60] = 0;
        else if (sel == 253 && i > 0) snprintf(names[i], sizeof names[i], "b%d", i - 1);
        else snprintf(names[i], sizeof names[i], "b%d", i);
        b->name = (sel == 252) ? NULL : names[i];
        uint8_t par = byte(&r);
        if (i == 0 || par % 5 == 0) b->parent = NULL;
        else if (par == 251) b->parent = "nobody";
        else if (par == 250 && i + 1 < def.nbody) b->parent = names[i + 1]; /* listed later */
        else b->parent = names[par % i];
        uint8_t j = byte(&r);
        b->joint = (gait_joint)(j < 250 ? j % 4 : j);  /* a few out-of-enum values */
        if (!b->parent && j < 250 && (j & 4)) b->joint = GAIT_JOINT_FREE;
        b->at[0] = number(&r); b->at[1] = number(&r);
        b->axis[0] = number(&r); b->axis[1] = number(&r);
        b->mass = positive(&r);
        b->inertia = positive(&r);
        b->com[0] = number(&r); b->com[1] = number(&r);
        uint8_t sp = byte(&r);
        if (sp & 1) {
            b->stiffness = positive(&r);
            b->rest = number(&r);
            b->damping = positive(&r);
        }
    }
    def.bodies = bodies;
    def.nfoot = byte(&r) % (MAX_FOOT + 1);
    for (int f = 0; f < def.nfoot; f++) {
        uint8_t which = byte(&r);
        feet[f].body = which == 255 ? "nobody" : which == 254 ? NULL : names[which % def.nbody];
        feet[f].at[0] = number(&r);
        feet[f].at[1] = number(&r);
    }
    def.feet = def.nfoot ? feet : NULL;

    char err[256];
    err[0] = 0;
    gait_model *m = gait_model_new(&def, err, sizeof err);
    if (!m) return check_message(err);

    gait_data *d = gait_data_new(m);
    if (!d) abort();  /* tiny allocations: not expected to fail here */

    /* A fuzzed start: perturb the default state. */
    uint8_t st = byte(&r);
    if (st & 1)
        for (int i = 0; i < m->nq; i++) d->q[i] += number(&r);
    if (st & 2)
        for (int i = 0; i < m->nq; i++) d->qd[i] = number(&r);
    uint8_t integ = byte(&r);
    d->integrator = (integ & 1) ? GAIT_ADAPTIVE : GAIT_RK4;
    /* Steps from 1e-6 to 0.05 s; the binding rejects others. */
    d->dt = 1e-6 * pow(10.0, (integ >> 1) % 5) * (1 + byte(&r) % 50);
    if (d->dt > 0.05) d->dt = 0.05;
    d->tolerance = (integ & 0x40) ? 1e-6 : 1e-10;

    /* Diagnostics on any state, finite or not: they must not crash. */
    gait_energy e;
    double p[3], c[2], v[2];
    gait_energy_of(m, d, &e);
    gait_momentum(m, d, p);
    gait_com(m, d, c, v);

    int nstep = 1 + byte(&r) % MAX_STEPS, stalled = 0;
    for (int k = 0; k < nstep; k++) {
        double t0 = d->t;
        int rc = gait_step(m, d);
        if (rc == GAIT_EDIVERGED) break;
        if (rc != GAIT_OK) {
            fprintf(stderr, "fuzz_model: gait_step returned %d\n", rc);
            abort();
        }
        /* A step cut at an event located at its very start takes no time;
         * a run of them is a stall that gait_advance would never leave. */
        if (!(d->t >= t0)) {
            fprintf(stderr, "fuzz_model: gait_step returned OK but time went from %.17g back to %.17g\n", t0, d->t);
            abort();
        }
        stalled = d->t > t0 ? 0 : stalled + 1;
        if (stalled > 2 * (m->nfoot + 1)) {
            fprintf(stderr, "fuzz_model: %d steps in a row at t = %.17g took no time\n", stalled, d->t);
            abort();
        }
        for (int i = 0; i < m->nq; i++) {
            if (!isfinite(d->q[i]) || !isfinite(d->qd[i])) {
                fprintf(stderr, "fuzz_model: gait_step returned OK with q[%d] = %g, qd[%d] = %g\n",
                        i, d->q[i], i, d->qd[i]);
                abort();
            }
        }
    }
    gait_energy_of(m, d, &e);
    if (byte(&r) & 1) {
        double *M = malloc((size_t)(m->nq ? m->nq * m->nq : 1) * sizeof *M);
        double *tau = malloc((size_t)(m->nq ? m->nq : 1) * sizeof *tau);
        if (!M || !tau) abort();
        gait_mass_matrix(m, d, d->q, M);
        gait_inverse(m, d, d->q, d->qd, d->qdd, tau);
        gait_forward_tau(m, d, d->q, d->qd, tau, d->qdd);
        free(M);
        free(tau);
    }
    gait_data_reset(d);
    gait_data_free(d);
    gait_model_free(m);
    return 0;
}
