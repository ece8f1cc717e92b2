/*
 * lgait_jobs.c: the thread pool behind gait.jobs.  A Lua state cannot be
 * shared between threads, so each worker thread opens a state of its own,
 * loads gait and the job function's module file into it, and runs jobs
 * from a shared queue.  Jobs and results cross between states as plain-data
 * text (gait.plain); the calling state hears of each result as it arrives,
 * so it can rewrite its checkpoint and progress line as the sweep goes.
 *
 *   gait._jobs_threads(spec, texts, nthreads, on_done) -> complete
 *       spec: the text gait.jobs' worker() turns into the job runner;
 *       texts: array of job texts; on_done(k, ok, text) per finished job k;
 *       complete is false when SIGINT stopped the sweep early.
 *   gait._jobs_lock(path) -> handle   (an exclusive lock on path; h:unlock())
 *   gait._isatty(fd) -> bool;  gait._cores() -> processors online
 *   gait._interrupts() -> SIGINTs consumed so far (by the calling thread's
 *       states): a job whose count changed was cut short, not finished.
 */
/* flock(2): a lock another descriptor in this same process also meets. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "lua/lgait.h"

int luaopen_gait(lua_State *L);

/* Interrupts consumed by states of the main thread; worker states never
 * consume one (lgait_jobs_note_interrupt), so only that thread counts. */
static long interrupts_consumed = 0;

int lgait_jobs_note_interrupt(lua_State *L)
{
    int worker = lua_getfield(L, LUA_REGISTRYINDEX, LGAIT_WORKER_KEY) != LUA_TNIL;
    lua_pop(L, 1);
    if (worker) return 0;
    interrupts_consumed++;
    return 1;
}

static int l_interrupts(lua_State *L)
{
    lua_pushinteger(L, interrupts_consumed);
    return 1;
}

typedef struct {
    char *text;
    size_t len;
} text_buf;

typedef struct {
    pthread_mutex_t mu;
    pthread_cond_t finished_cv;
    text_buf spec, path, cpath;
    size_t njobs;
    text_buf *job;
    text_buf *result;
    int *ok;
    size_t *order;      /* job indices in the order they finished */
    size_t next;        /* the next job to hand out */
    size_t nfinished;
    int stop;           /* hand out no more jobs */
    int alive;          /* worker threads still running */
    char *fatal;        /* why a worker could not start, if one could not */
} pool;

static int copy_text(text_buf *b, const char *s, size_t len)
{
    b->text = malloc(len + 1);
    if (!b->text) return 0;
    memcpy(b->text, s, len);
    b->text[len] = '\0';
    b->len = len;
    return 1;
}

static void pool_free(pool *p)
{
    free(p->spec.text);
    free(p->path.text);
    free(p->cpath.text);
    for (size_t i = 0; i < p->njobs; i++) {
        if (p->job) free(p->job[i].text);
        if (p->result) free(p->result[i].text);
    }
    free(p->job);
    free(p->result);
    free(p->ok);
    free(p->order);
    free(p->fatal);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->finished_cv);
}

