/*
 * lgait.h: shared declarations of the Lua binding (not part of the core API).
 *
 * The binding is split by area, one lgait_<area>.c per concern; each exports
 * one lgait_open_<area>(L) that adds its functions to the gait table on top
 * of the stack and registers its metatables.
 */
#ifndef LGAIT_H
#define LGAIT_H

#include <lua.h>
#include <lauxlib.h>
#include <signal.h>

#include "gait.h"

/* Raised by SIGINT while gait code runs; the core's long loops poll it. */
extern volatile sig_atomic_t lgait_interrupted;

/* The registry key marking a gait.jobs worker thread's state. */
#define LGAIT_WORKER_KEY "gait.jobs_worker"

/* Metatable names of gait's userdata. */
#define LGAIT_MODEL "gait.model"
#define LGAIT_RUN   "gait.simulation"

void lgait_open_model(lua_State *L);
void lgait_open_sim(lua_State *L);
void lgait_open_run(lua_State *L);
void lgait_open_runs(lua_State *L);
/* A batch of the given width (0: the widest) on m, left on the stack
 * (freed by __gc), or an error naming who (lgait_runs.c). */
gait_batch *lgait_push_batch(lua_State *L, const gait_model *m, int width, const char *who);
void lgait_open_search(lua_State *L);
void lgait_open_params(lua_State *L);
void lgait_open_misc(lua_State *L);
/* An animal's gait table at t: controller parameters and start. */
void lgait_read_ctrl_params(lua_State *L, int t, const char *gname, gait_ctrl_params *p);
void lgait_read_start(lua_State *L, int t, const char *gname, gait_start *st);
/* gait.measure, gait.classify_gallop, gait.cot_taylor (lgait_measure.c). */
void lgait_open_measure(lua_State *L);
/* The paper's measures, validity included, into the table on top. */
void lgait_push_measures(lua_State *L, const gait_measures *me, gait_gait g);
/* One stride record as a new table on the stack. */
void lgait_push_stride(lua_State *L, const gait_stride *s);
/* gait.run's options (less the trace and the progress line) from the
 * table at O, checked, errors naming `where` (lgait_run.c). */
void lgait_read_measured_opts(lua_State *L, int O, const char *where, gait_measured_opts *mo);
/* A run's data and a buffer of cap stride records, owned by a userdata
 * pushed on the stack. */
gait_data *lgait_new_runbuf(lua_State *L, const gait_model *m, int cap, gait_stride **strides);
/* The result table of a finished run, as gait._run returns it (no trace). */
void lgait_push_run_result(lua_State *L, const gait_model *m, const gait_controller *c, const char *gname,
                           const gait_measured *r, const gait_data *d, int settle);
/* t[k] = v in the table on top. */
void lgait_setnum(lua_State *L, const char *k, double v);
/* A zeroed userdata of size bytes, pushed, whose metatable `name` (made
 * on first use) has gc as its __gc: what the binding's C resources hang
 * on, so that they are freed when a call raises as when it returns. */
void *lgait_new_owned(lua_State *L, size_t size, const char *name, lua_CFunction gc);
/* The arguments (model, "trot"|"gallop", params, opts) of a controlled call:
 * checks the gait name and the tables at 2..4, reads the parameters and
 * returns an initialised controller in a userdata Lua frees (pushed). */
gait_controller *lgait_controller_args(lua_State *L, const char *where, const gait_model *m,
                                       const char **gname, gait_ctrl_params *p);

/* Model userdata at idx (raises a Lua error if it is not one). */
const gait_model *lgait_checkmodel(lua_State *L, int idx);
/* Ground description table at t into g (raises on bad fields). */
void lgait_read_ground(lua_State *L, int t, gait_ground *g);
/* States are tables {q = {...}, qd = {...}} in coordinate order. */
void lgait_push_state(lua_State *L, const gait_model *m, const double *q, const double *qd);
void lgait_read_state(lua_State *L, int idx, const gait_model *m, double *q, double *qd);
/* Traces are row-major buffers of ncol doubles per row.  Pushes column col
 * as an array; sets q, qd (nq columns each from qcol), force_x and force_y
 * (per foot, interleaved from fcol), names and n in the table on top. */
void lgait_push_column(lua_State *L, const double *buf, size_t nrow, size_t ncol, size_t col);
void lgait_set_state_columns(lua_State *L, const gait_model *m, const double *buf, size_t nrow,
                             size_t ncol, size_t qcol, size_t fcol);
/* Called when a C loop stopped on the interrupt flag: clears the flag and
 * the REPL's pending hook, so the partial result reaches the caller. */
