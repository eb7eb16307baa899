/* nanostage.mpi: the few MPI calls a sweep needs to run its cases on the
 * ranks of an `mpirun` job (lua/nanostage/cluster.lua; docs/CLUSTER.md).
 * Built as its own module, nanostage/mpi.so beside nanostage/core.so, linked
 * to Debian's OpenMPI; the host loads it only when it runs under mpirun
 * (OMPI_COMM_WORLD_SIZE set), so a plain run neither loads libmpi nor calls
 * MPI_Init. Messages are strings (JSON) between ranks of MPI_COMM_WORLD; a
 * receive polls (MPI_Iprobe, then a short sleep) instead of spinning in
 * MPI_Recv, so a rank that waits leaves its core to the ranks that compute. */
#define _GNU_SOURCE /* dladdr, RTLD_NODELETE; nanosleep */
#include <dlfcn.h>
#include <lauxlib.h>
#include <limits.h>
#include <lua.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int initialized; /* MPI_Init done here and MPI_Finalize not yet */

/* raises a Lua error for an MPI error code, naming the call */
static int mpi_fail(lua_State* L, const char* what, int rc)
{
  char text[MPI_MAX_ERROR_STRING];
  int n = 0;
  if (MPI_Error_string(rc, text, &n) != MPI_SUCCESS) n = 0;
  text[n] = 0;
  return luaL_error(L, "mpi: %s failed: %s", what, n ? text : "unknown error");
}

static void need_init(lua_State* L)
{
  if (!initialized) luaL_error(L, "mpi: not initialized (mpi.init first)");
}

/* mpi.init() -> rank, size, processor name: MPI_Init (once; later calls
 * return the same); errors come back as return codes, not an abort */
static int l_init(lua_State* L)
{
  if (!initialized) {
    int rc = MPI_Init(NULL, NULL);
    if (rc != MPI_SUCCESS) return mpi_fail(L, "MPI_Init", rc);
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    initialized = 1;
  }
  int rank = 0, size = 1, n = 0;
  char name[MPI_MAX_PROCESSOR_NAME];
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (MPI_Get_processor_name(name, &n) != MPI_SUCCESS) n = 0;
  name[n] = 0;
  lua_pushinteger(L, rank);
  lua_pushinteger(L, size);
  lua_pushstring(L, name);
  return 3;
}

/* mpi.send(dest, tag, text): a blocking standard-mode send of the string */
static int l_send(lua_State* L)
{
  need_init(L);
  lua_Integer dest = luaL_checkinteger(L, 1), tag = luaL_checkinteger(L, 2);
  size_t n;
  const char* s = luaL_checklstring(L, 3, &n);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  luaL_argcheck(L, dest >= 0 && dest < size, 1, "not a rank of the job");
  luaL_argcheck(L, tag >= 0 && tag <= 32767, 2, "tag must be in 0 .. 32767");
  luaL_argcheck(L, n <= (size_t)INT_MAX, 3, "message too long");
  int rc = MPI_Send(s, (int)n, MPI_BYTE, (int)dest, (int)tag, MPI_COMM_WORLD);
  if (rc != MPI_SUCCESS) return mpi_fail(L, "MPI_Send", rc);
  return 0;
}

/* mpi.recv([source[, tag[, timeout_s]]]) -> source, tag, text | nil on the
 * timeout: the next message from source (default any) with tag (default
 * any); polls MPI_Iprobe with sleeps growing from 20 µs to 2 ms */
static int l_recv(lua_State* L)
{
  need_init(L);
  int src = (int)luaL_optinteger(L, 1, -1), tag = (int)luaL_optinteger(L, 2, -1);
  double timeout = luaL_optnumber(L, 3, -1);
  if (src < 0) src = MPI_ANY_SOURCE;
  if (tag < 0) tag = MPI_ANY_TAG;
  struct timespec t0, now;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  long nap = 20000;
  MPI_Status st;
  for (;;) {
    int flag = 0;
    int rc = MPI_Iprobe(src, tag, MPI_COMM_WORLD, &flag, &st);
    if (rc != MPI_SUCCESS) return mpi_fail(L, "MPI_Iprobe", rc);
    if (flag) break;
    if (timeout >= 0) {
      clock_gettime(CLOCK_MONOTONIC, &now);
      if ((double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec) >= timeout) {
        luaL_pushfail(L);
        return 1;
      }
    }
    struct timespec ts = {0, nap};
    nanosleep(&ts, NULL);
    if (nap < 2000000) nap *= 2;
  }
  int count = 0;
  MPI_Get_count(&st, MPI_BYTE, &count);
  char* buf = malloc(count > 0 ? (size_t)count : 1);
  if (!buf) return luaL_error(L, "mpi: out of memory for a message of %d bytes", count);
  int rc = MPI_Recv(buf, count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (rc != MPI_SUCCESS) {
    free(buf);
    return mpi_fail(L, "MPI_Recv", rc);
  }
  lua_pushinteger(L, st.MPI_SOURCE);
  lua_pushinteger(L, st.MPI_TAG);
  lua_pushlstring(L, buf, (size_t)count);
  free(buf);
  return 3;
}

/* mpi.finalize(): MPI_Finalize (once; no MPI call is allowed after it) */
static int l_finalize(lua_State* L)
{
  if (initialized) {
    initialized = 0;
    int rc = MPI_Finalize();
    if (rc != MPI_SUCCESS) return mpi_fail(L, "MPI_Finalize", rc);
  }
  return 0;
}

/* mpi.abort(code): MPI_Abort on the whole job (every rank ends); never returns */
static int l_abort(lua_State* L)
{
  int code = (int)luaL_optinteger(L, 1, 1);
  if (initialized) MPI_Abort(MPI_COMM_WORLD, code);
  exit(code);
}

/* mpi.quiet(): standard output goes to /dev/null from here on (a worker
 * rank runs the script rank 0 runs; only rank 0 prints its results) */
static int l_quiet(lua_State* L)
{
  fflush(stdout);
  if (!freopen("/dev/null", "w", stdout)) return luaL_error(L, "mpi.quiet: cannot open /dev/null");
  return 0;
}

int luaopen_nanostage_mpi(lua_State* L)
{
  /* pinned: Lua unloads C modules when its state closes, but libmpi must stay
   * until the process ends (its exit handlers; and a leak checker can then
   * name the library that holds an allocation) */
  Dl_info self;
  if (dladdr((void*)luaopen_nanostage_mpi, &self) && self.dli_fname)
    dlopen(self.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
  static const luaL_Reg fns[] = {{"init", l_init},   {"send", l_send},   {"recv", l_recv}, {"finalize", l_finalize},
                                 {"abort", l_abort}, {"quiet", l_quiet}, {NULL, NULL}};
  luaL_newlib(L, fns);
  return 1;
}
