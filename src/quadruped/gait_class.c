/*
 * gait_class.c: whether recorded strides are a gallop.
 *
 * The definition comes before any fit, from the footfall patterns of the
 * gait literature (Hildebrand 1977, "Analysis of asymmetrical gaits";
 * doc/measures.md): a run (every duty factor below one half), a flight
 * with all four feet off the ground, the hind pair landing before the fore
 * pair with a gap after each pair, so that no diagonal pair lands together
 * (a canter), and the two feet of a pair apart (a half-bound is still a
 * gallop, a bound is not).  Every stride is judged, not the mean: a gait
 * that loses its flight one stride in two is not a gallop.
 */
#include <math.h>

#include "quadruped/gait_quadruped.h"

void gait_gallop_rule_defaults(gait_gallop_rule *r)
{
    r->duty_max = 0.5;
    r->flight_min = 0.05;
    r->gap_min = 0.05;
    r->lag_min = 0.01;
}

void gait_classify_gallop(const gait_stride *s, int n, const gait_gallop_rule *rule, gait_gallop_class *out)
{
    out->duty_max = -INFINITY;
    out->flight_min = out->gap_min = out->lag_min = INFINITY;
    int complete = n >= 1, order = n >= 1;
    for (int i = 0; i < n; i++) {
        const gait_stride *st = &s[i];
        double dur = st->t1 - st->t0;
        double ph[GAIT_NLEG];
        for (int l = 0; l < GAIT_NLEG; l++) {
            const gait_leg_record *lr = &st->leg[l];
            if (!lr->landed || !(dur > 0)) {
                complete = 0;
                ph[l] = NAN;
                continue;
            }
            ph[l] = (lr->touchdown - st->t0) / dur;
            /* A stance still going when the run ended has no duty factor. */
            if (lr->liftoff >= 0) out->duty_max = fmax(out->duty_max, lr->contact_time / dur);
        }
        out->flight_min = fmin(out->flight_min, dur > 0 ? st->aerial_time / dur : 0);
        /* First hind, second hind, first fore, second fore, next first hind. */
        double lag_hind = ph[GAIT_HIND_RIGHT] - ph[GAIT_HIND_LEFT];
        double gap_hind_fore = ph[GAIT_FORE_LEFT] - ph[GAIT_HIND_RIGHT];
        double lag_fore = ph[GAIT_FORE_RIGHT] - ph[GAIT_FORE_LEFT];
        double gap_fore_hind = 1 + ph[GAIT_HIND_LEFT] - ph[GAIT_FORE_RIGHT];
        if (!(lag_hind > 0 && gap_hind_fore > 0 && lag_fore > 0 && gap_fore_hind > 0)) order = 0;
        /* fmin passes over a NaN: a missing footfall is caught by complete. */
        out->gap_min = fmin(out->gap_min, fmin(gap_hind_fore, gap_fore_hind));
        out->lag_min = fmin(out->lag_min, fmin(lag_hind, lag_fore));
    }
    if (!complete) {
        out->duty_max = out->duty_max > -INFINITY ? out->duty_max : NAN;
        if (!(out->gap_min < INFINITY)) out->gap_min = NAN;
        if (!(out->lag_min < INFINITY)) out->lag_min = NAN;
    }
    if (!(out->flight_min < INFINITY)) out->flight_min = NAN;
    out->running = complete && out->duty_max < rule->duty_max;
    out->flight = complete && out->flight_min >= rule->flight_min;
    out->order = complete && order;
    out->gaps = out->order && out->gap_min >= rule->gap_min;
    out->lags = out->order && out->lag_min >= rule->lag_min;
    out->gallop = out->running && out->flight && out->order && out->gaps && out->lags;
}
