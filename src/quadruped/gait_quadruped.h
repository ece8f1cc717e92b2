/*
 * quadruped/gait_quadruped.h: the quadruped layer of the gait core: the
 * controller of Herr, Huang & McMahon 2002 and its parameter list, runs cut
 * into strides, the paper's measures and the run policy.  On the engine.
 */
#ifndef GAIT_QUADRUPED_H
#define GAIT_QUADRUPED_H

#include "engine/gait_engine.h"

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

/* The controller's parameters, listed once.  This list generates the
 * struct gait_ctrl_params and the descriptor table (gait_ctrl_param) from
 * which the controller's validation, the binding's reader, the animal-file
 * schema (lua/gait/animal.lua), the search's default ranges and the
 * starting sets' scaling all read; doc/parameters.md shows how to add one.
 *
 * X(field, name, type, unit, dimension, domain, off, on, gaits, need,
 *   range, a, b, searched):
 *   type       REAL (double) or SWITCH (int 0/1, written as one of two words)
 *   unit       SI unit as written in docs ("" for pure numbers; a fraction
 *              says of what: "L0", "of swing")
 *   dimension  what it scales with between animals (gait_dimension)
 *   domain     the values a file and a run accept (gait_domain)
 *   off, on    a switch's words for 0 and 1 (0, 0 for a number)
 *   gaits      the gait tables that hold it: TROT, GALLOP or BOTH
 *   need       REQUIRED (a table must give it) or DEFAULT(v): v when left out
 *   range      the search's default range about the present value v:
 *              SCALE {a v, b v}; SHIFT {v + a, v + b} cut to the domain;
 *              UPTO {0, max(a v, b T)}, T = sqrt(L0 / g); NONE (not searched)
 *   searched   the gaits whose default search varies it (BOTH, TROT,
 *              GALLOP or NOGAIT) */
