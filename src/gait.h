/*
 * gait.h: the public API of the gait core.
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
#ifndef GAIT_H
#define GAIT_H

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

/* Ground: linear spring-damper per foot, vertical and horizontal; the
 * horizontal spring is anchored where the foot touched down.  A finite
 * friction coefficient bounds the horizontal force (Coulomb); INFINITY
 * leaves it unbounded. */
typedef struct gait_ground {
    int enabled;
    double stiffness;         /* N/m, vertical */
    double damping;           /* N s/m, vertical */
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
} gait_model;

/* Builds and validates a model.  On failure returns NULL and writes a message
 * naming the body and field at fault into err. */
gait_model *gait_model_new(const gait_model_def *def, char *err, size_t errlen);
void gait_model_free(gait_model *m);

/* Index of a body by name, or -1. */
int gait_model_body(const gait_model *m, const char *name);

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

typedef struct gait_control {
    void *ctx;
    gait_force_fn force;      /* may be NULL: no actuation */
    int nguard;
    gait_guard_fn guard;
    gait_event_fn event;
    gait_contact_fn contact;  /* may be NULL */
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
 * 0.4 ms.  Returns NULL if memory runs out. */
gait_data *gait_data_new(const gait_model *m);
void gait_data_free(gait_data *d);

/* Restores time 0, the default state, the model's ground, no contacts. */
void gait_data_reset(gait_data *d);

/* Copies the state (t, q, qd, contacts, ground) of src into dst (same model). */
void gait_data_copy_state(gait_data *dst, const gait_data *src);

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

/* ------------------------------------------------------------------------
 * Integration
 * ---------------------------------------------------------------------- */

/* Advances d by one step of at most d->dt (RK4) or one adaptive step,
 * locating contact and controller events within it.  Returns GAIT_OK or
 * GAIT_EDIVERGED. */
int gait_step(const gait_model *m, gait_data *d);

/* Advances d to time t_end exactly.  Returns GAIT_OK, GAIT_EDIVERGED or
 * GAIT_EINTERRUPTED (d->interrupt raised; d stays consistent). */
int gait_advance(const gait_model *m, gait_data *d, double t_end);

/* ------------------------------------------------------------------------
 * Quadruped control (control.c): the scheme of Herr, Huang & McMahon 2002
 *
 * A state machine per leg: stance (passive leg spring; hip torque drives the
 * foot's tangential speed toward its target), swing (PD of the hip angle
 * and the leg length: shorten for clearance, then lengthen), retraction
 * (started by an internal clock: the leg swings back at a set foot speed
 * until it lands).  Back and neck are passive springs while any foot is on
 * the ground and PD-positioned in the air.  The controller senses joint
 * angles and rates relative to the trunk and foot contact, never pitch.
 * ---------------------------------------------------------------------- */

typedef enum { GAIT_TROT, GAIT_GALLOP } gait_gait;

/* Legs, in the order of the quadruped's feet. */
enum { GAIT_HIND_LEFT, GAIT_HIND_RIGHT, GAIT_FORE_LEFT, GAIT_FORE_RIGHT, GAIT_NLEG };

typedef struct gait_ctrl_params {
    gait_gait gait;
    double fore_target, hind_target;   /* m/s: stance tangential foot speeds */
    double gain;                       /* N s: stance hip and shoulder torque per m/s */
    int foot_speed_rest;               /* measured foot speed from L0 (1) or the current r (0) */
    double hip_target, shoulder_target;/* rad: swing targets relative to the trunk, + forward */
    double back_target, neck_target;   /* rad: aerial targets of the back and neck */
    double swing_length;               /* fraction of L0 held during early swing */
    double lengthen_at;                /* fraction of the hip's way to its target at which
                                          the leg lengthens again (then holds) */
    double lengthen_at_fore;           /* the same for forelegs (gallop); >= 1: at retraction */
    int lengthen_aerial;               /* trot: a swing leg lengthens no earlier than the
                                          aerial phase that ends the other pair's stance */
    double retract_speed;              /* aerial retraction foot speed / stance target */
    double delay;                      /* s: trot, retraction after the aerial phase begins;
                                          gallop, first hind retraction after the start */
    double period;                     /* s: gallop clock period of the first hind leg */
    double fore_delay;                 /* s: gallop, first fore after first hind retraction */
    double pd_hip, pd_shoulder, pd_back, pd_neck, pd_leg;  /* rad/s natural frequencies */
} gait_ctrl_params;

typedef enum { GAIT_LEG_STANCE, GAIT_LEG_SWING, GAIT_LEG_RETRACT } gait_leg_phase;

typedef struct gait_leg_state {
    gait_leg_phase phase;
    int lengthening;          /* swing: lengthening has been triggered */
    double liftoff_angle;     /* hip angle at the last lift-off */
    int touchdowns;           /* touchdowns (while retracting) */
    int bounces;              /* lift-offs ahead of the perpendicular: the foot
                                 bounced and the stance went on */
} gait_leg_state;

/* The indices a controller needs, found by name in a quadruped model. */
typedef struct gait_quad_layout {
    int trunk, front, head;               /* bodies */
    int back_q, neck_q;                   /* coordinates */
    int hip_q[GAIT_NLEG], slide_q[GAIT_NLEG], upper[GAIT_NLEG], lower[GAIT_NLEG];
    double hip_at[GAIT_NLEG][2];          /* hip joint in its trunk's frame */
    double leg_length;                    /* L0: hip to foot at slide 0 */
    double leg_inertia[GAIT_NLEG];        /* leg about its hip at full length, kg m^2 */
    double lower_mass[GAIT_NLEG];
    double back_inertia, neck_inertia;    /* parts beyond the joint, about it */
} gait_quad_layout;

/* A controller: parameters, layout and the state of one run. */
typedef struct gait_controller {
    gait_ctrl_params p;
    gait_quad_layout lay;
    gait_leg_state leg[GAIT_NLEG];
    double t_retract[GAIT_NLEG];  /* scheduled retraction starts, or -1 */
    double t_clock;               /* gallop: next first-hind retraction */
    int armed[GAIT_NLEG];         /* gallop: second leg of a pair waits for the first's crossing */
    int next_pair;                /* trot: pair (0: HL+FR, 1: HR+FL) to retract next */
    long stride_events;           /* touchdowns of the reference leg (hind left) */
    double aerial_start;          /* start of the last aerial phase */
} gait_controller;

/* Finds the quadruped's bodies and coordinates in m (the bodies of
 * gait.quadruped) and computes its gains' inertias.  Returns GAIT_EINVAL with
 * a message naming the missing body or bad parameter. */
int gait_controller_init(gait_controller *c, const gait_model *m, const gait_ctrl_params *p,
                         char *err, size_t errlen);

/* The controller's callbacks (see gait_control); ctx is the controller. */
void gait_controller_force(void *ctx, const gait_model *m, const gait_data *d, double t,
                           const double *q, const double *qd, double *tau);
void gait_controller_guard(void *ctx, const gait_model *m, const gait_data *d, double t,
                           const double *q, const double *qd, double *g);
void gait_controller_event(void *ctx, const gait_model *m, gait_data *d, int which);
void gait_controller_contact(void *ctx, const gait_model *m, gait_data *d, int foot, int down);
int gait_controller_nguard(const gait_controller *c);
/* Installs c's callbacks as d's control. */
void gait_controller_hook(gait_controller *c, gait_data *d);

/* Puts d in the starting state of a run (in the air, trunk level, the first
 * legs to land at their targets) and hooks the controller into d. */
typedef struct gait_start {
    double speed;     /* m/s forward */
    double vy;        /* m/s vertical */
    double height;    /* m: clearance of the lowest foot */
} gait_start;
void gait_controller_start(gait_controller *c, const gait_model *m, gait_data *d,
                           const gait_start *s);

/* ------------------------------------------------------------------------
 * Runs (run.c) and measures (metrics.c)
 * ---------------------------------------------------------------------- */

/* What happened to one leg during one stride (its stance that began in
 * the stride). */
typedef struct gait_leg_record {
    int landed;               /* 1 if it touched down in this stride */
    double touchdown, liftoff;/* s; liftoff < 0 if still on the ground at stride end */
    double contact_time;      /* s */
    double peak_force;        /* N, vertical, this leg */
    double dy;                /* m: centre of mass at touchdown minus its lowest in this stance */
    double angle_touchdown;   /* rad: hip-to-toe line from vertical at touchdown, + forward */
    double excursion;         /* rad: angle swept by the hip-to-toe line during stance */
    double length_touchdown;  /* m: hip-to-foot length at touchdown */
    int retracting;           /* 1 if it landed while retracting (a valid touchdown) */
    double swing_depth;       /* m: how much deeper than at its last lift-off the foot went
                                 below ground in the swing before it (a foot passing through
                                 the ground: the controller lets swing feet through) */
    double touchdown_depth;   /* m: below ground when the contact began (a leg lengthened
                                 into the ground in the air lands inside it) */
    int bounces;              /* lift-offs ahead of the perpendicular during the stance */
} gait_leg_record;

/* One stride: from one touchdown of the reference leg to the next. */
typedef struct gait_stride {
    double t0, t1;            /* s */
    double x0, x1;            /* m: centre of mass */
    double speed;             /* m/s: (x1 - x0) / (t1 - t0) */
    double height;            /* m: highest centre of mass in the stride */
    double pitch;             /* rad: trunk angle at the stride's start */
    double peak_force;        /* N: highest total vertical ground force */
    double aerial_time;       /* s: time with no foot on the ground */
    gait_leg_record leg[GAIT_NLEG];
} gait_stride;

typedef enum { GAIT_RUN_OK, GAIT_RUN_FELL, GAIT_RUN_DIVERGED, GAIT_RUN_INTERRUPTED } gait_run_status;

typedef struct gait_run_opts {
    int strides;              /* strides measured (after settling) */
    int settle;               /* strides run first and not measured */
    double max_time;          /* s: stop (fell: no progress) past this */
    int disturb_stride;       /* from this stride on (1-based; 0: none) ... */
    double disturb_time;      /* ... or from this time (< 0: none) ... */
    double disturb_ground;    /* ... the ground stiffness is multiplied by this */
    double pitch_limit;       /* rad: |trunk pitch| beyond this is a fall */
    double energy_tolerance;  /* the energy balance's bound (GAIT_ENERGY_TOLERANCE;
                                 0 or less: measured, not enforced) */
    /* Optional sampler, called at the start and then every sample_dt s
     * (at the first step end past each sample time); sample_dt = 0: at
     * every step end, event-cut steps included. */
    void (*sample)(void *ctx, const gait_model *m, gait_data *d);
    void *sample_ctx;
    double sample_dt;
} gait_run_opts;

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

/* Fills o with the defaults: 20 strides after 10 settling, 0.8 rad pitch,
 * the energy balance checked at GAIT_ENERGY_TOLERANCE. */
void gait_run_defaults(gait_run_opts *o);

typedef struct gait_run_result {
    gait_run_status status;
    char reason[160];
    double time;              /* s simulated */
    double energy_error;      /* largest |E - E(0) - (W - W(0))| / (peak |E| + gross
                                 work) seen (GAIT_ENERGY_TOLERANCE); NaN: adaptive */
    int nstride;              /* complete strides recorded (settling included) */
    int cap;                  /* capacity of strides[] */
    gait_stride *strides;     /* caller-allocated, cap entries */
} gait_run_result;

/* Runs the controlled quadruped from d's current state (see
 * gait_controller_start) until opts->settle + opts->strides strides are
 * complete or it falls, diverges or is interrupted.  Strides beyond cap are
 * not recorded but still run.  Returns GAIT_OK (the outcome is in r->status)
 * or GAIT_ENOMEM. */
int gait_run(const gait_model *m, gait_data *d, gait_controller *c,
             const gait_run_opts *opts, gait_run_result *r);

/* The paper's measures over strides[first .. first + n - 1]. */
typedef struct gait_measures {
    int n;                    /* strides used */
    double speed;             /* m/s, mean */
    double stride_time, stride_frequency;   /* s, Hz */
    double contact_time;      /* s: mean stance time over all legs */
    double peak_force;        /* N: mean of the strides' peak total vertical force */
    double dy;                /* m: mean stance drop of the centre of mass */
    double theta;             /* rad: asin(u t_c / (2 L0)) */
    double dl;                /* m: dy + L0 (1 - cos theta) */
    double k_leg, k_vert;     /* N/m: F / dl, F / dy */
    double cot;               /* J/(kg m): C0 / (u t_c), C0 = 1.8 J/kg */
    double hind_excursion;    /* rad: mean over hind legs */
    double fore_duty_factor;  /* fraction */
    double force_per_weight;  /* mean single-leg peak vertical force / (M g) */
    double duty_factor[GAIT_NLEG];
    double stance_time[GAIT_NLEG], swing_time[GAIT_NLEG];
    double touchdown_angle[GAIT_NLEG];      /* rad: measured hip-to-toe angle at touchdown */
    double footfall_phase[GAIT_NLEG];       /* touchdown time / stride time, in [0, 1) */
    double aerial_fraction;   /* fraction of the stride with no foot down */
    /* validity */
    int valid;                /* all checks below pass */
    int touchdowns_retracting;/* 1: every touchdown came while retracting */
    int full_length;          /* 1: every leg within 2 % of L0 at touchdown */
    double length_error;      /* the largest |length at touchdown - L0| / L0 */
    double pair_phase;        /* trot: phase of pair B's touchdown in the stride */
    int clearance;            /* 1: no swing foot went more than 0.2 % of L0 deeper than at
                                 its lift-off, and none landed more than 0.2 % of L0 deep */
    double swing_depth, touchdown_depth;    /* m: the largest of the legs' records */
    int distinct_footfalls;   /* gallop: the four mean footfall phases at least 3 % of a stride
                                 apart, and no two feet within 1 % of it in any stride */
    int gallop_order;         /* gallop: footfalls in the order first hind, second hind, first
                                 fore, second fore (a trot, pace or lateral sequence is not) */
    double alternation[3];    /* period-2 amplitude of height, speed and pitch over the
                                 second half of the strides, per mean height, mean speed, 1 rad */
    int period2;              /* 1: an alternation above 0.1 %: a period-2 gait (not valid) */
    int valid_period2;        /* valid but for period2: the verdict when period 2 is asked for */
} gait_measures;

int gait_measure(const gait_stride *s, int n, gait_gait gait, double leg_length, double mass,
                 double gravity, gait_measures *out, char *err, size_t errlen);

/* The paper's periodicity test over n strides: no significant trend
 * (P < alpha, t-test on the slope against stride number) in maximum height,
 * speed or pitch; a significant trend whose change over the window is below
 * rel_tol of the series' scale (mean height, mean speed, 1 rad for pitch)
 * counts as none.  Fills p[3] and change[3] (height, speed, pitch); returns
 * 1 when periodic, 0 when not, -1 when n < 3. */
int gait_periodicity(const gait_stride *s, int n, double alpha, double rel_tol,
                     double p[3], double change[3]);

/* ------------------------------------------------------------------------
 * Search (search.c): a real-coded genetic algorithm on POSIX threads
 * ---------------------------------------------------------------------- */

/* Cost of the parameter vector x (n entries, physical units).  ctx is the
 * calling thread's own context: evaluations run in parallel. */
typedef double (*gait_cost_fn)(void *ctx, const double *x, int n);

typedef struct gait_ga_progress {
    int generation, generations;
    double best, mean;
    long evaluations;
    double elapsed;           /* s */
} gait_ga_progress;

typedef struct gait_ga_opts {
    int n;                    /* parameters */
    const double *lo, *hi;    /* ranges, lo < hi */
    const double *start;      /* optional: individual 1 of generation 1 */
    int population, generations, elite, tournament;
    double crossover;         /* probability a child is a crossover */
    double eta;               /* SBX distribution index */
    double mutation;          /* probability per gene */
    double sigma;             /* mutation s.d., fraction of the range */
    unsigned long seed;
    int threads;              /* evaluation threads (contexts given) */
    double target;            /* stop once the best cost is <= this */
    int stall;                /* stop after this many generations without progress (0: never) */
    int stop_after;           /* stop after running this many generations in this call
                                 (0: no limit); with a checkpoint, resume later */
    const char *checkpoint;   /* file rewritten atomically after each generation, or NULL */
    int resume;               /* continue from the checkpoint */
    const char *tag;          /* identifies the problem; a checkpoint of another is refused */
    int force;                /* replace a checkpoint file that is not a checkpoint */
    long fail_after;          /* tests only: checkpoint writes fail after this many
                                 bytes (gait_write_opts); -1: off */
    const volatile sig_atomic_t *interrupt;
    void (*progress)(void *ctx, const gait_ga_progress *p);
    void *progress_ctx;
    /* A generation shared among `parts` processes running the same search
     * (MPI ranks): this one evaluates the candidates whose index is `part`
     * modulo `parts`, leaves +inf for the others, and share() must replace
     * each +inf by the cost another part found (an element-wise minimum
     * over the parts), so every part ranks the same costs.  Part 0 alone
     * writes the checkpoint.  Default: one part, share NULL. */
    int part, parts;
    void (*share)(void *ctx, double *costs, int count);
    void *share_ctx;
} gait_ga_opts;

void gait_ga_defaults(gait_ga_opts *o);

typedef enum { GAIT_GA_DONE, GAIT_GA_TARGET, GAIT_GA_STALLED, GAIT_GA_INTERRUPTED, GAIT_GA_PAUSED } gait_ga_status;

typedef struct gait_ga_result {
    gait_ga_status status;
    double best_cost;
    double *best;             /* caller-allocated, n */
    double *history;          /* caller-allocated, 3 per generation (best, mean, s.d.), or NULL */
    int history_len;
    int generations;          /* generations complete */
    int resumed_from;         /* first generation run here (0: fresh) */
    long evaluations;
    double wall;              /* s */
} gait_ga_result;

/* Runs the search; ctx[t] is thread t's context for cost.  Returns GAIT_OK
 * (the outcome in res->status), GAIT_EINVAL (bad options, unreadable or
 * foreign checkpoint), GAIT_EIO or GAIT_ENOMEM, with a message in err.
 * A checkpoint is written with gait_write_atomic and held under an
 * exclusive flock of "<checkpoint>.lock" (holding the holder's pid) for
 * the whole call: a second search on it fails with "in use by pid N".  On
 * resume the file must match exactly (magic line, tag, sizes; CRLF line
 * ends are read as LF), every cost be a number (not NaN, not -inf), and
 * the best max(1, elite) individuals' costs recompute to the stored ones. */
int gait_ga_run(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, gait_ga_result *res,
                char *err, size_t errlen);

/* ------------------------------------------------------------------------
 * Local refinement (refine.c): the Nelder-Mead simplex, on GSL, in a box
 * ---------------------------------------------------------------------- */

typedef struct gait_refine_opts {
    int n;                    /* parameters */
    const double *lo, *hi;    /* ranges, lo < hi */
    const double *start;      /* where the simplex starts, inside the ranges */
    double step;              /* first simplex's edge, fraction of each range */
    const double *steps;      /* optional: an edge per parameter instead */
    int max_evaluations;      /* stop once this many costs have been evaluated */
    double tolerance;         /* stop once the simplex is this small (fraction of the ranges) */
    double target;            /* stop once the best cost is <= this */
    const volatile sig_atomic_t *interrupt;
} gait_refine_opts;

void gait_refine_defaults(gait_refine_opts *o);

typedef enum {
    GAIT_REFINE_DONE,         /* the evaluations ran out */
    GAIT_REFINE_TARGET, GAIT_REFINE_CONVERGED, GAIT_REFINE_INTERRUPTED
} gait_refine_status;

typedef struct gait_refine_result {
    gait_refine_status status;
    double best_cost;         /* the lowest cost evaluated inside the ranges (the start's at worst) */
    double start_cost;        /* the start's */
    double *best;             /* caller-allocated, n */
    int iterations;
    long evaluations;
    double wall;              /* s */
} gait_refine_result;

/* Walks the simplex from o->start, one cost evaluation at a time, with ctx
 * the context of cost.  Returns GAIT_OK (the outcome in res->status) or
 * GAIT_EINVAL/GAIT_ENOMEM with a message in err. */
int gait_refine_run(const gait_refine_opts *o, gait_cost_fn cost, void *ctx, gait_refine_result *res,
                    char *err, size_t errlen);

/* ------------------------------------------------------------------------
 * The quadruped objective (objective.c): what the search minimises
 * ---------------------------------------------------------------------- */

/* Where a named parameter lives ("gain", "pd.hip", "start.speed",
 * "fore.stiffness", ...).  A switch is an int flag of the controller that a
 * real-coded search drives by thresholds: on for values >= 0.5 (so a range
 * {0, 1} gives each setting half the genes); "lengthen" is one (on:
 * "aerial"). */
typedef enum {
    GAIT_PARAM_CONTROL, GAIT_PARAM_START, GAIT_PARAM_FORE_STIFFNESS, GAIT_PARAM_HIND_STIFFNESS,
    GAIT_PARAM_SWITCH
} gait_param_kind;
typedef struct gait_param_ref { gait_param_kind kind; size_t offset; } gait_param_ref;

/* GAIT_OK and the reference of a known name, GAIT_EINVAL otherwise. */
int gait_param_lookup(const char *name, gait_param_ref *ref);
/* The k-th known name (from 0), NULL past the last: for listings. */
const char *gait_param_name(int k);

#define GAIT_MAX_PARAMS 32

typedef struct gait_objective {
    const gait_model *m;              /* the quadruped, shared by all evaluators */
    gait_ctrl_params base;            /* parameters not searched */
    gait_start start;
    double fore_stiffness, hind_stiffness;  /* N/m, limb springs not searched */
    int n;                            /* searched parameters */
    gait_param_ref ref[GAIT_MAX_PARAMS];
    gait_run_opts run;                /* strides, settle, ... */
    double dt;                        /* s */
    double target_speed;              /* m/s; 0: no speed term */
    double target_k_leg;              /* N/m; 0: no k_leg term (always none in the gallop) */
    double w_speed, w_k_leg;          /* weights of the squared relative errors */
    int stability;                    /* 1: certify periodic valid candidates by their
                                         limit cycle's Floquet multipliers (gait_cycle_find) */
    int cycle_threads;                /* threads of that certificate's maps (0 or 1: one;
                                         more where evaluations themselves run one at a time) */
    const volatile sig_atomic_t *interrupt;
} gait_objective;

/* The parameter set x applied to the objective's base. */
void gait_objective_apply(const gait_objective *o, const double *x, gait_ctrl_params *p,
                          gait_start *s, double *fore_k, double *hind_k);

/* One evaluator per thread: its own data and controller on the shared model. */
typedef struct gait_evaluator gait_evaluator;
gait_evaluator *gait_evaluator_new(const gait_objective *o);
void gait_evaluator_free(gait_evaluator *e);

typedef struct gait_evaluation {
    double cost;
    gait_run_status status;
    int strides;              /* completed */
    int periodic, valid;
    double speed, k_leg, variation;
    double max_multiplier;    /* with stability: largest |Floquet multiplier|, NAN if none */
} gait_evaluation;

/* Runs x and scores it.  GAIT_EINVAL (cost 1e6) for a parameter outside its
 * domain, e.g. a negative gain. */
int gait_evaluate(gait_evaluator *e, const double *x, gait_evaluation *out);

/* gait_cost_fn over an evaluator (ctx). */
double gait_objective_cost(void *ctx, const double *x, int n);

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
 * Limit cycles and stability (cycle.c)
 *
 * A Poincare section cuts every stride once; the stride return map P takes
 * the section state x to the next stride's.  A periodic gait is a fixed
 * point x* = P(x*), found by Newton's method on x - P(x) = 0 with a
 * central-difference Jacobian whose columns are evaluated in parallel; the
 * eigenvalues of DP(x*) are the gait's Floquet multipliers.
 * ---------------------------------------------------------------------- */

/* Largest section state and largest nq a snapshot holds. */
#define GAIT_CYCLE_NMAX 64
#define GAIT_SNAP_NQ 32

/* A return map evaluated by one worker: ctx is that worker's own state, so
 * workers run in parallel on a shared const model.  Writes P(x) into px and
 * the return time into *period; returns 0, or nonzero when P is undefined at
 * x (a fall, no return, another discrete state), with a reason. */
typedef int (*gait_map_fn)(void *ctx, const double *x, double *px, double *period,
                           char *reason, size_t reasonlen);

/* How the Jacobian DP of the multipliers is taken at the fixed point:
 * central differences (2n maps, error O(h^2)) are the certificate; a search
 * ranking many candidates can afford one-sided ones (n maps, O(h)). */
typedef enum { GAIT_MULTIPLIERS_CENTRAL, GAIT_MULTIPLIERS_ONE_SIDED } gait_multipliers;

typedef struct gait_shoot_opts {
    int max_iter;             /* Newton iterations (default 30) */
    double tol;               /* relative residual accepted (default 1e-10) */
    double fd_step;           /* finite-difference step, in units of scale (default 1e-6) */
    int threads;              /* workers for the Jacobian, at most the contexts given (default 2) */
    gait_multipliers multipliers;  /* default GAIT_MULTIPLIERS_CENTRAL */
    const volatile sig_atomic_t *interrupt;  /* may be NULL */
} gait_shoot_opts;

void gait_shoot_defaults(gait_shoot_opts *o);

typedef struct gait_cycle_result {
    int found;                /* converged: residual <= tol */
    char reason[200];         /* why not ("" when found) */
    int n;                    /* section state dimension */
    int iterations;           /* Newton iterations taken */
    int jacobians;            /* Jacobians evaluated */
    long evaluations;         /* return map evaluations */
    double residual;          /* |W (P(x) - x)| / |W x|, W = diag(1 / scale) */
    double period;            /* s: return time at x */
    double x[GAIT_CYCLE_NMAX];        /* the fixed point (the last iterate if not found) */
    double scale[GAIT_CYCLE_NMAX];    /* natural unit of each component */
    double jacobian[GAIT_CYCLE_NMAX * GAIT_CYCLE_NMAX];  /* DP(x), n x n row-major */
    int have_multipliers;     /* the Jacobian at x was evaluated */
    double mult_re[GAIT_CYCLE_NMAX], mult_im[GAIT_CYCLE_NMAX], mult_abs[GAIT_CYCLE_NMAX];
                              /* eigenvalues of DP(x), largest modulus first */
    double max_multiplier;    /* largest modulus */
    int stable;               /* every modulus < 1 */
    double wall;              /* s */
} gait_cycle_result;

/* Newton's method on x - P(x) = 0 from x0 (n <= GAIT_CYCLE_NMAX); ctx[0 ..
 * nctx-1] are the workers' contexts, scale[i] > 0 the unit of x[i] (steps
 * and residuals are measured in these units).  Failure to converge is a
 * result (found = 0, a reason), not an error: returns GAIT_OK, or
 * GAIT_EINVAL / GAIT_ENOMEM with a message. */
int gait_shoot(int n, gait_map_fn map, void *const *ctx, int nctx, const double *x0,
               const double *scale, const gait_shoot_opts *o, gait_cycle_result *out,
               char *err, size_t errlen);

/* Eigenvalues of the n x n row-major matrix J into out's multipliers
 * (GSL's nonsymmetric solver), largest modulus first. */
int gait_cycle_multipliers(int n, const double *J, gait_cycle_result *out);

/* Sections of the quadruped's stride. */
typedef enum {
    GAIT_SECTION_DEFAULT,     /* touchdown for the trot, clock for the gallop */
    GAIT_SECTION_TOUCHDOWN,   /* the reference leg (hind left) lands while retracting */
    GAIT_SECTION_AERIAL,      /* trot: the lift-off that starts the aerial phase after the
                                 reference pair's stance */
    GAIT_SECTION_CLOCK        /* gallop: the first hind leg's retraction starts (clock) */
} gait_section;

/* Everything a run needs to go on from a section: time, continuous state,
 * contacts, ground and the controller (parameters, discrete state and
 * schedule).  The section state x is taken relative to it. */
typedef struct gait_snapshot {
    gait_section section;
    double t;
    int nq;
    double q[GAIT_SNAP_NQ], qd[GAIT_SNAP_NQ];
    gait_contact contact[GAIT_NLEG];
    gait_ground ground;
    gait_controller c;
    int stretch[GAIT_NLEG];   /* 1: this foot's ground-spring stretch is in x */
    int timer[GAIT_NLEG + 1]; /* 1: this pending controller time is in x (legs'
                                 retractions, then the gallop's clock) */
    int n;                    /* section state dimension */
    double period;            /* s: last return time seen (0 if none) */
} gait_snapshot;

/* The section a gait uses by default, and the name of a section. */
gait_section gait_section_resolve(gait_section s, gait_gait g);
const char *gait_section_name(gait_section s);

/* Takes a snapshot of d and c, which must be at the section (just after the
 * event).  Returns GAIT_EINVAL if the model is too large. */
int gait_snapshot_take(gait_snapshot *s, const gait_model *m, const gait_data *d,
                       const gait_controller *c, gait_section section, char *err, size_t errlen);
/* Puts d and c in the snapshot's state and hooks c into d. */
void gait_snapshot_restore(const gait_snapshot *s, const gait_model *m, gait_data *d, gait_controller *c);
/* Section state of the snapshot, and a snapshot with its continuous state
 * replaced by x (the forward position is kept). */
void gait_snapshot_pack(const gait_snapshot *s, const gait_model *m, double *x);
void gait_snapshot_unpack(gait_snapshot *s, const gait_model *m, const double *x);
/* Natural units of the components of x: L0, 1 rad, sqrt(g L0), sqrt(g/L0). */
void gait_snapshot_scale(const gait_snapshot *s, const gait_model *m, double *scale);
/* Label of component i of x ("rear_trunk.y", "rate hind_left.angle", ...). */
void gait_snapshot_label(const gait_snapshot *s, const gait_model *m, int i, char *buf, size_t n);
/* Shifts every time of the snapshot (the state's, the contacts', the
 * controller's schedule) by dt, and moves it forward by dx. */
void gait_snapshot_shift(gait_snapshot *s, const gait_model *m, double dt, double dx);

/* Runs d, c (hooked) to the returns-th next crossing of the section.
 * Returns 0, or nonzero with a reason when the animal falls, the state
 * diverges, no crossing comes within max_time, or *interrupt is raised. */
int gait_run_to_section(const gait_model *m, gait_data *d, gait_controller *c, gait_section s,
                        int returns, double max_time, double pitch_limit,
                        char *reason, size_t reasonlen);

typedef struct gait_cycle_opts {
    gait_section section;
    int settle;               /* returns run from the start before Newton (default 10) */
    int returns;              /* returns per map: 2 finds a period-2 cycle (default 1) */
    double dt;                /* s (default 4e-4) */
    double pitch_limit;       /* rad (default 0.8) */
    int check_strides;        /* strides run from the fixed point for the validity checks (default 4) */
    double fore_stiffness, hind_stiffness;  /* N/m: limb springs in force (0: the model's),
                                               as a search varies them (gait_data.stiffness) */
    gait_shoot_opts shoot;
} gait_cycle_opts;

void gait_cycle_defaults(gait_cycle_opts *o);

/* What gait_cycle_find returns beyond the shooting result. */
typedef struct gait_cycle_orbit {
    gait_snapshot fixed;      /* the fixed point as a full state (time and position 0) */
    int measured;             /* strides run from it for the checks (0: none) */
    gait_measures measures;   /* over those strides: validity, speed, ... */
    char run_reason[160];     /* why the check run stopped early, or "" */
} gait_cycle_orbit;

/* Finds the limit cycle of the quadruped m under parameters p: from start
 * (a snapshot at the section) if given, else from gait_controller_start(st)
 * after o->settle returns.  Threads get their own data and controller. */
int gait_cycle_find(const gait_model *m, const gait_ctrl_params *p, const gait_start *st,
                    const gait_snapshot *start, const gait_cycle_opts *o,
                    gait_cycle_result *out, gait_cycle_orbit *orbit, char *err, size_t errlen);

/* The quadruped's return map at x from snapshot s, on data d and controller
 * c (scratch): P(x) into px.  For checks and tests. */
int gait_cycle_map(const gait_model *m, const gait_snapshot *s, int returns, double dt,
                   gait_data *d, gait_controller *c, const double *x, double *px,
                   double *period, char *reason, size_t reasonlen);

/* A reference system whose return map is known in closed form: a point mass
 * on a vertical slide under gravity g, bouncing off y = 0 by the rule
 * v+ = sqrt(e^2 v-^2 + 2 g c) (restitution e, then a lift c of energy per
 * weight).  Its apex map is h' = e^2 h + c: fixed point c / (1 - e^2),
 * multipliers e^2 and 0 on the section state (y, vy) at the apex. */
int gait_cycle_hopper(double e, double c, double g, double dt, double h0,
                      const gait_shoot_opts *o, gait_cycle_result *out, char *err, size_t errlen);

/* ------------------------------------------------------------------------
 * Files (atomic_file.c): the one writer every file gait writes goes through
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

#endif /* GAIT_H */
