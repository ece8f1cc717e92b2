/*
 * prompt.c: the interactive prompt.  The REPL loop itself is Lua
 * (lua/gait/repl.lua); this file gives it what only C can: GNU readline
 * with history and completion, and calls that Ctrl-C can interrupt
 * (interrupt.c).  At the prompt, SIGINT only clears the line being edited.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <fcntl.h>
#include <unistd.h>

#include <readline/readline.h>
#include <readline/history.h>

#include <lua.h>
#include <lauxlib.h>

#include "interrupt.h"
#include "prompt.h"

#define HISTORY_LINES 1000
#define HISTORY_LINE_MAX 4096

/* readline's callbacks can reach nothing but globals: the state completion
 * calls into, the flag SIGINT raises while readline waits for a key, and
 * the line the callback interface hands over. */
static lua_State *completionL = NULL;
static volatile sig_atomic_t prompt_sigint = 0;
static char *line_read = NULL;
static int line_done = 0;

static void on_sigint_prompt(int sig)
{
    (void)sig;
    prompt_sigint = 1;
}

static void on_line(char *line)
{
    line_read = line;
    line_done = 1;
    /* Removing the handler here keeps readline from printing the prompt
     * again: the Lua loop decides what comes next. */
    rl_callback_handler_remove();
}

/* readline(prompt) -> line | nil, "eof" | nil, "interrupted".  Uses the
 * callback interface so that Ctrl-C can abandon the line cleanly: our own
 * handler only raises a flag, and the flag is looked at between keys. */
static int l_readline(lua_State *L)
{
    const char *prompt = luaL_checkstring(L, 1);
    struct sigaction old;
    int interrupted = 0;
    int fd = fileno(rl_instream ? rl_instream : stdin);

    line_read = NULL;
    line_done = 0;
    prompt_sigint = 0;
    front_set_sigint(on_sigint_prompt, &old);
    rl_callback_handler_install(prompt, on_line);
    while (!line_done) {
        fd_set in;
        FD_ZERO(&in);
        FD_SET(fd, &in);
        int n = select(fd + 1, &in, NULL, NULL, NULL);
        if (prompt_sigint) {
            prompt_sigint = 0;
            interrupted = 1;
            /* Show the abandoned line as the shell does, then drop it. */
            FILE *out = rl_outstream ? rl_outstream : stdout;
            fputs("^C\n", out);
            fflush(out);
            rl_free_line_state();
            rl_callback_sigcleanup();
            rl_callback_handler_remove();
            break;
        }
        if (n < 0 && errno != EINTR) {
            rl_callback_handler_remove();
            break;
        }
        if (n > 0)
            rl_callback_read_char();
    }
    sigaction(SIGINT, &old, NULL);
    if (interrupted) {
        lua_pushnil(L);
        lua_pushliteral(L, "interrupted");
        return 2;
    }
    if (line_read == NULL) {
        lua_pushnil(L);
        lua_pushliteral(L, "eof");
        return 2;
    }
    lua_pushstring(L, line_read);
    free(line_read);
    line_read = NULL;
    return 1;
}

/* Where history lives: $GAIT_HISTORY, else ~/.gait_history. */
static const char *history_path(lua_State *L)
{
    const char *p = getenv("GAIT_HISTORY");
    if (p && *p)
        return p;
    const char *home = getenv("HOME");
    if (home == NULL || *home == '\0')
        return NULL;
    return lua_pushfstring(L, "%s/.gait_history", home);
}

/* history(path) loads the file, creating it private (0600) if missing. */
static int l_loadhistory(lua_State *L)
{
    const char *path = history_path(L);
    if (path == NULL)
        return 0;
    int fd = open(path, O_WRONLY | O_CREAT | O_APPEND, 0600);
    if (fd >= 0)
        close(fd);
    using_history();
    stifle_history(HISTORY_LINES);
    /* A function typed over several lines is one entry: written with its
     * newlines after a timestamp line, read back as one.  Files written
     * before, with no timestamps, still read a line an entry. */
    history_write_timestamps = 1;
    history_multiline_entries = 1;
    read_history(path);
    lua_pushstring(L, path);
    lua_setfield(L, LUA_REGISTRYINDEX, "gait.history_path");
    return 0;
}

/* addhistory(line) -> kept: in memory and appended to the file, which is
 * kept to HISTORY_LINES lines.  A line above HISTORY_LINE_MAX bytes (a
 * pasted table of data) runs but is not kept: the file stays small. */
static int l_addhistory(lua_State *L)
{
    size_t len;
    const char *line = luaL_checklstring(L, 1, &len);
    lua_pushboolean(L, len <= HISTORY_LINE_MAX);
    if (len > HISTORY_LINE_MAX)
        return 1;
    add_history(line);
    lua_getfield(L, LUA_REGISTRYINDEX, "gait.history_path");
    const char *path = lua_tostring(L, -1);
    if (path && append_history(1, path) == 0)
        history_truncate_file(path, HISTORY_LINES);
    lua_pushboolean(L, 1);
    return 1;
}

