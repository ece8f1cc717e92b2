/*
 * engine/gait_engine.h: the public API of the gait core's lowest layer, the
 * engine (models, data, dynamics, integration, energies) and its numerics
 * (fits and trend tests); with the named defaults of every layer.  The
 * quadruped (quadruped/gait_quadruped.h) and analysis
 * (analysis/gait_analysis.h) layers build on it; src/gait.h includes all.
 *
 * The core simulates planar trees of rigid bodies (the virtual quadrupeds of
 * Herr, Huang & McMahon 2002 among them), controls them, measures them and
 * fits the results.  It knows nothing of Lua: the binding (lgait*.c) and the
 * executable (main.c) sit on top of this header and nothing else.
 *
 * Conventions
 *   - SI units; y points up, gravity acts along -y; angles are radians,
 *     counter-clockwise.
 *   - A gait_model is immutable once built; a gait_data holds everything a
 *     run changes.  Many data may run on one model at once (one per thread).
 *   - Functions that can fail return 0 on success and a nonzero GAIT_E* code
 *     otherwise, with a message in a caller-supplied buffer (err, errlen).
 *     Nothing in the core prints, exits or keeps global mutable state.
 */
#ifndef GAIT_ENGINE_H
#define GAIT_ENGINE_H

#include <signal.h>
#include <stddef.h>

#define GAIT_VERSION "0.1.0"

/* Result codes. */
enum {
    GAIT_OK = 0,
    GAIT_EINVAL,      /* a description or argument is out of its domain */
    GAIT_ENOMEM,      /* an allocation failed */
    GAIT_EDIVERGED,   /* the state became NaN or infinite */
    GAIT_EINTERRUPTED,/* the caller's interrupt flag was raised */
    GAIT_EIO          /* a file could not be read or written */
};

/* Longest body name, including the terminating NUL. */
#define GAIT_NAME_MAX 48

/* ------------------------------------------------------------------------
 * Named defaults: every default and threshold of a run, written once here
 * and read by the core, the binding and (through gait.defaults) Lua.
 * ---------------------------------------------------------------------- */

#define GAIT_DEFAULT_DT          4e-4   /* s: the fixed RK4 step */
#define GAIT_MIN_DT              1e-6   /* s: the smallest step a run accepts */
#define GAIT_MAX_DT              0.05   /* s: the largest step accepted */
#define GAIT_MAX_STEPS           1e9    /* steps: the most a run of gait.run takes */
#define GAIT_DEFAULT_TOLERANCE   1e-8   /* the adaptive integrator's, in a run */
#define GAIT_DEFAULT_STRIDES     20     /* strides measured */
#define GAIT_DEFAULT_SETTLE      10     /* strides run first and not measured */
#define GAIT_DEFAULT_PITCH_LIMIT 0.8    /* rad: |trunk pitch| beyond this is a fall */
#define GAIT_PERIODIC_ALPHA      0.05   /* significance of a trend (periodicity test) */
#define GAIT_PERIODIC_REL_TOL    1e-3   /* a significant trend below 0.1 % counts as none */
/* m/s^2: a model's gravity when none is given, and the gravity that sets
 * the scales of a model without any (weights, time and speed units), so
 * that a zero-gravity model is measured and judged like any other. */
#define GAIT_DEFAULT_GRAVITY     9.81
/* Muscle efficiency of cot_work: positive work / metabolic energy. */
#define GAIT_DEFAULT_EFFICIENCY  0.25
/* The energy balance of a run.  E = kinetic + gravitational energy, W =
 * d->work_done (every force but gravity: actuators, joint springs and
 * dampers, ground).  In exact arithmetic E(t) - E(0) = W(t) - W(0).  RK4
 * integrates W with the same stages as the state, so the two differ by
 * the integration error alone, which is a fraction (of order (omega dt)^5
 * per step, omega the stiffest mode's frequency) of the energy each step
 * moves: summed over a run it is bounded by that fraction of the peak |E|
 * plus the gross work moved (the sum over steps of |work in the step|).
 * A run whose |E - E(0) - (W - W(0))| exceeds GAIT_ENERGY_TOLERANCE times
 * (peak |E| + gross work) so far has stopped being a solution of its
 * equations: it ends GAIT_RUN_DIVERGED with the balance in the reason.
 * A blow-up makes energy from nothing and drives the ratio to 1; the
 * twelve stored gaits reach at most 0.047 (the chipmunk's gallop at its
 * 0.1 ms step, an error that falls at fourth order with the step; 1.6e-5
 * to 0.025 for the others), measured in doc/energy.md. */
