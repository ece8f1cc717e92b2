/*
 * analysis/cycle_internal.h: what the snapshots (snapshot.c) share with the
 * quadruped's return map (return_map.c), not part of the API.
 */
#ifndef GAIT_CYCLE_INTERNAL_H
#define GAIT_CYCLE_INTERNAL_H

#include "analysis/gait_analysis.h"

/* Coordinate of the forward position: the free root's x. */
int gait__forward_q(const gait_controller *c, const gait_model *m);

/* x into d's state (forward position from s), the contacts' anchors from
 * the stretches, and c's timers. */
void gait__unpack_into(const gait_snapshot *s, const gait_model *m, const double *x, gait_data *d,
                       gait_controller *c);

/* The section state of d and c (at the section). */
void gait__pack_from(const gait_snapshot *s, const gait_model *m, gait_data *d, const gait_controller *c,
                     double *x);

#endif
