/* core.fs_*: the few file-system operations the Lua layer needs (listing,
 * directories, atomic whole-file writes), with errors as nil, message. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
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
  lua_pushfstring(L, "%s '%s': %s", what, path, strerror(err));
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

static int cmp_names(const void* a, const void* b)
{
  return strcmp(*(const char* const*)a, *(const char* const*)b);
}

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
      if (stat(p, &st) != 0 || !S_ISDIR(st.st_mode))
        return fail_errno(L, "cannot create directory", p, ENOTDIR);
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
      if (errno == EINTR) continue;
      return errno;
    }
    buf += w;
    n -= (size_t)w;
  }
  return 0;
}

/* fsyncs the directory that holds path; returns 0 or an errno value */
static int sync_parent(lua_State* L, const char* path)
{
  const char* slash = strrchr(path, '/');
  const char* dir = ".";
  if (slash == path) dir = "/";
  else if (slash) dir = lua_pushlstring(L, path, (size_t)(slash - path));
  int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  int err = fsync(fd) != 0 && errno != EINVAL ? errno : 0;
  close(fd);
  return err;
}

/* core.fs_write_atomic(path, data) -> true | nil, message: writes data to
 * "path.tmp.<pid>", syncs it, renames it over path and syncs the directory, so
 * that path holds either the old or the whole new content. On failure the
 * temporary file is removed and path is untouched. */
static int l_fs_write_atomic(lua_State* L)
{
  size_t n;
  const char* path = luaL_checkstring(L, 1);
  const char* data = luaL_checklstring(L, 2, &n);
  struct stat st;

  /* a rename would replace a device, FIFO or directory: write regular files only */
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return fail_errno(L, "cannot write", path, EISDIR);
  if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot write '%s': not a regular file", path);
    return 2;
  }
  const char* tmp = lua_pushfstring(L, "%s.tmp.%d", path, (int)getpid());

  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return fail_errno(L, "cannot write", path, errno);
  int err = write_all(fd, data, n);
  if (!err && fsync(fd) != 0) err = errno;
  if (close(fd) != 0 && !err) err = errno;
  if (!err && rename(tmp, path) != 0) err = errno;
  if (err) {
    unlink(tmp);
    return fail_errno(L, "cannot write", path, err);
  }
  err = sync_parent(L, path);
  if (err) return fail_errno(L, "cannot sync the directory of", path, err);
  lua_pushboolean(L, 1);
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
    lua_pushfstring(L, "cannot rename '%s' to '%s': %s", from, to, strerror(err));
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
                                 {"fs_remove", l_fs_remove},
                                 {"fs_rename", l_fs_rename},
                                 {NULL, NULL}};
  luaL_setfuncs(L, fns, 0);
}
