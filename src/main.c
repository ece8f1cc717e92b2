/*
 * main.c: the `gait` executable, a Lua 5.4 interpreter with gait preloaded.
 *
 * The command line mirrors `lua` (lua.c): options run in order, then the
 * script, then the REPL when asked for or when nothing else was given on a
 * terminal.  The REPL loop itself is Lua (lua/gait/repl.lua); this file
 * gives it what only C can: GNU readline with history and completion, and
 * calls that Ctrl-C can interrupt.
 *
 * Interrupts work as in lua.c: SIGINT sets a hook that raises "interrupted!"
 * at the next safe point of the Lua code, and raises lgait_interrupted,
 * which the C core's long loops poll.  At the prompt, SIGINT only clears the
 * line being edited.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#include <readline/readline.h>
#include <readline/history.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "lua/lgait.h"

#ifndef GAIT_PREFIX
#define GAIT_PREFIX "/usr/local"
#endif

/* Defined in lgait.c; lgait.h may not declare it (it is the module's entry
 * point, normally found by lua's loader by name), and a second compatible
 * declaration is harmless. */
int luaopen_gait(lua_State *L);
int luaopen_gait_core(lua_State *L);

#define PROGNAME "gait"
#define HISTORY_LINES 1000
#define HISTORY_LINE_MAX 4096

/* The interrupt plumbing, the program's only mutable globals: a signal
 * handler and readline's callbacks can reach nothing else.  globalL is the
 * state the SIGINT hook is set on and completion calls into. */
static lua_State *globalL = NULL;
/* Cleared while the REPL runs: elsewhere (scripts, -e, stdin) a second
 * Ctrl-C before the first was taken exits. */
static volatile sig_atomic_t exit_on_second = 1;
/* Raised by SIGINT while readline waits for a key. */
static volatile sig_atomic_t prompt_sigint = 0;

/* ------------------------------------------------------------------------
 * Signals
 * ---------------------------------------------------------------------- */

/* The hook SIGINT installs: runs at the next call, return or instruction
 * count of Lua code and turns the interrupt into an ordinary error. */
static void stop_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    lua_sethook(L, NULL, 0, 0);
    lgait_interrupted = 0;
    /* No position prefix: luaL_error would name the interrupted code's
     * caller; the traceback shows where it stopped. */
    lua_pushliteral(L, "interrupted!");
    lua_error(L);
}

/* SIGINTs a script has received: the first stops what runs (a simulation
 * keeps its partial result and the script goes on), a second exits. */
static volatile sig_atomic_t script_sigints = 0;

/* SIGINT while Lua code runs.  Only async-signal-safe work here: lua_sethook
 * is designed to be called from a handler (lua.c does the same).  A script
 * exits at its second Ctrl-C, whether or not the first was taken (by a C
 * loop that returned a partial result, or by the hook's error). */
static void on_sigint_run(int sig)
{
    (void)sig;
    if (exit_on_second && (lgait_interrupted || ++script_sigints >= 2))
        _exit(128 + SIGINT);
    lgait_interrupted = 1;
    lua_sethook(globalL, stop_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

static void on_sigint_prompt(int sig)
{
    (void)sig;
    prompt_sigint = 1;
}

/* Installs handler for SIGINT without SA_RESTART, so that a select() or
 * read() waiting for the user returns EINTR; saves the old action. */
static void set_sigint(void (*handler)(int), struct sigaction *old)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, old);
}

/* ------------------------------------------------------------------------
 * Protected calls
 * ---------------------------------------------------------------------- */

/* Message handler: adds a traceback to the error message. */
static int msghandler(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (msg == NULL) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING)
            return 1;
        msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
    }
    luaL_traceback(L, L, msg, 1);
    return 1;
}

/* Calls the function below its narg arguments with SIGINT interrupting it;
 * the previous SIGINT action is restored afterwards and a hook the handler
 * may have set too late to fire is removed. */
static int docall(lua_State *L, int narg, int nres)
{
    struct sigaction old;
    int base = lua_gettop(L) - narg;
    lua_pushcfunction(L, msghandler);
    lua_insert(L, base);
    lgait_interrupted = 0;
    set_sigint(on_sigint_run, &old);
    int status = lua_pcall(L, narg, nres, base);
    sigaction(SIGINT, &old, NULL);
    lua_sethook(L, NULL, 0, 0);
    lgait_interrupted = 0;
    lua_remove(L, base);
    return status;
}

static void message(const char *msg)
{
    fprintf(stderr, "%s: %s\n", PROGNAME, msg);
    fflush(stderr);
}

