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

/* Metatable names of gait's userdata. */
#define LGAIT_MODEL "gait.model"
#define LGAIT_RUN   "gait.simulation"

void lgait_open_model(lua_State *L);
/* gait._stats: power-law fits and trend tests (lgait_stats.c). */
void lgait_open_stats(lua_State *L);

/* Reads t[key] as a finite number; `where` names the table for messages. */
double lgait_number_field(lua_State *L, int t, const char *where, const char *key,
                          int required, double dflt);
/* Reads t[key] as a 2-vector {x, y}. */
void lgait_vec2_field(lua_State *L, int t, const char *where, const char *key,
                      int required, double dflt[2]);
/* Raises "where.key: expected what, got <type or value>". */
int lgait_field_error(lua_State *L, const char *where, const char *key,
                      const char *expected, int idx);

#endif
