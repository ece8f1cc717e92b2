/*
 * metrics.c: the paper's measures from recorded strides, and the checks
 * that a run is the gait it claims to be.
 *
 * Definitions (Herr, Huang & McMahon 2002, "Model outputs"; Farley et al.
 * 1993): F peak vertical ground force, dy stance drop of the centre of mass,
 * t_c contact time of a foot, u mean speed, theta = asin(u t_c / (2 L0)),
 * dl = dy + L0 (1 - cos theta), k_leg = F / dl, k_vert = F / dy,
 * COT = C0 / (u t_c) with C0 = 1.8 J/kg (Kram & Taylor 1990); beside it
 * cot_work = W+ / (efficiency M d), W+ the actuators' positive work over
 * the strides and d the distance they cover.
 */
#include <math.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"

#include "engine/internal.h"

#define C0_COST 1.8          /* J/kg, Kram & Taylor (1990) */
#define TAYLOR_A 10.7        /* J/(kg m) at 1 kg: Taylor, Heglund & Maloiy (1982) */
#define TAYLOR_A_EXP (-0.316)
#define TAYLOR_B 6.03        /* W/kg at 1 kg, the speed-independent part */
#define TAYLOR_B_EXP (-0.303)
#define TWO_PI 6.283185307179586
#define FULL_LENGTH_TOL 0.02 /* a leg within 2 % of L0 at touchdown is at full length */
#define PAIR_PHASE_TOL 0.1   /* trot: pair B lands within 0.1 of half a stride */
#define FOOTFALL_GAP 0.03    /* gallop: footfalls at least 3 % of a stride apart (mean phases) */
#define CLEARANCE_TOL 0.002  /* swing feet within 0.2 % of L0 of the ground (control-notes, fourth experiment) */
#define FOOTFALL_TOGETHER 0.01 /* gallop: two feet landing within 1 % of one stride land together */
#define ALTERNATION_TOL 1e-3 /* odd and even strides within 0.1 %: no period 2 */

/* Circular distance between two phases in [0, 1). */
static double phase_gap(double a, double b)
{
    double d = fabs(a - b);
    d -= floor(d);
    return d > 0.5 ? 1 - d : d;
}

/* The stricter verdict, on top of valid: legs land at full length and not
 * lengthening (a leg that lands short and still extending lands on the
 * ground damper, whose spike then passes for body support), and a gallop
 * has to be one by its footfalls.  The stored gaits are still judged by
 * valid until they are searched again under this one. */
static void judge_strict(const gait_stride *s, int n, gait_gait gait, gait_measures *out)
{
    out->landing = out->length_error <= GAIT_LANDING_LENGTH_TOL && out->length_rate_max <= GAIT_LANDING_RATE_TOL;
    if (gait == GAIT_GALLOP) {
        gait_gallop_rule rule;
        gait_gallop_rule_defaults(&rule);
        gait_classify_gallop(s, n, &rule, &out->gallop);
    }
    out->valid_strict = out->valid && out->landing && (gait != GAIT_GALLOP || out->gallop.gallop);
}

double gait_positive_work_step(double p0, double p1, double h)
{
    if (p0 >= 0 && p1 >= 0) return 0.5 * h * (p0 + p1);
    if (p0 <= 0 && p1 <= 0) return 0;
    /* A zero crossing: the positive triangle of the linear power. */
    double up = fmax(p0, p1);
    return 0.5 * h * up * up / (fabs(p0) + fabs(p1));
}

/* Taylor, Heglund & Maloiy (1982), J. Exp. Biol. 97, 1-21: the metabolic
 * rate of running birds and mammals, E/M = 10.7 M^-0.316 u + 6.03 M^-0.303
 * W/kg (their oxygen fit, 0.533 and 0.300 ml O2 s^-1 kg^-1, at 20.1 J per
 * ml O2), divided by the speed. */