/* Prints the error on top of the stack, if any; returns 1 on success. */
static int report(lua_State *L, int status)
{
    if (status != LUA_OK) {
        message(lua_tostring(L, -1));
        lua_pop(L, 1);
    }
    return status == LUA_OK;
}

/* ------------------------------------------------------------------------
 * Readline, as primitives for lua/gait/repl.lua
 * ---------------------------------------------------------------------- */

/* The line readline's callback interface hands over. */
static char *line_read = NULL;
static int line_done = 0;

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
    set_sigint(on_sigint_prompt, &old);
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
    int status = docall(L, lua_gettop(L) - 1, LUA_MULTRET);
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
    lua_State *L = globalL;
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
    rl_readline_name = PROGNAME;
    rl_catch_signals = 0;               /* SIGINT is ours, see l_readline */
    rl_attempted_completion_function = complete;
    /* '.' and ':' do not break words, so `gait.mo` completes as a whole;
     * '/' and '-' neither, for file names inside strings. */
    rl_basic_word_break_characters = " \t\n\"'`@$><=;|&{(,)[]+*%^#~";
    rl_completer_quote_characters = "\"'";
}

/* Runs require("gait.repl").run(primitives) inside the REPL's own loop. */
static void do_repl(lua_State *L)
{
    static const luaL_Reg prims[] = {
        {"readline", l_readline},
        {"addhistory", l_addhistory},
        {"loadhistory", l_loadhistory},
        {"call", l_call},
        {"setcompleter", l_setcompleter},
        {NULL, NULL}
    };
    init_readline();
    exit_on_second = 0;
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.repl");
    if (!report(L, lua_pcall(L, 1, 1, 0)))
        return;
    lua_getfield(L, -1, "run");
    lua_remove(L, -2);
    luaL_newlib(L, prims);
    lua_pushboolean(L, isatty(STDIN_FILENO));
    lua_setfield(L, -2, "tty");
    /* The loop never raises by itself: errors of typed code are caught in
     * call().  Anything escaping is a bug of the REPL, reported as such. */
    report(L, lua_pcall(L, 1, 0, 0));
    fputc('\n', stdout);
    fflush(stdout);
}

/* ------------------------------------------------------------------------
 * Module setup
 * ---------------------------------------------------------------------- */

/* Directory holding the executable, or NULL. */
static const char *exe_dir(lua_State *L)
{
    char buf[4096];
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0)
        return NULL;
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (slash == NULL)
        return NULL;
    *slash = '\0';
    return lua_pushstring(L, buf);
}

static int has_lua_tree(lua_State *L, const char *dir)
{
    const char *p = lua_pushfstring(L, "%s/lua/gait/init.lua", dir);
    int ok = access(p, R_OK) == 0;
    lua_pop(L, 1);
    return ok;
}

/* package.path: the source tree the executable sits in (its directory, or
 * the parent for build-san/gait), then the installed tree, then whatever
 * LUA_PATH or the default gave. */
static void set_path(lua_State *L)
{
    luaL_Buffer b;
    int top = lua_gettop(L);
    const char *dir = exe_dir(L);
    luaL_buffinit(L, &b);
    if (dir) {
        const char *tree = NULL;
        if (has_lua_tree(L, dir))
            tree = dir;
        else {
            /* The parent, spelled without "..": it shows in messages. */
            const char *slash = strrchr(dir, '/');
            lua_pushlstring(L, dir, slash ? (size_t)(slash - dir) : 0);
            if (has_lua_tree(L, lua_tostring(L, -1)))
                tree = lua_tostring(L, -1);
        }
        if (tree) {
            lua_pushfstring(L, "%s/lua/?.lua;", tree);
            luaL_addvalue(&b);
        }
    }
    luaL_addstring(&b, GAIT_PREFIX "/share/gait/lua/?.lua;");
    lua_getglobal(L, "package");
    lua_getfield(L, -1, "path");
    luaL_addstring(&b, lua_tostring(L, -1));
    lua_pop(L, 2);
    luaL_pushresult(&b);
    lua_getglobal(L, "package");
    lua_insert(L, -2);
    lua_setfield(L, -2, "path");
    lua_settop(L, top);
}

/* Preloads the module, sets gait = require "gait" and the globals a script
 * can use to know it runs in this executable. */
