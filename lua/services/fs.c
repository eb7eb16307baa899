/* core.fs_*: the few file-system operations the Lua layer needs (listing,
 * directories, temporary files and atomic whole-file writes, digests), with
 * errors as nil, message. */
#define _GNU_SOURCE /* mkostemps */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <openssl/evp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ns_lua.h"

/* pushes nil, "<what> '<path>': <strerror(err)>" and returns 2 */
static int fail_errno(lua_State* L, const char* what, const char* path, int err)
{
  luaL_pushfail(L);
  lua_pushfstring(L, "%s '%s': %s", what, NSLUA_EXCERPT_OF(path), strerror(err));
  return 2;
}

/* the directory being listed, closed whatever way the listing ends */
typedef struct {
  DIR* dir;
} dir_box;

static int dir_box_gc(lua_State* L)
{
  dir_box* b = (dir_box*)lua_touserdata(L, 1);
  if (b->dir) {
    closedir(b->dir);
    b->dir = NULL;
  }
  return 0;
}

static int cmp_names(const void* a, const void* b) { return strcmp(*(const char* const*)a, *(const char* const*)b); }

/* core.fs_list(dir) -> array of entry names (sorted bytewise, without . and ..)
 * | nil, message. */
static int l_fs_list(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  lua_settop(L, 1);
  dir_box* b = (dir_box*)lua_newuserdatauv(L, sizeof *b, 0); /* 2 */
  b->dir = NULL;
  lua_createtable(L, 0, 1);
  lua_pushcfunction(L, dir_box_gc);
  lua_setfield(L, -2, "__gc");
  lua_setmetatable(L, 2);
  b->dir = opendir(path);
  if (!b->dir) return fail_errno(L, "cannot list", path, errno);

  /* names, unsorted, anchored in table 3 */
  lua_newtable(L);
  lua_Integer n = 0;
  for (;;) {
    errno = 0;
    struct dirent* e = readdir(b->dir);
    if (!e) break;
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    lua_pushstring(L, e->d_name);
    lua_rawseti(L, 3, ++n);
  }
  int err = errno;
  closedir(b->dir);
  b->dir = NULL;
  if (err) return fail_errno(L, "cannot list", path, err);

  /* sort pointers to the anchored strings */
  const char** names = (const char**)lua_newuserdatauv(L, sizeof(char*) * (size_t)(n + 1), 0);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, 3, i);
    names[i - 1] = lua_tostring(L, -1);
    lua_pop(L, 1);
  }
  qsort(names, (size_t)n, sizeof(char*), cmp_names);
  lua_createtable(L, (int)n, 0);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_pushstring(L, names[i - 1]);
    lua_rawseti(L, -2, i);
  }
  return 1;
}

/* core.fs_isdir(path) -> boolean: path names a directory (symlinks followed). */
static int l_fs_isdir(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  struct stat st;
  lua_pushboolean(L, stat(path, &st) == 0 && S_ISDIR(st.st_mode));
  return 1;
}

/* core.fs_exists(path) -> boolean: path names something (symlinks followed). */
static int l_fs_exists(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  struct stat st;
  lua_pushboolean(L, stat(path, &st) == 0);
  return 1;
}

/* core.fs_realpath(path) -> the absolute path without symlinks, '.' or '..'
 * (realpath(3)) | nil, message */
static int l_fs_realpath(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  char* r = realpath(path, NULL);
  if (!r) return fail_errno(L, "cannot resolve", path, errno);
  lua_pushstring(L, r);
  free(r);
  return 1;
}

/* core.fs_mkdir_p(path) -> true | nil, message: creates path and its missing
 * parents (mode 0777 less the umask); an existing directory is success. */
