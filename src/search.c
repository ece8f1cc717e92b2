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
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gait.h"

int gait__fail(char *err, size_t errlen, const char *fmt, ...);

#define CHECKPOINT_MAGIC "gait-checkpoint 1"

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
} eval_job;

typedef struct { eval_job *job; int worker; } eval_arg;

static void to_physical(const gait_ga_opts *o, const double *u, double *x)
{
    for (int k = 0; k < o->n; k++) x[k] = o->lo[k] + u[k] * (o->hi[k] - o->lo[k]);
}

static void *eval_worker(void *p)
{
    eval_arg *a = p;
    eval_job *j = a->job;
    double *x = j->x + (size_t)a->worker * (size_t)j->o->n;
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
    return NULL;
}

static int evaluate(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, double *genes,
                    double *costs, int count, double *xbuf)
{
    int parts = o->parts > 1 && o->share ? o->parts : 1, part = parts > 1 ? o->part : 0;
    eval_job j = {o, cost, ctx, genes, costs, xbuf, count, part, parts, 0, PTHREAD_MUTEX_INITIALIZER};
    for (int i = 0; i < count; i++) costs[i] = INFINITY;
    int nt = o->threads < 1 ? 1 : o->threads;
    if (nt > count) nt = count;
    pthread_t th[64];
    eval_arg args[64];
    if (nt > 64) nt = 64;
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

static void breed(const gait_ga_opts *o, int gen, const double *pop, const ranked *order,
                  double *next, ranked *rank_of)
{
    const int n = o->n, P = o->population;
    for (int r = 0; r < P; r++) {
        rank_of[order[r].index].index = r;
        rank_of[order[r].index].cost = order[r].cost;
    }
    int elite = o->elite < P ? o->elite : P;
    for (int e = 0; e < elite; e++)
        memcpy(next + (size_t)e * n, pop + (size_t)order[e].index * n, (size_t)n * sizeof *next);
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

/* ---- checkpoints --------------------------------------------------------- */

static int write_checkpoint(const gait_ga_opts *o, int gen, long evals, const double *pop,
                            const double *cost, const double *hist, char *err, size_t errlen)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", o->checkpoint) >= (int)sizeof tmp)
        return gait__fail(err, errlen, "checkpoint: %s: path too long", o->checkpoint);
    FILE *f = fopen(tmp, "w");
    if (!f) return gait__fail(err, errlen, "checkpoint: %s: cannot write: %s", tmp, strerror(errno));
    fprintf(f, "%s\ntag %s\nn %d population %d seed %lu\ngeneration %d evaluations %ld\n",
            CHECKPOINT_MAGIC, o->tag ? o->tag : "", o->n, o->population, o->seed, gen, evals);
    for (int g = 0; g <= gen; g++)
        fprintf(f, "history %.17g %.17g %.17g\n", hist[3 * g], hist[3 * g + 1], hist[3 * g + 2]);
    for (int i = 0; i < o->population; i++) {
        fprintf(f, "ind %.17g", cost[i]);
        for (int k = 0; k < o->n; k++) fprintf(f, " %.17g", pop[(size_t)i * o->n + k]);
        fputc('\n', f);
    }
    fputs("end\n", f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        remove(tmp);
        return gait__fail(err, errlen, "checkpoint: %s: write failed", tmp);
    }
    if (rename(tmp, o->checkpoint) != 0) {
        int e = errno;
        remove(tmp);
        return gait__fail(err, errlen, "checkpoint: %s: cannot replace: %s", o->checkpoint, strerror(e));
    }
    return GAIT_OK;
}

static int read_checkpoint(const gait_ga_opts *o, int *gen, long *evals, double *pop, double *cost,
                           double *hist, char *err, size_t errlen)
{
    FILE *f = fopen(o->checkpoint, "r");
    if (!f) return gait__fail(err, errlen, "checkpoint: %s: cannot read: %s", o->checkpoint, strerror(errno));
    char line[8192];
    int rc = GAIT_EINVAL;
#define BAD(...) do { gait__fail(err, errlen, __VA_ARGS__); goto done; } while (0)
    if (!fgets(line, sizeof line, f) || strncmp(line, CHECKPOINT_MAGIC, strlen(CHECKPOINT_MAGIC)) != 0)
        BAD("checkpoint: %s: expected a gait checkpoint (first line '%s'), got another file", o->checkpoint, CHECKPOINT_MAGIC);
    if (!fgets(line, sizeof line, f) || strncmp(line, "tag ", 4) != 0)
        BAD("checkpoint: %s: line 2: expected 'tag ...', got a truncated or corrupt file", o->checkpoint);
    line[strcspn(line, "\n")] = 0;
    if (strcmp(line + 4, o->tag ? o->tag : "") != 0)
        BAD("checkpoint: %s: tag: expected '%s', got '%s' (a search of another animal, gait or parameter set)",
            o->checkpoint, o->tag ? o->tag : "", line + 4);
    int n, P;
    unsigned long seed;
    if (!fgets(line, sizeof line, f) || sscanf(line, "n %d population %d seed %lu", &n, &P, &seed) != 3)
        BAD("checkpoint: %s: line 3: expected 'n N population P seed S', got a corrupt line", o->checkpoint);
    if (n != o->n || P != o->population || seed != o->seed)
        BAD("checkpoint: %s: expected n %d, population %d, seed %lu, got n %d, population %d, seed %lu",
            o->checkpoint, o->n, o->population, o->seed, n, P, seed);
    if (!fgets(line, sizeof line, f) || sscanf(line, "generation %d evaluations %ld", gen, evals) != 2 ||
        *gen < 0 || *gen >= o->generations)
        BAD("checkpoint: %s: line 4: expected 'generation G evaluations E' with G below %d, got a corrupt line",
            o->checkpoint, o->generations);
    for (int g = 0; g <= *gen; g++) {
        if (!fgets(line, sizeof line, f) ||
            sscanf(line, "history %lf %lf %lf", &hist[3 * g], &hist[3 * g + 1], &hist[3 * g + 2]) != 3)
            BAD("checkpoint: %s: history of generation %d: expected three numbers, got a truncated file", o->checkpoint, g);
    }
    for (int i = 0; i < P; i++) {
        if (!fgets(line, sizeof line, f) || strncmp(line, "ind ", 4) != 0)
            BAD("checkpoint: %s: individual %d: expected 'ind ...', got a truncated file", o->checkpoint, i + 1);
        char *s = line + 4, *e;
        cost[i] = strtod(s, &e);
        for (int k = 0; k < n; k++) {
            s = e;
            double v = strtod(s, &e);
            if (e == s || !(v >= 0 && v <= 1))
                BAD("checkpoint: %s: individual %d, gene %d: expected a number in [0, 1], got a corrupt value",
                    o->checkpoint, i + 1, k + 1);
            pop[(size_t)i * n + k] = v;
        }
    }
    if (!fgets(line, sizeof line, f) || strncmp(line, "end", 3) != 0)
        BAD("checkpoint: %s: expected 'end' after the population, got a truncated file", o->checkpoint);
    rc = GAIT_OK;
done:
#undef BAD
    fclose(f);
    return rc;
}

/* ---- the search ---------------------------------------------------------- */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int gait_ga_run(const gait_ga_opts *o, gait_cost_fn cost, void **ctx, gait_ga_result *res,
                char *err, size_t errlen)
{
    const int n = o->n, P = o->population;
    if (n < 1) return gait__fail(err, errlen, "params: expected at least one parameter, got none");
    for (int k = 0; k < n; k++)
        if (!(isfinite(o->lo[k]) && isfinite(o->hi[k]) && o->lo[k] < o->hi[k]))
            return gait__fail(err, errlen, "params[%d]: expected a range {lo, hi} with lo < hi, got {%g, %g}",
                              k + 1, o->lo[k], o->hi[k]);
    if (P < 2 || P > 100000) return gait__fail(err, errlen, "population: expected 2 to 100000, got %d", P);
    if (o->generations < 1 || o->generations > 1000000)
        return gait__fail(err, errlen, "generations: expected 1 to 1000000, got %d", o->generations);
    if (o->tournament < 1) return gait__fail(err, errlen, "tournament: expected at least 1, got %d", o->tournament);
    if (o->elite < 0 || o->elite > P) return gait__fail(err, errlen, "elite: expected 0 to %d, got %d", P, o->elite);

    double *pop = malloc((size_t)P * n * sizeof *pop);
    double *next = malloc((size_t)P * n * sizeof *next);
    double *costs = malloc((size_t)P * sizeof *costs);
    ranked *order = malloc((size_t)P * sizeof *order);
    ranked *rank_of = malloc((size_t)P * sizeof *rank_of);
    double *xbuf = malloc((size_t)(o->threads > 0 ? o->threads : 1) * n * sizeof *xbuf);
    double *hist = malloc((size_t)o->generations * 3 * sizeof *hist);
    int rc = GAIT_OK;
    if (!pop || !next || !costs || !order || !rank_of || !xbuf || !hist) {
        gait__fail(err, errlen, "search: out of memory");
        rc = GAIT_ENOMEM;
        goto out;
    }
    double t0 = now();
    int gen = 0;
    long evals = 0;
    res->status = GAIT_GA_DONE;
    res->best_cost = INFINITY;
    res->generations = res->history_len = 0;
    if (o->resume && o->checkpoint) {
        int g;
        if ((rc = read_checkpoint(o, &g, &evals, pop, costs, hist, err, errlen)) != GAIT_OK) goto out;
        for (int i = 0; i < P; i++) order[i] = (ranked){costs[i], i};
        qsort(order, (size_t)P, sizeof *order, by_cost);
        gen = g + 1;
        res->resumed_from = g + 1;
        if (gen >= o->generations) goto finish;
        breed(o, gen, pop, order, next, rank_of);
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
        evaluate(o, cost, ctx, pop, costs, P, xbuf);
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
        if (o->checkpoint && o->part == 0 && (rc = write_checkpoint(o, gen, evals, pop, costs, hist, err, errlen)) != GAIT_OK) goto out;
        if (o->progress) {
            gait_ga_progress pr = {gen + 1, o->generations, hist[3 * gen], mean, evals, now() - t0};
            o->progress(o->progress_ctx, &pr);
        }
        if (order[0].cost < last_best) { last_best = order[0].cost; stall = 0; }
        else stall++;
        if (order[0].cost <= o->target) { res->status = GAIT_GA_TARGET; break; }
        if (o->stall > 0 && stall >= o->stall) { res->status = GAIT_GA_STALLED; break; }
        if (gen + 1 < o->generations) {
            breed(o, gen + 1, pop, order, next, rank_of);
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
    free(pop); free(next); free(costs); free(order); free(rank_of); free(xbuf); free(hist);
    return rc;
}