/* call(f, ...) -> true, results... | false, message-with-traceback: runs a
 * command typed at the prompt, interruptible by Ctrl-C. */
static int l_call(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TFUNCTION);
    int status = front_docall(L, lua_gettop(L) - 1, LUA_MULTRET);
    /* The terminal echoed ^C without a newline.  A call that took the
     * interrupt and returned (a run's partial result) would leave what
     * comes next, the prompt or the result, glued to it; the hook's
     * error is started on a line of its own by repl.lua. */
    if (front_docall_saw_sigint() && isatty(STDIN_FILENO) &&
        (status == LUA_OK || lua_type(L, -1) != LUA_TSTRING ||
         strncmp(lua_tostring(L, -1), FRONT_INTERRUPTED, strlen(FRONT_INTERRUPTED)) != 0)) {
        fputc('\n', stdout);
        fflush(stdout);
    }
    lua_pushboolean(L, status == LUA_OK);
    lua_insert(L, 1);
    return lua_gettop(L);
}

/* Readline's completion hook: asks the Lua completer (registry field
 * gait.completer) for candidates.  Inside an open string it is asked too,
 * with the quote character: it answers nil where it knows nothing to offer
 * (then file names are completed) and a list, perhaps empty, where it does
 * (animal names, a run's series names). */
static char **complete(const char *text, int start, int end)
{
    lua_State *L = completionL;
    char **matches = NULL;
    int quote = rl_completion_quote_character;
    int answered = 0;
    (void)end;
    rl_attempted_completion_over = 1;
    if (quote == 0)
        rl_completion_suppress_append = 1;

    int top = lua_gettop(L);
    lua_getfield(L, LUA_REGISTRYINDEX, "gait.completer");
    if (lua_isfunction(L, -1)) {
        lua_pushstring(L, text);
        lua_pushstring(L, rl_line_buffer);
        lua_pushinteger(L, start);
        if (quote != 0) {
            char q[2] = { (char)quote, 0 };
            lua_pushstring(L, q);
        } else {
            lua_pushnil(L);
        }
        if (lua_pcall(L, 4, 1, 0) == LUA_OK && lua_istable(L, -1)) {
            answered = 1;
            lua_Integer n = luaL_len(L, -1);
            if (n > 0 && (matches = calloc((size_t)n + 2, sizeof *matches)) != NULL) {
                /* matches[0] is what replaces text: the longest common
                 * prefix of the candidates. */
                size_t common = 0;
                for (lua_Integer i = 1; i <= n; i++) {
                    lua_rawgeti(L, -1, i);
                    const char *c = lua_tostring(L, -1);
                    matches[i] = strdup(c ? c : "");
                    lua_pop(L, 1);
                    if (i == 1)
                        common = strlen(matches[1]);
                    else
                        while (common > 0 && strncmp(matches[1], matches[i], common) != 0)
                            common--;
                }
                matches[0] = strndup(matches[1], common);
            }
        }
    }
    lua_settop(L, top);
    if (quote != 0 && !answered)
        return rl_completion_matches(text, rl_filename_completion_function);
    return matches;
}

/* setcompleter(f): f(text, line, start, quote) returns a list of candidates
 * (quote: the open string's quote character, or nil). */
static int l_setcompleter(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TFUNCTION);
    lua_settop(L, 1);
    lua_setfield(L, LUA_REGISTRYINDEX, "gait.completer");
    return 0;
}

static void init_readline(void)
{
    rl_readline_name = GAIT_PROGNAME;
    rl_catch_signals = 0;               /* SIGINT is ours, see l_readline */
    rl_attempted_completion_function = complete;
    /* '.' and ':' do not break words, so `gait.mo` completes as a whole;
     * '/' and '-' neither, for file names inside strings. */
    rl_basic_word_break_characters = " \t\n\"'`@$><=;|&{(,)[]+*%^#~";
    rl_completer_quote_characters = "\"'";
}

void prompt_run(lua_State *L)
{
    static const luaL_Reg prims[] = {
        {"readline", l_readline},
        {"addhistory", l_addhistory},
        {"loadhistory", l_loadhistory},
        {"call", l_call},
        {"setcompleter", l_setcompleter},
        {NULL, NULL}
    };
    completionL = L;
    init_readline();
    front_interrupt_keep_running();
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.repl");
    if (!front_report(L, lua_pcall(L, 1, 1, 0)))
        return;
    lua_getfield(L, -1, "run");
    lua_remove(L, -2);
    luaL_newlib(L, prims);
    lua_pushboolean(L, isatty(STDIN_FILENO));
    lua_setfield(L, -2, "tty");
    /* The loop never raises by itself: errors of typed code are caught in
     * call().  Anything escaping is a bug of the REPL, reported as such. */
    front_report(L, lua_pcall(L, 1, 0, 0));
    fputc('\n', stdout);
    fflush(stdout);
}
