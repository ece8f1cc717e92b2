/*
 * atomic_file.c: the one way gait replaces a file.
 *
 * A reader (or a crash, or a full disk) must only ever see the old file or
 * the whole new one.  So the new content goes to a temporary beside the
 * target, created with O_CREAT | O_EXCL under a name nobody can predict
 * (a planted symlink or a second writer cannot be followed or shared),
 * every write and the close are checked, the data is fsynced, and only
 * then is it renamed over the target and the directory fsynced.
 *
 * A symlinked target is written through: the link's final target is
 * replaced and the link stays, as editors do.  An existing target's
 * permission bits carry over to the new file.
 */
#define _DEFAULT_SOURCE   /* realpath's companions, fchmod, fsync */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "gait.h"

int gait__fail(char *err, size_t errlen, const char *fmt, ...);

void gait_write_defaults(gait_write_opts *o)
{
    memset(o, 0, sizeof *o);
    o->fail_after = -1;
}

int gait_check_output_path(const char *path, char *err, size_t errlen)
{
    if (!path || !*path) return gait__fail(err, errlen, "path: expected a file name, got an empty one");
    /* gnuplot's `set output '|cmd'` and Lua's io.popen would run it. */
    if (path[0] == '|')
        return gait__fail(err, errlen, "%s: expected a file name, got a path starting with '|' (a command)", path);
    if (strchr(path, '\n') || strchr(path, '\r'))
        return gait__fail(err, errlen, "path: expected a file name, got one containing a line break");
    return GAIT_OK;
}

/* The file a write to path lands in: path itself, or the end of the chain
 * when path is a symlink.  *st receives its status; *exists tells. */
static int resolve(const char *path, char *target, size_t tlen, struct stat *st, int *exists,
                   char *err, size_t errlen)
{
    struct stat lst;
    *exists = 0;
    if (lstat(path, &lst) != 0) {
        if (errno != ENOENT) return gait__fail(err, errlen, "cannot write %s: %s", path, strerror(errno));
        if (snprintf(target, tlen, "%s", path) >= (int)tlen)
            return gait__fail(err, errlen, "cannot write %s: path too long", path);
        return GAIT_OK;
    }
    if (S_ISLNK(lst.st_mode)) {
        char *real = realpath(path, NULL);
        if (!real)
            return gait__fail(err, errlen, "cannot write %s (through its symlink): %s", path, strerror(errno));
        int too_long = snprintf(target, tlen, "%s", real) >= (int)tlen;
        free(real);
        if (too_long) return gait__fail(err, errlen, "cannot write %s: path too long", path);
        if (stat(target, st) != 0) return gait__fail(err, errlen, "cannot write %s: %s", path, strerror(errno));
    } else {
        if (snprintf(target, tlen, "%s", path) >= (int)tlen)
            return gait__fail(err, errlen, "cannot write %s: path too long", path);
        *st = lst;
    }
    if (!S_ISREG(st->st_mode))
        return gait__fail(err, errlen, "cannot write %s: expected a regular file, got another kind", path);
    *exists = 1;
    return GAIT_OK;
}

/* An existing target must begin with o->kind unless o->force. */
static int check_kind(const char *path, const char *target, const gait_write_opts *o, char *err, size_t errlen)
{
    if (!o->kind || o->force) return GAIT_OK;
    size_t n = strlen(o->kind);
    char head[256];
    if (n > sizeof head) n = sizeof head;
    FILE *f = fopen(target, "rb");
    if (!f) return gait__fail(err, errlen, "cannot write %s: cannot read it to check its kind: %s", path, strerror(errno));
    size_t got = fread(head, 1, n, f);
    fclose(f);
    if (got == 0) return GAIT_OK;   /* an empty file holds nothing to lose */
    if (got < n || memcmp(head, o->kind, n) != 0)
        return gait__fail(err, errlen,
                          "cannot write %s: expected a file beginning '%s' (gait's own kind) to replace, got another file; "
                          "pass force = true to overwrite it", path, o->kind);
    return GAIT_OK;
}

