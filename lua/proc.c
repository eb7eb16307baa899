/* core.proc_*: worker processes for sweeps (fork, wait, exit, kill), a lock file, a monotonic clock, isatty. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* flock */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "ns_lua.h"

#define LOCK_MT "nanostage.lock"

/* argument arg as a process id: an integer in (0, INT_MAX] (pid_t is an int;
 * a wider value would wrap, and 0 or a negative pid signals a whole group) */
static pid_t checkpid(lua_State* L, int arg)
{
  lua_Integer pid = luaL_checkinteger(L, arg);
  luaL_argcheck(L, pid > 0 && pid <= INT_MAX, arg, "pid must be an integer in 1 .. 2147483647");
  return (pid_t)pid;
}

/* core.proc_fork() -> pid (0 in the child) | nil, message. Flushes every C
 * stream first, so the child starts with empty buffers. The child has its own
 * copy of the Lua state and must end with core.proc_exit. */
static int l_proc_fork(lua_State* L)
{
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot start a worker process: %s", strerror(errno));
    return 2;
  }
  lua_pushinteger(L, (lua_Integer)pid);
  return 1;
}

/* core.proc_wait([pid[, nohang]]) -> pid, "exit", code | pid, "signal",
 * signo | nil (no such child, or nohang and none finished). pid defaults to
 * any child. */
static int l_proc_wait(lua_State* L)
{
  pid_t want = lua_isnoneornil(L, 1) ? -1 : checkpid(L, 1);
  int nohang = lua_toboolean(L, 2);
  int st = 0;
  pid_t pid;
  do pid = waitpid(want, &st, nohang ? WNOHANG : 0);
  while (pid < 0 && errno == EINTR);
  if (pid <= 0) {
    luaL_pushfail(L);
    return 1;
  }
  lua_pushinteger(L, (lua_Integer)pid);
  if (WIFEXITED(st)) {
    lua_pushliteral(L, "exit");
    lua_pushinteger(L, WEXITSTATUS(st));
  } else {
    lua_pushliteral(L, "signal");
    lua_pushinteger(L, WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  }
  return 3;
}

/* core.proc_exit(code): flushes the C streams and ends the process at once
 * (_exit: no Lua finalizers, no atexit handlers). Never returns. */
static int l_proc_exit(lua_State* L)
{
  lua_Integer code = luaL_optinteger(L, 1, 0);
  fflush(NULL);
  _exit((int)(code & 0xff));
}

/* core.proc_kill(pid, [signal]) -> true | nil, message; signal is "TERM"
 * (default), "KILL" or "INT". */
static int l_proc_kill(lua_State* L)
{
  static const char* const names[] = {"TERM", "KILL", "INT", NULL};
  static const int sigs[] = {SIGTERM, SIGKILL, SIGINT};
  pid_t pid = checkpid(L, 1);
  int s = luaL_checkoption(L, 2, "TERM", names);
  if (kill(pid, sigs[s]) != 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot signal process %d: %s", (int)pid, strerror(errno));
    return 2;
  }
  lua_pushboolean(L, 1);
  return 1;
}

/* core.proc_nproc() -> the number of online processors (at least 1) */
static int l_proc_nproc(lua_State* L)
{
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  lua_pushinteger(L, n > 0 ? n : 1);
  return 1;
}

/* core.proc_isatty([fd]) -> boolean; fd 0, 1 or 2 (default 2, stderr) */
static int l_proc_isatty(lua_State* L)
{
  lua_Integer fd = luaL_optinteger(L, 1, 2);
  luaL_argcheck(L, fd >= 0 && fd <= 2, 1, "expected 0, 1 or 2");
  lua_pushboolean(L, isatty((int)fd));
  return 1;
}

/* core.proc_clock() -> seconds of a monotonic clock */
static int l_proc_clock(lua_State* L)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  lua_pushnumber(L, (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec);
  return 1;
}

/* core.proc_getpid() -> the process id */
static int l_proc_getpid(lua_State* L)
{
  lua_pushinteger(L, (lua_Integer)getpid());
  return 1;
}

/* A held lock file: fd < 0 once released, so __gc is safe twice. */
typedef struct llock {
  int fd;
} llock;

static int l_lock_release(lua_State* L)
{
  llock* k = luaL_checkudata(L, 1, LOCK_MT);
  if (k->fd >= 0) {
    flock(k->fd, LOCK_UN);
    close(k->fd);
    k->fd = -1;
  }
  return 0;
}

/* core.proc_lock(path) -> lock | nil, message: an exclusive flock(2) on path
 * (created if missing, holding the owner's pid). The lock ends with
 * lock:release(), its collection, or the process (and its forked workers).
 * Fails at once when another process holds it. */
static int l_proc_lock(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  llock* k = lua_newuserdatauv(L, sizeof *k, 0);
  k->fd = -1;
  luaL_setmetatable(L, LOCK_MT);
  int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot open the lock file '%s': %s", path, strerror(errno));
    return 2;
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    int err = errno;
    char buf[32] = {0};
    ssize_t r = pread(fd, buf, sizeof buf - 1, 0);
    close(fd);
    luaL_pushfail(L);
    if (err == EWOULDBLOCK)
      lua_pushfstring(L, "'%s' is held by another process%s%s%s", path, r > 0 ? " (pid " : "",
                      r > 0 ? buf : "", r > 0 ? ")" : "");
    else
      lua_pushfstring(L, "cannot lock '%s': %s", path, strerror(err));
    return 2;
  }
  char pid[32];
  int len = snprintf(pid, sizeof pid, "%ld", (long)getpid());
  int wrote = ftruncate(fd, 0) == 0 && pwrite(fd, pid, (size_t)len, 0) == len;
  (void)wrote; /* the pid only serves the other process's message */
  k->fd = fd;
  return 1;
}

/* sets the proc_* functions in the table on top of the stack */
void nslua_register_proc(lua_State* L)
{
  static const luaL_Reg fns[] = {{"proc_fork", l_proc_fork},     {"proc_wait", l_proc_wait},
                                 {"proc_exit", l_proc_exit},     {"proc_kill", l_proc_kill},
                                 {"proc_nproc", l_proc_nproc},   {"proc_isatty", l_proc_isatty},
                                 {"proc_clock", l_proc_clock},   {"proc_getpid", l_proc_getpid},
                                 {"proc_lock", l_proc_lock},     {NULL, NULL}};
  static const luaL_Reg lock_methods[] = {{"release", l_lock_release}, {NULL, NULL}};
  if (luaL_newmetatable(L, LOCK_MT)) {
    luaL_newlib(L, lock_methods);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, l_lock_release);
    lua_setfield(L, -2, "__gc");
  }
  lua_pop(L, 1);
  luaL_setfuncs(L, fns, 0);
}
