/* core.proc_*: worker processes for sweeps (fork, wait, exit, kill), a lock file, a monotonic clock, isatty. */
#define _GNU_SOURCE /* flock, pipe2, prctl */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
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

/* --- workers ----------------------------------------------------------------
 * Each worker forked by proc_fork has a pipe whose read end the parent keeps
 * until the worker is reaped: a worker's error message comes back through it
 * (even when the disk is full). Workers die with their parent (SIGKILL on its
 * death), and they do not hold the parent's lock files. */

enum { MSG_MAX = 4000 }; /* below PIPE_BUF: a worker never blocks writing it */

typedef struct worker {
  pid_t pid;
  int fd; /* the read end of its message pipe */
} worker;

static worker* workers;
static int nworkers, capworkers;

static int held_locks[64]; /* the fds of this process's lock files (closed in workers) */
static int nheld;

/* the index of pid in workers, or -1 */
static int find_worker(pid_t pid)
{
  for (int i = 0; i < nworkers; i++)
    if (workers[i].pid == pid) return i;
  return -1;
}

/* forgets worker i and pushes its message (nil when it sent none) */
static void push_worker_message(lua_State* L, int i)
{
  char buf[MSG_MAX + 1];
  size_t n = 0;
  ssize_t r;
  while (n < MSG_MAX && ((r = read(workers[i].fd, buf + n, MSG_MAX - n)) > 0 || (r < 0 && errno == EINTR)))
    if (r > 0) n += (size_t)r;
  close(workers[i].fd);
  workers[i] = workers[--nworkers];
  if (n > 0) lua_pushlstring(L, buf, n);
  else lua_pushnil(L);
}

/* kills (SIGKILL) and reaps every worker not yet reaped; returns their number */
static int stop_workers(void)
{
  int n = nworkers;
  for (int i = 0; i < nworkers; i++) kill(workers[i].pid, SIGKILL);
  for (int i = 0; i < nworkers; i++) {
    while (waitpid(workers[i].pid, NULL, 0) < 0 && errno == EINTR) {}
    close(workers[i].fd);
  }
  nworkers = 0;
  return n;
}

/* in a new worker: what it must not keep of its parent */
static void worker_start(pid_t parent)
{
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(1); /* the parent died before the line above */
  for (int i = 0; i < nheld; i++) close(held_locks[i]);
  nheld = 0;
  for (int i = 0; i < nworkers; i++) close(workers[i].fd);
  nworkers = 0;
}

/* core.proc_fork(fn) -> pid | nil, message. Runs fn() in a worker process (a
 * copy of this one, with its own copy of the Lua state) and returns its pid;
 * the worker never returns to the caller: it ends when fn does, with status
 * fn's integer result (default 0), or, if fn raises, status 1 and the
 * message (its first 4000 bytes) sent to the parent (proc_wait). fn cannot
 * yield. Flushes every C stream first, so the worker starts with empty buffers. */
static int l_proc_fork(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TFUNCTION);
  lua_settop(L, 1);
  if (nworkers == capworkers) {
    int cap = capworkers ? 2 * capworkers : 16;
    worker* w = realloc(workers, (size_t)cap * sizeof *w);
    if (!w) return luaL_error(L, "out of memory");
    workers = w, capworkers = cap;
  }
  int p[2];
  if (pipe2(p, O_CLOEXEC) != 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot start a worker process: %s", strerror(errno));
    return 2;
  }
  fflush(NULL);
  pid_t parent = getpid();
  pid_t pid = fork();
  if (pid < 0) {
    int e = errno;
    close(p[0]), close(p[1]);
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot start a worker process: %s", strerror(e));
    return 2;
  }
  if (pid == 0) {
    close(p[0]);
    worker_start(parent);
    int code = 0;
    if (lua_pcall(L, 0, 1, 0) != LUA_OK) {
      size_t n = 0;
      const char* msg = lua_tolstring(L, -1, &n);
      if (!msg) msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, -1)), n = strlen(msg);
      ssize_t w = write(p[1], msg, n < MSG_MAX ? n : MSG_MAX);
      (void)w;
      code = 1;
    } else if (lua_isinteger(L, -1)) {
      code = (int)(lua_tointeger(L, -1) & 0xff);
    }
    fflush(NULL);
    _exit(code);
  }
  close(p[1]);
  fcntl(p[0], F_SETFL, O_NONBLOCK);
  workers[nworkers].pid = pid, workers[nworkers].fd = p[0];
  nworkers++;
  lua_pushinteger(L, (lua_Integer)pid);
  return 1;
}

/* core.proc_wait([pid[, nohang]]) -> pid, "exit", code, message | pid,
 * "signal", signo, message | nil (no such child, or nohang and none
 * finished). pid defaults to any child; message: what a proc_fork worker
 * sent (its error), or nil. A Ctrl-C or the host's time limit while waiting
 * stops every worker (proc_stop_workers) and raises the host's message. */