static int open_gait(lua_State *L)
{
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushcfunction(L, luaopen_gait);
    lua_setfield(L, -2, "gait");
    lua_pushcfunction(L, luaopen_gait_core);
    lua_setfield(L, -2, "gait.core");
    lua_pop(L, 1);
    set_path(L);

    const char *dir = exe_dir(L);
    if (dir) {
        lua_pushfstring(L, "%s/%s", dir, PROGNAME);
        lua_setglobal(L, "GAIT_EXECUTABLE");
        lua_pop(L, 1);
    }
    /* The install prefix, on the core before the Lua layer reads it
     * (gait.find_animal looks under it; gait.prefix copies it). */
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.core");
    int status = docall(L, 1, 1);
    if (status != LUA_OK)
        return report(L, status);
    lua_pushliteral(L, GAIT_PREFIX);
    lua_setfield(L, -2, "prefix");
    lua_pop(L, 1);
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait");
    status = docall(L, 1, 1);
    if (status != LUA_OK)
        return report(L, status);
    /* help() at the prompt and in scripts, when the Lua layer defines it. */
    lua_getfield(L, -1, "help");
    lua_setglobal(L, "help");
    lua_setglobal(L, "gait");
    return 1;
}

/* ------------------------------------------------------------------------
 * Command line
 * ---------------------------------------------------------------------- */

static void print_usage(FILE *f, const char *badoption)
{
    if (badoption) {
        if (badoption[1] == 'e' || badoption[1] == 'l')
            fprintf(f, "%s: '%s' needs argument\n", PROGNAME, badoption);
        else
            fprintf(f, "%s: unrecognized option '%s'\n", PROGNAME, badoption);
    }
    fprintf(f,
        "usage: %s [options] [script [args]]\n"
        "Available options are:\n"
        "  -e stat   execute string 'stat'\n"
        "  -i        enter interactive mode after executing 'script'\n"
        "  -l mod    require library 'mod' into global 'mod'\n"
        "  -v        show version information\n"
        "  -W        turn warnings on\n"
        "  -E        ignore environment variables (LUA_INIT, LUA_PATH, LUA_CPATH)\n"
        "  -h        show this help\n"
        "  --        stop handling options\n"
        "  -         stop handling options and execute stdin\n"
        "With no arguments on a terminal, %s starts its prompt (help() there).\n",
        PROGNAME, PROGNAME);
    fflush(f);
}

static void print_version(void)
{
    printf("%s %s (%s)\n", PROGNAME, GAIT_VERSION, LUA_RELEASE);
    fflush(stdout);
}

enum { HAS_ERROR = 1, HAS_I = 2, HAS_V = 4, HAS_E = 8, HAS_H = 16, HAS_W = 32, HAS_NOENV = 64 };

/* Scans options; returns the HAS_ bits and sets *script to the index of the
 * script (argc if none).  On a bad option *script is its index. */
static int collect_args(char **argv, int argc, int *script)
{
    int flags = 0;
    int i;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (a[0] != '-')
            break;
        switch (a[1]) {
        case '\0':                  /* "-": the script is stdin */
            *script = i;
            return flags;
        case '-':
            if (a[2] != '\0')
                goto bad;
            *script = i + 1;
            return flags;
        case 'i':
            if (a[2] != '\0')
                goto bad;
            flags |= HAS_I | HAS_V;
            break;
        case 'v':
            if (a[2] != '\0')
                goto bad;
            flags |= HAS_V;
            break;
        case 'W':
            if (a[2] != '\0')
                goto bad;
            flags |= HAS_W;
            break;
        case 'E':
            if (a[2] != '\0')
                goto bad;
            flags |= HAS_NOENV;
            break;
        case 'h':
            if (a[2] != '\0')
                goto bad;
            flags |= HAS_H;
            break;
        case 'e':
            flags |= HAS_E;
            /* fall through */
        case 'l':
            if (a[2] == '\0' && (++i >= argc || argv[i][0] == '-')) {
                *script = i - 1;
                return flags | HAS_ERROR;
            }
            break;
        default:
            goto bad;
        }
    }
    *script = i;
    return flags;
bad:
    *script = i;
    return flags | HAS_ERROR;
}

/* LUA_INIT_5_4 or LUA_INIT, as lua runs it: "@file" runs the file, anything
 * else is code.  It runs after gait is loaded, so it can use it. */
static int run_init(lua_State *L)
{
    const char *name = "=LUA_INIT_5_4";
    const char *init = getenv(name + 1);
    if (init == NULL) {
        name = "=LUA_INIT";
        init = getenv(name + 1);
    }
    if (init == NULL)
        return 1;
    int status = init[0] == '@' ? luaL_loadfile(L, init + 1)
                                : luaL_loadbuffer(L, init, strlen(init), name);
    if (status == LUA_OK)
        status = docall(L, 0, 0);
    return report(L, status);
}

