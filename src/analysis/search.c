/*
 * search.c: a real-coded genetic algorithm on POSIX threads, seeded,
 * checkpointed and resumable.
 *
 * Determinism: every random draw of generation g, child i comes from its own
 * GSL generator seeded from (seed, g, i), and the population is ranked by
 * (cost, index); evaluations are independent and themselves deterministic.
 * So the result is bit-identical whatever the number of threads, and a
 * search resumed from a checkpoint ends where an uninterrupted one does.
 *
 * Operators (Goldberg 1989; Deb & Agrawal 1995 for SBX): tournament
 * selection, simulated binary crossover, Gaussian mutation clipped to the
 * range, elitism.  Genes are kept normalised to [0, 1].
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "analysis/gait_analysis.h"
#include "analysis/search_checkpoint.h"

#include "engine/internal.h"

void gait_ga_defaults(gait_ga_opts *o)
{
    memset(o, 0, sizeof *o);
    o->population = 40;
    o->generations = 30;
    o->elite = 2;
    o->tournament = 3;
    o->crossover = 0.9;
    o->eta = 10;
    o->mutation = 0.2;
    o->sigma = 0.1;
    o->seed = 1;
    o->threads = 1;
    o->target = -INFINITY;
    o->stall = 0;
    o->part = 0;
    o->parts = 1;
    o->fail_after = -1;
}

/* SplitMix64: decorrelated seeds for the per-child generators. */
static uint64_t mix(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

static unsigned long child_seed(unsigned long seed, int gen, int i)
{
    return (unsigned long)(mix(mix((uint64_t)seed) ^ mix(((uint64_t)gen << 32) | (uint32_t)i)) & 0xffffffffUL);
}

/* ---- parallel evaluation ----------------------------------------------- */

typedef struct {
    const gait_ga_opts *o;
    gait_cost_fn cost;
    void **ctx;
    double *genes, *costs, *x;   /* x: one physical vector per thread */
    int count;
    int part, parts;             /* this process evaluates i = part + k parts */
    int next;
    pthread_mutex_t lock;
    double cpu;                  /* the threads' CPU seconds, summed under lock */
    int take;                    /* candidates per call of cost_many */
} eval_job;

typedef struct { eval_job *job; int worker; } eval_arg;

static void to_physical(const gait_ga_opts *o, const double *u, double *x)
{
    for (int k = 0; k < o->n; k++) x[k] = o->lo[k] + u[k] * (o->hi[k] - o->lo[k]);
}

/* The width of one thread's share of xbuf: a group of physical vectors
 * and their costs. */
static int group_of(const gait_ga_opts *o) { return o->cost_many && o->group > 1 ? o->group : 1; }
static size_t xbuf_per_thread(const gait_ga_opts *o) { return (size_t)group_of(o) * (size_t)(o->n + 1); }

/* Groups of consecutive candidates (of this part) per call of cost_many. */
static void eval_groups(eval_job *j, int worker)
{
    const gait_ga_opts *o = j->o;
    const int G = j->take, n = o->n;
    double *x = j->x + (size_t)worker * xbuf_per_thread(o), *c = x + (size_t)group_of(o) * (size_t)n;
    int idx[GAIT_GA_MAX_GROUP];
    for (;;) {
        pthread_mutex_lock(&j->lock);
        int k = j->next;
        j->next += G;
        pthread_mutex_unlock(&j->lock);
        int m = 0;
        for (int q = 0; q < G; q++) {
            int i = j->part + (k + q) * j->parts;
            if (i >= j->count) break;
            to_physical(o, j->genes + (size_t)i * (size_t)n, x + (size_t)m * (size_t)n);
            idx[m++] = i;
        }
        if (!m) break;
        o->cost_many(j->ctx[worker], x, m, n, c);
        for (int q = 0; q < m; q++) j->costs[idx[q]] = isnan(c[q]) ? INFINITY : c[q];
    }
}

static double thread_cpu(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void evaluate_share(eval_arg *a);

/* A thread's share of the evaluations, and the CPU time it took. */
static void *eval_worker(void *p)
{
    eval_arg *a = p;
    const double c0 = thread_cpu();
    evaluate_share(a);
    const double c = thread_cpu() - c0;
    pthread_mutex_lock(&a->job->lock);
    a->job->cpu += c;
    pthread_mutex_unlock(&a->job->lock);
    return NULL;
}

static void evaluate_share(eval_arg *a)
{
    eval_job *j = a->job;
    if (group_of(j->o) > 1) {
        eval_groups(j, a->worker);
        return;
    }
    double *x = j->x + (size_t)a->worker * xbuf_per_thread(j->o);
    for (;;) {
        pthread_mutex_lock(&j->lock);
        int k = j->next++;
        pthread_mutex_unlock(&j->lock);
        int i = j->part + k * j->parts;
        if (i >= j->count) break;
        to_physical(j->o, j->genes + (size_t)i * (size_t)j->o->n, x);
        double c = j->cost(j->ctx[a->worker], x, j->o->n);
        /* A cost that is not a number ranks last, never first. */
        j->costs[i] = isnan(c) ? INFINITY : c;
    }
}

/* The costs of count candidates; their evaluations' CPU seconds (every
 * thread's) are added to *cpu. */
static int evaluate(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, double *genes,
                    double *costs, int count, double *xbuf, double *cpu)
{
    if (count <= 0) return GAIT_OK;   /* on every rank alike: no share to make */
    int parts = o->parts > 1 && o->share ? o->parts : 1, part = parts > 1 ? o->part : 0;
    eval_job j = {o, cost, ctx, genes, costs, xbuf, count, part, parts, 0, PTHREAD_MUTEX_INITIALIZER, 0, 1};
    for (int i = 0; i < count; i++) costs[i] = INFINITY;
    int nt = o->threads < 1 ? 1 : o->threads;
    if (nt > count) nt = count;
    pthread_t th[64];
    eval_arg args[64];
    if (nt > 64) nt = 64;
    /* A group to each thread at least: of 24 candidates two threads take
     * 12 each, not 24 and none (groups of three widths of 8 lanes). */
    const int mine = (count - part + parts - 1) / parts, share = (mine + nt - 1) / nt;
    j.take = group_of(o) < share ? group_of(o) : share > 0 ? share : 1;
    int started = 0;
    for (int t = 1; t < nt; t++) {
        args[t] = (eval_arg){&j, t};
        if (pthread_create(&th[t], NULL, eval_worker, &args[t]) != 0) break;
        started = t;
    }
    args[0] = (eval_arg){&j, 0};
    eval_worker(&args[0]);
    for (int t = 1; t <= started; t++) pthread_join(th[t], NULL);
    pthread_mutex_destroy(&j.lock);
    *cpu += j.cpu;
    if (parts > 1) o->share(o->share_ctx, costs, count);
    return GAIT_OK;
}

/* ---- ranking and breeding ------------------------------------------------ */

typedef struct { double cost; int index; } ranked;

static int by_cost(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    if (x->cost < y->cost) return -1;
    if (x->cost > y->cost) return 1;
    return (x->index > y->index) - (x->index < y->index);
}

static int tournament(const gait_ga_opts *o, const ranked *rank_of, gsl_rng *r)
{
    /* rank_of[i].index = rank position of individual i: lower wins. */
    int best = (int)gsl_rng_uniform_int(r, (unsigned long)o->population);
    for (int k = 1; k < o->tournament; k++) {
        int c = (int)gsl_rng_uniform_int(r, (unsigned long)o->population);
        if (rank_of[c].index < rank_of[best].index) best = c;
    }
    return best;
}

static double clip01(double v) { return v < 0 ? 0 : v > 1 ? 1 : v; }

/* The next generation from pop ranked by order; returns the number of
 * elites copied to its front, whose costs go to costs[0 .. elites - 1]. */
static int breed(const gait_ga_opts *o, int gen, const double *pop, const ranked *order,
                 double *next, ranked *rank_of, double *costs)
{
    const int n = o->n, P = o->population;
    for (int r = 0; r < P; r++) {
        rank_of[order[r].index].index = r;
        rank_of[order[r].index].cost = order[r].cost;
    }
    int elite = o->elite < P ? o->elite : P;
    for (int e = 0; e < elite; e++) {
        memcpy(next + (size_t)e * n, pop + (size_t)order[e].index * n, (size_t)n * sizeof *next);
        costs[e] = order[e].cost;
    }
    /* Mutation anneals from sigma to a fiftieth of it over the search:
     * broad exploration first, then refinement near the best. */
    const double sigma = o->sigma * pow(0.02, (double)gen / (o->generations > 1 ? o->generations - 1 : 1));
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    for (int i = elite; i < P; i++) {
        gsl_rng_set(r, child_seed(o->seed, gen, i));
        const double *a = pop + (size_t)tournament(o, rank_of, r) * n;
        const double *b = pop + (size_t)tournament(o, rank_of, r) * n;
        double *c = next + (size_t)i * n;
        int cross = gsl_rng_uniform(r) < o->crossover;
        for (int k = 0; k < n; k++) {
            double v = a[k];
            if (cross && gsl_rng_uniform(r) < 0.5) {
                /* Simulated binary crossover: spread factor beta with density
                 * shaped by eta around the parents. */
                double u = gsl_rng_uniform(r);
                double beta = u <= 0.5 ? pow(2 * u, 1 / (o->eta + 1)) : pow(1 / (2 * (1 - u)), 1 / (o->eta + 1));
                v = 0.5 * ((1 + beta) * a[k] + (1 - beta) * b[k]);
            }
            if (gsl_rng_uniform(r) < o->mutation) v += gsl_ran_gaussian(r, sigma);
            c[k] = clip01(v);
        }
    }
    gsl_rng_free(r);
    return elite;
}

static void initial_population(const gait_ga_opts *o, double *pop)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    for (int i = 0; i < o->population; i++) {
        gsl_rng_set(r, child_seed(o->seed, -1, i));
        for (int k = 0; k < o->n; k++) {
            /* Individual 0 starts from the given point, if any. */
            if (i == 0 && o->start) pop[k] = clip01((o->start[k] - o->lo[k]) / (o->hi[k] - o->lo[k]));
            else pop[(size_t)i * o->n + k] = gsl_rng_uniform(r);
        }
    }
    gsl_rng_free(r);
}

/* The best k individuals of a read checkpoint, evaluated again: a file
 * edited, or written for another problem under the same tag, costs
 * something else (evaluations are deterministic, so equal means equal).
 * GAIT_OK, or GAIT_EINVAL naming the first that differs; *interrupted is
 * set if the caller's flag cut the evaluations short. */
static int verify_elite(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, const double *pop,
                        const double *costs, const ranked *order, double *genes, double *xbuf,
                        int *interrupted, char *err, size_t errlen)
{
    const int n = o->n, k = o->elite > 1 ? (o->elite < o->population ? o->elite : o->population) : 1;
    double again[64], cpu = 0;   /* not the search's evaluations */
    for (int start = 0; start < k; start += 64) {
        int m = k - start < 64 ? k - start : 64;
        for (int j = 0; j < m; j++)
            memcpy(genes + (size_t)j * n, pop + (size_t)order[start + j].index * n, (size_t)n * sizeof *genes);
        evaluate(o, cost, ctx, genes, again, m, xbuf, &cpu);
        if (o->interrupt && *o->interrupt) { *interrupted = 1; return GAIT_OK; }
        for (int j = 0; j < m; j++) {
            double stored = costs[order[start + j].index];
            if (!(again[j] == stored))
                return gait__fail(err, errlen,
                                  "checkpoint: %s: individual %d (rank %d): its cost recomputes to %.17g, the file "
                                  "says %.17g (an edited checkpoint, or one of another problem)",
                                  o->checkpoint, order[start + j].index + 1, start + j + 1, again[j], stored);
        }
    }
    return GAIT_OK;
}

/* ---- the search ---------------------------------------------------------- */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A whole-number option from lo to hi. */
static int check_count(const char *name, int v, int lo, int hi, const char *what, char *err, size_t errlen)
{
    if (v >= lo && v <= hi) return GAIT_OK;
    return gait__fail(err, errlen, "%s: expected a whole number from %d to %d%s, got %d", name, lo, hi, what, v);
}

/* A number option in [lo, hi], or (lo, hi] when open_lo. */
static int check_real(const char *name, double v, double lo, double hi, int open_lo, const char *what,
                      char *err, size_t errlen)
{
    if ((open_lo ? v > lo : v >= lo) && v <= hi) return GAIT_OK;
    return gait__fail(err, errlen, "%s: expected %s in %s%g, %g], got %g", name, what, open_lo ? "(" : "[", lo, hi,
                      v);
}

int gait_ga_validate(const gait_ga_opts *o, char *err, size_t errlen)
{
    const int n = o->n, P = o->population;
    int rc;
    if (n < 1) return gait__fail(err, errlen, "params: expected at least one parameter, got none");
    if (!o->lo || !o->hi) return gait__fail(err, errlen, "params: expected the ranges lo and hi, got none");
    for (int k = 0; k < n; k++)
        if (!(isfinite(o->lo[k]) && isfinite(o->hi[k]) && o->lo[k] < o->hi[k]))
            return gait__fail(err, errlen, "params[%d]: expected a range {lo, hi} with lo < hi, got {%g, %g}",
                              k + 1, o->lo[k], o->hi[k]);
    if (o->start)
        for (int k = 0; k < n; k++)
            if (!isfinite(o->start[k]))
                return gait__fail(err, errlen, "start[%d]: expected a finite number, got %g", k + 1, o->start[k]);
    if ((rc = check_count("population", P, 2, 100000, "", err, errlen)) ||
        (rc = check_count("generations", o->generations, 1, 1000000, "", err, errlen)) ||
        (rc = check_count("elite", o->elite, 0, P, " (the population)", err, errlen)) ||
        (rc = check_count("tournament", o->tournament, 1, P, " (the population)", err, errlen)) ||
        (rc = check_real("crossover", o->crossover, 0, 1, 0, "a probability", err, errlen)) ||
        (rc = check_real("mutation", o->mutation, 0, 1, 0, "a probability", err, errlen)) ||
        (rc = check_real("sigma", o->sigma, 0, 1, 1, "a fraction of the range", err, errlen)) ||
        (rc = check_count("threads", o->threads, 1, GAIT_GA_MAX_THREADS, "", err, errlen)) ||
        (rc = check_count("stall", o->stall, 0, 1000000, " (0: never)", err, errlen)) ||
        (rc = check_count("stop_after", o->stop_after, 0, 1000000, " (0: no limit)", err, errlen)) ||
        (o->cost_many && (rc = check_count("group", o->group, 0, GAIT_GA_MAX_GROUP, "", err, errlen))))
        return rc;
    if (!(o->eta >= 0 && isfinite(o->eta)))
        return gait__fail(err, errlen, "eta: expected a finite distribution index >= 0, got %g", o->eta);
    if (isnan(o->target)) return gait__fail(err, errlen, "target: expected a cost to stop at, got nan");
    if (o->resume && !o->checkpoint)
        return gait__fail(err, errlen, "resume: expected a checkpoint file to resume from, got none");
    if (o->fail_after < -1)
        return gait__fail(err, errlen, "fail_after: expected a byte count, or -1 for none, got %ld", o->fail_after);
    if (o->parts < 1 || o->part < 0 || o->part >= o->parts)
        return gait__fail(err, errlen, "part: expected a part from 0 to parts - 1 of parts >= 1, got part %d of %d",
                          o->part, o->parts);
    if (o->parts > 1 && !o->share)
        return gait__fail(err, errlen, "share: expected a function sharing the costs among %d parts, got none",
                          o->parts);
    return GAIT_OK;
}

int gait_ga_run(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, gait_ga_result *res,
                char *err, size_t errlen)
{
    const int n = o->n, P = o->population;
    int vrc = gait_ga_validate(o, err, errlen);
    if (vrc != GAIT_OK) return vrc;

    double *pop = malloc((size_t)P * n * sizeof *pop);
    double *next = malloc((size_t)P * n * sizeof *next);
    double *costs = malloc((size_t)P * sizeof *costs);
    ranked *order = malloc((size_t)P * sizeof *order);
    ranked *rank_of = malloc((size_t)P * sizeof *rank_of);
    double *xbuf = malloc((size_t)(o->threads > 0 ? o->threads : 1) * xbuf_per_thread(o) * sizeof *xbuf);
    double *hist = malloc((size_t)o->generations * 3 * sizeof *hist);
    int rc = GAIT_OK, lock = -1;
    char lock_path[PATH_MAX];
    if (!pop || !next || !costs || !order || !rank_of || !xbuf || !hist) {
        gait__fail(err, errlen, "search: out of memory");
        rc = GAIT_ENOMEM;
        goto out;
    }
    double t0 = now();
    int gen = 0, carried = 0;   /* carried: the elites at the front of pop, their costs known */
    long evals = 0;
    res->status = GAIT_GA_DONE;
    res->cpu = 0;
    res->best_cost = INFINITY;
    res->generations = res->history_len = 0;
    /* Part 0 alone writes the checkpoint, so it alone holds the lock. */
    if (o->checkpoint && ((rc = gait__ga_check_foreign(o, err, errlen)) != GAIT_OK ||
                          (o->part == 0 &&
                           (rc = gait__ga_lock_checkpoint(o->checkpoint, lock_path, sizeof lock_path, &lock, err, errlen)) != GAIT_OK)))
        goto out;
    if (o->resume && o->checkpoint) {
        int g, cut = 0;
        if ((rc = gait__ga_read_checkpoint(o, &g, &evals, pop, costs, hist, err, errlen)) != GAIT_OK) goto out;
        for (int i = 0; i < P; i++) order[i] = (ranked){costs[i], i};
        qsort(order, (size_t)P, sizeof *order, by_cost);
        if ((rc = verify_elite(o, cost, ctx, pop, costs, order, next, xbuf, &cut, err, errlen)) != GAIT_OK) goto out;
        if (cut) {
            /* Interrupted while checking: nothing new was run. */
            res->status = GAIT_GA_INTERRUPTED;
            gen = g + 1;
            res->resumed_from = g + 1;
            goto finish;
        }
        gen = g + 1;
        res->resumed_from = g + 1;
        if (gen >= o->generations) goto finish;
        carried = breed(o, gen, pop, order, next, rank_of, costs);
        double *t = pop; pop = next; next = t;
    } else {
        initial_population(o, pop);
        res->resumed_from = 0;
    }
    int stall = 0, ran = 0;
    double last_best = INFINITY;
    for (; gen < o->generations; gen++) {
        if (o->stop_after > 0 && ran == o->stop_after) { res->status = GAIT_GA_PAUSED; break; }
        ran++;
        /* The elites bred into this generation keep their costs: an
         * evaluation is deterministic, so running them again gives the same
         * numbers (verify_elite relies on it too).  They count as scored:
         * evaluations stay P a generation. */
        evaluate(o, cost, ctx, pop + (size_t)carried * n, costs + carried, P - carried, xbuf, &res->cpu);
        if (o->interrupt && *o->interrupt) {
            /* This generation's costs may come from cut-short runs: the
             * result and the checkpoint stay those of the last complete one. */
            res->status = GAIT_GA_INTERRUPTED;
            break;
        }
        evals += P;
        for (int i = 0; i < P; i++) order[i] = (ranked){costs[i], i};
        qsort(order, (size_t)P, sizeof *order, by_cost);
        double mean = 0, m2 = 0;
        int finite = 0;
        for (int i = 0; i < P; i++)
            if (isfinite(costs[i])) { mean += costs[i]; finite++; }
        mean = finite ? mean / finite : INFINITY;
        for (int i = 0; i < P; i++)
            if (isfinite(costs[i])) m2 += (costs[i] - mean) * (costs[i] - mean);
        hist[3 * gen] = order[0].cost;
        hist[3 * gen + 1] = mean;
        hist[3 * gen + 2] = finite > 1 ? sqrt(m2 / (finite - 1)) : 0;
        res->generations = gen + 1;
        res->history_len = gen + 1;
        if (order[0].cost < res->best_cost || gen == 0 || !isfinite(res->best_cost)) {
            res->best_cost = order[0].cost;
            to_physical(o, pop + (size_t)order[0].index * n, res->best);
        }
        if (o->checkpoint && o->part == 0 && (rc = gait__ga_write_checkpoint(o, gen, evals, pop, costs, hist, err, errlen)) != GAIT_OK) goto out;
        if (o->progress) {
            gait_ga_progress pr = {gen + 1, o->generations, hist[3 * gen], mean, evals, now() - t0};
            o->progress(o->progress_ctx, &pr);
        }
        if (order[0].cost < last_best) { last_best = order[0].cost; stall = 0; }
        else stall++;
        if (order[0].cost <= o->target) { res->status = GAIT_GA_TARGET; break; }
        if (o->stall > 0 && stall >= o->stall) { res->status = GAIT_GA_STALLED; break; }
        if (gen + 1 < o->generations) {
            carried = breed(o, gen + 1, pop, order, next, rank_of, costs);
            double *t = pop; pop = next; next = t;
        }
    }
    goto report;
finish:
    /* Resumed from the last generation: its ranking is the answer. */
    res->generations = gen;
    res->history_len = gen;
    res->best_cost = order[0].cost;
    to_physical(o, pop + (size_t)order[0].index * n, res->best);
report:
    if (res->history) memcpy(res->history, hist, (size_t)res->history_len * 3 * sizeof *hist);
    res->evaluations = evals;
    res->wall = now() - t0;
out:
    if (lock >= 0) {
        unlink(lock_path);   /* while still holding it (see gait__ga_lock_checkpoint) */
        close(lock);         /* releases the flock */
    }
    free(pop); free(next); free(costs); free(order); free(rank_of); free(xbuf); free(hist);
    return rc;
}