#define GAIT_CTRL_PARAMS(X) \
    /* stance: tangential foot speeds and the hip torque that drives them */ \
    X(fore_target,     "fore_target",     REAL,   "m/s",   SPEED,    POSITIVE,  0, 0,           BOTH,   REQUIRED, SCALE, 0.9, 1.1, BOTH) \
    X(hind_target,     "hind_target",     REAL,   "m/s",   SPEED,    POSITIVE,  0, 0,           BOTH,   REQUIRED, SCALE, 0.9, 1.1, BOTH) \
    X(gain,            "gain",            REAL,   "N s",   GAIN,     NONNEG,    0, 0,           BOTH,   REQUIRED, SCALE, 0.6, 1.6, BOTH) \
    /* measured foot speed from L0 (rest) or the current leg length */ \
    X(foot_speed_rest, "foot_speed",      SWITCH, "",      NONE,     SWITCH,    "current", "rest", BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    /* swing targets relative to the trunk (+ forward), aerial back and neck */ \
    X(hip_target,      "hip_target",      REAL,   "rad",   ANGLE,    ANGLE,     0, 0,           BOTH,   REQUIRED, SHIFT, -0.15, 0.15, BOTH) \
    X(shoulder_target, "shoulder_target", REAL,   "rad",   ANGLE,    ANGLE,     0, 0,           BOTH,   REQUIRED, SHIFT, -0.15, 0.15, BOTH) \
    X(back_target,     "back_target",     REAL,   "rad",   ANGLE,    ANGLE,     0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(neck_target,     "neck_target",     REAL,   "rad",   ANGLE,    ANGLE,     0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    /* fraction of L0 held in early swing; the hip's share of its way at \
     * which the leg lengthens again (forelegs' own in the gallop) */ \
    X(swing_length,    "swing_length",    REAL,   "L0",    FRACTION, FRACTION1, 0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(lengthen_at,     "lengthen_at",     REAL,   "of swing", FRACTION, FRACTION1, 0, 0,           BOTH,   REQUIRED, SHIFT, -0.1, 0.1, BOTH) \
    /* trot: a swing leg lengthens no earlier than the aerial phase */ \
    X(lengthen_aerial, "lengthen",        SWITCH, "",      NONE,     SWITCH,    "swing", "aerial", BOTH,   DEFAULT(0), NONE,  0,   0,   NOGAIT) \
    /* aerial retraction foot speed, per stance target */ \
    X(retract_speed,   "retract_speed",   REAL,   "of stance target", FRACTION, NONNEG,    0, 0,           BOTH,   REQUIRED, SCALE, 0.7, 1.3, BOTH) \
    /* trot: retraction after the aerial phase begins; gallop: the first \
     * hind retraction after the start */ \
    X(delay,           "delay",           REAL,   "s",     TIME,     NONNEG,    0, 0,           BOTH,   REQUIRED, UPTO,  2,   0.1, TROT) \
    /* PD natural frequencies */ \
    X(pd_hip,          "pd.hip",          REAL,   "rad/s", RATE,     POSITIVE,  0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(pd_shoulder,     "pd.shoulder",     REAL,   "rad/s", RATE,     POSITIVE,  0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(pd_back,         "pd.back",         REAL,   "rad/s", RATE,     POSITIVE,  0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(pd_neck,         "pd.neck",         REAL,   "rad/s", RATE,     POSITIVE,  0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    X(pd_leg,          "pd.leg",          REAL,   "rad/s", RATE,     POSITIVE,  0, 0,           BOTH,   REQUIRED, NONE,  0,   0,   NOGAIT) \
    /* gallop: the clock's period, the first fore leg after the first hind */ \
    X(period,          "period",          REAL,   "s",     TIME,     POSITIVE,  0, 0,           GALLOP, REQUIRED, SCALE, 0.8, 1.25, GALLOP) \
    X(fore_delay,      "fore_delay",      REAL,   "s",     TIME,     NONNEG,    0, 0,           GALLOP, REQUIRED, SCALE, 0.7, 1.4, GALLOP) \
    X(lengthen_at_fore, "lengthen_at_fore", REAL, "of fore swing", FRACTION, FRACTION1, 0, 0,           GALLOP, REQUIRED, NONE,  0,   0,   NOGAIT)

#define GAIT__CTYPE_REAL double
#define GAIT__CTYPE_SWITCH int
#define GAIT__FIELD(field, name, type, ...) GAIT__CTYPE_##type field;
/* Parameters a controller implementation may add to the list (its own
 * descriptors, offsets into extra: gait_ctrl_extra_offset). */
#define GAIT_CTRL_NEXTRA 16
typedef struct gait_ctrl_params {
    gait_gait gait;
    GAIT_CTRL_PARAMS(GAIT__FIELD)
    double extra[GAIT_CTRL_NEXTRA];
} gait_ctrl_params;
#undef GAIT__FIELD

/* What a parameter scales with between animals of leg length L0 and mass
 * M (U = sqrt(g L0), T = sqrt(L0 / g)): a speed with U, a time with T, a
 * rate with 1 / T, a gain (N s per m/s) with M U; angles and fractions
 * not at all. */
typedef enum {
    GAIT_DIM_NONE, GAIT_DIM_SPEED, GAIT_DIM_TIME, GAIT_DIM_RATE, GAIT_DIM_GAIN,
    GAIT_DIM_ANGLE, GAIT_DIM_FRACTION
} gait_dimension;

/* The values a parameter accepts. */
typedef enum {
    GAIT_DOMAIN_POSITIVE,     /* (0, inf) */
    GAIT_DOMAIN_NONNEG,       /* [0, inf) */
    GAIT_DOMAIN_FRACTION1,    /* (0, 1] */
    GAIT_DOMAIN_ANGLE,        /* [-pi/2, pi/2] rad */
    GAIT_DOMAIN_SWITCH        /* 0 or 1, written as one of two words */
} gait_domain;

typedef enum { GAIT_RANGE_NONE, GAIT_RANGE_SCALE, GAIT_RANGE_SHIFT, GAIT_RANGE_UPTO } gait_range_kind;

/* Sets of gaits, as bits. */
enum { GAIT_FOR_TROT = 1, GAIT_FOR_GALLOP = 2, GAIT_FOR_BOTH = 3 };

/* One parameter as the table describes it. */
typedef struct gait_param_desc {
    const char *name;         /* as in animal files: "gain", "pd.hip" */
    const char *field;        /* the struct field: "gain", "pd_hip" */
    size_t offset;            /* in gait_ctrl_params */
    int is_switch;            /* an int 0/1 (else a double) */
    const char *off, *on;     /* a switch's words */
    const char *unit;
    gait_dimension dimension;
    gait_domain domain;
    int gaits;                /* GAIT_FOR_*: the gait tables that hold it */
    int required;             /* a table must give it */
    double dflt;              /* its value otherwise */
    gait_range_kind range;
    double range_a, range_b;
    int searched;             /* GAIT_FOR_*: the gaits a default search varies it in */
} gait_param_desc;

/* The k-th controller parameter (from 0), NULL past the last. */
const gait_param_desc *gait_ctrl_param(int k);
int gait_ctrl_nparams(void);
/* The parameter of a name, or NULL. */
const gait_param_desc *gait_ctrl_param_find(const char *name);
/* The domain's bounds and what it expects, in words ("a positive number"). */
void gait_domain_bounds(gait_domain dom, double *lo, double *hi, int *lo_open, int *hi_open);
const char *gait_domain_expect(gait_domain dom);
/* 1 if v lies in the domain (finite). */
int gait_domain_holds(gait_domain dom, double v);
/* p for gait g with every optional parameter at its default and the
 * required ones 0; and the check of every parameter of g against its
 * domain (GAIT_EINVAL naming the parameter, what it expects and got). */
void gait_ctrl_params_defaults(gait_ctrl_params *p, gait_gait g);
int gait_ctrl_params_validate(const gait_ctrl_params *p, char *err, size_t errlen);
/* The value of parameter d in p, as a double (a switch as 0 or 1), and
 * the setting of it. */
double gait_ctrl_param_get(const gait_ctrl_params *p, const gait_param_desc *d);
void gait_ctrl_param_set(gait_ctrl_params *p, const gait_param_desc *d, double v);

/* The offset in gait_ctrl_params of added parameter k (0 ..
 * GAIT_CTRL_NEXTRA - 1): what an added descriptor's offset holds. */
size_t gait_ctrl_extra_offset(int k);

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

/* ------------------------------------------------------------------------
 * Controller implementations (the interface) and held actions (actions.c)
 *
 * A controller implementation is named, declares the parameters it adds
 * to the built-in list (descriptors, like gait_ctrl_param's) and the
 * per-leg numbers it keeps, and supplies callbacks: at the start of a run
 * (after the starting posture is set), at each touchdown and lift-off,
 * for its guards (a scheduled time, a joint angle crossing: the integrator
 * locates where one goes from negative to non-negative and calls event),
 * for the joint forces (and the actuators' positive power), and
 * optionally before each step.  The paper's trot and gallop are two
 * (gait_ctrl_trot, gait_ctrl_gallop); gait_ctrl_actions is the one for
 * controllers decided elsewhere (a Lua function): at each event a host
 * decides one action per joint, held by the C side until the next event.
 * ---------------------------------------------------------------------- */

/* The actuated joints of the quadruped, as actions name them: the hips
 * (hip or shoulder pin) and leg lengths (slides) of legs 0..3, back, neck. */
enum { GAIT_AJ_HIP = 0, GAIT_AJ_LENGTH = GAIT_NLEG, GAIT_AJ_BACK = 2 * GAIT_NLEG, GAIT_AJ_NECK, GAIT_NAJ };

/* One held action on one joint (I the inertia the joint moves, as the
 * built-in laws use, r the leg's length, or L0 with rest):
 *   PASSIVE   nothing: the joint's passive spring alone
 *   TORQUE    a: constant torque (force on a slide)
 *   PD        a: target, b: natural frequency w; the passive spring is
 *             cancelled ("positioned, not springy"): I (w^2 (a - q) - 2 w qd)
 *   SPRING    a: stiffness, b: rest: a (b - q), added to the passive one
 *   SPEED     hips: the paper's stance law, a: target foot speed, b: gain
 *             (N s): -b (a + r qd)
 *   SPEED_AIR hips: a swing at foot speed a, b: natural frequency w:
 *             2 w I (-a / r - qd) */
typedef enum {
    GAIT_ACT_PASSIVE, GAIT_ACT_TORQUE, GAIT_ACT_PD, GAIT_ACT_SPRING, GAIT_ACT_SPEED, GAIT_ACT_SPEED_AIR
} gait_action_kind;

typedef struct gait_action {
    gait_action_kind kind;
    double a, b;
    int rest;                 /* SPEED, SPEED_AIR: r is L0, not the present length */
} gait_action;

/* Scheduled times and angle crossings a held-action controller may ask for. */
#define GAIT_ACT_NSLOT 8
/* Per-leg numbers a controller may keep. */
#define GAIT_CTRL_NSTATE 8

typedef enum { GAIT_EV_START, GAIT_EV_TOUCHDOWN, GAIT_EV_LIFTOFF, GAIT_EV_TIMER, GAIT_EV_CROSS } gait_event_kind;

typedef struct gait_ctrl_event {
    gait_event_kind kind;
    int leg;                  /* touchdown, lift-off: the foot's leg */
    int slot;                 /* timer, crossing: the slot that fired */
    double at;                /* timer: the time it was scheduled for (the event is
                                 located within the step, so d->t is near it, not it) */
} gait_ctrl_event;

typedef struct gait_controller gait_controller;

/* The decisions of a held-action controller, made outside the core.  decide
 * is called at the start and at every event with the controller, whose
 * held actions (act), slots and legs' phases it may change (through
 * gait_action_set_phase for phases); step, if not NULL, before each step,
 * may set step_tau.  Either returns nonzero when it failed: the run then
 * stops with status "error" and the host's reason (why). */
typedef struct gait_action_host {
    void *ctx;
    int (*decide)(void *ctx, gait_controller *c, const gait_model *m, gait_data *d, const gait_ctrl_event *ev);
    int (*step)(void *ctx, gait_controller *c, const gait_model *m, gait_data *d);
    const char *(*why)(void *ctx);
} gait_action_host;

typedef struct gait_ctrl_impl {
    const char *name;
    int nparam;                       /* added parameters, offsets from gait_ctrl_extra_offset */
    const gait_param_desc *param;
    int nstate;                       /* per-leg numbers (at most GAIT_CTRL_NSTATE), in c->state */
    const char *const *state_names;
    void (*start)(gait_controller *c, const gait_model *m, gait_data *d);
    void (*contact)(gait_controller *c, const gait_model *m, gait_data *d, int foot, int down);
    int (*nguard)(const gait_controller *c);
    void (*guard)(const gait_controller *c, const gait_model *m, const gait_data *d, double t,
                  const double *q, const double *qd, double *g);
    void (*event)(gait_controller *c, const gait_model *m, gait_data *d, int which);
    /* tau: the forces added into it (NULL: none); pw: the actuators'
     * positive power added into it (NULL: none), from the same torques.
     * force and guard read q, qd, t and d's discrete state, never d's
     * workspace (gait_eval_*): a batch calls them on its lanes' stage
     * states (gait_control.batchable). */
    void (*force)(const gait_controller *c, const gait_model *m, const gait_data *d,
                  const double *q, const double *qd, double *tau, double *pw);
    void (*step)(gait_controller *c, const gait_model *m, gait_data *d);   /* may be NULL */
    /* Why the run must stop ("controller error: ..."), or NULL; may be NULL. */
    const char *(*failure)(const gait_controller *c);
} gait_ctrl_impl;

extern const gait_ctrl_impl gait_ctrl_trot, gait_ctrl_gallop, gait_ctrl_actions;

/* The held actions, slots and failure of a gait_ctrl_actions controller. */
typedef struct gait_action_state {
    gait_action act[GAIT_NAJ];
    double step_tau[GAIT_NAJ];        /* set by the host's step; added to the held actions */
    double at[GAIT_ACT_NSLOT];        /* scheduled times, or -1 */
    int cross_joint[GAIT_ACT_NSLOT];  /* GAIT_AJ_* whose coordinate is watched */
    int cross_dir[GAIT_ACT_NSLOT];    /* +1: rising through the angle, -1: falling, 0: off */
    double cross_at[GAIT_ACT_NSLOT];
    int failed;                       /* the host failed: the run stops */
} gait_action_state;

/* A controller: parameters, layout and the state of one run. */
struct gait_controller {
    const gait_ctrl_impl *impl;       /* gait_ctrl_trot, gait_ctrl_gallop, ... */
    const gait_action_host *host;     /* gait_ctrl_actions only */
    gait_ctrl_params p;
    gait_quad_layout lay;
    gait_leg_state leg[GAIT_NLEG];
    double t_retract[GAIT_NLEG];  /* scheduled retraction starts, or -1 */
    double t_clock;               /* gallop: next first-hind retraction */
    int armed[GAIT_NLEG];         /* gallop: second leg of a pair waits for the first's crossing */
    int next_pair;                /* trot: pair (0: HL+FR, 1: HR+FL) to retract next */
    long stride_events;           /* touchdowns of the reference leg (hind left) */
    double aerial_start;          /* start of the last aerial phase */
    double state[GAIT_NLEG][GAIT_CTRL_NSTATE];  /* the implementation's per-leg numbers */
    gait_action_state hold;       /* gait_ctrl_actions */
};

/* Sets leg l's phase as the built-in controllers do: a swing leg's foot
 * passes through the ground (ghost), a retracting one meets it, and a
 * touchdown while retracting counts (touchdowns; hind left: stride_events);
 * a lift-off that keeps the stance counts a bounce. */
void gait_action_set_phase(gait_controller *c, gait_data *d, int l, gait_leg_phase phase);
/* The parameter of a name among the built-in ones and those impl adds. */
const gait_param_desc *gait_ctrl_param_find_impl(const gait_ctrl_impl *impl, const char *name);
/* gait_ctrl_params_validate, and impl's added parameters against their domains. */
int gait_ctrl_params_validate_impl(const gait_ctrl_params *p, const gait_ctrl_impl *impl, char *err, size_t errlen);

/* Finds the quadruped's parts in m by its structure, not by body names
 * (leg l: foot l's sliding lower segment and its pinned parent; the trunk
 * and front trunk: the hind and fore legs' parents; the head: the front
 * trunk's other child) and computes its gains' inertias.  Returns
 * GAIT_EINVAL with a message naming what is missing or the bad parameter. */
int gait_controller_init(gait_controller *c, const gait_model *m, const gait_ctrl_params *p,
                         char *err, size_t errlen);
/* The same for implementation impl (NULL: the built-in one of p->gait);
 * host: gait_ctrl_actions' decisions (NULL for the others). */
int gait_controller_init_impl(gait_controller *c, const gait_model *m, const gait_ctrl_params *p,
                              const gait_ctrl_impl *impl, const gait_action_host *host,
                              char *err, size_t errlen);
/* Before each step: the implementation's step callback, if any. */
void gait_controller_prestep(gait_controller *c, const gait_model *m, gait_data *d);
/* Why the run must stop because the controller failed, or NULL. */
const char *gait_controller_failure(const gait_controller *c);

/* The controller's callbacks (see gait_control); ctx is the controller. */
void gait_controller_force(void *ctx, const gait_model *m, const gait_data *d, double t,
                           const double *q, const double *qd, double *tau);
/* The actuators' positive power at d's state: the sum over the actuated
 * joints of max(tau_active omega, 0), tau_active the controller's torque
 * less the part that switches a passive spring (limb, back, neck) off.
 * The passive springs and the ground do no work here (doc/measures.md). */
double gait_controller_positive_power(const gait_controller *c, const gait_model *m, const gait_data *d);
/* The integral of max(P, 0) over a step of length h whose power goes
 * linearly from p0 to p1: exact for a linear P, a zero crossing included. */
double gait_positive_work_step(double p0, double p1, double h);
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
    double peak_force;        /* N: highest body-support force of this leg, the vertical
                                 component of the force along its axis (doc/measures.md) */
    double peak_force_ground; /* N: highest vertical ground force on this foot */
    double dy;                /* m: centre of mass at touchdown minus its lowest in this stance */
    double angle_touchdown;   /* rad: hip-to-toe line from vertical at touchdown, + forward */
    double excursion;         /* rad: angle swept by the hip-to-toe line during stance */
    double length_touchdown;  /* m: hip-to-foot length at touchdown */
    double length_rate_touchdown; /* m/s: its rate at touchdown, + lengthening */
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
    double peak_force;        /* N: highest total body-support force of the stance legs */
    double peak_force_ground; /* N: highest total vertical ground force */
    double aerial_time;       /* s: time with no foot on the ground */
    double positive_work;     /* J: the actuators' positive work in the stride
                                 (gait_controller_positive_power, trapezoid per step) */
    double slide_rate;        /* m/s: the fastest any leg's telescoping joint moved in the
                                 stride, either way (at the steps' ends) */
    gait_leg_record leg[GAIT_NLEG];
} gait_stride;

/* GAIT_RUN_ERROR: the controller failed (a host's callback raised, or
 * returned what it may not); the reason says how. */
typedef enum { GAIT_RUN_OK, GAIT_RUN_FELL, GAIT_RUN_DIVERGED, GAIT_RUN_INTERRUPTED, GAIT_RUN_ERROR } gait_run_status;

/* "ok", "fell", "diverged", "interrupted", "error" ("?" for anything else). */
const char *gait_run_status_name(gait_run_status s);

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

/* Fills o with the defaults (GAIT_DEFAULT_STRIDES after GAIT_DEFAULT_SETTLE,
 * GAIT_DEFAULT_PITCH_LIMIT, the energy balance checked at
 * GAIT_ENERGY_TOLERANCE), and checks o: GAIT_OK, or GAIT_EINVAL with a
 * message naming the field, what it expects and what it got. */
void gait_run_defaults(gait_run_opts *o);
int gait_run_validate(const gait_run_opts *o, char *err, size_t errlen);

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

/* What makes a gallop (doc/measures.md, after Hildebrand 1977): a running
 * gait with every leg's duty factor below duty_max, a flight phase of at
 * least flight_min of every stride, footfalls in the order first hind,
 * second hind, first fore, second fore, the gaps from the second hind to
 * the first fore and from the second fore to the next first hind at least
 * gap_min of a stride, the lags within the hind and the fore pair at least
 * lag_min.  Fractions of a stride, judged in every stride. */
typedef struct gait_gallop_rule {
    double duty_max, flight_min, gap_min, lag_min;
} gait_gallop_rule;

/* The rule above: 0.5, 0.05, 0.05, 0.01. */
void gait_gallop_rule_defaults(gait_gallop_rule *r);

/* The verdict, with the worst stride's value of each quantity. */
typedef struct gait_gallop_class {
    int gallop;               /* all of the following */
    int running, flight, order, gaps, lags;
    double duty_max;          /* largest duty factor of any leg in any stride */
    double flight_min;        /* shortest flight, fraction of its stride */
    double gap_min;           /* smallest of the two gaps */
    double lag_min;           /* smallest of the two lags */
} gait_gallop_class;

/* Classifies the footfalls of strides s[0 .. n-1] (n >= 1), each starting
 * at the first hind's touchdown (GAIT_HIND_LEFT; second hind GAIT_HIND_RIGHT,
 * first fore GAIT_FORE_LEFT, second fore GAIT_FORE_RIGHT).  A stride where
 * a leg did not land is no gallop; a stance that had not ended when the
 * strides did has no duty factor. */
void gait_classify_gallop(const gait_stride *s, int n, const gait_gallop_rule *rule, gait_gallop_class *out);

/* How a leg must land (doc/measures.md): within length_tol of L0 and not
 * lengthening faster than rate_tol sqrt(g L0): 0.005 and 0.01. */
#define GAIT_LANDING_LENGTH_TOL 0.005
#define GAIT_LANDING_RATE_TOL 0.01

/* The paper's measures over strides[first .. first + n - 1]. */
typedef struct gait_measures {
    int n;                    /* strides used */
    double speed;             /* m/s, mean */
    double stride_time, stride_frequency;   /* s, Hz */
    double contact_time;      /* s: mean stance time over all legs */
    double peak_force;        /* N: mean of the strides' peak total body-support force */
    double peak_force_ground; /* N: mean of the strides' peak total vertical ground force */
    double dy;                /* m: mean stance drop of the centre of mass */
    double theta;             /* rad: asin(u t_c / (2 L0)) */
    double dl;                /* m: dy + L0 (1 - cos theta) */
    double k_leg, k_vert;     /* N/m: F / dl, F / dy, F the body-support peak */
    double k_leg_ground, k_vert_ground;     /* N/m: the same from the ground-force peak */
    double cot;               /* J/(kg m): C0 / (u t_c), C0 = 1.8 J/kg */
    double positive_work;     /* J: mean actuators' positive work per stride */
    double cot_work;          /* J/(kg m): summed positive work / (efficiency M distance) */
    double hind_excursion;    /* rad: mean over hind legs */
    double fore_duty_factor;  /* fraction */
    double force_per_weight;  /* mean single-leg peak body-support force / (M g) */
    double force_per_weight_ground;         /* the same of the ground force */
    double duty_factor[GAIT_NLEG];
    double stance_time[GAIT_NLEG], swing_time[GAIT_NLEG];
    double touchdown_angle[GAIT_NLEG];      /* rad: measured hip-to-toe angle at touchdown */
    double footfall_phase[GAIT_NLEG];       /* touchdown time / stride time, in [0, 1) */
    double aerial_fraction;   /* fraction of the stride with no foot down */
    double slide_rate_max;    /* the largest stride slide_rate, in sqrt(g L0): how fast the
                                 legs telescope against the running speed's scale */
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
    /* The stricter judgement (doc/measures.md): legs land at full length
     * and not lengthening, and a gallop is a gallop by gait_classify_gallop. */
    int landing;              /* every touchdown within the GAIT_LANDING_* bounds */
    double length_rate_max;   /* the largest leg-length rate at touchdown, per sqrt(g L0) */
    gait_gallop_class gallop; /* gallop only (zero in the trot) */
    int valid_strict;         /* valid, landing and, in the gallop, gallop.gallop */
} gait_measures;

/* efficiency: the muscles', turning positive work into metabolic cost
 * (GAIT_DEFAULT_EFFICIENCY), in (0, 1]. */
int gait_measure(const gait_stride *s, int n, gait_gait gait, double leg_length, double mass,
                 double gravity, double efficiency, gait_measures *out, char *err, size_t errlen);

/* The measured metabolic cost of transport of Taylor, Heglund & Maloiy
 * (1982), J/(kg m): 10.7 M^-0.316 + 6.03 M^-0.303 / u, mass M in kg and
 * speed u in m/s, both positive and finite (GAIT_EINVAL otherwise, with
 * the argument named in err). */
int gait_cot_taylor(double mass, double speed, double *cot, char *err, size_t errlen);

/* The paper's periodicity test over n strides: no significant trend
 * (P < alpha, t-test on the slope against stride number) in maximum height,
 * speed or pitch; a significant trend whose change over the window is below
 * rel_tol of the series' scale (mean height, mean speed, 1 rad for pitch)
 * counts as none.  Fills p[3] and change[3] (height, speed, pitch); returns
 * 1 when periodic, 0 when not, -1 when n < 3. */
int gait_periodicity(const gait_stride *s, int n, double alpha, double rel_tol,
                     double p[3], double change[3]);

/* ------------------------------------------------------------------------
 * The run policy (policy.c): run, cut into strides, measure, judge.  The
 * one home of how a run is judged; gait.run, the search objective and the
 * limit-cycle code all call it.
 * ---------------------------------------------------------------------- */

/* The gravity a model's scales are taken at: its own, or
 * GAIT_DEFAULT_GRAVITY when it has none. */
double gait_scale_gravity(const gait_model *m);

/* The natural time unit of the controlled quadruped, sqrt(L0 / g). */
double gait_time_unit(const gait_model *m, const gait_controller *c);

/* Why the animal in d (kinematics current, as after gait_step) has fallen,
 * or NULL: the hip, back, shoulder or head at the ground, a leg squeezed
 * below half its length, the trunk pitched beyond pitch_limit, or a foot
 * on the ground for over 10 time units sqrt(L0/g).  The returned text is
 * static or written into buf. */
const char *gait_fall_reason(const gait_model *m, const gait_data *d, const gait_controller *c,
                             double pitch_limit, char *buf, size_t n);

/* Why the state of d has run away (not finite, or speeds beyond any
 * running: 100 sqrt(g L0) or 1000 sqrt(g / L0)), or NULL.  step_rc is what
 * the step that led there returned. */
const char *gait_runaway_reason(const gait_model *m, const gait_data *d, const gait_controller *c,
                                int step_rc);

/* The energy balance of a run as of its last step (GAIT_ENERGY_TOLERANCE):
 * E motion energy, W the work of the non-gravity forces, gross the sum of
 * each step's |work|.  Off (on = 0) for the adaptive integrator, which
 * does not integrate W. */
typedef struct gait_energy_watch {
    double e0, w0, peak, worst, wlast, gross;
    int on;
} gait_energy_watch;

/* Starts watching d's balance from its present state. */
void gait_energy_watch_start(gait_energy_watch *ew, const gait_model *m, gait_data *d);

/* After a step that returned step_rc: why the balance is broken beyond
 * tol (the reason in buf), or NULL; ew->worst keeps the largest relative
 * error seen.  tol <= 0 measures without judging. */
const char *gait_energy_reason(gait_energy_watch *ew, const gait_model *m, const gait_data *d, int step_rc,
                               double tol, char *buf, size_t n);

typedef struct gait_measured_opts {
    gait_run_opts run;        /* strides, settle, pitch limit, ... */
    double dt;                /* s (GAIT_DEFAULT_DT) */
    gait_integrator integrator;          /* GAIT_RK4 */
    double tolerance;         /* adaptive only (GAIT_DEFAULT_TOLERANCE) */
    double alpha, rel_tol;    /* the periodicity test's (GAIT_PERIODIC_*) */
    double efficiency;        /* cot_work's muscle efficiency (GAIT_DEFAULT_EFFICIENCY) */
} gait_measured_opts;

void gait_measured_defaults(gait_measured_opts *o);
int gait_measured_validate(const gait_measured_opts *o, char *err, size_t errlen);

typedef struct gait_measured {
    gait_run_result run;      /* status, reason, time and the strides (settling included) */
    int first, n;             /* measured: run.strides[first .. first + n - 1] (the strides
                                 after settling, or all of them if the run stopped sooner) */
    int complete;             /* the run is ok and every stride asked for was run */
    int have_measures;        /* measures computed (n >= 1) */
    gait_measures measures;
    int periodicity;          /* gait_periodicity over the measured strides (-1: under 3) */
    double p[3], change[3];   /* its p-values and changes (NAN when not computed) */
    int periodic;             /* complete and periodicity == 1 */
    int valid;                /* measures computed and valid */
} gait_measured;

/* Runs the quadruped from d's current state (set by gait_controller_start
 * or a snapshot, limb springs included) with the integrator of o, then
 * measures and judges it.  strides[0 .. cap - 1] is the caller's buffer
 * (settle + strides + 1 entries hold a whole run).  Returns GAIT_OK (the
 * outcome in r), GAIT_EINVAL for bad options or GAIT_ENOMEM, with a
 * message in err. */
int gait_run_measured(const gait_model *m, gait_data *d, gait_controller *c,
                      const gait_measured_opts *o, gait_stride *strides, int cap,
                      gait_measured *r, char *err, size_t errlen);

#include "quadruped/gait_run.h"  /* the run in pieces, batched runs */

#endif /* GAIT_QUADRUPED_H */
