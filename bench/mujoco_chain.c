/*
 * mujoco_chain.c: the MuJoCo peer of gait's benchmark (make bench).
 *
 * A planar chain of NROD uniform rods (0.1 m, 1 kg each, hinge joints about
 * y, the chain in the x-z plane, gravity -9.81 z) hangs from a fixed pivot
 * at the origin and is released from rest lying along +x.  RK4 at 0.4 ms,
 * contacts disabled, no damping or armature; every body's mass properties
 * are given explicitly (<inertial>) as those of a uniform rod: mass 1 kg,
 * centre at the rod's middle, inertia m l^2 / 12 about the axis of motion.
 * gait's side of the comparison (scripts/bench.lua) builds the same chain.
 *
 * Prints key = value lines for the script:
 *   version, steps (per run), repetitions, run_s and cpu_s (each run's wall
 *   and thread CPU time), median_s, median_cpu_s, steps_per_second (from
 *   the median wall time), tip_x, tip_z (tip of the last rod at 1 s).
 *
 * Not part of gait: compiled by `make bench` only when MuJoCo's headers are
 * present (Debian: libmujoco-dev).  Usage: mujoco_chain [repetitions]
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define NROD 11
#define ROD_L 0.1
#define ROD_M 1.0
#define DT 0.0004
#define DURATION 10.0
#define TIP_TIME 1.0

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *x, int n)
{
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* Appends formatted text to buf (capacity cap, length *len). */
static void put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + *len, cap - *len, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= cap - *len) {
        fprintf(stderr, "mujoco_chain: XML buffer too small\n");
        exit(1);
    }
    *len += (size_t)n;
}

static void build_xml(char *buf, size_t cap)
{
    size_t len = 0;
    const double I = ROD_M * ROD_L * ROD_L / 12.0;
    put(buf, cap, &len,
        "<mujoco model=\"chain\">\n"
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
        "  <option timestep=\"%.17g\" integrator=\"RK4\" gravity=\"0 0 -9.81\">\n"
        "    <flag contact=\"disable\"/>\n"
        "  </option>\n"
        "  <default>\n"
        "    <joint type=\"hinge\" axis=\"0 1 0\" pos=\"0 0 0\" damping=\"0\" armature=\"0\"/>\n"
        "    <geom type=\"capsule\" size=\"0.005\" contype=\"0\" conaffinity=\"0\"/>\n"
        "  </default>\n"
        "  <worldbody>\n", DT);
    for (int i = 0; i < NROD; i++) {
        put(buf, cap, &len, "%*s<body name=\"rod%d\" pos=\"%.17g 0 0\">\n", 4 + 2 * i, "",
            i + 1, i == 0 ? 0.0 : ROD_L);
        put(buf, cap, &len, "%*s<joint name=\"j%d\"/>\n", 6 + 2 * i, "", i + 1);
        /* Thin rod along x: inertia I about y and z, (nearly) none about x. */
        put(buf, cap, &len,
            "%*s<inertial pos=\"%.17g 0 0\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n",
            6 + 2 * i, "", 0.5 * ROD_L, ROD_M, 1e-9, I, I);
        put(buf, cap, &len, "%*s<geom fromto=\"0 0 0 %.17g 0 0\"/>\n", 6 + 2 * i, "", ROD_L);
        if (i == NROD - 1)
            put(buf, cap, &len, "%*s<site name=\"tip\" pos=\"%.17g 0 0\"/>\n", 6 + 2 * i, "", ROD_L);
    }
    for (int i = NROD - 1; i >= 0; i--) put(buf, cap, &len, "%*s</body>\n", 4 + 2 * i, "");
    put(buf, cap, &len, "  </worldbody>\n</mujoco>\n");
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 7;
    if (reps < 1 || reps > 1000) {
        fprintf(stderr, "usage: mujoco_chain [repetitions 1..1000]\n");
        return 2;
    }
    static char xml[16384];
    build_xml(xml, sizeof xml);
    if (getenv("MUJOCO_CHAIN_XML")) fputs(xml, stderr);

    mjVFS *vfs = malloc(sizeof *vfs);
    if (!vfs) return 1;
    mj_defaultVFS(vfs);
    const int xlen = (int)strlen(xml);
    if (mj_makeEmptyFileVFS(vfs, "chain.xml", xlen) != 0) {
        fprintf(stderr, "mujoco_chain: cannot create the in-memory file\n");
        return 1;
    }
    int fi = mj_findFileVFS(vfs, "chain.xml");
    memcpy(vfs->filedata[fi], xml, (size_t)xlen);
    char err[1000] = "";
    mjModel *m = mj_loadXML("chain.xml", vfs, err, sizeof err);
    mj_deleteVFS(vfs);
    free(vfs);
    if (!m) {
        fprintf(stderr, "mujoco_chain: %s\n", err);
        return 1;
    }
    if (m->nq != NROD || m->nv != NROD) {
        fprintf(stderr, "mujoco_chain: expected %d coordinates, got %d\n", NROD, m->nq);
        return 1;
    }
    mjData *d = mj_makeData(m);
    int tip = mj_name2id(m, mjOBJ_SITE, "tip");
    const long nstep = (long)(DURATION / DT + 0.5);
    const long ntip = (long)(TIP_TIME / DT + 0.5);

    /* The released state is qpos = qvel = 0 (the chain lies along +x). */
    double tip_x = 0, tip_z = 0;
    double *run = malloc(2 * (size_t)reps * sizeof *run), *cpu = run + reps;
    for (int r = -1; r < reps; r++) {   /* r = -1: untimed warm-up */
        mj_resetData(m, d);
        double c0 = clock_s(CLOCK_THREAD_CPUTIME_ID), t0 = clock_s(CLOCK_MONOTONIC);
        for (long k = 0; k < nstep; k++) {
            mj_step(m, d);
            if (r == -1 && k + 1 == ntip) {
                mj_kinematics(m, d);   /* positions of the state just reached */
                tip_x = d->site_xpos[3 * tip];
                tip_z = d->site_xpos[3 * tip + 2];
            }
        }
        double dt = clock_s(CLOCK_MONOTONIC) - t0, dc = clock_s(CLOCK_THREAD_CPUTIME_ID) - c0;
        if (r >= 0) { run[r] = dt; cpu[r] = dc; }
    }
    printf("version = %s\n", mj_versionString());
    printf("steps = %ld\n", nstep);
    printf("repetitions = %d\n", reps);
    printf("time = %.17g\n", d->time);
    printf("run_s =");
    for (int r = 0; r < reps; r++) printf(" %.6g", run[r]);
    printf("\n");
    printf("cpu_s =");
    for (int r = 0; r < reps; r++) printf(" %.6g", cpu[r]);
    printf("\n");
    double med = median(run, reps);
    printf("median_s = %.9g\n", med);
    printf("median_cpu_s = %.9g\n", median(cpu, reps));
    printf("steps_per_second = %.9g\n", (double)nstep / med);
    printf("tip_x = %.17g\n", tip_x);
    printf("tip_z = %.17g\n", tip_z);
    free(run);
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}
