/*
 * interrupt.h: Lua calls that Ctrl-C can interrupt, and the reports of
 * their errors (interrupt.c), shared by the command line (main.c) and the
 * prompt (prompt.c).  Private to the front.
 */
#ifndef GAIT_FRONT_INTERRUPT_H
#define GAIT_FRONT_INTERRUPT_H

#include <signal.h>

#include <lua.h>

#define GAIT_PROGNAME "gait"
/* The error a Ctrl-C raises in Lua code, before its traceback. */
#define FRONT_INTERRUPTED "interrupted!"

/* L is the state the SIGINT hook is set on: the program's one state. */
void front_interrupt_init(lua_State *L);
/* From now on a second Ctrl-C stops what runs, as the first does, instead
 * of exiting: the prompt is there to return to. */
void front_interrupt_keep_running(void);
/* Installs handler for SIGINT without SA_RESTART, so that a select() or
 * read() waiting for the user returns EINTR; saves the old action. */
void front_set_sigint(void (*handler)(int), struct sigaction *old);
/* Calls the function below its narg arguments with SIGINT interrupting it
 * and a traceback added to an error; returns lua_pcall's status. */
int front_docall(lua_State *L, int narg, int nres);
/* Whether a SIGINT arrived during the last front_docall. */
int front_docall_saw_sigint(void);
/* "gait: msg" on stderr. */
void front_message(const char *msg);
/* Prints the error on top of the stack, if any; returns 1 on success. */
int front_report(lua_State *L, int status);

#endif
