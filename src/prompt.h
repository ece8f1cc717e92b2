/*
 * prompt.h: the interactive prompt (prompt.c), GNU readline with history
 * and completion under the REPL loop of lua/gait/repl.lua.  Private to the
 * front.
 */
#ifndef GAIT_FRONT_PROMPT_H
#define GAIT_FRONT_PROMPT_H

#include <lua.h>

/* Runs require("gait.repl").run(primitives) until the user leaves. */
void prompt_run(lua_State *L);

#endif