static uint64_t mix(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

/* Creates a fresh file beside target: "<dir>/.<name>.tmp-<16 hex>".  The
 * name mixes the clock, the pid and a stack address; O_EXCL makes a clash
 * (or a planted file) a retry, never a shared or followed file. */
static int create_temp(const char *target, mode_t mode, char *tmp, size_t tmplen, int *fd,
                       char *err, size_t errlen)
{
    const char *slash = strrchr(target, '/');
    int dirlen = slash ? (int)(slash - target + 1) : 0;
    const char *base = slash ? slash + 1 : target;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t seed = mix((uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 30) ^ ((uint64_t)getpid() << 16) ^
                        (uint64_t)(uintptr_t)&seed);
    for (int attempt = 0; attempt < 100; attempt++) {
        seed = mix(seed + (uint64_t)attempt);
        if (snprintf(tmp, tmplen, "%.*s.%s.tmp-%016llx", dirlen, target, base, (unsigned long long)seed) >=
            (int)tmplen)
            return gait__fail(err, errlen, "cannot write %s: path too long", target);
        *fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode);
        if (*fd >= 0) return GAIT_OK;
        if (errno != EEXIST)
            return gait__fail(err, errlen, "cannot write %s: no temporary file beside it: %s", target,
                              strerror(errno));
    }
    return gait__fail(err, errlen, "cannot write %s: no temporary file beside it: every name taken", target);
}

static int sync_dir(const char *target)
{
    char dir[PATH_MAX];
    const char *slash = strrchr(target, '/');
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == target) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)(slash - target), target);
    int fd = open(dir, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    /* Some file systems cannot sync a directory; the rename stands. */
    if (rc != 0 && (errno == EINVAL || errno == EBADF)) rc = 0;
    close(fd);
    return rc;
}

/* fsync, close, mode, rename, directory sync; removes tmp on failure. */
static int install(int fd, const char *tmp, const char *path, const char *target, int exists,
                   const struct stat *st, char *err, size_t errlen)
{
    const char *what = NULL;
    int e = 0;
    if (exists && fchmod(fd, st->st_mode & 07777) != 0) { what = "cannot keep its mode"; e = errno; }
    if (!what && fsync(fd) != 0) { what = "cannot sync it"; e = errno; }
    if (close(fd) != 0 && !what) { what = "cannot close it"; e = errno; }
    if (!what && rename(tmp, target) != 0) { what = "cannot replace it"; e = errno; }
    if (what) {
        unlink(tmp);
        return gait__fail(err, errlen, "cannot write %s: %s: %s", path, what, strerror(e));
    }
    if (sync_dir(target) != 0)
        return gait__fail(err, errlen, "%s: written, but its directory cannot be synced: %s", path,
                          strerror(errno));
    return GAIT_OK;
}

int gait_write_atomic(const char *path, const void *data, size_t len, const gait_write_opts *o,
                      char *err, size_t errlen)
{
    gait_write_opts dflt;
    if (!o) { gait_write_defaults(&dflt); o = &dflt; }
    int rc = gait_check_output_path(path, err, errlen);
    if (rc != GAIT_OK) return rc;
    char target[PATH_MAX], tmp[PATH_MAX + 64];
    struct stat st;
    int exists, fd;
    if ((rc = resolve(path, target, sizeof target, &st, &exists, err, errlen)) != GAIT_OK) return rc;
    if (exists && (rc = check_kind(path, target, o, err, errlen)) != GAIT_OK) return rc;
    /* A new file gets 0666 less the umask; an old one's mode is set by
     * install, and until then nobody else may read the temporary. */
    if ((rc = create_temp(target, exists ? 0600 : 0666, tmp, sizeof tmp, &fd, err, errlen)) != GAIT_OK)
        return GAIT_EIO;
    const char *p = data;
    size_t left = len, written = 0;
    while (left > 0) {
        size_t chunk = left;
        if (o->fail_after >= 0) {
            if (written >= (size_t)o->fail_after) { errno = ENOSPC; goto write_failed; }
            if (chunk > (size_t)o->fail_after - written) chunk = (size_t)o->fail_after - written;
        }
        ssize_t w = write(fd, p, chunk);
        if (w < 0) {
            if (errno == EINTR) continue;
            goto write_failed;
        }
        if (w == 0) { errno = ENOSPC; goto write_failed; }
        p += w;
        left -= (size_t)w;
        written += (size_t)w;
    }
    rc = install(fd, tmp, path, target, exists, &st, err, errlen);
    return rc == GAIT_OK ? GAIT_OK : GAIT_EIO;
write_failed: {
        int e = errno;
        close(fd);
        unlink(tmp);
        gait__fail(err, errlen, "cannot write %s: %s%s", path, strerror(e),
                   o->fail_after >= 0 ? " (injected by the test hook)" : "");
        return GAIT_EIO;
    }
}

