/*
 * internal.h: private declarations shared by the core's files.
 *
 * Spatial vectors are planar (Featherstone's 3-vectors): a motion vector is
 * (omega, vx, vy), a force vector (moment, fx, fy), both expressed in world
 * axes at a reference point o that is fixed for one evaluation (the first
 * root body's origin: keeping o near the animal keeps the inertia terms
 * m |c|^2 small, so nothing is lost to cancellation far down the track).
 */
#ifndef GAIT_INTERNAL_H
#define GAIT_INTERNAL_H

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>

#include "engine/gait_engine.h"

/* The evaluation's hot functions are compiled twice, for any x86-64 and
 * for x86-64-v3 (AVX2, FMA), and the dynamic loader picks the one the
 * processor runs (an ifunc, glibc only): one portable binary, FMA where
 * there is FMA.  The two differ at round-off (FMA rounds once), so a run's
 * last bits depend on the processor.  GCC's vectoriser is kept off them:
 * with AVX2 it packs the planar pairs into wider vectors, and the shuffles
 * lengthened the chain of dependent operations from one body to the next
 * (an 11-rod chain stepped 9 % slower).  -DGAIT_NO_CLONES builds one. */
#if defined(__x86_64__) && defined(__GLIBC__) && defined(__has_attribute) && !defined(GAIT_NO_CLONES)
#if __has_attribute(target_clones)
#define GAIT__HOT_VEC __attribute__((target_clones("default", "arch=x86-64-v3")))
#if defined(__clang__)
#define GAIT__HOT GAIT__HOT_VEC
#else
#define GAIT__HOT __attribute__((target_clones("default", "arch=x86-64-v3"), optimize("no-tree-vectorize")))
#endif
#endif
#endif
#ifndef GAIT__HOT
#define GAIT__HOT
#endif
/* The same clones with the vectoriser left on, for loops over whole state
 * vectors (RK4's stage combinations), where four-wide FMA is the gain. */
#ifndef GAIT__HOT_VEC
#define GAIT__HOT_VEC
#endif

/* Helpers of a cloned function are inlined into each clone, so that they
 * are compiled for its processor (called, they would run the portable
 * code). */
#if defined(__GNUC__)
#define GAIT__INLINE static inline __attribute__((always_inline))
#else
#define GAIT__INLINE static inline
#endif

/* The shortest step a contact may ask for, as a fraction of d->dt. */
#define GAIT__CONTACT_SUBSTEPS_MIN 1e-3

/* Symmetric 3x3 matrix, upper triangle: 00 01 02 11 12 22. */
typedef double gait__sym3[6];

/* Per-body workspace of one evaluation. */
typedef struct gait__bodywork {
    double th;          /* world angle */
    double cs[2];       /* cos, sin of the world angle */
    double p[2];        /* frame origin relative to o */
    double cw[2];       /* centre of mass relative to o */
    double S[3][3];     /* motion subspace columns (nq of them) */
    double v[3];        /* spatial velocity */
    double c[3];        /* velocity-product acceleration (c[0] is always 0) */
    gait__sym3 IA;      /* scratch of the mass matrix */
    double pA[3];       /* scratch of inverse dynamics */
    /* For free joints: U = IA S per column, D the inverse of S^T IA S,
     * u = tau - S^T pA.  For one-coordinate joints what the outward pass
     * needs: U[0] = IA S / D and u[0] = (tau - S^T pA - U.c) / D. */
    double U[3][3];
    gait__sym3 D;
    double u[3];
    double a[3];        /* spatial acceleration */
    double fext[3];     /* external (ground) force */
    /* What the body hands its parent in the inward pass: its articulated
     * inertia and bias seen through the joint.  The parent reads them (its
     * children are listed in gait__work), so nothing has to be zeroed
     * before a pass and sums stay in registers. */
    gait__sym3 Ia;
    double pa[3];
    /* ... scaled: they are Ia / sc and pa / sc (see aba in dynamics.c);
     * rsc = 1 / sc. */
    double sc, rsc;
    /* cos and sin of jk / 16 rad, the world angle to the nearest 1/16 rad
     * (see angle_sincos in dynamics.c): sine-cosine pairs were a large
     * share of an evaluation. */
    double jk, jc, js;
} gait__bodywork;

/* A one-coordinate joint's passive spring and damper, listed once when the
 * data is made so that an evaluation's joint forces are one short loop
 * (the stiffness itself stays in gait_data: a run may change it). */
typedef struct gait__spring {
    int body, qadr;
    double rest, damping;
} gait__spring;

/* Trial steps an event location keeps (gait__work.trial_s): it evaluates
 * about ten, four of them twice (measured over a batched search's 6283
 * located events). */
#define GAIT__TRIALS 8