#define GAIT_ENERGY_TOLERANCE 0.25

/* ------------------------------------------------------------------------
 * Model: a planar tree of rigid bodies
 * ---------------------------------------------------------------------- */

typedef enum {
    GAIT_JOINT_FREE,   /* x, y, angle of the body frame in the world (roots only) */
    GAIT_JOINT_PIN,    /* angle relative to the parent */
    GAIT_JOINT_SLIDE,  /* displacement along an axis fixed in the parent */
    GAIT_JOINT_FIXED   /* welded to the parent */
} gait_joint;

/* Description of one body, as a caller fills it in.  Bodies are listed
 * parents first.  The body frame's origin is the joint point. */
typedef struct gait_body_def {
    const char *name;
    const char *parent;   /* NULL: attached to the world */
    gait_joint joint;
    double at[2];         /* joint point in the parent frame (world for roots);
                             for a free joint, the default position */
    double axis[2];       /* slide axis in the parent frame (normalised on build) */
    double mass;          /* kg, > 0 */
    double inertia;       /* kg m^2 about the centre of mass, > 0 */
    double com[2];        /* centre of mass in the body frame */
    double stiffness;     /* joint spring, N/m or N m/rad, >= 0 */
    double rest;          /* spring rest value, m or rad */
    double damping;       /* joint damper, N s/m or N m s/rad, >= 0 */
} gait_body_def;

/* A contact point fixed on a body. */
typedef struct gait_foot_def {
    const char *body;
    double at[2];         /* in the body frame */
} gait_foot_def;

/* The vertical contact law of a foot at penetration p >= 0 (rate p'):
 * linear, F = k p + c p' (a Kelvin-Voigt spring-damper, whose damper makes
 * the force jump at touchdown), or Hunt & Crossley's (1975) with a linear
 * spring, F = k p (1 + 3/2 c_hc p'), whose damping grows with the
 * penetration, so the force starts from 0 (as OpenSim's and Simbody's
 * HuntCrossleyForce, there with a Hertzian p^(3/2)).  Either never pulls. */
typedef enum { GAIT_GROUND_LINEAR, GAIT_GROUND_HUNT_CROSSLEY } gait_ground_model;

/* Ground: spring-damper per foot, vertical and horizontal; the horizontal
 * spring is anchored where the foot touched down.  A finite friction
 * coefficient bounds the horizontal force (Coulomb); INFINITY leaves it
 * unbounded. */
typedef struct gait_ground {
    int enabled;
    gait_ground_model model;  /* vertical law (0: linear) */
    double stiffness;         /* N/m, vertical */
    double damping;           /* N s/m, vertical (linear law) */
    double dissipation;       /* s/m: c_hc of the Hunt-Crossley law */
    double stiffness_x;       /* N/m, horizontal */
    double damping_x;         /* N s/m, horizontal */
    double friction;          /* Coulomb coefficient >= 0, or INFINITY */
    double release;           /* lift-off hysteresis height, m (>= 0) */
} gait_ground;

typedef struct gait_model_def {
    double gravity;           /* m/s^2, >= 0, acting along -y */
    gait_ground ground;
    int nbody;
    const gait_body_def *bodies;
    int nfoot;
    const gait_foot_def *feet;
} gait_model_def;