static int l_fs_mkdir_p(lua_State* L)
{
  size_t n;
  const char* path = luaL_checklstring(L, 1, &n);
  struct stat st;
  if (n == 0) {
    luaL_pushfail(L);
    lua_pushliteral(L, "cannot create directory '': empty path");
    return 2;
  }
  char* p = (char*)lua_newuserdatauv(L, n + 1, 0);
  memcpy(p, path, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (p[i] != '/' && p[i] != 0) continue;
    char saved = p[i];
    p[i] = 0;
    if (mkdir(p, 0777) != 0) {
      int err = errno;
      if (err != EEXIST) return fail_errno(L, "cannot create directory", p, err);
      if (stat(p, &st) != 0 || !S_ISDIR(st.st_mode)) return fail_errno(L, "cannot create directory", p, ENOTDIR);
    }
    p[i] = saved;
  }
  lua_pushboolean(L, 1);
  return 1;
}

/* writes all of buf to fd; returns 0 or an errno value */
static int write_all(int fd, const char* buf, size_t n)
{
  while (n > 0) {
    ssize_t w = write(fd, buf, n);
    if (w < 0) {
      if (errno == EINTR && !nslua_cancelled()) continue;
      return errno;
    }
    buf += w;
    n -= (size_t)w;
  }
  return 0;
}

/* fsyncs the directory dir; returns 0 or an errno value */
static int sync_dir(const char* dir)
{
  int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  int err = fsync(fd) != 0 && errno != EINVAL ? errno : 0;
  close(fd);
  return err;
}

/* fsyncs the directory that holds path; returns 0 or an errno value */
static int sync_parent(const char* path)
{
  const char* slash = strrchr(path, '/');
  char dir[PATH_MAX];
  if (!slash) return sync_dir(".");
  if (slash == path) return sync_dir("/");
  if ((size_t)(slash - path) >= sizeof dir) return ENAMETOOLONG;
  snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
  return sync_dir(dir);
}

/* core.fs_sync_dir(dir) -> true | nil, message: fsync(2) of a directory, so
 * that the removals and renames in it are durable */
static int l_fs_sync_dir(lua_State* L)
{
  const char* dir = luaL_checkstring(L, 1);
  int err = sync_dir(dir);
  if (err) return fail_errno(L, "cannot sync the directory", dir, err);
  lua_pushboolean(L, 1);
  return 1;
}

/* --- temporary files: the one atomic writer --------------------------------
 * A temporary is created beside its target as "DIR/.BASE.PID.XXXXXX.tmp"
 * (mkstemps: O_CREAT | O_EXCL, mode 0600, so a planted file or symlink is never
 * opened, and a leading '.' and the '.tmp' suffix keep it out of '*.png' style
 * globs); it is written, synced and given the mode a new file would have
 * (0666 less the umask), then renamed over the target and the directory
 * synced. A temporary that is not committed is removed (discard, __gc). */

enum { TEMP_OPEN, TEMP_CLOSED, TEMP_DONE };

typedef struct ltemp {
  int fd; /* the open file while TEMP_OPEN */
  int state;
  size_t size; /* once closed: the size and SHA-256 of the content */
  char sha[65];
  char* tmp; /* the temporary's name, then the target's (inline, below) */
  char* path;
} ltemp;

static ltemp* checktemp(lua_State* L, int idx) { return (ltemp*)luaL_checkudata(L, idx, TEMP_MT); }

/* the SHA-256 of the whole file open at fd, and its size; 0 or an errno value */
static int digest_fd(int fd, size_t* size, char hex[65])
{
  unsigned char buf[1 << 16], md[EVP_MAX_MD_SIZE];
  unsigned int mdlen = 0;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  if (!ctx || EVP_DigestInit_ex(ctx, EVP_sha256(), NULL) != 1) {
    EVP_MD_CTX_free(ctx);
    return ENOMEM;
  }
  int err = 0;
  off_t off = 0;
  for (;;) {
    if (nslua_cancelled()) {
      err = EINTR;
      break;
    }
    ssize_t r = pread(fd, buf, sizeof buf, off);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      err = errno;
      break;
    }
    if (r == 0) break;
    EVP_DigestUpdate(ctx, buf, (size_t)r);
    off += r;
  }
  if (!err && EVP_DigestFinal_ex(ctx, md, &mdlen) != 1) err = ENOMEM;
  EVP_MD_CTX_free(ctx);
  if (err) return err;
  for (unsigned int i = 0; i < mdlen; i++) snprintf(hex + 2 * i, 3, "%02x", md[i]);
  *size = (size_t)off;
  return 0;
}

