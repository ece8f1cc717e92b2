/*
 * batch_plan.c: which runs a batch's lanes step, when more runs than
 * lanes share them (gait_batch_advance, gait_run_batch, the certificate's
 * return maps).
 *
 * The lanes go to the runs under way that have taken the fewest steps,
 * chosen again every GAIT__PLAN_SLICE group steps and when a run ends.
 * Filled in the runs' order, the lanes left a search generation's last
 * long runs alone in a narrow lane set for a whole run's length (19 long
 * runs of 24 on 8 lanes: the last 3); kept level, runs of like length end
 * together.  Within a slice a group keeps its lanes, so that its end
 * kinematics serve its next step (gait_batch_step); the change of group,
 * one step that takes its start kinematics again, comes once a slice.
 */
#include <stdlib.h>
#include <string.h>

#include "engine/internal.h"

enum { WAITING, IN_GROUP, ENDED };

int gait__plan_init(gait__batch_plan *p, int cap, int width)
{
    memset(p, 0, sizeof *p);
    const size_t n = cap > 0 ? (size_t)cap : 1;
    p->cap = cap;
    p->width = width;
    p->slot = malloc((size_t)width * sizeof *p->slot);
    p->live = malloc(n * sizeof *p->live);
    p->base = malloc(n * sizeof *p->base);
    p->d = malloc(n * sizeof *p->d);
    p->state = malloc(n);
    if (!p->slot || !p->live || !p->base || !p->d || !p->state) {
        gait__plan_free(p);
        return GAIT_ENOMEM;
    }
    return GAIT_OK;
}

void gait__plan_free(gait__batch_plan *p)
{
    free(p->slot);
    free(p->live);
    free(p->base);
    free(p->d);
    free(p->state);
    memset(p, 0, sizeof *p);
}

void gait__plan_start(gait__batch_plan *p)
{
    p->k = p->nlive = 0;
    p->since = 0;
    p->ended = 0;
    memset(p->state, ENDED, p->cap > 0 ? (size_t)p->cap : 1);   /* none under way yet */
}

void gait__plan_add(gait__batch_plan *p, int i, const gait_data *d)
{
    p->live[p->nlive++] = i;
    p->base[i] = d->steps;
    p->d[i] = d;
    p->state[i] = WAITING;
}

static long stepped(const gait__batch_plan *p, int i) { return p->d[i]->steps - p->base[i]; }

/* The waiting run that has taken the fewest steps (of equals the first in
 * live), or -1. */
static int least_stepped(const gait__batch_plan *p)
{
    int best = -1;
    long fewest = 0;
    for (int j = 0; j < p->nlive; j++) {
        const int i = p->live[j];
        if (p->state[i] != WAITING) continue;
        const long s = stepped(p, i);
        if (best < 0 || s < fewest) { best = i; fewest = s; }
    }
    return best;
}

/* Whether run i is among the first `size` of the runs under way in
 * least_stepped's order. */
static int among_least(const gait__batch_plan *p, int i, int size)
{
    const long si = stepped(p, i);
    int before = 0, past = 0;
    for (int j = 0; j < p->nlive; j++) {
        const int o = p->live[j];
        if (o == i) past = 1;
        else before += past ? stepped(p, o) < si : stepped(p, o) <= si;
    }
    return before < size;
}

int gait__plan_group(gait__batch_plan *p)
{
    if (p->ended) {
        int kept = 0;
        for (int j = 0; j < p->nlive; j++)
            if (p->state[p->live[j]] != ENDED) p->live[kept++] = p->live[j];
        p->nlive = kept;
        p->ended = 0;
    }
    const int W = p->width;
    if (p->since++ % GAIT__PLAN_SLICE == 0 && p->nlive > W) {
        for (int j = 0; j < p->k; j++) {
            const int i = p->slot[j];
            if (i >= 0 && !among_least(p, i, W)) { p->state[i] = WAITING; p->slot[j] = -1; }
        }
    }
    /* empty lanes first, then new ones, take the least stepped waiting */
    for (int j = 0; j < W; j++) {
        if (j < p->k && p->slot[j] >= 0) continue;
        const int i = least_stepped(p);
        if (i < 0) break;
        p->slot[j] = i;
        p->state[i] = IN_GROUP;
        if (j >= p->k) p->k = j + 1;
    }
    /* none waiting: the lanes left close up, in their order */
    int kk = 0;
    for (int j = 0; j < p->k; j++)
        if (p->slot[j] >= 0) p->slot[kk++] = p->slot[j];
    return p->k = kk;
}

int gait__plan_under_way(const gait__batch_plan *p, int i) { return p->state[i] != ENDED; }

void gait__plan_end(gait__batch_plan *p, int j)
{
    p->state[p->slot[j]] = ENDED;
    p->slot[j] = -1;
    p->ended = 1;
}

void gait__plan_stop(gait__batch_plan *p, int i)
{
    for (int j = 0; j < p->k; j++)
        if (p->slot[j] == i) p->slot[j] = -1;
    p->state[i] = ENDED;
    p->ended = 1;
}