/* A built body: the description resolved and normalised. */
typedef struct gait_body {
    char name[GAIT_NAME_MAX];
    int parent;               /* index of the parent body, -1 for the world */
    gait_joint joint;
    int qadr;                 /* first coordinate of this joint in q */
    int nq;                   /* number of coordinates: 3, 1 or 0 */
    double at[2], axis[2];
    double mass, inertia, com[2];
    double stiffness, rest, damping;
} gait_body;

typedef struct gait_foot {
    int body;
    double at[2];
} gait_foot;

/* The immutable model.  Read it freely; change it only through the builder. */
typedef struct gait_model {
    int nbody, nq, nfoot;
    double gravity;
    gait_ground ground;       /* default ground of new data */
    double total_mass;
    gait_body *body;          /* nbody */
    gait_foot *foot;          /* nfoot */
    char (*qname)[GAIT_NAME_MAX + 8];  /* nq names such as "thigh.angle" */
    unsigned char *qangle;    /* nq: 1 where the coordinate is an angle (a pin's, a free joint's third) */
} gait_model;

/* Builds and validates a model.  On failure returns NULL and writes a message
 * naming the body and field at fault into err. */
gait_model *gait_model_new(const gait_model_def *def, char *err, size_t errlen);
void gait_model_free(gait_model *m);

/* Index of a body by name, or -1. */
int gait_model_body(const gait_model *m, const char *name);

/* 1 when a and b hold the same numbers (bodies, joints, feet, gravity,
 * the default ground, each number to the bit; the joints' spring
 * stiffnesses too unless springs is 0), else 0.  The dynamics read a
 * spring's stiffness from the data (gait_data.stiffness, set from the
 * model by gait_data_reset), so data made for one of two models the same
 * but for their springs, given the other's stiffnesses, runs the other's
 * runs step for step. */
int gait_model_same(const gait_model *a, const gait_model *b, int springs);

/* Default coordinates: free joints at their `at`, every other coordinate 0. */
void gait_model_default_q(const gait_model *m, double *q);

/* ------------------------------------------------------------------------
 * Data: the mutable state of one run
 * ---------------------------------------------------------------------- */

typedef struct gait_data gait_data;

/* Joint torques and forces applied at every derivative evaluation.  tau has
 * nq entries, zeroed before the call; the callback adds to it.  It may read
 * the discrete state of d (contacts, its own context) but must not change it:
 * within one step the discrete state is frozen. */
typedef void (*gait_force_fn)(void *ctx, const gait_model *m, const gait_data *d,
                              double t, const double *q, const double *qd, double *tau);

/* Event functions of a controller: fills g[0..nguard-1].  An event fires when
 * g_i goes from negative to non-negative; the integrator locates the instant
 * within the step.  Inactive guards return a negative constant. */
typedef void (*gait_guard_fn)(void *ctx, const gait_model *m, const gait_data *d,
                              double t, const double *q, const double *qd, double *g);

/* Called at the located instant for each guard that fired. */
typedef void (*gait_event_fn)(void *ctx, const gait_model *m, gait_data *d, int which);

/* Called when foot f touches down (down = 1) or lifts off (down = 0). */
typedef void (*gait_contact_fn)(void *ctx, const gait_model *m, gait_data *d, int foot, int down);

/* The lane sets of a batch (gait_batch_isa names them): the width and
 * the instruction set its arithmetic is compiled for. */
typedef enum {
    GAIT_LANES_PORTABLE2,     /* 2 lanes, the build's own instructions */
    GAIT_LANES_AVX2_2,        /* 2 lanes, AVX2 and FMA */
    GAIT_LANES_AVX2_4,        /* 4 lanes, AVX2 and FMA */
    GAIT_LANES_AVX512_8,      /* 8 lanes, AVX-512 */
} gait_lanes_isa;