int gait_cot_taylor(double mass, double speed, double *cot, char *err, size_t errlen)
{
    if (!(mass > 0 && isfinite(mass)))
        return gait__fail(err, errlen, "mass: expected a positive mass in kg, got %g", mass);
    if (!(speed > 0 && isfinite(speed)))
        return gait__fail(err, errlen, "speed: expected a positive speed in m/s, got %g", speed);
    *cot = TAYLOR_A * pow(mass, TAYLOR_A_EXP) + TAYLOR_B * pow(mass, TAYLOR_B_EXP) / speed;
    return GAIT_OK;
}

int gait_measure(const gait_stride *s, int n, gait_gait gait, double L0, double mass,
                 double gravity, double efficiency, gait_measures *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (n < 1) return gait__fail(err, errlen, "strides: expected at least 1, got %d", n);
    if (!(L0 > 0) || !(mass > 0) || !(gravity > 0))
        return gait__fail(err, errlen, "measures: expected positive leg length, mass and gravity, got %g, %g, %g",
                          L0, mass, gravity);
    if (!(efficiency > 0 && efficiency <= 1))
        return gait__fail(err, errlen, "efficiency: expected a fraction in (0, 1], got %g", efficiency);
    double speed = 0, T = 0, F = 0, Fg = 0, air = 0, work = 0, dist = 0;
    double stance[GAIT_NLEG] = {0}, angle[GAIT_NLEG] = {0}, exc[GAIT_NLEG] = {0}, peak[GAIT_NLEG] = {0};
    double peak_ground[GAIT_NLEG] = {0};
    double ps[GAIT_NLEG] = {0}, pc[GAIT_NLEG] = {0};
    int nst[GAIT_NLEG] = {0}, nland[GAIT_NLEG] = {0};
    double dy = 0;
    int ndy = 0;
    out->touchdowns_retracting = 1;
    out->full_length = 1;
    out->length_error = 0;
    out->swing_depth = out->touchdown_depth = 0;
    /* The gallop's four footfalls must be distinct in every stride, not
     * only on average: mean phases can stay apart while two legs land
     * together now and then.  A single stride is held to a looser gap than
     * the mean phases: the stored gallops' closest pair (second hind, first
     * fore) comes within 2.7 % of a stride while settling. */
    int distinct_each = 1;
    for (int i = 0; i < n; i++) {
        const gait_stride *st = &s[i];
        double dur = st->t1 - st->t0;
        if (!(dur > 0)) return gait__fail(err, errlen, "strides[%d]: expected t1 > t0, got %g and %g", i + 1, st->t0, st->t1);
        for (int a = 0; a < GAIT_NLEG; a++)
            for (int b = a + 1; b < GAIT_NLEG; b++)
                if (st->leg[a].landed && st->leg[b].landed &&
                    !(phase_gap((st->leg[a].touchdown - st->t0) / dur, (st->leg[b].touchdown - st->t0) / dur) >= FOOTFALL_TOGETHER))
                    distinct_each = 0;
        speed += st->speed;
        work += st->positive_work;
        dist += st->x1 - st->x0;
        T += dur;
        F += st->peak_force;
        Fg += st->peak_force_ground;
        air += st->aerial_time / dur;
        out->slide_rate_max = fmax(out->slide_rate_max, st->slide_rate / sqrt(gravity * L0));
        for (int l = 0; l < GAIT_NLEG; l++) {
            const gait_leg_record *lr = &st->leg[l];
            if (!lr->landed) continue;
            nland[l]++;
            angle[l] += lr->angle_touchdown;
            double ph = TWO_PI * (lr->touchdown - st->t0) / dur;
            ps[l] += sin(ph);
            pc[l] += cos(ph);
            if (!lr->retracting) out->touchdowns_retracting = 0;
            out->length_error = fmax(out->length_error, fabs(lr->length_touchdown - L0) / L0);
            out->length_rate_max = fmax(out->length_rate_max, lr->length_rate_touchdown / sqrt(gravity * L0));
            out->swing_depth = fmax(out->swing_depth, lr->swing_depth);
            out->touchdown_depth = fmax(out->touchdown_depth, lr->touchdown_depth);
            if (lr->liftoff >= 0) {
                stance[l] += lr->contact_time;
                exc[l] += lr->excursion;
                peak[l] += lr->peak_force;
                peak_ground[l] += lr->peak_force_ground;
                dy += lr->dy;
                ndy++;
                nst[l]++;
            }
        }
    }
    out->n = n;
    out->speed = speed / n;
    out->stride_time = T / n;
    out->stride_frequency = 1 / out->stride_time;
    out->peak_force = F / n;
    out->peak_force_ground = Fg / n;
    out->aerial_fraction = air / n;
    int every_leg = 1;
    double tc = 0, fpw = 0, fpw_ground = 0;
    int ntc = 0;
    for (int l = 0; l < GAIT_NLEG; l++) {
        if (nland[l] < n || nst[l] == 0) every_leg = 0;
        out->stance_time[l] = nst[l] ? stance[l] / nst[l] : NAN;
        out->swing_time[l] = out->stride_time - out->stance_time[l];
        out->duty_factor[l] = out->stance_time[l] / out->stride_time;
        out->touchdown_angle[l] = nland[l] ? angle[l] / nland[l] : NAN;
        double ph = atan2(ps[l], pc[l]) / (TWO_PI);
        out->footfall_phase[l] = nland[l] ? ph - floor(ph) : NAN;
        if (nst[l]) {
            tc += stance[l];
            fpw += peak[l];
            fpw_ground += peak_ground[l];
            ntc += nst[l];
        }
    }
    out->contact_time = ntc ? tc / ntc : NAN;
    out->force_per_weight = ntc ? fpw / ntc / (mass * gravity) : NAN;
    out->force_per_weight_ground = ntc ? fpw_ground / ntc / (mass * gravity) : NAN;
    out->dy = ndy ? dy / ndy : NAN;
    double u = out->speed;
    double arg = u * out->contact_time / (2 * L0);
    out->theta = arg <= 1 ? asin(arg) : NAN;
    out->dl = out->dy + L0 * (1 - cos(out->theta));
    out->k_leg = out->peak_force / out->dl;
    out->k_vert = out->peak_force / out->dy;
    out->k_leg_ground = out->peak_force_ground / out->dl;
    out->k_vert_ground = out->peak_force_ground / out->dy;
    out->cot = C0_COST / (u * out->contact_time);
    out->positive_work = work / n;
    out->cot_work = work / (efficiency * mass * dist);
    out->hind_excursion = 0.5 * ((nst[GAIT_HIND_LEFT] ? exc[GAIT_HIND_LEFT] / nst[GAIT_HIND_LEFT] : NAN) +
                                 (nst[GAIT_HIND_RIGHT] ? exc[GAIT_HIND_RIGHT] / nst[GAIT_HIND_RIGHT] : NAN));
    out->fore_duty_factor = 0.5 * (out->duty_factor[GAIT_FORE_LEFT] + out->duty_factor[GAIT_FORE_RIGHT]);

    /* A swing foot may not pass through the ground, nor a leg lengthen
     * into it before it lands. */
    out->full_length = out->length_error <= FULL_LENGTH_TOL;
    out->clearance = out->swing_depth <= CLEARANCE_TOL * L0 && out->touchdown_depth <= CLEARANCE_TOL * L0;
    const double *ph = out->footfall_phase;
    if (gait == GAIT_TROT) {
        /* Pair B's phase: the circular mean of its two legs. */
        double a = TWO_PI * ph[GAIT_HIND_RIGHT], b = TWO_PI * ph[GAIT_FORE_LEFT];
        double pb = atan2(sin(a) + sin(b), cos(a) + cos(b)) / (TWO_PI);
        out->pair_phase = pb - floor(pb);
        out->distinct_footfalls = 0;
        out->valid = every_leg && out->touchdowns_retracting && out->full_length && out->clearance &&
                     fabs(out->pair_phase - 0.5) < PAIR_PHASE_TOL &&
                     phase_gap(ph[GAIT_HIND_LEFT], ph[GAIT_FORE_RIGHT]) < PAIR_PHASE_TOL &&
                     phase_gap(ph[GAIT_HIND_RIGHT], ph[GAIT_FORE_LEFT]) < PAIR_PHASE_TOL;
    } else {
        int distinct = every_leg && distinct_each;
        for (int a = 0; a < GAIT_NLEG; a++)
            for (int b = a + 1; b < GAIT_NLEG; b++)
                if (!(phase_gap(ph[a], ph[b]) >= FOOTFALL_GAP)) distinct = 0;
        out->distinct_footfalls = distinct;
        /* Phases are measured from the first hind's touchdown, so the
         * gallop's sequence H1 H2 F1 F2 is increasing phase (control-notes,
         * fourth experiment: without this check a search drifts to trot
         * orders, shuffles and lateral sequences). */
        out->gallop_order = ph[GAIT_HIND_RIGHT] < ph[GAIT_FORE_LEFT] && ph[GAIT_FORE_LEFT] < ph[GAIT_FORE_RIGHT];
        out->pair_phase = NAN;
        out->valid = every_leg && distinct && out->gallop_order && out->touchdowns_retracting && out->full_length &&
                     out->clearance;
    }
    /* Period 2: odd and even strides differ (a search loophole, and what a
     * multiplier near -1 leaves behind).  The second difference removes
     * any trend; a stable cycle's decaying alternation is judged on the
     * second half of the strides, when it has had time to die out. */
    out->valid_period2 = out->valid;
    if (n >= 4) {
        double scale[3] = {0, fabs(out->speed), 1}, sum[3] = {0, 0, 0};
        for (int i = 0; i < n; i++) scale[0] += s[i].height / n;
        scale[0] = fabs(scale[0]);
        int from = n / 2 > 1 ? n / 2 : 1, cnt = 0;
        for (int i = from; i < n - 1; i++, cnt++) {
            const double y[3][3] = {{s[i - 1].height, s[i].height, s[i + 1].height},
                                    {s[i - 1].speed, s[i].speed, s[i + 1].speed},
                                    {s[i - 1].pitch, s[i].pitch, s[i + 1].pitch}};
            for (int k = 0; k < 3; k++) sum[k] += 0.5 * fabs(y[k][1] - 0.5 * (y[k][0] + y[k][2]));
        }
        for (int k = 0; k < 3; k++) {
            out->alternation[k] = cnt && scale[k] > 0 ? sum[k] / cnt / scale[k] : 0;
            if (out->alternation[k] > ALTERNATION_TOL) out->period2 = 1;
        }
    }
    out->valid = out->valid && !out->period2;
    judge_strict(s, n, gait, out);
    return GAIT_OK;
}

int gait_periodicity(const gait_stride *s, int n, double alpha, double rel_tol,
                     double p[3], double change[3])
{
    double y[3][256];
    if (n < 3) return -1;
    if (n > 256) { s += n - 256; n = 256; }
    for (int i = 0; i < n; i++) {
        y[0][i] = s[i].height;
        y[1][i] = s[i].speed;
        y[2][i] = s[i].pitch;
    }
    int periodic = 1;
    for (int k = 0; k < 3; k++) {
        gait_trend tr;
        char err[64];
        if (gait_trend_test(y[k], n, &tr, err, sizeof err)) {
            p[k] = NAN;
            change[k] = NAN;
            periodic = 0;
            continue;
        }
        p[k] = tr.p;
        change[k] = tr.change;
        double scale = k == 2 ? 1.0 : fabs(tr.mean);
        if (!(tr.p >= alpha || fabs(tr.change) < rel_tol * scale)) periodic = 0;
    }
    return periodic;
}
