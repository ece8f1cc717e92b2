/*
 * analysis/search_checkpoint.h: the genetic search's checkpoint file and
 * its lock (search_checkpoint.c), for search.c alone.  Each returns GAIT_OK
 * or an error code with a message in err naming the file.
 */
#ifndef GAIT_SEARCH_CHECKPOINT_H
#define GAIT_SEARCH_CHECKPOINT_H

#include "analysis/gait_analysis.h"

/* Writes generation gen (its population, costs and the history up to it)
 * to o->checkpoint atomically. */
int gait__ga_write_checkpoint(const gait_ga_opts *o, int gen, long evals, const double *pop,
                              const double *cost, const double *hist, char *err, size_t errlen);
/* Refuses a checkpoint path that holds another kind of file, unless
 * o->force (and never when resuming). */
int gait__ga_check_foreign(const gait_ga_opts *o, char *err, size_t errlen);
/* Takes the exclusive lock "<ck>.lock" (its path into path) holding this
 * process's pid; *fd_out keeps it.  The holder unlinks path, then closes. */
int gait__ga_lock_checkpoint(const char *ck, char *path, size_t pathlen, int *fd_out, char *err, size_t errlen);
/* Reads o->checkpoint back: the generation done, the evaluations, the
 * population, its costs and the history; the file must match o exactly. */
int gait__ga_read_checkpoint(const gait_ga_opts *o, int *gen, long *evals, double *pop, double *cost,
                             double *hist, char *err, size_t errlen);

#endif
