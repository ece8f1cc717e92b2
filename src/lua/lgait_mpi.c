/*
 * lgait_mpi.c: gait._mpi, the few MPI calls gait.jobs needs, on Open MPI.
 *
 * Compiled with MPI only when the Makefile finds it (GAIT_HAVE_MPI); without
 * it, and in a process mpirun (or srun) did not start, gait._mpi is
 * { available = false, rank = 0, size = 1 } and gait.jobs runs on threads.
 * MPI is started once per process, by the first state that opens gait (the
 * main one: worker threads' states open gait later and only read it).  Only
 * the main thread calls MPI (MPI_THREAD_FUNNELED).
 *
 *   gait._mpi.send(dest, text)        to rank dest
 *   gait._mpi.recv() -> source, text  from any rank (blocks)
 *   gait._mpi.probe() -> bool         a message is waiting
 *   gait._mpi.bcast(text | nil) -> text   rank 0's text on every rank
 *   gait._mpi.solo(on)                gait.jobs running jobs: searches stay local
 *   gait._mpi.abort(status)           every rank ends
 *
 * gait.search called on every rank shares each generation's candidates
 * among the ranks (lgait_mpi_split, from lgait_search.c); inside a
 * gait.jobs job, or on a worker thread, a search is the rank's own.
 *
 * Ranks other than 0 send their standard output to /dev/null, so a script
 * prints once (GAIT_MPI_OUTPUT=all keeps every rank's).  Errors go to
 * stderr from every rank.  GAIT_MPI=off: never start MPI.
 */
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"

/* _mpi.worker: this state is a gait.jobs worker thread's. */
static void set_worker(lua_State *L)
{
    int worker = lua_getfield(L, LUA_REGISTRYINDEX, LGAIT_WORKER_KEY) != LUA_TNIL;
    lua_pop(L, 1);
    lua_pushboolean(L, worker);
    lua_setfield(L, -2, "worker");
}

#ifdef GAIT_HAVE_MPI
#include <mpi.h>

/* MPI is a process-wide resource; these mirror it and are set once, by the
 * main thread, before any worker thread exists. */
static int mpi_started = 0;
static int mpi_rank = 0, mpi_size = 1;
static pthread_t mpi_thread;
/* > 0 while gait.jobs runs jobs: a search inside a job is that rank's
 * alone.  Only the main thread changes or reads it. */
static int mpi_solo = 0;

enum { JOBS_TAG = 26 };

/* GAIT_MPI=off: a child a rank starts (scripts/search_seeds.lua) inherits
 * the rank's environment but must not join its MPI job. */
static int under_mpirun(void)
{
    const char *off = getenv("GAIT_MPI");
    if (off && strcmp(off, "off") == 0) return 0;
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK");
}

/* For gait.so in another interpreter: finalise at a normal exit. */
static void finalize_at_exit(void)
{
    int done = 0;
    MPI_Finalized(&done);
    if (!done) MPI_Finalize();
}

static void start_mpi(void)
{
    if (mpi_started || !under_mpirun()) return;
    int provided;
    MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &mpi_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &mpi_size);
    mpi_started = 1;
    mpi_thread = pthread_self();
    atexit(finalize_at_exit);
    const char *out = getenv("GAIT_MPI_OUTPUT");
    if (mpi_rank != 0 && !(out && strcmp(out, "all") == 0)) {
        /* Only onto the real device: a /dev/null that is a file or a link
         * (a broken machine) would collect every rank's output. */
        int fd = open("/dev/null", O_WRONLY | O_NOFOLLOW);
        struct stat st;
        if (fd >= 0 && fstat(fd, &st) == 0 && S_ISCHR(st.st_mode)) dup2(fd, STDOUT_FILENO);
        if (fd >= 0) close(fd);
    }
}

void lgait_mpi_exit(int ok)
{
    if (!mpi_started) return;
    int done = 0;
    MPI_Finalized(&done);
    if (done) return;
    /* A rank that failed must take the others down: they may be waiting
     * for it, and MPI_Finalize would wait for them. */
    if (!ok) MPI_Abort(MPI_COMM_WORLD, EXIT_FAILURE);
    MPI_Finalize();
}

static int checked_len(lua_State *L, size_t len)
{
    if (len > INT_MAX) luaL_error(L, "gait.jobs: a message of %d MB is too long for MPI", (int)(len >> 20));
    return (int)len;
}