/* pushes "cannot write '<target>': <strerror(err)>" (or "interrupted" when
 * the host's Ctrl-C or time limit stopped the write) as nil, message; 2 */
static int temp_fail(lua_State* L, const ltemp* t, int err)
{
  if (nslua_cancelled()) {
    const char* why = nslua_take_interrupt(L);
    luaL_pushfail(L);
    lua_pushfstring(L, "writing '%s': %s", t->path, why);
    return 2;
  }
  return fail_errno(L, "cannot write", t->path, err);
}

/* removes the temporary unless it was renamed; safe to call twice */
static void temp_discard(ltemp* t)
{
  if (t->state == TEMP_OPEN) close(t->fd);
  if (t->state != TEMP_DONE) unlink(t->tmp);
  t->state = TEMP_DONE;
  t->fd = -1;
}

static int l_temp_gc(lua_State* L)
{
  temp_discard(checktemp(L, 1));
  return 0;
}

void nslua_temp_discard(lua_State* L, int idx) { temp_discard(checktemp(L, idx)); }

int nslua_temp_new(lua_State* L, const char* path)
{
  struct stat st;
  /* a rename would replace a device, FIFO or directory: write regular files only */
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return fail_errno(L, "cannot write", path, EISDIR);
  if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot write '%s': not a regular file", NSLUA_EXCERPT_OF(path));
    return 2;
  }
  size_t n = strlen(path);
  const char* slash = strrchr(path, '/');
  size_t dlen = slash ? (size_t)(slash - path) + 1 : 0; /* the directory, with its '/' */
  size_t cap = n + 48;
  ltemp* t = (ltemp*)lua_newuserdatauv(L, sizeof *t + cap + n + 1, 0);
  t->fd = -1;
  t->state = TEMP_DONE; /* nothing to remove until created */
  t->tmp = (char*)(t + 1);
  t->path = t->tmp + cap;
  memcpy(t->path, path, n + 1);
  luaL_setmetatable(L, TEMP_MT);
  snprintf(t->tmp, cap, "%.*s.%s.%ld.XXXXXX.tmp", (int)dlen, path, path + dlen, (long)getpid());
  int fd = mkostemps(t->tmp, 4, O_CLOEXEC);
  if (fd < 0) return fail_errno(L, "cannot write", path, errno);
  t->fd = fd;
  t->state = TEMP_OPEN;
  return 1;
}

int nslua_temp_fd(lua_State* L, int idx, const char** target)
{
  ltemp* t = checktemp(L, idx);
  if (t->state != TEMP_OPEN) luaL_argerror(L, idx, "the temporary file is already closed");
  if (target) *target = t->path;
  return t->fd;
}

/* syncs, sets the final mode, digests and closes an open temporary; 0 or an errno value */
static int temp_close(ltemp* t)
{
  if (t->state != TEMP_OPEN) return t->state == TEMP_CLOSED ? 0 : EBADF;
  mode_t mask = umask(0);
  umask(mask);
  int err = 0;
  if (fsync(t->fd) != 0) err = errno;
  if (!err && fchmod(t->fd, 0666 & ~mask) != 0) err = errno;
  if (!err) err = digest_fd(t->fd, &t->size, t->sha);
  if (close(t->fd) != 0 && !err) err = errno;
  t->fd = -1;
  t->state = TEMP_CLOSED;
  return err;
}

/* pushes true, size, sha256 and returns 3 */
static int push_digest(lua_State* L, const ltemp* t)
{
  lua_pushboolean(L, 1);
  lua_pushinteger(L, (lua_Integer)t->size);
  lua_pushstring(L, t->sha);
  return 3;
}