void lgait_consume_interrupt(lua_State *L);
/* gait._stats: power-law fits and trend tests (lgait_stats.c). */
void lgait_open_stats(lua_State *L);
/* gait._bench: timing loops of scripts/bench.lua (lgait_bench.c). */
void lgait_open_bench(lua_State *L);
/* gait._bench.lane_force and batch_reports (lgait_bench_lanes.c). */
int lgait_bench_lane_force(lua_State *L);
int lgait_bench_batch_reports(lua_State *L);
/* gait._bench.cpus and pin (lgait_bench_cpus.c). */
int lgait_bench_cpus(lua_State *L);
int lgait_bench_pin(lua_State *L);
/* gait._cycle, gait._cycle_hopper: limit cycles (lgait_cycle.c). */
void lgait_open_cycle(lua_State *L);
/* gait._jobs_threads and friends: gait.jobs' thread pool (lgait_jobs.c). */
void lgait_open_jobs(lua_State *L);
/* A worker thread's own state W made ready (lgait_jobs.c): marked a
 * worker, the standard libraries, the given package paths (NULL: left as
 * they are), gait required and set as the global; leaves gait on W's
 * stack.  Raises on error: call it protected. */
void lgait_worker_gait(lua_State *W, const char *path, size_t path_len, const char *cpath, size_t cpath_len);
/* Called as an interrupt is consumed in L: 0 in a gait.jobs worker's state
 * (the flag stays up for the sweep to see and stop on), else 1, counting
 * it for gait._interrupts(). */
int lgait_jobs_note_interrupt(lua_State *L);
/* gait._mpi, and the end of MPI at exit (ok: finalise; else abort every
 * rank): lgait_mpi.c, a stub without MPI. */
void lgait_open_mpi(lua_State *L);
void lgait_mpi_exit(int ok);
/* Shares o's generations among the MPI ranks when the search runs on every
 * rank (MPI up, size > 1, main thread, not inside gait.jobs); else no-op. */
void lgait_mpi_split(gait_ga_opts *o);
/* gait._write_atomic and friends: the core's atomic writer (lgait_files.c). */
void lgait_open_files(lua_State *L);
/* The test hook's verdict for the next write of len bytes: -1 (write it)
 * or the byte count after which it fails; consumes one allowed write. */
long lgait_take_write_failure(lua_State *L, size_t len);
/* Starts d and c (initialised with the run's parameters) from the run state
 * table at idx (a gait.cycle result's run_state): lgait_cycle.c. */
void lgait_apply_run_state(lua_State *L, int idx, const gait_model *m, gait_controller *c, gait_data *d);

/* gait._controller_impl: controllers written in Lua (lgait_control.c).
 * lgait_lua_controller makes the host of the controller table at spec
 * (gait.controller's: impl, init, event, step, budget), whose callbacks see
 * a copy of the gait table at params; the host's userdata is pushed and
 * must stay on the stack for the run.  *impl: its implementation. */
void lgait_open_control(lua_State *L);
const gait_action_host *lgait_lua_controller(lua_State *L, int spec, int params, const gait_ctrl_impl **impl);
/* The added parameters of impl from the gait table at t (its
 * controller_params table) into p, checked against their descriptors,
 * and into the view the host's callbacks see. */
void lgait_read_added_params(lua_State *L, int t, const char *gname, const gait_ctrl_impl *impl,
                             const gait_action_host *host, gait_ctrl_params *p);
/* Hosts for a search's evaluators over the Lua controller in the file at
 * path (lgait_workers.c): each in a Lua state of its own, which loads gait
 * and the file, with a copy of the gait table at params for its view; its
 * implementation must match impl.  Pushes the factory's userdata, which
 * must stay on the stack while evaluators are made (on this thread). */
const gait_host_factory *lgait_host_factory(lua_State *L, const char *path, int params, const gait_ctrl_impl *impl);
/* Parameter d's row of gait.parameters, named name, pushed (lgait_params.c). */
void lgait_push_param_row(lua_State *L, const gait_param_desc *d, const char *name);
/* The full failure (traceback included) of a Lua controller, or NULL. */
const char *lgait_controller_error(const gait_controller *c);

/* gait._load_data: animal files in a Lua state of their own (lgait_sandbox.c). */
void lgait_open_sandbox(lua_State *L);

/* Reads t[key] as a finite number; `where` names the table for messages. */
double lgait_number_field(lua_State *L, int t, const char *where, const char *key,
                          int required, double dflt);
/* Pushes t[key], which must be a table (else the error names it and
 * `expected`); returns its stack index. */
int lgait_table_field(lua_State *L, int t, const char *where, const char *key, const char *expected);
/* Reads t[key] as an array of exactly n finite numbers into v. */
void lgait_numbers_field(lua_State *L, int t, const char *where, const char *key, double *v, int n);
/* Reads t[key] as a 2-vector {x, y}. */
void lgait_vec2_field(lua_State *L, int t, const char *where, const char *key,
                      int required, double dflt[2]);
/* luaL_error with the whole of C's printf formats (Lua's own lacks %g). */
int lgait_error(lua_State *L, const char *fmt, ...);
/* Raises "where.key: expected what, got <type or value>". */
int lgait_field_error(lua_State *L, const char *where, const char *key,
                      const char *expected, int idx);

#endif