/* A controller's force written once over the lanes of a batch: each
 * lane's forces bit for bit those of its force callback.  prepare reads
 * the lanes' contexts and discrete states (fixed within a step) into
 * block (bytes long, 64-byte aligned) at a step's start: lanes
 * 0..nl-1, the others of the width repeating lane 0.  force then gives
 * the joint forces at one stage: q, qd and act are nq vectors of the
 * width's lanes each (coordinate i's lanes at [i * width]), act written
 * whole (0 where the controller adds nothing); with report (not NULL)
 * also one number per lane that the controller reports at that state
 * (the built-in ones: their actuators' positive power), which a batch
 * takes at a batched step's end (gait_batch_report). */
typedef struct gait_lane_force {
    size_t bytes;
    void (*prepare)(void *const *ctx, const gait_model *m, gait_data *const *d, int nl, int width, void *block);
    void (*force)(gait_lanes_isa isa, const gait_model *m, const void *block, const double *q,
                  const double *qd, double *act, double *report);
} gait_lane_force;

typedef struct gait_control {
    void *ctx;
    gait_force_fn force;      /* may be NULL: no actuation */
    int nguard;
    gait_guard_fn guard;
    gait_event_fn event;
    gait_contact_fn contact;  /* may be NULL */
    /* 1: force and guard read only their arguments and the discrete state
     * of d (contacts, stiffnesses, ground, their context), never its
     * workspace (gait_eval_*), so a batch may call them on its own lanes'
     * stage states; 0: a batch steps this data by the scalar step. */
    int batchable;
    /* NULL, or the same force over a batch's lanes: lanes that share it
     * are given their forces by one call per stage. */
    const gait_lane_force *lanes;
} gait_control;

typedef enum { GAIT_RK4, GAIT_ADAPTIVE } gait_integrator;

/* Per-foot contact state. */
typedef struct gait_contact {
    int active;               /* in contact with the ground */
    double anchor;            /* x of the horizontal spring's anchor */
    double force[2];          /* ground reaction at the last evaluation, N */
    double touchdown_time;    /* time of the last touchdown */
    double liftoff_time;      /* time of the last lift-off */
    int events;               /* touchdowns so far */
    int ghost;                /* 1: the foot passes through the ground (set by a
                                 controller for swinging feet) */
} gait_contact;

struct gait_data {
    const gait_model *m;
    double t;
    double *q, *qd;           /* nq each: the state */
    double *qdd;              /* nq: accelerations at the last evaluation */
    double *tau;              /* nq: joint forces of the last evaluation (actuation + passive) */
    gait_ground ground;       /* may be changed during a run */
    double *stiffness;        /* nbody: joint spring stiffness in force, the
                                 model's after a reset; a search varies limb
                                 stiffness here without rebuilding the model */
    gait_contact *contact;    /* nfoot */
    gait_control control;
    gait_integrator integrator;
    double dt;                /* fixed step, or the adaptive integrator's largest step */
    double tolerance;         /* adaptive integrator's relative and absolute tolerance */
    const volatile sig_atomic_t *interrupt;  /* checked in long loops; may be NULL */
    long steps, evaluations, events;         /* counters */
    /* J: work done on the bodies by every force but gravity (joint
     * actuation, springs and dampers; ground forces) since the reset,
     * integrated by RK4 with the state (the same stages, so to the same
     * order); NaN once the adaptive integrator has stepped.  Kinetic plus
     * gravitational energy changes by exactly this much. */
    double work_done;
    void *work;               /* private workspace of the dynamics and integrators */
};

/* Allocates data on m with the default state, the model's ground, RK4 at
 * GAIT_DEFAULT_DT.  Returns NULL if memory runs out. */
gait_data *gait_data_new(const gait_model *m);
void gait_data_free(gait_data *d);

/* Restores time 0, the default state, the model's ground, no contacts. */
void gait_data_reset(gait_data *d);

/* Copies the state (t, q, qd, contacts, ground) of src into dst (same model). */
void gait_data_copy_state(gait_data *dst, const gait_data *src);

/* ------------------------------------------------------------------------
 * Batches (engine/batch.c): many data of one model stepped together
 * ---------------------------------------------------------------------- */