int nslua_temp_commit(lua_State* L, int idx)
{
  ltemp* t = checktemp(L, idx);
  if (t->state == TEMP_DONE) luaL_argerror(L, idx, "the temporary file was already committed or discarded");
  int err = temp_close(t);
  if (!err && rename(t->tmp, t->path) != 0) err = errno;
  if (err) {
    temp_discard(t);
    return temp_fail(L, t, err);
  }
  t->state = TEMP_DONE;
  err = sync_parent(t->path);
  if (err) return fail_errno(L, "cannot sync the directory of", t->path, err);
  return push_digest(L, t);
}

/* core.fs_temp(path) -> temp | nil, message: a new temporary file for path
 * (see above). temp:write(s) -> true | nil, message; temp:close() -> true,
 * size, sha256 (hex) | nil, message (synced, final mode, still at its
 * temporary name); temp:commit() -> true, size, sha256 | nil, message (closes if open,
 * renames over path, syncs the directory; on failure the temporary is
 * removed); temp:discard() removes it; temp:name() -> the temporary's name;
 * temp:target() -> path. A temporary collected uncommitted is removed. */
static int l_fs_temp(lua_State* L) { return nslua_temp_new(L, luaL_checkstring(L, 1)); }

static int l_temp_write(lua_State* L)
{
  size_t n;
  ltemp* t = checktemp(L, 1);
  const char* data = luaL_checklstring(L, 2, &n);
  nslua_temp_fd(L, 1, NULL);
  int err = write_all(t->fd, data, n);
  if (err) return temp_fail(L, t, err);
  lua_pushboolean(L, 1);
  return 1;
}

static int l_temp_close(lua_State* L)
{
  ltemp* t = checktemp(L, 1);
  int err = temp_close(t);
  if (err) {
    temp_discard(t);
    return temp_fail(L, t, err);
  }
  return push_digest(L, t);
}

static int l_temp_commit(lua_State* L) { return nslua_temp_commit(L, 1); }

static int l_temp_discard(lua_State* L)
{
  nslua_temp_discard(L, 1);
  return 0;
}

static int l_temp_name(lua_State* L)
{
  lua_pushstring(L, checktemp(L, 1)->tmp);
  return 1;
}

static int l_temp_target(lua_State* L)
{
  lua_pushstring(L, checktemp(L, 1)->path);
  return 1;
}

/* core.fs_write_atomic(path, data) -> true, size, sha256 | nil, message: data
 * written whole to a temporary (see above), synced and renamed over path, so
 * that path holds either the old or the whole new content. On failure the
 * temporary is removed and path is untouched. */
static int l_fs_write_atomic(lua_State* L)
{
  size_t n;
  const char* path = luaL_checkstring(L, 1);
  const char* data = luaL_checklstring(L, 2, &n);
  lua_settop(L, 2);
  if (nslua_temp_new(L, path) != 1) return 2;
  int err = write_all(nslua_temp_fd(L, 3, NULL), data, n);
  if (err) {
    ltemp* t = checktemp(L, 3);
    temp_discard(t);
    return temp_fail(L, t, err);
  }
  return nslua_temp_commit(L, 3);
}

/* core.fs_digest(path) -> true, size, sha256 (hex) | nil, message: of a regular file */
static int l_fs_digest(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return fail_errno(L, "cannot read", path, errno);
  struct stat st;
  ltemp t;
  int err = fstat(fd, &st) != 0 ? errno : !S_ISREG(st.st_mode) ? EINVAL : digest_fd(fd, &t.size, t.sha);
  close(fd);
  if (err) return fail_errno(L, "cannot read", path, err);
  return push_digest(L, &t);
}

/* the pid in a temporary's name (".BASE.PID.XXXXXX.tmp"), or in the names
 * of earlier versions ("BASE.tmp.PID", "BASE.tmp.PID.EXT"); 0 if name is none */
