/*
 * main.c: the `gait` executable, a Lua 5.4 interpreter with gait preloaded.
 *
 * The command line mirrors `lua` (lua.c): options run in order, then the
 * script, then the REPL (prompt.c) when asked for or when nothing else was
 * given on a terminal.  Every call into Lua code can be interrupted by
 * Ctrl-C (interrupt.c).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lua.h>
#include <lauxlib.h>
#include <lualib.h>

#include "lua/lgait.h"
#include "interrupt.h"
#include "prompt.h"

#ifndef GAIT_PREFIX
#define GAIT_PREFIX "/usr/local"
#endif

/* Defined in lgait.c; lgait.h may not declare it (it is the module's entry
 * point, normally found by lua's loader by name), and a second compatible
 * declaration is harmless. */
int luaopen_gait(lua_State *L);
int luaopen_gait_core(lua_State *L);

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
        lua_pushfstring(L, "%s/%s", dir, GAIT_PROGNAME);
        lua_setglobal(L, "GAIT_EXECUTABLE");
        lua_pop(L, 1);
    }
    /* The install prefix, on the core before the Lua layer reads it
     * (gait.find_animal looks under it; gait.prefix copies it). */
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait.core");
    int status = front_docall(L, 1, 1);
    if (status != LUA_OK)
        return front_report(L, status);
    lua_pushliteral(L, GAIT_PREFIX);
    lua_setfield(L, -2, "prefix");
    lua_pop(L, 1);
    lua_getglobal(L, "require");
    lua_pushliteral(L, "gait");
    status = front_docall(L, 1, 1);
    if (status != LUA_OK)
        return front_report(L, status);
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
            fprintf(f, "%s: '%s' needs argument\n", GAIT_PROGNAME, badoption);
        else
            fprintf(f, "%s: unrecognized option '%s'\n", GAIT_PROGNAME, badoption);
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
        GAIT_PROGNAME, GAIT_PROGNAME);
    fflush(f);
}

static void print_version(void)
{
    printf("%s %s (%s)\n", GAIT_PROGNAME, GAIT_VERSION, LUA_RELEASE);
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
        status = front_docall(L, 0, 0);
    return front_report(L, status);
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
                status = front_docall(L, 0, 0);
        } else {
            lua_getglobal(L, "require");
            lua_pushstring(L, val);
            status = front_docall(L, 1, 1);
            if (status == LUA_OK)
                lua_setglobal(L, val);
        }
        if (!front_report(L, status))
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
        status = front_docall(L, n, 0);
    }
    return front_report(L, status);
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
        prompt_run(L);
    } else if (script >= argc && !(flags & (HAS_E | HAS_V))) {
        if (isatty(STDIN_FILENO)) {
            print_version();
            prompt_run(L);
        } else {
            int status = luaL_loadfile(L, NULL);
            if (status == LUA_OK)
                status = front_docall(L, 0, 0);
            if (!front_report(L, status))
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
        front_message("cannot create state: not enough memory");
        return EXIT_FAILURE;
    }
    front_interrupt_init(L);
    lua_pushcfunction(L, pmain);
    lua_pushinteger(L, argc);
    lua_pushlightuserdata(L, argv);
    int status = lua_pcall(L, 2, 1, 0);
    int ok = lua_toboolean(L, -1);
    front_report(L, status);
    lua_close(L);
    lgait_mpi_exit(status == LUA_OK && ok);
    return (status == LUA_OK && ok) ? EXIT_SUCCESS : EXIT_FAILURE;
}