static int l_send(lua_State *L)
{
    int dest = (int)luaL_checkinteger(L, 1);
    size_t len;
    const char *s = luaL_checklstring(L, 2, &len);
    if (dest < 0 || dest >= mpi_size) return luaL_error(L, "gait._mpi.send: no rank %d", dest);
    MPI_Send(s, checked_len(L, len), MPI_BYTE, dest, JOBS_TAG, MPI_COMM_WORLD);
    return 0;
}

static int l_recv(lua_State *L)
{
    MPI_Status st;
    MPI_Probe(MPI_ANY_SOURCE, JOBS_TAG, MPI_COMM_WORLD, &st);
    int count = 0;
    MPI_Get_count(&st, MPI_BYTE, &count);
    luaL_Buffer b;
    char *buf = luaL_buffinitsize(L, &b, (size_t)count);
    MPI_Recv(buf, count, MPI_BYTE, st.MPI_SOURCE, JOBS_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    luaL_pushresultsize(&b, (size_t)count);
    lua_pushinteger(L, st.MPI_SOURCE);
    lua_insert(L, -2);
    return 2;
}

static int l_probe(lua_State *L)
{
    int flag = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, JOBS_TAG, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    lua_pushboolean(L, flag);
    return 1;
}

static int l_bcast(lua_State *L)
{
    long long len = 0;
    size_t slen = 0;
    const char *s = NULL;
    if (mpi_rank == 0) {
        s = luaL_checklstring(L, 1, &slen);
        len = checked_len(L, slen);
    }
    MPI_Bcast(&len, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    if (mpi_rank == 0) {
        MPI_Bcast((void *)s, (int)len, MPI_BYTE, 0, MPI_COMM_WORLD);
        lua_pushvalue(L, 1);
        return 1;
    }
    luaL_Buffer b;
    char *buf = luaL_buffinitsize(L, &b, (size_t)len);
    MPI_Bcast(buf, (int)len, MPI_BYTE, 0, MPI_COMM_WORLD);
    luaL_pushresultsize(&b, (size_t)len);
    return 1;
}

/* The generation's costs: each rank filled its own candidates' and left
 * +inf for the rest, so the element-wise minimum is every rank's. */
static void share_costs(void *ctx, double *costs, int count)
{
    (void)ctx;
    MPI_Allreduce(MPI_IN_PLACE, costs, count, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
}

void lgait_mpi_split(gait_ga_opts *o)
{
    if (!mpi_started || mpi_size < 2 || mpi_solo > 0 || !pthread_equal(pthread_self(), mpi_thread)) return;
    o->part = mpi_rank;
    o->parts = mpi_size;
    o->share = share_costs;
    o->share_ctx = NULL;
}

/* gait._mpi.abort(status): ends every rank now (os.exit with a failure
 * status under mpirun; see lua/gait/mpi.lua). */
static int l_abort(lua_State *L)
{
    int status = (int)luaL_optinteger(L, 1, EXIT_FAILURE);
    fflush(NULL);
    MPI_Abort(MPI_COMM_WORLD, status ? status : EXIT_FAILURE);
    return 0;
}

/* gait._mpi.solo(true | false): entering or leaving gait.jobs' jobs. */
static int l_solo(lua_State *L)
{
    mpi_solo += lua_toboolean(L, 1) ? 1 : -1;
    if (mpi_solo < 0) mpi_solo = 0;
    return 0;
}

void lgait_open_mpi(lua_State *L)
{
    start_mpi();
    lua_createtable(L, 0, 8);
    set_worker(L);
    lua_pushboolean(L, 1); /* built with MPI; size > 1 only under mpirun */
    lua_setfield(L, -2, "available");
    lua_pushinteger(L, mpi_rank);
    lua_setfield(L, -2, "rank");
    lua_pushinteger(L, mpi_size);
    lua_setfield(L, -2, "size");
    static const luaL_Reg fns[] = {
        {"send", l_send}, {"recv", l_recv}, {"probe", l_probe}, {"bcast", l_bcast}, {"solo", l_solo},
        {"abort", l_abort},
        {NULL, NULL}};
    if (mpi_started) luaL_setfuncs(L, fns, 0);
    lua_setfield(L, -2, "_mpi");
}

#else

void lgait_mpi_exit(int ok)
{
    (void)ok;
}

void lgait_mpi_split(gait_ga_opts *o)
{
    (void)o;
}

void lgait_open_mpi(lua_State *L)
{
    lua_createtable(L, 0, 4);
    set_worker(L);
    lua_pushboolean(L, 0);
    lua_setfield(L, -2, "available");
    lua_pushinteger(L, 0);
    lua_setfield(L, -2, "rank");
    lua_pushinteger(L, 1);
    lua_setfield(L, -2, "size");
    lua_setfield(L, -2, "_mpi");
}

#endif