int gait_reserve_temp(const char *path, char *tmp, size_t tmplen, char *err, size_t errlen)
{
    int rc = gait_check_output_path(path, err, errlen);
    if (rc != GAIT_OK) return rc;
    char target[PATH_MAX];
    struct stat st;
    int exists, fd;
    if ((rc = resolve(path, target, sizeof target, &st, &exists, err, errlen)) != GAIT_OK) return rc;
    if ((rc = create_temp(target, exists ? 0600 : 0666, tmp, tmplen, &fd, err, errlen)) != GAIT_OK)
        return GAIT_EIO;
    if (close(fd) != 0) {
        unlink(tmp);
        return gait__fail(err, errlen, "cannot write %s: no temporary file beside it: %s", path, strerror(errno));
    }
    return GAIT_OK;
}

/* Does the file at fd look like a whole picture of the format?  Head and
 * tail, so a picture cut short by a full disk is caught too. */
static const char *check_format(int fd, off_t size, const char *format)
{
    unsigned char head[16] = {0}, tail[64] = {0};
    size_t nt = size < (off_t)sizeof tail ? (size_t)size : sizeof tail;
    if (pread(fd, head, sizeof head, 0) < 0) return "cannot be read back";
    if (pread(fd, tail, nt, size - (off_t)nt) != (ssize_t)nt) return "cannot be read back";
    if (strcmp(format, "png") == 0) {
        static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        static const unsigned char iend[8] = {'I', 'E', 'N', 'D', 0xae, 'B', 0x60, 0x82};
        if (memcmp(head, sig, 8) != 0) return "is not a PNG (no PNG signature)";
        if (nt < 8 || memcmp(tail + nt - 8, iend, 8) != 0) return "is a PNG cut short (no IEND chunk)";
    } else if (strcmp(format, "svg") == 0) {
        if (memcmp(head, "<?xml", 5) != 0 && memcmp(head, "<svg", 4) != 0) return "is not an SVG";
        tail[nt < sizeof tail ? nt : sizeof tail - 1] = 0;
        if (!strstr((const char *)tail, "</svg>")) return "is an SVG cut short (no </svg>)";
    } else if (strcmp(format, "gif") == 0) {
        if (memcmp(head, "GIF8", 4) != 0) return "is not a GIF";
        if (tail[nt - 1] != 0x3b) return "is a GIF cut short (no trailer)";
    } else if (strcmp(format, "pdf") == 0) {
        if (memcmp(head, "%PDF", 4) != 0) return "is not a PDF";
        tail[nt < sizeof tail ? nt : sizeof tail - 1] = 0;
        if (!strstr((const char *)tail, "%%EOF")) return "is a PDF cut short (no %%EOF)";
    } else if (strcmp(format, "eps") == 0) {
        if (memcmp(head, "%!PS", 4) != 0) return "is not PostScript";
    }
    return NULL;
}

int gait_install_temp(const char *tmp, const char *path, const gait_write_opts *o, char *err, size_t errlen)
{
    gait_write_opts dflt;
    if (!o) { gait_write_defaults(&dflt); o = &dflt; }
    int rc = gait_check_output_path(path, err, errlen);
    if (rc != GAIT_OK) { unlink(tmp); return rc; }
    char target[PATH_MAX];
    struct stat st, tst;
    int exists;
    if ((rc = resolve(path, target, sizeof target, &st, &exists, err, errlen)) != GAIT_OK) {
        unlink(tmp);
        return rc;
    }
    if (exists && (rc = check_kind(path, target, o, err, errlen)) != GAIT_OK) { unlink(tmp); return rc; }
    int fd = open(tmp, O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) {
        gait__fail(err, errlen, "cannot write %s: the program writing it left no file: %s", path, strerror(errno));
        unlink(tmp);
        return GAIT_EIO;
    }
    /* The test hook: the writer's output ends after fail_after bytes. */
    if (o->fail_after >= 0 && fstat(fd, &tst) == 0 && tst.st_size > o->fail_after &&
        ftruncate(fd, o->fail_after) != 0) {
        close(fd); unlink(tmp);
        return gait__fail(err, errlen, "cannot write %s: the test hook cannot cut the file short", path);
    }
    const char *bad = NULL;
    if (fstat(fd, &tst) != 0) bad = "cannot be read back";
    else if (tst.st_size == 0) bad = "is empty (a full disk?)";
    else if (o->format) bad = check_format(fd, tst.st_size, o->format);
    if (bad) {
        close(fd);
        unlink(tmp);
        gait__fail(err, errlen, "cannot write %s: the new file %s; the old one is left as it was", path, bad);
        return GAIT_EIO;
    }
    rc = install(fd, tmp, path, target, exists, &st, err, errlen);
    return rc == GAIT_OK ? GAIT_OK : GAIT_EIO;
}