/* A batch steps many data of one model at once, one lane of a vector each
 * (8 with AVX-512, 4 with AVX2, 2 otherwise), and each lane exactly as
 * gait_step and gait_advance step it alone: the same state, time,
 * counters and work to the last bit, however the data are grouped.  A
 * controller's force is called per lane at each stage (or, for lanes
 * that share a control.lanes, once over them), its guards per lane at
 * the step's ends (control.batchable; else the lane goes scalar).  A lane the vectors do not take (the adaptive integrator, a
 * step that crosses an event or settles a contact) is stepped by the
 * scalar step for that step.  After a batched step a controlled data's
 * workspace holds its state's kinematics, as after gait_step; a passive
 * one's does not (gait_kinematics computes them).  A batch holds its own
 * workspace: one per thread. */
typedef struct gait_batch gait_batch;

/* The widths (lanes) this processor runs bit-identically to the scalar
 * step, widest first, into widths[0..max-1]; 1 (scalar) is always one.
 * Returns how many. */
int gait_batch_widths(int *widths, int max);

/* A batch on m of the given width (0: the widest), or NULL with a message. */
gait_batch *gait_batch_new(const gait_model *m, int width, char *err, size_t errlen);
void gait_batch_free(gait_batch *b);
int gait_batch_width(const gait_batch *b);
/* The instruction set chosen, e.g. "avx512 (8 lanes, FMA)", and its lane
 * set (what a gait_lane_force is called with). */
const char *gait_batch_isa(const gait_batch *b);
gait_lanes_isa gait_batch_lane_set(const gait_batch *b);
/* Lane steps taken by the vectors and by the scalar step so far, the
 * group steps in which some lanes went each way, and the group steps (one
 * step of the lane arithmetic, up to a width of lanes); any may be NULL. */
void gait_batch_counts(const gait_batch *b, long *batched, long *scalar, long *mixed, long *groups);

/* gait_step on each of d[0..n-1] (distinct data of the batch's model, else
 * GAIT_EINVAL and nothing stepped); rc (may be NULL) gets each one's
 * result.  Returns GAIT_OK or the first error. */
int gait_batch_step(gait_batch *b, gait_data *const *d, int n, int *rc);
/* After gait_batch_step: 1 and *v the report of d[i]'s control.lanes at
 * its new state (gait_lane_force), if the vectors took its step; else 0. */
int gait_batch_report(const gait_batch *b, int i, double *v);
/* gait_advance(m, d[i], t_end) on each; a lane that fails stops there. */
int gait_batch_advance(gait_batch *b, gait_data *const *d, int n, double t_end, int *rc);

/* ------------------------------------------------------------------------
 * Dynamics
 * ---------------------------------------------------------------------- */

/* Forward dynamics at (t, q, qd) with the discrete state of d: fills qdd, the
 * ground forces in d->contact[].force and d->tau.  Uses d's workspace only. */
void gait_forward(const gait_model *m, gait_data *d, double t, const double *q,
                  const double *qd, double *qdd);

/* Forward dynamics with given joint forces tau and no ground, controller or
 * passive elements: qdd = M^-1 (tau - h).  For tests. */
void gait_forward_tau(const gait_model *m, gait_data *d, const double *q,
                      const double *qd, const double *tau, double *qdd);

/* Inverse dynamics (recursive Newton-Euler): the joint forces that produce qdd
 * at (q, qd) with gravity and no ground or passive elements. */
void gait_inverse(const gait_model *m, gait_data *d, const double *q,
                  const double *qd, const double *qdd, double *tau);

/* Joint-space mass matrix, nq x nq row-major (composite rigid bodies). */
void gait_mass_matrix(const gait_model *m, gait_data *d, const double *q, double *M);

/* ------------------------------------------------------------------------
 * Kinematics and diagnostics
 * ---------------------------------------------------------------------- */

