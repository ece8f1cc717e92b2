/*
 * analysis/gait_analysis.h: the analysis layer of the gait core: the
 * genetic search, local refinement, the quadruped objective, and limit
 * cycles (shooting, snapshots, the quadruped's return map).  On the
 * quadruped layer.
 */
#ifndef GAIT_ANALYSIS_H
#define GAIT_ANALYSIS_H

#include "quadruped/gait_quadruped.h"

/* ------------------------------------------------------------------------
 * Search (search.c): a real-coded genetic algorithm on POSIX threads
 * ---------------------------------------------------------------------- */

/* Cost of the parameter vector x (n entries, physical units).  ctx is the
 * calling thread's own context: evaluations run in parallel. */
typedef double (*gait_cost_fn)(void *ctx, const double *x, int n);
/* The costs of count candidates x[i n .. i n + n - 1] into costs[i]. */
typedef void (*gait_cost_many_fn)(void *ctx, const double *x, int count, int n, double *costs);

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
    /* Optional: the costs of up to `group` candidates per call, on the
     * threads' contexts (a candidate's cost as cost's, so grouping does
     * not change the search); NULL or group < 2: one at a time. */
    gait_cost_many_fn cost_many;
    int group;
} gait_ga_opts;

/* At most this many evaluation threads (the caller gives a context each). */
#define GAIT_GA_MAX_THREADS 64
/* At most this many candidates per call of cost_many. */
#define GAIT_GA_MAX_GROUP 64

void gait_ga_defaults(gait_ga_opts *o);
/* GAIT_OK, or GAIT_EINVAL naming the first bad option, what it expects and
 * what it got.  gait_ga_run calls it first. */
int gait_ga_validate(const gait_ga_opts *o, char *err, size_t errlen);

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
    double cpu;               /* s: the evaluations' CPU time, every thread's (this process's) */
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
/* GAIT_OK, or GAIT_EINVAL naming the option, what it expects and got. */
int gait_refine_validate(const gait_refine_opts *o, char *err, size_t errlen);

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

/* Where a named parameter lives: a controller parameter of the list
 * (gait_ctrl_param: "gain", "pd.hip", the switch "lengthen", driven by a
 * real-coded search by threshold, on from 0.5), a start value
 * ("start.speed", "start.vy", "start.height") or a limb spring
 * ("fore.stiffness", "hind.stiffness"). */
typedef enum {
    GAIT_PARAM_CONTROL, GAIT_PARAM_START, GAIT_PARAM_FORE_STIFFNESS, GAIT_PARAM_HIND_STIFFNESS
} gait_param_kind;
typedef struct gait_param_ref {
    gait_param_kind kind;
    const gait_param_desc *desc;  /* GAIT_PARAM_CONTROL */
    size_t offset;                /* GAIT_PARAM_START: in gait_start */
} gait_param_ref;

/* GAIT_OK and the reference of a known name, GAIT_EINVAL otherwise. */
int gait_param_lookup(const char *name, gait_param_ref *ref);
/* The same, and "controller_params.<name>": a parameter that controller
 * implementation impl adds (its descriptor, as its gait table holds it). */
int gait_param_lookup_impl(const char *name, const gait_ctrl_impl *impl, gait_param_ref *ref);
/* The k-th known name (from 0: the controller's, then the others), NULL
 * past the last: for listings. */
const char *gait_param_name(int k);

#define GAIT_MAX_PARAMS 32

/* Hosts of a controller decided outside the core (gait_ctrl_actions: one
 * written in Lua).  A host's decisions are not thread-safe (a Lua state
 * each), so every evaluator has its own: gait_evaluator_new asks make for
 * one, on the thread that calls it, and gait_evaluator_free gives it back
 * to drop (which may come after ctx is gone: it gets the host alone).
 * make returns NULL with a message in err when it cannot. */
typedef struct gait_host_factory {
    void *ctx;
    const gait_action_host *(*make)(void *ctx, char *err, size_t errlen);
    void (*drop)(const gait_action_host *host);
} gait_host_factory;