typedef struct gait__work {
    double o[2];                 /* reference point of the evaluation */
    gait__bodywork *b;           /* nbody */
    /* The tree's children: body i's first child is child[i], the next
     * sibling of body k is child[nbody + k]; -1 ends a list.  Built from
     * the model when the data is made (the model never changes). */
    int *child;
    /* footed[i]: body i carries a foot, so it may feel a ground force
     * (the others' fext stay 0, and the inward pass skips them). */
    unsigned char *footed;
    /* Some foot's body may hold a nonzero fext (see gait__ground_forces);
     * 0 while all are 0 (as allocated). */
    int fext_set;
    gait__spring *spring;        /* nspring: the bodies with one coordinate */
    int nspring;
    /* The coordinates of joints with several (free joints), whose force
     * is the actuation alone: nfreeq of them, listed in freeq. */
    int *freeq;
    int nfreeq;
    double *footp, *footv;       /* 2 nfoot: foot positions (absolute) and velocities */
    double *act;                 /* nq: actuation from the controller */
    /* integrator */
    double *x0, *x1, *xt, *k1, *k2, *k3, *k4;   /* 2 nq each */
    double *g0, *g1, *gs;        /* guards (nfoot + controller's) at step start, end, trial */
    int nguard;
    gsl_root_fsolver *root;
    gsl_odeiv2_system sys;
    gsl_odeiv2_step *ode_step;
    gsl_odeiv2_control *ode_control;
    gsl_odeiv2_evolve *ode_evolve;
    double h_adaptive;           /* adaptive integrator's current step */
    /* The state (q, qd) whose kinematics the workspace holds, when a step
     * left them there: the next step starts from that state and need not
     * compute them again.  Any other kinematics pass clears kin_valid. */
    double *kq;                  /* 2 nq */
    int kin_valid;
    /* The trial steps of the current step's event location (RK4), kept:
     * Brent's method comes back to points it has evaluated (the bracket's
     * ends, the step's whole length first of all), and a trial step from
     * the same start of the same length is the same to the last bit.  Each
     * of the ntrial entries: its length trial_s, its work trial_w, its end
     * state (2 nq) and guards (nguard) in trial_xg; trial_kin: the entry
     * whose kinematics the workspace holds (-1: none). */
    double *trial_xg, trial_s[GAIT__TRIALS], trial_w[GAIT__TRIALS];
    int ntrial, trial_next, trial_kin;
    /* Power of the non-gravity forces at the last evaluation, the four
     * RK4 stages' powers of the current step, and the work of the last
     * trial step (which, when accepted, is added to d->work_done). */
    double power, stage_power[4], trial_work;
} gait__work;

#define GAIT__W(d) ((gait__work *)(d)->work)

/* gait_eval_body, gait_eval_body_com and gait_eval_foot (gait_engine.h),
 * inline for the checks a run makes every step (run.c, policy.c), where
 * the calls were a tenth of the checks' instructions. */
static inline void gait__eval_body(const gait_data *d, int b, double pos[2], double *cosa, double *sina)
{
    const gait__work *w = GAIT__W(d);
    pos[0] = w->b[b].p[0] + w->o[0];
    pos[1] = w->b[b].p[1] + w->o[1];
    if (cosa) *cosa = w->b[b].cs[0];
    if (sina) *sina = w->b[b].cs[1];
}

static inline void gait__eval_body_com(const gait_data *d, int b, double pos[2])
{
    const gait__work *w = GAIT__W(d);
    pos[0] = w->b[b].cw[0] + w->o[0];
    pos[1] = w->b[b].cw[1] + w->o[1];
}

static inline void gait__eval_foot(const gait_data *d, int f, double pos[2], double vel[2])
{
    const gait__work *w = GAIT__W(d);
    if (pos) { pos[0] = w->footp[2 * f]; pos[1] = w->footp[2 * f + 1]; }
    if (vel) { vel[0] = w->footv[2 * f]; vel[1] = w->footv[2 * f + 1]; }
}

int gait__fail(char *err, size_t errlen, const char *fmt, ...);

/* Positions and velocities of every body and foot into the workspace. */
void gait__kinematics(const gait_model *m, gait_data *d, const double *q, const double *qd);

/* gait_forward without the kinematics pass: the workspace already holds
 * the kinematics of (q, qd). */
void gait__forward_at(const gait_model *m, gait_data *d, double t, const double *q,
                      const double *qd, double *qdd);

/* gait_forward for an RK4 stage: the feet not in contact are left out of
 * the kinematics unless a controller (which may read them) is set. */
void gait__forward_stage(const gait_model *m, gait_data *d, double t, const double *q,
                         const double *qd, double *qdd);

/* Ground reaction forces of the feet in contact, from the workspace
 * kinematics; writes d->contact[].force and adds to the bodies' fext. */
