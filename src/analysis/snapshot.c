/*
 * snapshot.c: the quadruped's state at a Poincare section (snapshots), and
 * the section state x the return map works on.
 *
* The quadruped's map is built on snapshots: the whole state of a
 * run (data and controller) at a Poincare section.  The discrete state at
 * the section (leg phases, contacts, the clock's schedule) is held fixed
 * from a snapshot of a settled run; the section state x is every coordinate
 * and velocity but the forward position (the ground is flat: P does not
 * depend on it) plus the horizontal ground-spring stretch of each foot that
 * is on the ground at the section and did not land there (the landing
 * foot's stretch is zero by construction), plus the time left on each of
 * the controller's pending timers (scheduled retractions, the gallop's
 * clock; every pending time slot of a held-action controller), in the
 * order they fall due at the section.  The timers are state like any
 * other: at a touchdown section the gallop's clock phase varies from
 * stride to stride, and leaving it out would give the map of another
 * system, whose fixed point drifts against the clock.  A timer the section itself sets (the clock at a clock tick)
 * has a constant row in DP, which adds a zero multiplier and leaves the
 * others as they are.
 *
 * Time: a map evaluation always starts at the snapshot's time, so the
 * controller's scheduled times (absolute) stay consistent with it; a
 * snapshot handed out as a starting state is shifted to t = 0.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/gait_analysis.h"
#include "analysis/cycle_internal.h"
#include "engine/internal.h"

/* Both gaits default to the reference leg's touchdown, the stride boundary
 * of a run: one return is one stride whatever the gait's clock does (the
 * small horse's gallop clock ticks twice a stride, and every other tick
 * falls while the first hind leg stands). */
gait_section gait_section_resolve(gait_section s, gait_gait g)
{
    (void)g;
    return s != GAIT_SECTION_DEFAULT ? s : GAIT_SECTION_TOUCHDOWN;
}

const char *gait_section_name(gait_section s)
{
    switch (s) {
    case GAIT_SECTION_TOUCHDOWN: return "touchdown";
    case GAIT_SECTION_AERIAL: return "aerial";
    case GAIT_SECTION_CLOCK: return "clock";
    default: return "default";
    }
}

/* Coordinate of the forward position: the free root's x. */
int gait__forward_q(const gait_controller *c, const gait_model *m)
{
    return m->body[c->lay.trunk].qadr;
}

/* The controller's pending time of id i (gait_snapshot.timer): a
 * held-action controller's time slot i, or the built-in leg i's scheduled
 * retraction (i < GAIT_NLEG) and the gallop's clock (i == GAIT_NLEG). */
static double *timer_slot(gait_controller *c, int i)
{
    if (c->host) return &c->hold.at[i];
    return i < GAIT_NLEG ? &c->t_retract[i] : &c->t_clock;
}

/* The pending times of c into s, in the order they fall due (ties by id).
 * The order is the section state's, fixed for every return: two
 * controllers that schedule the same times in different slots (the Lua
 * gallop keeps its clock in slot 1, the built-in one after the legs) then
 * have the same section state, component for component, and Newton's
 * arithmetic on it is the same. */
static void take_timers(gait_snapshot *s, const gait_controller *c)
{
    int ids[GAIT_SNAP_NTIMER], n = 0;
    if (c->host) {
        for (int k = 0; k < GAIT_ACT_NSLOT; k++)
            if (c->hold.at[k] >= 0) ids[n++] = k;
    } else {
        for (int l = 0; l < GAIT_NLEG; l++)
            if (c->t_retract[l] >= 0) ids[n++] = l;
        if (c->p.gait == GAIT_GALLOP) ids[n++] = GAIT_NLEG;
    }
    for (int i = 1; i < n; i++) {
        const int id = ids[i];
        const double due = *timer_slot((gait_controller *)c, id);
        int j = i;
        for (; j > 0 && *timer_slot((gait_controller *)c, ids[j - 1]) > due; j--) ids[j] = ids[j - 1];
        ids[j] = id;
    }
    s->ntimer = n;
    memcpy(s->timer, ids, (size_t)n * sizeof *ids);
}

