/* The nanostage host: Lua 5.4 with the nanostage package preloaded, run with
 * a memory cap, a time limit and Ctrl-C handling; the subcommands themselves
 * (and the help text of the host options parsed here) live in
 * lua/nanostage/cli.lua. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <libgen.h>
#include <limits.h>
#include <lualib.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>
#include <unistd.h>

#include "ns_lua.h"

/* --- the allocator: a cap on the bytes Lua holds ---------------------------- */

typedef struct {
  size_t used;  /* bytes currently allocated through this allocator */
  size_t limit; /* refuse a request that would take used beyond this */
  int hit;      /* set when a request was refused because of the cap */
} mem_cap;

/* lua_Alloc: realloc/free with accounting; returns NULL (Lua raises "not
 * enough memory", after an emergency collection) beyond the cap */
static void* cap_alloc(void* ud, void* ptr, size_t osize, size_t nsize)
{
  mem_cap* c = (mem_cap*)ud;
  size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    free(ptr);
    c->used -= old;
    return NULL;
  }
  if (nsize > old && nsize - old > c->limit - c->used) {
    c->hit = 1;
    return NULL;
  }
  void* p = realloc(ptr, nsize);
  if (!p) return NULL;
  c->used = c->used - old + nsize;
  return p;
}

/* "4G", "512M", "64MiB", "1e9", "100000 k" -> bytes; 0 on a bad size */
static size_t parse_size(const char* s)
{
  char* end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || errno || !(v > 0)) return 0;
  while (*end == ' ') end++;
  double mult = 1;
  switch (*end) {
  case 'k':
  case 'K':
    mult = 1024.0, end++;
    break;
  case 'm':
  case 'M':
    mult = 1024.0 * 1024, end++;
    break;
  case 'g':
  case 'G':
    mult = 1024.0 * 1024 * 1024, end++;
    break;
  case 't':
  case 'T':
    mult = 1024.0 * 1024 * 1024 * 1024, end++;
    break;
  default:
    break;
  }
  if (mult > 1 && end[0] == 'i' && end[1] == 'B') end += 2;
  else if (*end == 'B') end++;
  if (*end) return 0;
  v *= mult;
  if (v < 1024 * 1024 || v > (double)SIZE_MAX / 2) return 0; /* at least 1 MiB */
  return (size_t)v;
}

/* a positive number of seconds; 0 on bad input */
static double parse_seconds(const char* s)
{
  char* end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end || errno || !(v > 0) || v > 1e7) return 0;
  return v;
}

/* --- signals: Ctrl-C and the time limit ------------------------------------- */

static volatile int cancel_flag;                /* the kernel stops between steps */
static volatile sig_atomic_t interrupt_pending; /* the count hook raises "interrupted" */
static volatile sig_atomic_t timeout_pending;   /* the count hook raises "time limit" */
static volatile sig_atomic_t sigint_count;
static double timeout_s;

/* Ctrl-C: the running simulation stops between steps, Lua code stops at the
 * next count hook; a third Ctrl-C (a hung C call) ends the process at once */
static void on_sigint(int sig)
{
  (void)sig;
  cancel_flag = 1;
  interrupt_pending = 1;
  if (++sigint_count >= 3) {
    static const char msg[] = "nanostage: interrupted (third Ctrl-C)\n";
    ssize_t w = write(2, msg, sizeof msg - 1);
    (void)w;
    _exit(130);
  }
}

/* the time limit: like Ctrl-C, but reported as a timeout; a script that
 * swallows the error (pcall in a loop) is ended GRACE_S seconds later */
enum { GRACE_S = 2 };
static void on_sigalrm(int sig)
{
  static volatile sig_atomic_t fired;
  (void)sig;
  cancel_flag = 1;
  if (fired++) {
    static const char msg[] = "nanostage: time limit exceeded and the script did not stop; ended\n";
    ssize_t w = write(2, msg, sizeof msg - 1);
    (void)w;
    _exit(1);
  }
  timeout_pending = 1;
  struct itimerval it;
  memset(&it, 0, sizeof it);
  it.it_value.tv_sec = GRACE_S;
  setitimer(ITIMER_REAL, &it, NULL);
}

/* pushes the message of a pending Ctrl-C or time limit and clears it;
 * returns 0 (nothing pushed) when none is pending */