void gait__ground_forces(const gait_model *m, gait_data *d);

/* One foot's share of gait__ground_forces: its force into c->force, and
 * added to fe (a body's fext) as a spatial force at o. */
void gait__ground_force_one(const gait_ground *g, gait_contact *c, const double p[2],
                            const double v[2], const double o[2], double fe[3]);

/* Contact guards: 1 per foot (touchdown or lift-off), from the workspace. */
void gait__ground_guards(const gait_model *m, const gait_data *d, double *g);

/* Applies a contact event of foot f at the current state. */
void gait__ground_event(const gait_model *m, gait_data *d, int f);

/* Re-anchors slipping feet after a step (Coulomb limit). */
void gait__ground_slip(const gait_model *m, gait_data *d);

/* The longest RK4 step that carries the contacts of the feet on the
 * ground (INFINITY when none is), from the workspace kinematics. */
double gait__ground_step_limit(const gait_model *m, const gait_data *d);

/* The same from the foot positions footp (2 nfoot) instead of the workspace. */
double gait__ground_step_limit_at(const gait_model *m, const gait_data *d, const double *footp);

/* One step of at most h from d's state, as gait_advance takes it (t_stop:
 * see integrate.c): the batched step's way back to the scalar one. */
int gait__step(const gait_model *m, gait_data *d, double h, double t_stop);

/* 1 when the evaluation's hot functions (the clone the processor runs)
 * contract a * b + c into one rounding (FMA); the batched step follows. */
int gait__hot_contracts(void);

/* Elastic energy stored in the ground springs. */
double gait__ground_energy(const gait_model *m, const gait_data *d);
/* Kinetic plus gravitational energy from the workspace kinematics (which
 * must be those of d's state, as after a step). */
double gait__motion_energy(const gait_model *m, const gait_data *d);
/* After gait_batch_step: 1, *e gait__motion_energy and com gait_eval_com
 * of d[i]'s new state if the vectors took its step under a controller
 * and computed them there (where the build rounds those functions'
 * products on their own), and top (may be NULL) the largest |qd| of a
 * length and of an angle (gait__runaway_speeds); else 0. */
int gait__batch_energy(const gait_batch *b, int i, double *e, double com[2], double top[2]);
/* bodies (nbody flags) not NULL: from the next gait_batch_step, a
 * controlled lane whose energy gait__batch_energy hands over gets back
 * the poses (angle, cosine and sine, origin, centre of mass) of the
 * flagged bodies alone, the feet as always, and no velocities, which only
 * gait__motion_energy reads after a step: for a caller that takes that
 * energy from the batch and reads no other body (gait_run_batch: the
 * trunk, back, head and upper legs its checks look at).  Writing every
 * body's velocities into each lane's own workspace cost 3 % of a batched
 * search.  The next scalar step of such a lane computes its kinematics
 * again.  NULL: the whole kinematics, as the scalar step leaves them.
 * bodies must outlive the setting; returns the one it replaces. */
const unsigned char *gait__batch_poses_only(gait_batch *b, const unsigned char *bodies);

/* Which runs a batch's lanes step when runs of unlike length share them
 * (batch_plan.c; gait_batch_advance's lanes, gait_run_batch's runs, the
 * certificate's maps): the runs under way that have taken the fewest steps,
 * chosen again every GAIT__PLAN_SLICE group steps and when a run ends; a
 * run that stays keeps its lane.  Use: init (cap runs, the batch's width),
 * start, add each run that is under way with its data, then while
 * gait__plan_group gives k > 0 lanes, step the data of slot[0..k-1] as
 * lanes 0..k-1 and after the step end (gait__plan_end) each lane whose
 * run is done.  gait__plan_under_way: run i was added and has not ended
 * (a caller that stops early ends those itself). */
#define GAIT__PLAN_SLICE 1024

typedef struct gait__batch_plan {
    int cap, width;
    int *slot, k;                /* the group: the run in each lane */
    int *live, nlive;            /* the runs under way (added, not ended) */
    long *base;                  /* cap: each run's d->steps when added */
    const gait_data **d;         /* cap */
    unsigned char *state;        /* cap: waiting, in the group, ended */
    long since;                  /* group steps given */
    int ended;                   /* some run ended since the last group */
} gait__batch_plan;

int gait__plan_init(gait__batch_plan *p, int cap, int width);
void gait__plan_free(gait__batch_plan *p);
void gait__plan_start(gait__batch_plan *p);
void gait__plan_add(gait__batch_plan *p, int i, const gait_data *d);
int gait__plan_group(gait__batch_plan *p);
void gait__plan_end(gait__batch_plan *p, int j);
void gait__plan_stop(gait__batch_plan *p, int i);   /* run i ends, in a lane or waiting */
int gait__plan_under_way(const gait__batch_plan *p, int i);

#endif