typedef struct gait_objective {
    const gait_model *m;              /* the quadruped, shared by all evaluators */
    gait_ctrl_params base;            /* parameters not searched */
    gait_start start;
    double fore_stiffness, hind_stiffness;  /* N/m, limb springs not searched */
    int n;                            /* searched parameters */
    gait_param_ref ref[GAIT_MAX_PARAMS];
    gait_measured_opts measure;       /* the run and its judgement: strides, settle,
                                         dt, pitch limit, ... (gait_run_measured) */
    double target_speed;              /* m/s; 0: no speed term */
    double target_k_leg;              /* N/m; 0: no k_leg term (always none in the gallop) */
    double w_speed, w_k_leg;          /* weights of the squared relative errors */
    int stability;                    /* 1: certify periodic valid candidates by their
                                         limit cycle's Floquet multipliers (gait_cycle_find) */
    int strict;                       /* 1: steer toward the strict acceptance with margins
                                         (gait_strict_aims; doc/measures.md) */
    int cycle_threads;                /* threads of that certificate's maps (0 or 1: one;
                                         more where evaluations themselves run one at a time;
                                         one with a host) */
    const volatile sig_atomic_t *interrupt;
    /* The controller every candidate runs: NULL, the built-in one of
     * base.gait; with hosts, their implementation (gait_ctrl_actions'). */
    const gait_ctrl_impl *impl;
    const gait_host_factory *hosts;
} gait_objective;

/* What a strict objective aims at: inside the strict acceptance's bounds
 * (gait.acceptance: speed 3 %, trot k_leg 10 %, legs landing within
 * GAIT_LANDING_LENGTH_TOL and GAIT_LANDING_RATE_TOL, a gallop by
 * gait_gallop_rule_defaults, max |multiplier| 0.95) by a margin, so that
 * a candidate the search ends on still passes once the step and the
 * ground change. */
typedef struct gait_strict_aims {
    double speed, k_leg;              /* relative errors: 0.02, 0.07 */
    double length, rate;              /* landing: 0.004 (of L0), 0.008 (sqrt(g L0)) */
    double flight, duty, gap, lag;    /* gallop, fractions of a stride: 0.08, 0.47, 0.07, 0.015 */
    double multiplier;                /* 0.9 */
} gait_strict_aims;

void gait_strict_aims_defaults(gait_strict_aims *a);

/* The parameter set x applied to the objective's base. */
void gait_objective_apply(const gait_objective *o, const double *x, gait_ctrl_params *p,
                          gait_start *s, double *fore_k, double *hind_k);

/* One evaluator per thread: its own data and controller (and host) on the
 * shared model.  NULL with a message in err when out of memory or when the
 * objective's factory cannot make a host. */
typedef struct gait_evaluator gait_evaluator;
gait_evaluator *gait_evaluator_new(const gait_objective *o, char *err, size_t errlen);
void gait_evaluator_free(gait_evaluator *e);

typedef struct gait_evaluation {
    double cost;
    gait_run_status status;
    int strides;              /* completed */
    int periodic, valid;
    double speed, k_leg, variation;   /* k_leg: gait_measures.k_leg, from the body-support
                                         force (src/analysis/objective.c) */
    double margin_cost;       /* strict: what the margins added (0 inside every aim) */
    char reason[160];         /* why the run stopped early, or "" */
    int have_measures;        /* measures holds the run's measures */
    gait_measures measures;
    double max_multiplier;    /* with stability: largest |Floquet multiplier|, NAN if none */
} gait_evaluation;

/* Runs x and scores it.  GAIT_EINVAL (cost 1e6) for a parameter outside its
 * domain, e.g. a negative gain. */
int gait_evaluate(gait_evaluator *e, const double *x, gait_evaluation *out);

/* gait_cost_fn over an evaluator (ctx). */
double gait_objective_cost(void *ctx, const double *x, int n);

/* Evaluators for up to size candidates at once, their runs stepped
 * together on one batch of the given width (0: the widest;
 * gait_run_batch): each candidate's evaluation is gait_evaluate's to the
 * last bit.  One per thread.  NULL with a message in err. */
typedef struct gait_evaluator_group gait_evaluator_group;
gait_evaluator_group *gait_evaluator_group_new(const gait_objective *o, int size, int width, char *err,
                                               size_t errlen);
void gait_evaluator_group_free(gait_evaluator_group *g);
int gait_evaluator_group_size(const gait_evaluator_group *g);
/* gait_evaluate on x[i n .. i n + n - 1] into out[i], i < count <= size;
 * returns GAIT_OK or the first candidate's error. */
