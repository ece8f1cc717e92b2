/*
 * search_checkpoint.c: the genetic search's checkpoint (search.c): the
 * file's text, written through the one atomic writer and read back
 * strictly, and the lock a search holds on it for the whole run.  The
 * format, line by line: the magic line, "tag <text>", "n <n> population
 * <P> seed <s>", "generation <g> evaluations <e>", "history <best>
 * <mean> <sd>" for each generation up to it, one "ind <cost> <genes...>" per
 * individual (genes normalised to [0, 1]), and "end".
 */
#define _DEFAULT_SOURCE   /* flock */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/gait_analysis.h"
#include "analysis/search_checkpoint.h"

#include "engine/internal.h"

#define CHECKPOINT_MAGIC "gait-checkpoint 1"
/* What any gait checkpoint begins with: a file that does not is not one
 * of gait's and is not replaced without force. */
#define CHECKPOINT_KIND "gait-checkpoint "


int gait__ga_write_checkpoint(const gait_ga_opts *o, int gen, long evals, const double *pop,
                              const double *cost, const double *hist, char *err, size_t errlen)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return gait__fail(err, errlen, "checkpoint: %s: out of memory", o->checkpoint), GAIT_ENOMEM;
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
        free(buf);
        return gait__fail(err, errlen, "checkpoint: %s: out of memory", o->checkpoint), GAIT_ENOMEM;
    }
    gait_write_opts wo;
    gait_write_defaults(&wo);
    wo.kind = CHECKPOINT_KIND;
    wo.force = o->force;
    wo.fail_after = o->fail_after;
    char why[512];
    int rc = gait_write_atomic(o->checkpoint, buf, len, &wo, why, sizeof why);
    free(buf);
    if (rc != GAIT_OK) return gait__fail(err, errlen, "checkpoint: %s", why), rc;
    return GAIT_OK;
}

/* A checkpoint path that holds another kind of file (an animal file given
 * by mistake) is refused before anything is written beside it. */
int gait__ga_check_foreign(const gait_ga_opts *o, char *err, size_t errlen)
{
    FILE *f = fopen(o->checkpoint, "rb");
    if (!f) return GAIT_OK;   /* none yet (or unreadable: the write will say) */
    char head[sizeof CHECKPOINT_KIND] = {0};
    size_t got = fread(head, 1, sizeof head - 1, f);
    fclose(f);
    if (got == 0 || (got == sizeof head - 1 && memcmp(head, CHECKPOINT_KIND, got) == 0)) return GAIT_OK;
    if (o->resume)
        return gait__fail(err, errlen, "checkpoint: %s: expected a gait checkpoint (first line exactly '%s'), "
                          "got another file", o->checkpoint, CHECKPOINT_MAGIC);
    if (o->force) return GAIT_OK;
    return gait__fail(err, errlen, "checkpoint: %s: expected a gait checkpoint to replace, got another file "
                      "(not overwritten; pass force = true to replace it)", o->checkpoint);
}

/* The lock a search holds on its checkpoint: flock on "<checkpoint>.lock"
 * (the checkpoint itself is replaced by rename, so its inode cannot carry
 * a lock).  The file holds the holder's pid for the message; the kernel
 * drops the lock when the holder dies, even by kill -9.  The holder
 * removes the file when done; a lock taken on a file removed meanwhile is
 * retried on the new one, so two searches never both hold the path. */
int gait__ga_lock_checkpoint(const char *ck, char *path, size_t pathlen, int *fd_out, char *err, size_t errlen)
{
    if (snprintf(path, pathlen, "%s.lock", ck) >= (int)pathlen)
        return gait__fail(err, errlen, "checkpoint: %s: path too long", ck);
    int fd = -1;
    for (int attempt = 0; attempt < 100; attempt++) {
        fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (fd < 0)
            return gait__fail(err, errlen, "checkpoint: %s: cannot open its lock %s: %s", ck, path, strerror(errno));
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) break;
        struct stat held, now;
        if (fstat(fd, &held) == 0 && stat(path, &now) == 0 && held.st_ino == now.st_ino && held.st_dev == now.st_dev)
            goto locked;
        close(fd);
        fd = -1;
    }
    if (fd < 0) return gait__fail(err, errlen, "checkpoint: %s: cannot lock %s: it keeps being replaced", ck, path);
    {
        int e = errno;
        char pid[32] = {0};
        ssize_t got = pread(fd, pid, sizeof pid - 1, 0);
        close(fd);
        if (e != EWOULDBLOCK) return gait__fail(err, errlen, "checkpoint: %s: cannot lock %s: %s", ck, path, strerror(e));
        pid[got > 0 ? strcspn(pid, "\n") : 0] = 0;
        return gait__fail(err, errlen, "checkpoint: %s: in use by pid %s (another search holds %s)", ck,
                          pid[0] ? pid : "?", path);
    }