/* Computes the kinematics of (q, qd) into d's workspace, for the
 * gait_eval_* accessors below. */
void gait_kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd);

/* Energies of the state of d (t, q, qd, contacts, ground), J.  The
 * diagnostics use d's workspace, hence the non-const d. */
typedef struct gait_energy {
    double kinetic, gravity, springs, ground, total;
} gait_energy;
void gait_energy_of(const gait_model *m, gait_data *d, gait_energy *e);

/* Linear momentum p[0], p[1] and angular momentum p[2] about the world origin. */
void gait_momentum(const gait_model *m, gait_data *d, double p[3]);

/* Centre of mass of the whole tree, and its velocity (vel may be NULL). */
void gait_com(const gait_model *m, gait_data *d, double pos[2], double vel[2]);

/* Kinematics of the state being evaluated, valid inside a force or guard
 * callback (and after gait_forward or any diagnostic): world pose of body b,
 * and world position and velocity of foot f.  No recomputation. */
void gait_eval_body(const gait_data *d, int b, double pos[2], double *cosa, double *sina);
void gait_eval_foot(const gait_data *d, int f, double pos[2], double vel[2]);
/* World centre of mass of body b, and of the whole tree, from the same
 * kinematics (no recomputation, unlike gait_com). */
void gait_eval_body_com(const gait_data *d, int b, double pos[2]);
void gait_eval_com(const gait_model *m, const gait_data *d, double pos[2]);

/* ------------------------------------------------------------------------
 * Integration
 * ---------------------------------------------------------------------- */

/* Advances d by one step of at most d->dt (RK4) or one adaptive step,
 * locating contact and controller events within it.  Returns GAIT_OK,
 * GAIT_EDIVERGED, or GAIT_ENOMEM when the guards' or the adaptive
 * integrator's workspace could not be allocated (first step only). */
int gait_step(const gait_model *m, gait_data *d);

/* The compiled version of the hot functions this processor runs:
 * "x86-64-v3" (AVX2 and FMA), "x86-64", or "single" for a build with one
 * version (GAIT_NO_CLONES, or not x86-64 with glibc).  Runs agree to the
 * last bit only within one class. */
const char *gait_code_class(void);

/* Advances d to time t_end exactly.  Returns GAIT_OK, GAIT_EDIVERGED or
 * GAIT_EINTERRUPTED (d->interrupt raised; d stays consistent). */
int gait_advance(const gait_model *m, gait_data *d, double t_end);

/* ------------------------------------------------------------------------
 * Statistics: power-law fits and trend tests (stats.c, on GSL)
 *
 * Messages name the offending array as "masses" or "values" with indices
 * counted from 1, as the Lua binding shows them to users.
 * ---------------------------------------------------------------------- */

/* y = a M^b fitted by least squares on log-log axes (natural logarithms):
 * ln y = ln a + b ln M. */
typedef struct gait_powerfit {
    double a, b;          /* prefactor (units of y) and exponent */
    double log_a;         /* ln a, the fitted intercept */
    double se_b;          /* standard error of b: sqrt of GSL's cov11 */
    double se_log_a;      /* standard error of ln a: sqrt of cov00 */
    double cov_log_a_b;   /* covariance of ln a and b (cov01) */
    double r2;            /* coefficient of determination on log axes; 1 for
                             a fit with zero residuals, also a constant y */
    double sumsq;         /* residual sum of squares on log axes */
    double level;         /* confidence level of ci_b, e.g. 0.95 */
    double t_crit;        /* Student t quantile at (1 + level) / 2, n - 2 dof */
    double ci_b[2];       /* b -/+ t_crit * se_b */
    int n;                /* number of points */
} gait_powerfit;

/* Fits y = a M^b to n points.  mass[i] and y[i] must be positive and finite,
 * n >= 3, not all masses equal, 0 < level < 1.  residuals (may be NULL)
 * receives the n residuals ln y_i - (ln a + b ln M_i).  Returns GAIT_OK, or
 * GAIT_EINVAL with a message such as "values[3]: expected a positive finite
 * number, got -2" in err; out is then unspecified. */