static long temp_pid(const char* name)
{
  size_t n = strlen(name);
  if (name[0] == '.' && n > 4 && strcmp(name + n - 4, ".tmp") == 0) {
    const char* end = name + n - 4 - 7; /* ".PID.XXXXXX.tmp": the '.' before XXXXXX */
    if (end <= name || *end != '.') return 0;
    const char* p = end;
    while (p > name && p[-1] >= '0' && p[-1] <= '9') p--;
    if (p == end || p <= name + 1 || p[-1] != '.' || end - p > 9) return 0;
    return strtol(p, NULL, 10);
  }
  const char* t = strstr(name, ".tmp.");
  if (!t || t == name) return 0;
  char* end;
  long pid = strtol(t + 5, &end, 10);
  if (end == t + 5 || end - (t + 5) > 9) return 0; /* a pid has at most 9 digits (pid_max ≤ 2^22) */
  if (!*end) return pid;
  /* "BASE.tmp.PID.EXT": EXT is BASE's own extension */
  size_t ext = strlen(end);
  return (size_t)(t - name) > ext && memcmp(t - ext, end, ext) == 0 ? pid : 0;
}

/* core.fs_clean_temps(dir) -> n removed | nil, message: removes the
 * temporaries in dir (see above, and the names of earlier versions) whose
 * writing process is no longer running */
static int l_fs_clean_temps(lua_State* L)
{
  const char* dir = luaL_checkstring(L, 1);
  lua_settop(L, 1);
  lua_pushcfunction(L, l_fs_list);
  lua_pushvalue(L, 1);
  lua_call(L, 1, 2);
  if (lua_isnil(L, 2)) return 2;
  lua_Integer removed = 0, n = luaL_len(L, 2);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, 2, i);
    const char* name = lua_tostring(L, -1);
    long pid = temp_pid(name);
    if (pid > 0 && !nslua_process_alive(pid)) {
      const char* p = lua_pushfstring(L, "%s/%s", dir, name);
      struct stat st;
      if (lstat(p, &st) == 0 && S_ISREG(st.st_mode) && unlink(p) == 0) removed++;
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  lua_pushinteger(L, removed);
  return 1;
}

/* core.fs_remove(path) -> true | nil, message: removes a file or an empty directory. */
static int l_fs_remove(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  if (remove(path) != 0) return fail_errno(L, "cannot remove", path, errno);
  lua_pushboolean(L, 1);
  return 1;
}

/* core.fs_rename(from, to) -> true | nil, message: rename(2), replacing to. */
static int l_fs_rename(lua_State* L)
{
  const char* from = luaL_checkstring(L, 1);
  const char* to = luaL_checkstring(L, 2);
  if (rename(from, to) != 0) {
    int err = errno;
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot rename '%s' to '%s': %s", NSLUA_EXCERPT_OF(from), NSLUA_EXCERPT_OF(to), strerror(err));
    return 2;
  }
  lua_pushboolean(L, 1);
  return 1;
}

/* sets the fs_* functions in the table on top of the stack */
void nslua_register_fs(lua_State* L)
{
  static const luaL_Reg fns[] = {{"fs_list", l_fs_list},
                                 {"fs_isdir", l_fs_isdir},
                                 {"fs_exists", l_fs_exists},
                                 {"fs_mkdir_p", l_fs_mkdir_p},
                                 {"fs_write_atomic", l_fs_write_atomic},
                                 {"fs_temp", l_fs_temp},
                                 {"fs_digest", l_fs_digest},
                                 {"fs_clean_temps", l_fs_clean_temps},
                                 {"fs_sync_dir", l_fs_sync_dir},
                                 {"fs_realpath", l_fs_realpath},
                                 {"fs_remove", l_fs_remove},
                                 {"fs_rename", l_fs_rename},
                                 {NULL, NULL}};
  static const luaL_Reg temp_methods[] = {{"write", l_temp_write},
                                          {"close", l_temp_close},
                                          {"commit", l_temp_commit},
                                          {"discard", l_temp_discard},
                                          {"name", l_temp_name},
                                          {"target", l_temp_target},
                                          {NULL, NULL}};
  if (luaL_newmetatable(L, TEMP_MT)) {
    luaL_newlib(L, temp_methods);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, l_temp_gc);
    lua_setfield(L, -2, "__gc");
  }
  lua_pop(L, 1);
  luaL_setfuncs(L, fns, 0);
}