static int l_proc_wait(lua_State* L)
{
  pid_t want = lua_isnoneornil(L, 1) ? -1 : checkpid(L, 1);
  int nohang = lua_toboolean(L, 2);
  int st = 0;
  pid_t pid;
  do pid = waitpid(want, &st, nohang ? WNOHANG : 0);
  while (pid < 0 && errno == EINTR && !nslua_cancelled());
  if (pid < 0 && errno == EINTR) {
    stop_workers();
    return nslua_raise_interrupt(L);
  }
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
  int i = find_worker(pid);
  if (i >= 0) push_worker_message(L, i);
  else lua_pushnil(L);
  return 4;
}

/* core.proc_stop_workers() -> n: kills (SIGKILL) and reaps every proc_fork
 * worker not yet reaped */
static int l_proc_stop_workers(lua_State* L)
{
  lua_pushinteger(L, stop_workers());
  return 1;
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
  int s = nslua_checkoption(L, 2, "TERM", names);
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
    int emptied = ftruncate(k->fd, 0) == 0; /* an empty lock file: released in order */
    (void)emptied;
    flock(k->fd, LOCK_UN);
    close(k->fd);
    for (int i = 0; i < nheld; i++)
      if (held_locks[i] == k->fd) held_locks[i] = held_locks[--nheld];
    k->fd = -1;
  }
  return 0;
}

/* the pid recorded in the lock file open at fd, or 0 */
static long lock_owner(int fd)
{
  char buf[32] = {0};
  ssize_t r = pread(fd, buf, sizeof buf - 1, 0);
  if (r <= 0) return 0;
  char* end;
  long pid = strtol(buf, &end, 10);
  return end != buf && pid > 0 && pid <= INT_MAX ? pid : 0;
}

int nslua_process_alive(long pid)
{
  if (pid <= 0 || pid > INT_MAX) return 0;
  if (kill((pid_t)pid, 0) != 0 && errno == ESRCH) return 0;
  char path[64], buf[512];
  snprintf(path, sizeof path, "/proc/%ld/stat", pid);
  FILE* f = fopen(path, "r");
  if (!f) return 1;
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = 0;
  const char* paren = strrchr(buf, ')'); /* "pid (comm) S ...": the state after the name */
  return !(paren && paren[1] == ' ' && paren[2] == 'Z');
}

/* core.proc_lock(path) -> lock[, stale_pid] | nil, message: an exclusive
 * flock(2) on path, a regular file (created if missing, never through a
 * symlink) that holds the owner's pid while it is held. stale_pid: the
 * process that held it before and ended without releasing it (its lock is
 * taken over). The lock ends with lock:release(), its collection, or the
 * process; workers of proc_fork do not hold it. Fails at once when another
 * process holds it. */
static int l_proc_lock(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  llock* k = lua_newuserdatauv(L, sizeof *k, 0);
  k->fd = -1;
  luaL_setmetatable(L, LOCK_MT);
  if (nheld == (int)(sizeof held_locks / sizeof held_locks[0]))
    return luaL_error(L, "cannot lock '%s': this process holds %d locks already", path, nheld);
  int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
  struct stat st;
  if (fd >= 0 && (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))) {
    close(fd);
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot open the lock file '%s': not a regular file", NSLUA_EXCERPT_OF(path));
    return 2;
  }
  if (fd < 0) {
    int e = errno;
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot open the lock file '%s': %s", NSLUA_EXCERPT_OF(path),
                    e == ELOOP ? "it is a symbolic link" : strerror(e));
    return 2;
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    int err = errno;
    long owner = lock_owner(fd);
    close(fd);
    luaL_pushfail(L);
    if (err == EWOULDBLOCK && owner)
      lua_pushfstring(L, "'%s' is held by another process (pid %d)", NSLUA_EXCERPT_OF(path), (int)owner);
    else if (err == EWOULDBLOCK) lua_pushfstring(L, "'%s' is held by another process", NSLUA_EXCERPT_OF(path));
    else lua_pushfstring(L, "cannot lock '%s': %s", NSLUA_EXCERPT_OF(path), strerror(err));
    return 2;
  }
  long before = lock_owner(fd);
  char pid[32];
  int len = snprintf(pid, sizeof pid, "%ld", (long)getpid());
  int wrote = ftruncate(fd, 0) == 0 && pwrite(fd, pid, (size_t)len, 0) == len;
  (void)wrote; /* the pid only serves the other process's message */
  k->fd = fd;
  held_locks[nheld++] = fd;
  if (before && before != (long)getpid() && !nslua_process_alive(before)) {
    lua_pushinteger(L, (lua_Integer)before);
    return 2;
  }
  return 1;
}

/* sets the proc_* functions in the table on top of the stack */
void nslua_register_proc(lua_State* L)
{
  static const luaL_Reg fns[] = {{"proc_fork", l_proc_fork},
                                 {"proc_wait", l_proc_wait},
                                 {"proc_exit", l_proc_exit},
                                 {"proc_kill", l_proc_kill},
                                 {"proc_nproc", l_proc_nproc},
                                 {"proc_isatty", l_proc_isatty},
                                 {"proc_clock", l_proc_clock},
                                 {"proc_getpid", l_proc_getpid},
                                 {"proc_lock", l_proc_lock},
                                 {"proc_stop_workers", l_proc_stop_workers},
                                 {NULL, NULL}};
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