int gait_snapshot_take(gait_snapshot *s, const gait_model *m, const gait_data *d,
                       const gait_controller *c, gait_section section, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (m->nq > GAIT_SNAP_NQ || m->nfoot != GAIT_NLEG)
        return gait__fail(err, errlen, "cycle: model: expected a quadruped with at most %d coordinates", GAIT_SNAP_NQ);
    section = gait_section_resolve(section, c->p.gait);
    if (section == GAIT_SECTION_CLOCK && c->p.gait != GAIT_GALLOP)
        return gait__fail(err, errlen, "section: the clock section is the gallop's (the trot's clock follows the aerial phase)");
    if (section == GAIT_SECTION_AERIAL && c->p.gait != GAIT_TROT)
        return gait__fail(err, errlen, "section: the aerial section is the trot's");
    s->section = section;
    s->t = d->t;
    s->nq = m->nq;
    memcpy(s->q, d->q, (size_t)m->nq * sizeof *s->q);
    memcpy(s->qd, d->qd, (size_t)m->nq * sizeof *s->qd);
    memcpy(s->contact, d->contact, GAIT_NLEG * sizeof *s->contact);
    s->ground = d->ground;
    s->c = *c;
    int n = 2 * m->nq - 1;
    for (int f = 0; f < GAIT_NLEG; f++) {
        /* A foot that lands at the section has no stretch yet. */
        s->stretch[f] = s->contact[f].active && s->contact[f].touchdown_time != d->t;
        n += s->stretch[f];
    }
    take_timers(s, c);
    n += s->ntimer;
    s->n = n;
    if (n > GAIT_CYCLE_NMAX) return gait__fail(err, errlen, "cycle: section state of %d numbers is too large", n);
    return GAIT_OK;
}

void gait_snapshot_restore(const gait_snapshot *s, const gait_model *m, gait_data *d, gait_controller *c)
{
    d->t = s->t;
    memcpy(d->q, s->q, (size_t)m->nq * sizeof *d->q);
    memcpy(d->qd, s->qd, (size_t)m->nq * sizeof *d->qd);
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    d->ground = s->ground;
    *c = s->c;
    gait_controller_hook(c, d);
}


/* The timers' part of a section state, as time left after t. */
static void pack_timers(const gait_snapshot *s, const gait_controller *c, double t, double *x)
{
    for (int i = 0; i < s->ntimer; i++) x[i] = *timer_slot((gait_controller *)c, s->timer[i]) - t;
}

static void unpack_timers(const gait_snapshot *s, gait_controller *c, double t, const double *x)
{
    for (int i = 0; i < s->ntimer; i++) *timer_slot(c, s->timer[i]) = t + x[i];
}

static int ntimers(const gait_snapshot *s) { return s->ntimer; }

/* x into d's state (forward position from s), anchors from the stretches,
 * and c's timers. */
void gait__unpack_into(const gait_snapshot *s, const gait_model *m, const double *x, gait_data *d,
                        gait_controller *c)
{
    const int fx = gait__forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++) d->q[i] = i == fx ? s->q[i] : x[k++];
    for (int i = 0; i < m->nq; i++) d->qd[i] = x[k++];
    gait_kinematics(m, d, d->q, d->qd);
    for (int f = 0; f < GAIT_NLEG; f++) {
        if (!d->contact[f].active) continue;
        double p[2];
        gait_eval_foot(d, f, p, NULL);
        d->contact[f].anchor = p[0] - (s->stretch[f] ? x[k++] : 0);
    }
    unpack_timers(s, c, s->t, x + k);
}

/* The section state of d and c (at the section). */
void gait__pack_from(const gait_snapshot *s, const gait_model *m, gait_data *d, const gait_controller *c, double *x)
{
    const int fx = gait__forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++)
        if (i != fx) x[k++] = d->q[i];
    for (int i = 0; i < m->nq; i++) x[k++] = d->qd[i];
    pack_timers(s, c, d->t, x + s->n - ntimers(s));
    if (k == s->n - ntimers(s)) return;
    gait_kinematics(m, d, d->q, d->qd);
    for (int f = 0; f < GAIT_NLEG; f++) {
        if (!s->stretch[f]) continue;
        double p[2];
        gait_eval_foot(d, f, p, NULL);
        x[k++] = p[0] - d->contact[f].anchor;
    }
}