static int take_interrupt(lua_State* L)
{
  if (timeout_pending) {
    timeout_pending = 0;
    lua_pushfstring(L, "time limit of %f s exceeded (--timeout / NANOSTAGE_TIMEOUT)", timeout_s);
    return 1;
  }
  if (interrupt_pending) {
    interrupt_pending = 0;
    lua_pushliteral(L, "interrupted");
    return 1;
  }
  return 0;
}

/* runs every HOOK_COUNT VM instructions (coroutines inherit it); raises once
 * per event, so a message handler running afterwards is not interrupted (the
 * kernel's cancel flag stays set) */
enum { HOOK_COUNT = 1000 };
static void count_hook(lua_State* L, lua_Debug* ar)
{
  (void)ar;
  if (!timeout_pending && !interrupt_pending) return;
  luaL_where(L, 0); /* the running function's file:line */
  take_interrupt(L);
  lua_concat(L, 2);
  lua_error(L);
}

/* --- the Lua state --------------------------------------------------------- */

static int show_traceback; /* --traceback */

/* message handler: the message, with a traceback under --traceback */
static int traceback(lua_State* L)
{
  const char* msg = lua_tostring(L, 1);
  if (msg == NULL) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  if (show_traceback) luaL_traceback(L, L, msg, 1);
  return 1;
}

/* Pushes the installation prefix (an absolute path), the one place the host
 * looks for its own files: NANOSTAGE_ROOT if set, else the directory above
 * the one holding the executable (/proc/self/exe is PREFIX/bin/nanostage;
 * the build tree has the same layout). Raises if PREFIX holds no nanostage
 * package: nothing is then searched elsewhere (the working directory, a
 * compiled-in path). */
static void push_prefix(lua_State* L)
{
  const char* env = getenv("NANOSTAGE_ROOT");
  int from_env = env && *env;
  char path[PATH_MAX];
  const char* prefix = path;
  if (from_env) {
    if (!realpath(env, path))
      luaL_error(L, "no nanostage installation at %s (from NANOSTAGE_ROOT): %s", env, strerror(errno));
  } else {
    if (!realpath("/proc/self/exe", path))
      luaL_error(L,
                 "cannot find the executable's location (/proc/self/exe: %s); set NANOSTAGE_ROOT "
                 "to the installation prefix",
                 strerror(errno));
    prefix = dirname(dirname(path));
  }
  const char* cli = lua_pushfstring(L, "%s/" NS_LUADIR "/nanostage/cli.lua", prefix);
  if (access(cli, R_OK) != 0)
    luaL_error(L, "no nanostage installation at %s (from %s): %s: %s", prefix,
               from_env ? "NANOSTAGE_ROOT" : "the executable's location", cli, strerror(errno));
  lua_pop(L, 1);
  lua_pushstring(L, prefix);
}

/* load, loadfile, dofile and require's Lua-file searcher accept text only:
 * precompiled chunks (string.dump, luac) can crash the VM, so none is loaded */
static const char TEXT_ONLY[] =
    "local rawload, rawloadfile, pack, unpack, select = load, loadfile, table.pack, table.unpack, select\n"
    "function load(...)\n"
    "  local a, n = pack(...), select('#', ...)\n"
    "  a[3] = 't'\n"
    "  return rawload(unpack(a, 1, n < 3 and 3 or n))\n"
    "end\n"
    "function loadfile(...)\n"
    "  local a, n = pack(...), select('#', ...)\n"
    "  a[2] = 't'\n"
    "  return rawloadfile(unpack(a, 1, n < 2 and 2 or n))\n"
    "end\n"
    "function dofile(name)\n"
    "  local f, e = rawloadfile(name, 't')\n"
    "  if not f then error(e, 2) end\n"
    "  return f()\n"
    "end\n"
    "package.searchers[2] = function(name)\n"
    "  local path, err = package.searchpath(name, package.path)\n"
    "  if not path then return err end\n"
    "  local f, e = rawloadfile(path, 't')\n"
    "  if not f then\n"
    "    error((\"error loading module '%s' from file '%s':\\n\\t%s\"):format(name, path, e), 2)\n"
    "  end\n"
    "  return f, path\n"
    "end\n";

/* runs require("nanostage.cli").main(argv) and returns its exit status */
static int pmain(lua_State* L)
{
  int argc = (int)lua_tointeger(L, 1);
  char** argv = (char**)lua_touserdata(L, 2);
  luaL_openlibs(L);
  push_prefix(L);
  nslua_open_package(L, lua_tostring(L, -1));
  lua_pop(L, 1);
  if (luaL_loadbufferx(L, TEXT_ONLY, sizeof TEXT_ONLY - 1, "=(host)", "t") != LUA_OK) lua_error(L);
  lua_call(L, 0, 0);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "nanostage.cli");
  lua_call(L, 1, 1);
  lua_getfield(L, -1, "main");
  lua_createtable(L, argc, 0);
  for (int i = 1; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i);
  }
  lua_createtable(L, 0, 1);
  lua_pushboolean(L, show_traceback);
  lua_setfield(L, -2, "traceback");
  lua_call(L, 2, 1);
  return 1;
}