int gait_fit_power(const double *mass, const double *y, int n, double level,
                   gait_powerfit *out, double *residuals, char *err, size_t errlen);

/* Least-squares trend of a series against its index 0 .. n-1, the test of
 * periodicity over a window of strides. */
typedef struct gait_trend {
    double slope;         /* change per index step */
    double intercept;     /* fitted value at index 0 */
    double se;            /* standard error of the slope */
    double t;             /* slope / se, 0 or +-inf when se is 0 */
    double p;             /* two-sided p-value of slope = 0, n - 2 dof */
    double mean;          /* mean of the series */
    double change;        /* slope * (n - 1): fitted change over the window */
    double rel_change;    /* change / |mean|; 0 if change is 0, inf if only
                             the mean is 0 */
    int n;
} gait_trend;

/* Tests y[0..n-1] (finite, n >= 3) for a linear trend.  A series whose
 * residuals and fitted change are both at rounding level (below 16 machine
 * epsilons of its largest magnitude) has no trend: slope and change are
 * reported as computed but p = 1 and t = 0.  Residuals at rounding level with
 * a real slope (an exact ramp) give p = 0 and t = +-inf.  Returns GAIT_OK or
 * GAIT_EINVAL with a message in err. */
int gait_trend_test(const double *y, int n, gait_trend *out, char *err, size_t errlen);

/* 1 if every one of the ntrend series shows no change: p >= alpha (the trend
 * is not significant) or |rel_change| < rel_tol (significant but negligible,
 * e.g. rel_tol = 1e-3 for 0.1 % of the mean over the window).  A NaN p counts
 * as a change.  0 otherwise; 1 for ntrend = 0. */
int gait_periodic(const gait_trend *tr, int ntrend, double alpha, double rel_tol);

/* ------------------------------------------------------------------------
 * Files (engine/atomic_file.c): the one writer every file gait writes goes through
 * ---------------------------------------------------------------------- */

/* A write replaces path only with the whole new content: a temporary beside
 * the target, created O_CREAT | O_EXCL under an unpredictable name, every
 * write and the close checked, fsync, rename, fsync of the directory.  A
 * symlink is written through (its target replaced, the link kept); an
 * existing target keeps its permission bits.  A failed write leaves the
 * old file as it was and no temporary behind. */
typedef struct gait_write_opts {
    const char *kind;    /* if set, an existing non-empty target must begin with
                            this text (gait's own kind of file)... */
    int force;           /* ...unless force is nonzero */
    const char *format;  /* install: "png", "svg", "gif", "pdf" or "eps": the
                            file is checked to be a whole one; NULL: non-empty */
    long fail_after;     /* tests only: the write fails with ENOSPC after this
                            many bytes (install: the file is cut to it); -1 off */
} gait_write_opts;

void gait_write_defaults(gait_write_opts *o);
/* GAIT_EINVAL for a path that is empty, starts with '|' (gnuplot and popen
 * would run it as a command) or holds a line break. */
int gait_check_output_path(const char *path, char *err, size_t errlen);
/* Writes len bytes of data to path atomically.  GAIT_OK, GAIT_EINVAL (bad
 * path, foreign file) or GAIT_EIO, with a message naming path. */
int gait_write_atomic(const char *path, const void *data, size_t len, const gait_write_opts *o,
                      char *err, size_t errlen);
/* For a file another program writes (gnuplot): creates an empty temporary
 * beside path's target and puts its name in tmp; gait_install_temp then
 * checks it (non-empty; o->format) and renames it over path, or removes
 * it and reports why. */
int gait_reserve_temp(const char *path, char *tmp, size_t tmplen, char *err, size_t errlen);
int gait_install_temp(const char *tmp, const char *path, const gait_write_opts *o, char *err, size_t errlen);

#endif /* GAIT_ENGINE_H */
