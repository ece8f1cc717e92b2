/*
 * lgait_sandbox.h: what the animal-file loader (lgait_sandbox.c) and the
 * library it gives the file's Lua state (lgait_sandbox_lib.c) share: the
 * limits the state runs under, kept as its allocator's user data.  Private
 * to the two files.
 */
#ifndef GAIT_LUA_SANDBOX_H
#define GAIT_LUA_SANDBOX_H

#include <stddef.h>

#include <lua.h>

typedef struct {
    size_t used, limit;       /* bytes the child state holds, and its cap */
    int memory_hit;           /* an allocation was refused */
    double work, max_work;    /* instructions run plus C work charged */
    double deadline;          /* monotonic seconds */
    const char *path;
} child_limits;

static inline child_limits *limits_of(lua_State *C)
{
    void *ud;
    lua_getallocf(C, &ud);
    return ud;
}

/* Raises the instruction limit's error, where ("file:line: " or "")
 * first. */
int lgait_sandbox_budget_error(lua_State *C, const char *where);
/* Opens in C (the child) the parts of base, string, table and math that a
 * data file needs, each call that does more than O(1) work charging it to
 * the budget first. */
void lgait_sandbox_library(lua_State *C);

#endif
