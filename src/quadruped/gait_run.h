/*
 * gait_run.h: a controlled run in pieces, and many runs of one model in
 * lock-step on one batch (run.c).  Included by gait_quadruped.h.
 */
#ifndef GAIT_RUN_H
#define GAIT_RUN_H

#include "quadruped/gait_quadruped.h"

/* The leg line (dx forward, dy down from the hip to the foot) at an
 * extreme of its angle atan2(dx, dy) over a stance; the angle a, taken
 * when needed (have_a), and r = dx / dy. */
typedef struct gait__leg_extreme {
    double dx, dy, r, a;
    int have_a;
} gait__leg_extreme;

/* A stance in progress: where its record lives and what it has seen. */
typedef struct gait__stance_track {
    int active;
    int stride;              /* index of the stride whose record it fills, -1: none */
    double com_touchdown, com_min;
    gait__leg_extreme angle_min, angle_max;
    double t_touchdown;
} gait__stance_track;

/* One run in progress (its fields are run.c's).  The data's control
 * points at it: it stays in place from gait_run_begin to gait_run_end. */
typedef struct gait_run_state {
    const gait_model *m;
    gait_data *d;
    gait_controller *c;
    const gait_run_opts *o;
    gait_run_result *r;
    int current;             /* stride being recorded, -1 before the first */
    gait__stance_track st[GAIT_NLEG];
    double swing_depth[GAIT_NLEG];    /* deepest below ground of each swinging foot */
    double liftoff_depth[GAIT_NLEG];  /* below ground at its last lift-off: a damped
                                         ground lets go of a rising foot still inside it */
    double t_air;            /* start of the current aerial phase, -1 if on the ground */
    double t_last_stride;
    gait_energy_watch ew;
    int want, disturbed, began_in, done;
    long n;
    double next_sample, power, t_prev;
    double tscale, v_max, w_max;      /* the run's constants of its checks */
    int power_given, energy_given;    /* power_next; energy_next, com_next, top_next: the batch's */
    double power_next, energy_next;   /* positive power, motion energy and centre of */
    double com_next[2];               /* mass at the step's end, and the runaway */
    double top_next[2];               /* check's speeds (gait__runaway_speeds) */
} gait_run_state;

/* gait_run is gait_run_begin, then while the run is not done
 * gait_run_before_step, gait_step and gait_run_after_step with the step's
 * result, then gait_run_end.  begin returns 1 when the run is done before
 * any step (its controller failed as it started), else 0; after_step sets
 * *done and returns GAIT_OK, or GAIT_ENOMEM (the run is then abandoned). */
int gait_run_begin(gait_run_state *s, const gait_model *m, gait_data *d, gait_controller *c,
                   const gait_run_opts *o, gait_run_result *r);
void gait_run_before_step(gait_run_state *s);
int gait_run_after_step(gait_run_state *s, int step_rc, int *done);
void gait_run_end(gait_run_state *s);

/* gait_run on each of d[0..n-1] (distinct data of b's model) with c[i],
 * o and r[i], the runs stepped together by b (gait_batch_step), a run
 * that ends leaving the others: each result bit-identical to gait_run's.
 * Returns GAIT_OK, GAIT_EINVAL (data not of b's model, or one twice) or
 * GAIT_ENOMEM. */
int gait_run_batch(gait_batch *b, const gait_model *m, gait_data *const *d, gait_controller *const *c,
                   const gait_run_opts *o, gait_run_result *const *r, int n);

/* gait_fall_reason at the time unit tscale (gait_time_unit), and
 * gait_runaway_reason with the speed limits of gait__runaway_limits, and
 * gait_energy_reason with the motion energy given (NULL: computed): the
 * same checks, their constants computed once per run. */
const char *gait__fall_reason_at(const gait_model *m, const gait_data *d, const gait_controller *c,
                                 double pitch_limit, double tscale, char *buf, size_t n);
const char *gait__energy_reason_at(gait_energy_watch *ew, const gait_model *m, const gait_data *d, int step_rc,
                                   double tol, const double *given, char *buf, size_t n);
void gait__runaway_limits(const gait_model *m, const gait_controller *c, double *v, double *w);
const char *gait__runaway_reason_at(const gait_model *m, const gait_data *d, int step_rc, double v, double w);
/* The runaway check's speeds, the largest |qd| of a length (top[0]) and
 * of an angle (top[1]) coordinate (gait_model.qangle; a NaN is no speed:
 * a state not finite is the step's own failure), which a batch's lanes
 * hand over too (gait__batch_energy); and the check on them. */
void gait__runaway_speeds(const gait_model *m, const double *qd, double top[2]);
const char *gait__runaway_reason_of(const double top[2], double v, double w);

/* The built-in controllers' force over a batch's lanes (control_lanes.c):
 * for data whose control context is the controller (gait_controller_hook)
 * or a run's state (gait_run_begin).  gait__ctrl_has_lanes: whether c's
 * force is the one they repeat. */
extern const gait_lane_force gait__ctrl_lanes, gait__run_lanes;
int gait__ctrl_has_lanes(const gait_controller *c);

/* gait_run_measured in pieces (policy.c): begin checks o and readies d
 * and r (as gait_run_measured does before its run), judge measures and
 * judges r once its run is over. */
/* gait_run_measured of n runs of one model at once, in the lanes of the
 * batch b (gait_run_batch): d[i] under c[i] into strides[i] (cap records
 * each) and r[i], each as gait_run_measured would run and judge it. */
int gait_run_measured_batch(gait_batch *b, const gait_model *m, gait_data *const *d, gait_controller *const *c,
                            const gait_measured_opts *o, gait_stride *const *strides, int cap,
                            gait_measured *const *r, int n, char *err, size_t errlen);
int gait_run_measured_begin(gait_data *d, const gait_measured_opts *o, gait_stride *strides, int cap,
                            gait_measured *r, char *err, size_t errlen);
void gait_run_measured_judge(const gait_model *m, const gait_controller *c, const gait_measured_opts *o,
                             gait_measured *r);

#endif
