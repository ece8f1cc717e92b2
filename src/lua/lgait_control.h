/*
 * lgait_control.h: what the two files of Lua controllers share
 * (lgait_control.c, the implementation and the host; lgait_control_read.c,
 * the reading of a callback's answer).  Private to the binding.
 */
#ifndef LGAIT_CONTROL_H
#define LGAIT_CONTROL_H

#include <stdarg.h>
#include <stdio.h>

#include "lua/lgait.h"

/* Paths in messages, cut short if they must be: a cut path still names
 * where, and the compiler need not warn of it at every call. */
static inline void lgait_ctl_say(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, n, fmt, ap);
    va_end(ap);
}
#define SAY(buf, ...) lgait_ctl_say(buf, sizeof buf, __VA_ARGS__)

/* A controller's implementation: name, added parameters, per-leg numbers. */
typedef struct {
    gait_ctrl_impl impl;
    gait_param_desc param[GAIT_CTRL_NEXTRA];
    char pname[GAIT_CTRL_NEXTRA][48], punit[GAIT_CTRL_NEXTRA][16];
    char sname[GAIT_CTRL_NSTATE][48];
    const char *sptr[GAIT_CTRL_NSTATE];
    char name[64];
} lua_impl;

/* The host: the Lua state and the call being read. */
typedef struct {
    lua_State *L;
    const lua_impl *li;
    gait_action_host host;
    long budget, count;       /* instructions per call */
    int interrupted;
    int has_step;
    char why[1024];           /* the failure, traceback included */
    /* the call being read (set around each protected call) */
    gait_controller *c;
    const gait_model *m;
    gait_data *d;
    const gait_ctrl_event *ev;
    const char *fname;
} lua_host;

/* The joints by name, in the order of the joint kinds (hip, length, back, neck). */
extern const char *const lgait_ctl_joint_names[4];

/* The decisions of the table at idx into h's controller (raises on a bad one). */
void lgait_ctl_read_decisions(lua_State *L, int idx, lua_host *h);
/* A step callback's torques at idx (nil: none) into h's controller. */
void lgait_ctl_read_step(lua_State *L, int idx, lua_host *h);

#endif