int gait_evaluate_group(gait_evaluator_group *g, const double *x, int count, gait_evaluation *out);
/* gait_cost_many_fn over a group (ctx). */
void gait_objective_costs(void *ctx, const double *x, int count, int n, double *costs);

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
/* Pending controller times a section state may hold: every time slot of a
 * held-action controller, or the built-in legs' retractions and clock. */
#define GAIT_SNAP_NTIMER (GAIT_ACT_NSLOT > GAIT_NLEG + 1 ? GAIT_ACT_NSLOT : GAIT_NLEG + 1)

/* A return map evaluated by one worker: ctx is that worker's own state, so
 * workers run in parallel on a shared const model.  Writes P(x) into px and
 * the return time into *period; returns 0, or nonzero when P is undefined at
 * x (a fall, no return, another discrete state), with a reason. */
typedef int (*gait_map_fn)(void *ctx, const double *x, double *px, double *period,
                           char *reason, size_t reasonlen);
/* count maps at once, x and px count x n, each as gait_map_fn's: failed[i]
 * nonzero with its reason at reason + i reasonlen.  Returns GAIT_OK, or an
 * error when it could not map at all. */
typedef int (*gait_map_many_fn)(void *ctx, int count, const double *x, double *px, int *failed,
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
    /* Optional (NULL: map, one at a time): a Jacobian worker's maps in one
     * call on many_ctx[worker], each as map's, so J is the same. */
    gait_map_many_fn map_many;
    void *const *many_ctx;
} gait_shoot_opts;

void gait_shoot_defaults(gait_shoot_opts *o);
/* GAIT_OK, or GAIT_EINVAL naming the option, what it expects and got. */
int gait_shoot_validate(const gait_shoot_opts *o, char *err, size_t errlen);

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
    int ntimer;               /* pending controller times in x, */
    int timer[GAIT_SNAP_NTIMER];  /* as ids in the order they fall due: a held-action
                                 controller's slots, or the built-in legs'
                                 retractions (0..3) and the gallop's clock (4) */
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
    double dt;                /* s (default GAIT_DEFAULT_DT) */
    double pitch_limit;       /* rad: in settling, every map and the checks
                                 (default GAIT_DEFAULT_PITCH_LIMIT) */
    int check_strides;        /* strides run from the fixed point for the validity checks (default 4) */
    double fore_stiffness, hind_stiffness;  /* N/m: limb springs in force (0: the model's),
                                               as a search varies them (gait_data.stiffness) */
    gait_shoot_opts shoot;
    /* The controller's implementation and host (gait_controller_init_impl);
     * NULL: the built-in one of the gait.  A host's decisions are not
     * thread-safe: with a host, shoot.threads must be 1. */
    const gait_ctrl_impl *impl;
    const gait_action_host *host;
    int no_batch;             /* 1: the Jacobian's maps one by one, not in a batch's
                                 lanes (the same multipliers; without a host they batch) */
} gait_cycle_opts;

void gait_cycle_defaults(gait_cycle_opts *o);
/* GAIT_OK, or GAIT_EINVAL naming the field; from_state: Newton starts from
 * a given snapshot (settle may then be 0). */
int gait_cycle_validate(const gait_cycle_opts *o, int from_state, char *err, size_t errlen);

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
                   double pitch_limit, gait_data *d, gait_controller *c, const double *x, double *px,
                   double *period, char *reason, size_t reasonlen);

/* A reference system whose return map is known in closed form: a point mass
 * on a vertical slide under gravity g, bouncing off y = 0 by the rule
 * v+ = sqrt((e^2 - k) v-^2 + 2 g c) (restitution e, then a lift c of energy
 * per weight, less a lift gain k on the height fallen).  Its apex map is
 * h' = (e^2 - k) h + c: fixed point c / (1 - e^2 + k), multipliers e^2 - k
 * and 0 on the section state (y, vy) at the apex; stable for k < 1 + e^2. */
int gait_cycle_hopper(double e, double c, double gain, double g, double dt, double h0,
                      const gait_shoot_opts *o, gait_cycle_result *out, char *err, size_t errlen);

#endif /* GAIT_ANALYSIS_H */