void gait_snapshot_pack(const gait_snapshot *s, const gait_model *m, double *x)
{
    /* Stretches need the feet's positions: a data in the snapshot's state. */
    gait_data *d = gait_data_new(m);
    if (!d) return;
    d->t = s->t;
    memcpy(d->q, s->q, (size_t)m->nq * sizeof *d->q);
    memcpy(d->qd, s->qd, (size_t)m->nq * sizeof *d->qd);
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    gait__pack_from(s, m, d, &s->c, x);
    gait_data_free(d);
}

void gait_snapshot_unpack(gait_snapshot *s, const gait_model *m, const double *x)
{
    gait_data *d = gait_data_new(m);
    if (!d) return;
    memcpy(d->contact, s->contact, GAIT_NLEG * sizeof *d->contact);
    gait__unpack_into(s, m, x, d, &s->c);
    memcpy(s->q, d->q, (size_t)m->nq * sizeof *s->q);
    memcpy(s->qd, d->qd, (size_t)m->nq * sizeof *s->qd);
    memcpy(s->contact, d->contact, GAIT_NLEG * sizeof *s->contact);
    gait_data_free(d);
}

static int is_angular(const gait_model *m, int qi)
{
    for (int b = 0; b < m->nbody; b++) {
        const gait_body *bd = &m->body[b];
        if (qi < bd->qadr || qi >= bd->qadr + bd->nq) continue;
        return bd->joint == GAIT_JOINT_PIN || (bd->joint == GAIT_JOINT_FREE && qi - bd->qadr == 2);
    }
    return 0;
}

void gait_snapshot_scale(const gait_snapshot *s, const gait_model *m, double *scale)
{
    const double L0 = s->c.lay.leg_length, g = gait_scale_gravity(m);
    const double v = sqrt(g * L0), w = sqrt(g / L0);
    const int fx = gait__forward_q(&s->c, m);
    int k = 0;
    for (int i = 0; i < m->nq; i++)
        if (i != fx) scale[k++] = is_angular(m, i) ? 1 : L0;
    for (int i = 0; i < m->nq; i++) scale[k++] = is_angular(m, i) ? w : v;
    for (; k < s->n - ntimers(s); k++) scale[k] = L0;
    for (; k < s->n; k++) scale[k] = 1 / w;
}

void gait_snapshot_label(const gait_snapshot *s, const gait_model *m, int i, char *buf, size_t n)
{
    static const char *const legs[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};
    const int fx = gait__forward_q(&s->c, m);
    if (i < m->nq - 1) {
        snprintf(buf, n, "%s", m->qname[i < fx ? i : i + 1]);
    } else if (i < 2 * m->nq - 1) {
        snprintf(buf, n, "rate %s", m->qname[i - (m->nq - 1)]);
    } else {
        int k = 2 * m->nq - 1;
        for (int f = 0; f < GAIT_NLEG; f++) {
            if (!s->stretch[f]) continue;
            if (k++ == i) { snprintf(buf, n, "stretch %s", legs[f]); return; }
        }
        for (int j = 0; j < s->ntimer; j++) {
            if (k++ != i) continue;
            const int t = s->timer[j];
            if (s->c.host) snprintf(buf, n, "time to slot %d", t + 1);
            else if (t < GAIT_NLEG) snprintf(buf, n, "time to retraction %s", legs[t]);
            else snprintf(buf, n, "time to clock tick");
            return;
        }
        snprintf(buf, n, "?");
    }
}

void gait_snapshot_shift(gait_snapshot *s, const gait_model *m, double dt, double dx)
{
    s->t += dt;
    s->q[gait__forward_q(&s->c, m)] += dx;
    for (int f = 0; f < GAIT_NLEG; f++) {
        gait_contact *k = &s->contact[f];
        k->anchor += dx;
        k->touchdown_time += dt;
        k->liftoff_time += dt;
    }
    gait_controller *c = &s->c;
    /* Scheduled times are either pending (>= 0) or -1 (none). */
    for (int l = 0; l < GAIT_NLEG; l++)
        if (c->t_retract[l] >= 0) c->t_retract[l] += dt;
    c->t_clock += dt;
    c->aerial_start += dt;
    for (int k = 0; k < GAIT_ACT_NSLOT; k++)
        if (c->hold.at[k] >= 0) c->hold.at[k] += dt;
}