/* Runs -e and -l in the order given. */
static int run_args(lua_State *L, char **argv, int n)
{
    for (int i = 1; i < n; i++) {
        const char *a = argv[i];
        if (a[1] != 'e' && a[1] != 'l')
            continue;
        const char *val = a[2] ? a + 2 : argv[++i];
        int status;
        if (a[1] == 'e') {
            status = luaL_loadbuffer(L, val, strlen(val), "=(command line)");
            if (status == LUA_OK)
                status = docall(L, 0, 0);
        } else {
            lua_getglobal(L, "require");
            lua_pushstring(L, val);
            status = docall(L, 1, 1);
            if (status == LUA_OK)
                lua_setglobal(L, val);
        }
        if (!report(L, status))
            return 0;
    }
    return 1;
}

/* The global `arg`: arg[0] the script, arg[1..] its arguments, negative
 * indices the interpreter and its options, as lua.c makes it. */
static void create_arg(lua_State *L, char **argv, int argc, int script)
{
    int narg = argc - (script + 1);
    lua_createtable(L, narg, script + 1);
    for (int i = 0; i < argc; i++) {
        lua_pushstring(L, argv[i]);
        lua_rawseti(L, -2, i - script);
    }
    lua_setglobal(L, "arg");
}

/* Runs the script at argv[script] ("-" is stdin) with its arguments. */
static int run_script(lua_State *L, char **argv, int argc, int script)
{
    const char *fname = argv[script];
    if (strcmp(fname, "-") == 0 && strcmp(argv[script - 1], "--") != 0)
        fname = NULL;
    int status = luaL_loadfile(L, fname);
    if (status == LUA_OK) {
        int n = argc - script - 1;
        luaL_checkstack(L, n, "too many arguments to script");
        for (int i = script + 1; i < argc; i++)
            lua_pushstring(L, argv[i]);
        status = docall(L, n, 0);
    }
    return report(L, status);
}

/* The whole program, run in protected mode so that even a memory error
 * while setting up is reported rather than aborting. */
static int pmain(lua_State *L)
{
    int argc = (int)lua_tointeger(L, 1);
    char **argv = (char **)lua_touserdata(L, 2);
    int script = argc;
    int flags = collect_args(argv, argc, &script);

    if (flags & HAS_ERROR) {
        print_usage(stderr, argv[script]);
        return 0;
    }
    if (flags & HAS_H) {
        print_usage(stdout, NULL);
        lua_pushboolean(L, 1);
        return 1;
    }
    if (flags & HAS_NOENV) {
        /* Read by the package library: ignore LUA_PATH and LUA_CPATH. */
        lua_pushboolean(L, 1);
        lua_setfield(L, LUA_REGISTRYINDEX, "LUA_NOENV");
    }
    luaL_openlibs(L);
    create_arg(L, argv, argc, script < argc ? script : 0);
    if (flags & HAS_V)
        print_version();
    if (flags & HAS_W)
        lua_warning(L, "@on", 0);
    if (!open_gait(L))
        return 0;
    if (!(flags & HAS_NOENV) && !run_init(L))
        return 0;
    if (!run_args(L, argv, script))
        return 0;
    if (script < argc && !run_script(L, argv, argc, script))
        return 0;
    if (flags & HAS_I) {
        do_repl(L);
    } else if (script >= argc && !(flags & (HAS_E | HAS_V))) {
        if (isatty(STDIN_FILENO)) {
            print_version();
            do_repl(L);
        } else {
            int status = luaL_loadfile(L, NULL);
            if (status == LUA_OK)
                status = docall(L, 0, 0);
            if (!report(L, status))
                return 0;
        }
    }
    lua_pushboolean(L, 1);
    return 1;
}

int main(int argc, char **argv)
{
    lua_State *L = luaL_newstate();
    if (L == NULL) {
        message("cannot create state: not enough memory");
        return EXIT_FAILURE;
    }
    globalL = L;
    lua_pushcfunction(L, pmain);
    lua_pushinteger(L, argc);
    lua_pushlightuserdata(L, argv);
    int status = lua_pcall(L, 2, 1, 0);
    int ok = lua_toboolean(L, -1);
    report(L, status);
    lua_close(L);
    lgait_mpi_exit(status == LUA_OK && ok);
    return (status == LUA_OK && ok) ? EXIT_SUCCESS : EXIT_FAILURE;
}