int main(int argc, char** argv)
{
  mem_cap cap = {0, (size_t)4 << 30, 0};
  const char* env = getenv("NANOSTAGE_MAX_MEMORY");
  if (env && *env && !(cap.limit = parse_size(env))) {
    fprintf(stderr, "nanostage: NANOSTAGE_MAX_MEMORY: invalid size '%s' (e.g. 512M, 4G; at least 1M)\n", env);
    return 2;
  }
  env = getenv("NANOSTAGE_TIMEOUT");
  if (env && *env && (timeout_s = parse_seconds(env)) <= 0) {
    fprintf(stderr, "nanostage: NANOSTAGE_TIMEOUT: invalid number of seconds '%s'\n", env);
    return 2;
  }

  /* host options come before the command; the rest goes to the CLI */
  int first = 1;
  while (first < argc && (!strcmp(argv[first], "--max-memory") || !strcmp(argv[first], "--timeout") ||
                          !strcmp(argv[first], "--traceback"))) {
    const char* opt = argv[first];
    if (!strcmp(opt, "--traceback")) {
      show_traceback = 1;
      first += 1;
      continue;
    }
    const char* val = first + 1 < argc ? argv[first + 1] : NULL;
    if (!val) {
      fprintf(stderr, "nanostage: option %s needs a value (see nanostage --help)\n", opt);
      return 2;
    }
    if (opt[2] == 'm' && !(cap.limit = parse_size(val))) {
      fprintf(stderr, "nanostage: --max-memory: invalid size '%s' (e.g. 512M, 4G; at least 1M)\n", val);
      return 2;
    }
    if (opt[3] == 'i' && (timeout_s = parse_seconds(val)) <= 0) {
      fprintf(stderr, "nanostage: --timeout: invalid number of seconds '%s'\n", val);
      return 2;
    }
    first += 2;
  }
  argv[first - 1] = argv[0];
  argc -= first - 1;
  argv += first - 1;

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_sigint;
  sigaction(SIGINT, &sa, NULL);
  sa.sa_handler = on_sigalrm;
  sigaction(SIGALRM, &sa, NULL);
  signal(SIGXFSZ, SIG_IGN); /* a file-size limit becomes a write error, not a kill */
  nslua_set_cancel(&cancel_flag);
  nslua_set_interrupt(take_interrupt);

  lua_State* L = lua_newstate(cap_alloc, &cap);
  if (!L) {
    fprintf(stderr, "nanostage: cannot create the Lua state (out of memory)\n");
    return 1;
  }
  lua_sethook(L, count_hook, LUA_MASKCOUNT, HOOK_COUNT);
  lua_setwarnf(L, NULL, NULL);
  if (timeout_s > 0) {
    struct itimerval it;
    memset(&it, 0, sizeof it);
    it.it_value.tv_sec = (time_t)timeout_s;
    it.it_value.tv_usec = (suseconds_t)((timeout_s - (double)(time_t)timeout_s) * 1e6);
    if (it.it_value.tv_sec == 0 && it.it_value.tv_usec == 0) it.it_value.tv_usec = 1;
    setitimer(ITIMER_REAL, &it, NULL);
  }

  lua_pushcfunction(L, traceback);
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  int status = lua_pcall(L, 2, 1, 1);
  int code = 0;
  if (status != LUA_OK) {
    const char* msg = lua_tostring(L, -1);
    fprintf(stderr, "nanostage: %s\n", msg ? msg : "(error object is not a string)");
    code = 1;
  } else {
    code = lua_isinteger(L, -1) ? (int)lua_tointeger(L, -1) : 0;
  }
  if (cap.hit && code != 0)
    fprintf(stderr,
            "nanostage: the Lua heap reached its cap of %.0f MiB (raise it with --max-memory SIZE "
            "or NANOSTAGE_MAX_MEMORY)\n",
            (double)cap.limit / (1024.0 * 1024.0));
  lua_close(L);
  if (code != 0 && sigint_count > 0) code = 130; /* the shell's convention for SIGINT */
  return code;
}