void lgait_worker_gait(lua_State *W, const char *path, size_t path_len, const char *cpath, size_t cpath_len)
{
    lua_pushboolean(W, 1);
    lua_setfield(W, LUA_REGISTRYINDEX, LGAIT_WORKER_KEY);
    luaL_openlibs(W);
    lua_getglobal(W, "package");
    if (path) {
        lua_pushlstring(W, path, path_len);
        lua_setfield(W, -2, "path");
    }
    if (cpath) {
        lua_pushlstring(W, cpath, cpath_len);
        lua_setfield(W, -2, "cpath");
    }
    lua_pop(W, 1);
    luaL_getsubtable(W, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushcfunction(W, luaopen_gait);
    lua_setfield(W, -2, "gait");
    lua_pop(W, 1);
    lua_getglobal(W, "require");
    lua_pushliteral(W, "gait");
    lua_call(W, 1, 1);
    lua_pushvalue(W, -1);
    lua_setglobal(W, "gait");
}

/* Runs in the worker's state, protected: the package paths of the calling
 * state, gait itself, then the runner gait.jobs builds from the spec. */
static int worker_open(lua_State *W)
{
    pool *p = lua_touserdata(W, 1);
    lgait_worker_gait(W, p->path.text, p->path.len, p->cpath.text, p->cpath.len);
    lua_pop(W, 1);
    lua_getglobal(W, "require");
    lua_pushliteral(W, "gait.jobs");
    lua_call(W, 1, 1);
    lua_getfield(W, -1, "worker");
    lua_pushlstring(W, p->spec.text, p->spec.len);
    lua_call(W, 1, 1);
    return 1;
}

static void set_fatal(pool *p, const char *msg)
{
    pthread_mutex_lock(&p->mu);
    if (!p->fatal) {
        size_t n = strlen(msg);
        p->fatal = malloc(n + 1);
        if (p->fatal) memcpy(p->fatal, msg, n + 1);
    }
    p->stop = 1;
    pthread_mutex_unlock(&p->mu);
}

/* One job in W, whose runner is at index 1: its result text and whether
 * the job succeeded (the runner catches the job's own errors; what reaches
 * here is a failure of the runner, such as memory). */
static void run_job(lua_State *W, pool *p, size_t i)
{
    lua_settop(W, 1);
    lua_pushvalue(W, 1);
    lua_pushlstring(W, p->job[i].text, p->job[i].len);
    int ok = 0;
    if (lua_pcall(W, 1, 2, 0) == LUA_OK)
        ok = lua_toboolean(W, -2);
    size_t len = 0;
    const char *s = lua_tolstring(W, -1, &len);
    if (!s) {
        s = "gait.jobs: the job runner returned no text";
        len = strlen(s);
        ok = 0;
    }
    text_buf out = {NULL, 0};
    if (!copy_text(&out, s, len)) ok = 0; /* out.text stays NULL: reported as out of memory */
    pthread_mutex_lock(&p->mu);
    p->result[i] = out;
    p->ok[i] = ok;
    p->order[p->nfinished++] = i;
    pthread_cond_signal(&p->finished_cv);
    pthread_mutex_unlock(&p->mu);
}

static void *worker(void *arg)
{
    pool *p = arg;
    lua_State *W = luaL_newstate();
    if (!W) {
        set_fatal(p, "gait.jobs: a worker thread cannot create its Lua state: out of memory");
    } else {
        lua_pushcfunction(W, worker_open);
        lua_pushlightuserdata(W, p);
        if (lua_pcall(W, 1, 1, 0) != LUA_OK) {
            const char *msg = lua_tostring(W, -1);
            set_fatal(p, msg ? msg : "gait.jobs: a worker thread cannot load its job function");
        } else {
            for (;;) {
                pthread_mutex_lock(&p->mu);
                int take = !p->stop && p->next < p->njobs;
                size_t i = p->next;
                if (take) p->next++;
                pthread_mutex_unlock(&p->mu);
                if (!take) break;
                run_job(W, p, i);
            }
        }
        lua_close(W);
    }
    pthread_mutex_lock(&p->mu);
    p->alive--;
    pthread_cond_signal(&p->finished_cv);
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

static int pool_init(lua_State *L, pool *p, size_t njobs)
{
    size_t len;
    const char *s = luaL_checklstring(L, 1, &len);
    int ok = copy_text(&p->spec, s, len);
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "path");
    s = lua_tolstring(L, -1, &len);
    ok = ok && s && copy_text(&p->path, s, len);
    lua_getfield(L, -2, "cpath");
    s = lua_tolstring(L, -1, &len);
    ok = ok && s && copy_text(&p->cpath, s, len);
    lua_pop(L, 3);
    p->njobs = njobs;
    p->job = calloc(njobs ? njobs : 1, sizeof *p->job);
    p->result = calloc(njobs ? njobs : 1, sizeof *p->result);
    p->ok = calloc(njobs ? njobs : 1, sizeof *p->ok);
    p->order = calloc(njobs ? njobs : 1, sizeof *p->order);
    ok = ok && p->job && p->result && p->ok && p->order;
    for (size_t i = 0; ok && i < njobs; i++) {
        lua_geti(L, 2, (lua_Integer)i + 1);
        s = lua_tolstring(L, -1, &len);
        if (!s) {
            lua_pop(L, 1);
            pool_free(p);
            return luaL_error(L, "gait._jobs_threads: texts[%d]: expected a string", (int)i + 1);
        }
        ok = copy_text(&p->job[i], s, len);
        lua_pop(L, 1);
    }
    if (!ok) {
        pool_free(p);
        return luaL_error(L, "gait.jobs: out of memory for %d jobs", (int)njobs);
    }
    return 0;
}

static void wait_a_while(pool *p)
{
    /* Wake at least every 0.2 s to notice SIGINT. */
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_nsec += 200000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    pthread_cond_timedwait(&p->finished_cv, &p->mu, &until);
}

static int l_jobs_threads(lua_State *L)
{
    luaL_checkstring(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_Integer nthreads = luaL_checkinteger(L, 3);
    luaL_checktype(L, 4, LUA_TFUNCTION);
    lua_Integer n = luaL_len(L, 2);
    if (n < 0) n = 0;
    if (nthreads < 1) nthreads = 1;
    if (nthreads > n) nthreads = n > 0 ? n : 1;
    if (nthreads > 256) nthreads = 256;

    pool p;
    memset(&p, 0, sizeof p);
    pthread_mutex_init(&p.mu, NULL);
    pthread_cond_init(&p.finished_cv, NULL);
    pool_init(L, &p, (size_t)n);

    pthread_t tid[256];
    int started = 0;
    for (int t = 0; t < nthreads; t++) {
        pthread_mutex_lock(&p.mu);
        p.alive++;
        pthread_mutex_unlock(&p.mu);
        if (pthread_create(&tid[t], NULL, worker, &p) != 0) {
            pthread_mutex_lock(&p.mu);
            p.alive--;
            pthread_mutex_unlock(&p.mu);
            break;
        }
        started++;
    }

    /* Report finished jobs to on_done in the order they finished; an error
     * in on_done stops the pool, which is joined before the error goes on. */
    size_t reported = 0;
    int interrupted = 0, failed = 0;
    for (;;) {
        pthread_mutex_lock(&p.mu);
        while (reported == p.nfinished && p.alive > 0 && !lgait_interrupted)
            wait_a_while(&p);
        if (lgait_interrupted && !interrupted) {
            p.stop = 1;
            interrupted = 1;
        }
        while (interrupted && p.alive > 0) /* the running jobs stop on the flag too */
            wait_a_while(&p);
        size_t upto = p.nfinished;
        int done = p.alive == 0 && reported == upto;
        pthread_mutex_unlock(&p.mu);
        if (done) break;
        for (; reported < upto; reported++) {
            size_t i = p.order[reported];
            /* After SIGINT a result may come from a cut-short run: dropped,
             * so the job runs again on resume. */
            if (failed || interrupted) continue;
            lua_pushvalue(L, 4);
            lua_pushinteger(L, (lua_Integer)i + 1);
            lua_pushboolean(L, p.ok[i]);
            if (p.result[i].text)
                lua_pushlstring(L, p.result[i].text, p.result[i].len);
            else
                lua_pushliteral(L, "gait.jobs: out of memory for a job's result");
            free(p.result[i].text);
            p.result[i].text = NULL;
            if (lua_pcall(L, 3, 0, 0) != LUA_OK) {
                failed = 1;
                pthread_mutex_lock(&p.mu);
                p.stop = 1;
                pthread_mutex_unlock(&p.mu);
            }
        }
    }
    for (int t = 0; t < started; t++)
        pthread_join(tid[t], NULL);

    if (failed) {
        pool_free(&p);
        return lua_error(L); /* on_done's error, on top of the stack */
    }
    if (p.fatal || started == 0) {
        lua_pushstring(L, p.fatal ? p.fatal : "gait.jobs: cannot start a worker thread");
        pool_free(&p);
        return lua_error(L);
    }
    pool_free(&p);
    if (interrupted) lgait_consume_interrupt(L);
    lua_pushboolean(L, !interrupted && reported == (size_t)n);
    return 1;
}

/* The checkpoint's lock: flock on a file beside it (the checkpoint itself
 * is replaced by each rewrite), held while the sweep runs, so two runs never
 * rewrite one checkpoint. */
typedef struct {
    int fd;
} job_lock;

static void release(job_lock *k)
{
    if (k->fd >= 0) {
        close(k->fd); /* closing drops the lock */
        k->fd = -1;
    }
}

static int lock_release(lua_State *L)
{
    release(luaL_checkudata(L, 1, "gait.jobs_lock"));
    return 0;
}

static int l_jobs_lock(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    job_lock *k = lua_newuserdatauv(L, sizeof *k, 0);
    k->fd = -1;
    luaL_setmetatable(L, "gait.jobs_lock");
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        return luaL_error(L, "%s: cannot open the lock file: %s", path, strerror(errno));
    k->fd = fd;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        release(k);
        if (e == EWOULDBLOCK)
            return luaL_error(L, "%s: locked: another run is using this checkpoint", path);
        return luaL_error(L, "%s: cannot lock: %s", path, strerror(e));
    }
    return 1;
}

static int l_cores(lua_State *L)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    lua_pushinteger(L, n > 0 ? n : 1);
    return 1;
}

static int l_isatty(lua_State *L)
{
    lua_pushboolean(L, isatty((int)luaL_checkinteger(L, 1)));
    return 1;
}

void lgait_open_jobs(lua_State *L)
{
    if (luaL_newmetatable(L, "gait.jobs_lock")) {
        lua_pushcfunction(L, lock_release);
        lua_setfield(L, -2, "__gc");
        lua_pushcfunction(L, lock_release);
        lua_setfield(L, -2, "__close");
        lua_newtable(L);
        lua_pushcfunction(L, lock_release);
        lua_setfield(L, -2, "unlock");
        lua_setfield(L, -2, "__index");
    }
    lua_pop(L, 1);
    lua_pushcfunction(L, l_jobs_threads);
    lua_setfield(L, -2, "_jobs_threads");
    lua_pushcfunction(L, l_jobs_lock);
    lua_setfield(L, -2, "_jobs_lock");
    lua_pushcfunction(L, l_isatty);
    lua_setfield(L, -2, "_isatty");
    lua_pushcfunction(L, l_cores);
    lua_setfield(L, -2, "_cores");
    lua_pushcfunction(L, l_interrupts);
    lua_setfield(L, -2, "_interrupts");
}