locked:;
    char text[32];
    int len = snprintf(text, sizeof text, "%ld\n", (long)getpid());
    /* Over the old text, then cut: an old lock's page takes the pid even
     * on a full disk. */
    if (pwrite(fd, text, (size_t)len, 0) != len || ftruncate(fd, len) != 0) {
        int e = errno;
        unlink(path);
        close(fd);
        return gait__fail(err, errlen, "checkpoint: %s: cannot write its lock %s: %s", ck, path, strerror(e));
    }
    *fd_out = fd;
    return GAIT_OK;
}

/* Reads one line without its line end ("\n" or "\r\n"); 0 at the end of
 * the file or on a line too long for buf. */
static int read_line(FILE *f, char *buf, size_t n)
{
    if (!fgets(buf, (int)n, f)) return 0;
    size_t len = strlen(buf);
    if (len == 0 || buf[len - 1] != '\n') return feof(f) && len > 0 ? 1 : 0;
    buf[--len] = 0;
    if (len > 0 && buf[len - 1] == '\r') buf[--len] = 0;
    return 1;
}

static int only_space(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return *s == 0;
}

int gait__ga_read_checkpoint(const gait_ga_opts *o, int *gen, long *evals, double *pop, double *cost,
                             double *hist, char *err, size_t errlen)
{
    FILE *f = fopen(o->checkpoint, "r");
    if (!f) return gait__fail(err, errlen, "checkpoint: %s: cannot read: %s", o->checkpoint, strerror(errno));
    char line[8192];
    int rc = GAIT_EINVAL;
#define BAD(...) do { gait__fail(err, errlen, __VA_ARGS__); goto done; } while (0)
    if (!read_line(f, line, sizeof line) || strcmp(line, CHECKPOINT_MAGIC) != 0)
        BAD("checkpoint: %s: expected a gait checkpoint (first line exactly '%s'), got another file",
            o->checkpoint, CHECKPOINT_MAGIC);
    if (!read_line(f, line, sizeof line) || strncmp(line, "tag ", 4) != 0)
        BAD("checkpoint: %s: line 2: expected 'tag ...', got a truncated or corrupt file", o->checkpoint);
    if (strcmp(line + 4, o->tag ? o->tag : "") != 0)
        BAD("checkpoint: %s: tag: expected '%s', got '%s' (a search of another animal, gait, parameter set, "
            "option, seed or gait version)", o->checkpoint, o->tag ? o->tag : "", line + 4);
    int n, P;
    unsigned long seed;
    char tail;
    if (!read_line(f, line, sizeof line) ||
        sscanf(line, "n %d population %d seed %lu %c", &n, &P, &seed, &tail) != 3)
        BAD("checkpoint: %s: line 3: expected 'n N population P seed S', got a corrupt line", o->checkpoint);
    if (n != o->n || P != o->population || seed != o->seed)
        BAD("checkpoint: %s: expected n %d, population %d, seed %lu, got n %d, population %d, seed %lu",
            o->checkpoint, o->n, o->population, o->seed, n, P, seed);
    if (!read_line(f, line, sizeof line) ||
        sscanf(line, "generation %d evaluations %ld %c", gen, evals, &tail) != 2 ||
        *gen < 0 || *gen >= o->generations || *evals < 0)
        BAD("checkpoint: %s: line 4: expected 'generation G evaluations E' with G below %d, got a corrupt line",
            o->checkpoint, o->generations);
    for (int g = 0; g <= *gen; g++) {
        if (!read_line(f, line, sizeof line) ||
            sscanf(line, "history %lf %lf %lf %c", &hist[3 * g], &hist[3 * g + 1], &hist[3 * g + 2], &tail) != 3)
            BAD("checkpoint: %s: history of generation %d: expected three numbers, got a truncated file", o->checkpoint, g);
    }
    for (int i = 0; i < P; i++) {
        if (!read_line(f, line, sizeof line) || strncmp(line, "ind ", 4) != 0)
            BAD("checkpoint: %s: individual %d: expected 'ind ...', got a truncated file", o->checkpoint, i + 1);
        char *s = line + 4, *e;
        cost[i] = strtod(s, &e);
        /* +inf is a failed evaluation's cost; NaN and -inf are no cost. */
        if (e == s || isnan(cost[i]) || cost[i] == -INFINITY)
            BAD("checkpoint: %s: individual %d: expected a cost (a number, or inf), got '%.40s'",
                o->checkpoint, i + 1, s);
        for (int k = 0; k < n; k++) {
            s = e;
            double v = strtod(s, &e);
            if (e == s || !(v >= 0 && v <= 1))
                BAD("checkpoint: %s: individual %d, gene %d: expected a number in [0, 1], got a corrupt value",
                    o->checkpoint, i + 1, k + 1);
            pop[(size_t)i * n + k] = v;
        }
        if (!only_space(e))
            BAD("checkpoint: %s: individual %d: expected %d genes, got more after them", o->checkpoint, i + 1, n);
    }
    if (!read_line(f, line, sizeof line) || strcmp(line, "end") != 0)
        BAD("checkpoint: %s: expected 'end' after the population, got a truncated file", o->checkpoint);
    rc = GAIT_OK;
done:
#undef BAD
    fclose(f);
    return rc;
}
