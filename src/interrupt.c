/*
 * interrupt.c: Lua calls that Ctrl-C can interrupt, as in lua.c: SIGINT
 * sets a hook that raises "interrupted!" at the next safe point of the Lua
 * code, and raises lgait_interrupted, which the C core's long loops poll.
 * At the prompt, SIGINT only clears the line being edited (prompt.c).
 */
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>

#include "lua/lgait.h"
#include "interrupt.h"

/* The interrupt plumbing, with the prompt's (prompt.c) the program's only
 * mutable globals: a signal handler can reach nothing else.  globalL is
 * the state the SIGINT hook is set on. */
static lua_State *globalL = NULL;
/* Cleared while the REPL runs: elsewhere (scripts, -e, stdin) a second
 * Ctrl-C before the first was taken exits. */
static volatile sig_atomic_t exit_on_second = 1;
/* SIGINTs a script has received: the first stops what runs (a simulation
 * keeps its partial result and the script goes on), a second exits. */
static volatile sig_atomic_t script_sigints = 0;
/* Raised by a SIGINT during the present (or last) front_docall. */
static volatile sig_atomic_t call_sigint = 0;

void front_interrupt_init(lua_State *L)
{
    globalL = L;
}

void front_interrupt_keep_running(void)
{
    exit_on_second = 0;
}

/* The hook SIGINT installs: runs at the next call, return or instruction
 * count of Lua code and turns the interrupt into an ordinary error. */
static void stop_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    lua_sethook(L, NULL, 0, 0);
    lgait_interrupted = 0;
    /* No position prefix: luaL_error would name the interrupted code's
     * caller; the traceback shows where it stopped. */
    lua_pushliteral(L, FRONT_INTERRUPTED);
    lua_error(L);
}

/* SIGINT while Lua code runs.  Only async-signal-safe work here: lua_sethook
 * is designed to be called from a handler (lua.c does the same).  A script
 * exits at its second Ctrl-C, whether or not the first was taken (by a C
 * loop that returned a partial result, or by the hook's error). */
static void on_sigint_run(int sig)
{
    (void)sig;
    call_sigint = 1;
    if (exit_on_second && (lgait_interrupted || ++script_sigints >= 2))
        _exit(128 + SIGINT);
    lgait_interrupted = 1;
    lua_sethook(globalL, stop_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

void front_set_sigint(void (*handler)(int), struct sigaction *old)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, old);
}

/* gait's short traceback of the error at index msg (lua/gait/traceback.lua:
 * the user's frames and gait's entry points by their public names), pushed;
 * 0 if that module cannot be had (a stripped install) or fails. */
static int short_traceback(lua_State *L, int msg)
{
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.traceback");
    if (lua_pcall(L, 1, 1, 0) != LUA_OK || !lua_istable(L, -1)) {
        lua_pop(L, 1);
        return 0;
    }
    lua_getfield(L, -1, "format");
    lua_remove(L, -2);
    lua_pushvalue(L, msg);
    lua_pushinteger(L, 3);  /* format, this handler, then the frame that raised */
    if (lua_pcall(L, 2, 1, 0) != LUA_OK || lua_type(L, -1) != LUA_TSTRING) {
        lua_pop(L, 1);
        return 0;
    }
    return 1;
}

/* Message handler: the error message with a traceback. */
static int msghandler(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (msg == NULL) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            return 1;
        msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
    }
    if (short_traceback(L, 1)) return 1;
    luaL_traceback(L, L, msg, 1);
    return 1;
}

/* The previous SIGINT action is restored afterwards and a hook the handler
 * may have set too late to fire is removed. */
int front_docall(lua_State *L, int narg, int nres)
{
    struct sigaction old;
    int base = lua_gettop(L) - narg;
    lua_pushcfunction(L, msghandler);
    lua_insert(L, base);
    lgait_interrupted = 0;
    call_sigint = 0;
    front_set_sigint(on_sigint_run, &old);
    int status = lua_pcall(L, narg, nres, base);
    sigaction(SIGINT, &old, NULL);
    lua_sethook(L, NULL, 0, 0);
    lgait_interrupted = 0;
    lua_remove(L, base);
    return status;
}

int front_docall_saw_sigint(void)
{
    return call_sigint;
}

void front_message(const char *msg)
{
    fprintf(stderr, "%s: %s\n", GAIT_PROGNAME, msg);
    fflush(stderr);
}

int front_report(lua_State *L, int status)
{
    if (status != LUA_OK) {
        front_message(lua_tostring(L, -1));
        lua_pop(L, 1);
    }
    return status == LUA_OK;
}
