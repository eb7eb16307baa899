/* core.h5_*: HDF5 files of sweep results (docs/RESULTS.md, "HDF5"), through
 * the serial C API of Debian's libhdf5. A file is written from a Lua tree in
 * one call and read back into the same tree:
 *   node = {attrs = {name = number | string}, groups = {name = node},
 *           datasets = {name = {data = {numbers} | {strings}, attrs = {...},
 *                               compress = true}}}
 * Datasets are one-dimensional: float64 (NaN where a value is missing) or
 * variable-length UTF-8 strings; compress = true makes a numeric dataset
 * chunked with the shuffle filter and deflate (level 6). Names are written in
 * sorted order and object times are not stored, so the same tree always gives
 * the same bytes (a sweep under mpirun writes the file the forked run does). */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"

/* HDF5's own error stack printing is off: every failure becomes a Lua error */
static void quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

/* the sorted string keys of the table at idx (pushed as a Lua array; returns its length) */
static int sorted_keys(lua_State* L, int idx, const char* ctx)
{
  idx = lua_absindex(L, idx);
  lua_newtable(L);
  int n = 0;
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING) luaL_error(L, "h5_write: %s: names must be strings", ctx);
    const char* k = lua_tostring(L, -1);
    if (!*k || strchr(k, '/')) luaL_error(L, "h5_write: %s: bad name '%s' (empty or with '/')", ctx, k);
    lua_pushvalue(L, -1);
    lua_rawseti(L, -3, ++n);
  }
  lua_getglobal(L, "table");
  lua_getfield(L, -1, "sort");
  lua_remove(L, -2);
  lua_pushvalue(L, -2);
  lua_call(L, 1, 0);
  return n;
}

static hid_t str_type(void)
{
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

/* writes the attributes of table idx (numbers or strings) on object obj */
static void write_attrs(lua_State* L, hid_t obj, int idx, const char* ctx)
{
  if (lua_isnoneornil(L, idx)) return;
  luaL_checktype(L, idx, LUA_TTABLE);
  idx = lua_absindex(L, idx);
  int n = sorted_keys(L, idx, ctx);
  for (int i = 1; i <= n; i++) {
    lua_rawgeti(L, -1, i);
    const char* name = lua_tostring(L, -1); /* kept alive by the key list */
    lua_gettable(L, idx);
    hid_t sp = H5Screate(H5S_SCALAR), a = -1;
    herr_t rc = -1;
    if (lua_type(L, -1) == LUA_TNUMBER) {
      double v = lua_tonumber(L, -1);
      a = H5Acreate2(obj, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) rc = H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    } else if (lua_type(L, -1) == LUA_TSTRING) {
      const char* s = lua_tostring(L, -1);
      hid_t t = str_type();
      a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) rc = H5Awrite(a, t, &s);
      H5Tclose(t);
    } else {
      H5Sclose(sp);
      luaL_error(L, "h5_write: %s: attribute '%s' must be a number or a string", ctx, name);
    }
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    if (rc < 0) luaL_error(L, "h5_write: %s: cannot write attribute '%s'", ctx, name);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

/* the dataset spec at the top of the stack, named name in group g */
static void write_dataset(lua_State* L, hid_t g, const char* name, const char* ctx)
{
  int spec = lua_gettop(L);
  luaL_checktype(L, spec, LUA_TTABLE);
  lua_getfield(L, spec, "data");
  if (!lua_istable(L, -1)) luaL_error(L, "h5_write: %s/%s: 'data' must be an array", ctx, name);
  int data = lua_gettop(L);
  lua_Integer n = luaL_len(L, data);
  lua_getfield(L, spec, "compress");
  int compress = lua_toboolean(L, -1);
  lua_pop(L, 1);
  int strings = n > 0 && (lua_rawgeti(L, data, 1), lua_type(L, -1) == LUA_TSTRING);
  if (n > 0) lua_pop(L, 1);
  hsize_t dim = (hsize_t)n;
  hid_t sp = H5Screate_simple(1, &dim, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE), ds = -1;
  H5Pset_obj_track_times(dcpl, 0);
  herr_t rc = -1;
  if (strings) {
    const char** v = lua_newuserdatauv(L, (size_t)n * sizeof *v, 0);
    for (lua_Integer i = 0; i < n; i++) {
      lua_rawgeti(L, data, i + 1);
      if (lua_type(L, -1) != LUA_TSTRING)
        luaL_error(L, "h5_write: %s/%s: element %d is not a string", ctx, name, (int)(i + 1));
      v[i] = lua_tostring(L, -1);
      lua_pop(L, 1); /* still referenced by the data table */
    }
    hid_t t = str_type();
    ds = H5Dcreate2(g, name, t, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds >= 0) rc = n > 0 ? H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : 0;
    H5Tclose(t);
    lua_pop(L, 1);
  } else {
    double* v = lua_newuserdatauv(L, (size_t)(n > 0 ? n : 1) * sizeof *v, 0);
    for (lua_Integer i = 0; i < n; i++) {
      int t = lua_rawgeti(L, data, i + 1);
      if (t == LUA_TNUMBER) v[i] = lua_tonumber(L, -1);
      else if (t == LUA_TNIL || t == LUA_TBOOLEAN) v[i] = NAN; /* a missing value */
      else luaL_error(L, "h5_write: %s/%s: element %d is not a number", ctx, name, (int)(i + 1));
      lua_pop(L, 1);
    }
    if (compress && n > 0) {
      hsize_t chunk = dim < 4096 ? dim : 4096;
      H5Pset_chunk(dcpl, 1, &chunk);
      H5Pset_shuffle(dcpl);
      H5Pset_deflate(dcpl, 6);
    }
    ds = H5Dcreate2(g, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds >= 0) rc = n > 0 ? H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : 0;
    lua_pop(L, 1);
  }
  H5Pclose(dcpl);
  H5Sclose(sp);
  if (rc < 0) {
    if (ds >= 0) H5Dclose(ds);
    luaL_error(L, "h5_write: %s/%s: cannot write the dataset", ctx, name);
  }
  lua_getfield(L, spec, "attrs");
  write_attrs(L, ds, -1, name);
  lua_pop(L, 1);
  H5Dclose(ds);
  lua_settop(L, spec);
}

/* writes the node at idx into group g (ctx: its path, for messages) */
static void write_node(lua_State* L, hid_t g, int idx, const char* ctx)
{
  idx = lua_absindex(L, idx);
  luaL_checktype(L, idx, LUA_TTABLE);
  lua_getfield(L, idx, "attrs");
  write_attrs(L, g, -1, ctx);
  lua_pop(L, 1);
  lua_getfield(L, idx, "datasets");
  if (lua_istable(L, -1)) {
    int n = sorted_keys(L, -1, ctx);
    for (int i = 1; i <= n; i++) {
      lua_rawgeti(L, -1, i);
      const char* name = lua_tostring(L, -1);
      lua_gettable(L, -3);
      write_dataset(L, g, name, ctx);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  lua_getfield(L, idx, "groups");
  if (lua_istable(L, -1)) {
    int n = sorted_keys(L, -1, ctx);
    for (int i = 1; i <= n; i++) {
      lua_rawgeti(L, -1, i);
      const char* name = lua_tostring(L, -1);
      const char* sub = lua_pushfstring(L, "%s/%s", ctx, name);
      hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
      H5Pset_obj_track_times(gcpl, 0);
      hid_t c = H5Gcreate2(g, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
      H5Pclose(gcpl);
      if (c < 0) luaL_error(L, "h5_write: cannot create group %s", sub);
      lua_pushvalue(L, -2);
      lua_gettable(L, -5);
      write_node(L, c, -1, sub);
      H5Gclose(c);
      lua_pop(L, 3);
    }
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

/* the open file of a call, closed on every way out (a Lua error included) */
typedef struct {
  hid_t f;
} h5file;

static int h5file_gc(lua_State* L)
{
  h5file* h = lua_touserdata(L, 1);
  if (h->f >= 0) H5Fclose(h->f);
  h->f = -1;
  return 0;
}

static h5file* new_handle(lua_State* L)
{
  h5file* h = lua_newuserdatauv(L, sizeof *h, 0);
  h->f = -1;
  if (luaL_newmetatable(L, "nanostage.h5file")) {
    lua_pushcfunction(L, h5file_gc);
    lua_setfield(L, -2, "__gc");
  }
  lua_setmetatable(L, -2);
  return h;
}

/* nil, "cannot write 'path': reason", reason: the system's reason (errno of
 * the failed write, e.g. a full disk) where HDF5 left one */
static int write_fail(lua_State* L, const char* path)
{
  const char* why = errno ? strerror(errno) : "the HDF5 library failed";
  luaL_pushfail(L);
  lua_pushfstring(L, "cannot write '%s': %s", NSLUA_EXCERPT_OF(path), why);
  lua_pushstring(L, why);
  return 3;
}

/* core.h5_write(path, node) -> true | nil, message, reason: a new HDF5 file at path
 * (replaced if present; callers write a temporary, core.fs_temp, and commit
 * it) holding the tree node (see above) as its root group */
static int l_h5_write(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  luaL_checktype(L, 2, LUA_TTABLE);
  quiet();
  h5file* h = new_handle(L);
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  errno = 0;
  h->f = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (h->f < 0) return write_fail(L, path);
  write_node(L, h->f, 2, "");
  herr_t rc = H5Fflush(h->f, H5F_SCOPE_GLOBAL);
  if (H5Fclose(h->f) < 0) rc = -1;
  h->f = -1;
  if (rc < 0) return write_fail(L, path);
  lua_pushboolean(L, 1);
  return 1;
}

/* --- reading ---------------------------------------------------------------- */

/* H5Aiterate2's callback: sets the table on top [name] = the attribute (a number or a string) */
static herr_t read_attr(hid_t obj, const char* name, const H5A_info_t* info, void* op)
{
  (void)info;
  lua_State* L = op;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return -1;
  hid_t t = H5Aget_type(a);
  herr_t rc = -1;
  if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
    char* s = NULL;
    hid_t mt = str_type();
    rc = H5Aread(a, mt, &s);
    if (rc >= 0) {
      lua_pushstring(L, s ? s : "");
      hid_t sp = H5Aget_space(a);
      H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, &s);
      H5Sclose(sp);
    }
    H5Tclose(mt);
  } else if (H5Tget_class(t) == H5T_FLOAT || H5Tget_class(t) == H5T_INTEGER) {
    double v;
    rc = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
    if (rc >= 0) lua_pushnumber(L, v);
  } else {
    lua_pushnil(L);
    rc = 0;
  }
  H5Tclose(t);
  H5Aclose(a);
  if (rc >= 0) lua_setfield(L, -2, name);
  return rc < 0 ? -1 : 0;
}

static void read_attrs(lua_State* L, hid_t obj)
{
  lua_newtable(L);
  hsize_t idx = 0;
  if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, read_attr, L) < 0)
    luaL_error(L, "h5_read: cannot read attributes");
}

/* pushes the data of a 1-D dataset as a Lua array (numbers, NaN for nil, or strings) */
static void read_data(lua_State* L, hid_t ds, const char* name)
{
  hid_t sp = H5Dget_space(ds), t = H5Dget_type(ds);
  if (H5Sget_simple_extent_ndims(sp) != 1) {
    H5Sclose(sp), H5Tclose(t);
    luaL_error(L, "h5_read: dataset '%s' is not one-dimensional", name);
  }
  hsize_t n;
  H5Sget_simple_extent_dims(sp, &n, NULL);
  lua_createtable(L, (int)n, 0);
  herr_t rc = 0;
  if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
    char** v = calloc(n ? n : 1, sizeof *v);
    hid_t mt = str_type();
    rc = v ? H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : -1;
    for (hsize_t i = 0; rc >= 0 && i < n; i++) {
      lua_pushstring(L, v[i] ? v[i] : "");
      lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    if (v && rc >= 0) H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, v);
    H5Tclose(mt);
    free(v);
  } else if (H5Tget_class(t) == H5T_FLOAT || H5Tget_class(t) == H5T_INTEGER) {
    double* v = malloc((n ? n : 1) * sizeof *v);
    rc = v ? H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : -1;
    for (hsize_t i = 0; rc >= 0 && i < n; i++) {
      lua_pushnumber(L, v[i]);
      lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    free(v);
  } else {
    rc = -1;
  }
  H5Sclose(sp);
  H5Tclose(t);
  if (rc < 0) luaL_error(L, "h5_read: cannot read dataset '%s' (numbers or strings expected)", name);
}

static void read_node(lua_State* L, hid_t g);

static herr_t read_member(hid_t g, const char* name, const H5L_info_t* info, void* op)
{
  (void)info;
  lua_State* L = op;
  H5O_info_t oi;
  if (H5Oget_info_by_name2(g, name, &oi, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return -1;
  if (oi.type == H5O_TYPE_GROUP) {
    hid_t c = H5Gopen2(g, name, H5P_DEFAULT);
    if (c < 0) return -1;
    lua_getfield(L, -1, "groups");
    read_node(L, c);
    lua_setfield(L, -2, name);
    lua_pop(L, 1);
    H5Gclose(c);
  } else if (oi.type == H5O_TYPE_DATASET) {
    hid_t ds = H5Dopen2(g, name, H5P_DEFAULT);
    if (ds < 0) return -1;
    lua_getfield(L, -1, "datasets");
    lua_newtable(L);
    read_data(L, ds, name);
    lua_setfield(L, -2, "data");
    read_attrs(L, ds);
    lua_setfield(L, -2, "attrs");
    lua_setfield(L, -2, name);
    lua_pop(L, 1);
    H5Dclose(ds);
  }
  return 0;
}

/* pushes the node of group g */
static void read_node(lua_State* L, hid_t g)
{
  lua_newtable(L);
  read_attrs(L, g);
  lua_setfield(L, -2, "attrs");
  lua_newtable(L);
  lua_setfield(L, -2, "groups");
  lua_newtable(L);
  lua_setfield(L, -2, "datasets");
  hsize_t idx = 0;
  if (H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, &idx, read_member, L) < 0)
    luaL_error(L, "h5_read: cannot list a group");
}

/* core.h5_read(path[, group]) -> node | nil, message: the tree (see above) of
 * the file's root group, or of the group at that path inside it */
static int l_h5_read(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  const char* group = luaL_optstring(L, 2, "/");
  quiet();
  if (H5Fis_hdf5(path) <= 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' is not a readable HDF5 file", NSLUA_EXCERPT_OF(path));
    return 2;
  }
  h5file* h = new_handle(L);
  h->f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h->f < 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot open the HDF5 file '%s'", NSLUA_EXCERPT_OF(path));
    return 2;
  }
  hid_t g = H5Gopen2(h->f, group, H5P_DEFAULT);
  if (g < 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: no group '%s'", NSLUA_EXCERPT_OF(path), NSLUA_EXCERPT_OF(group));
    return 2;
  }
  read_node(L, g);
  H5Gclose(g);
  H5Fclose(h->f);
  h->f = -1;
  return 1;
}

void nslua_register_hdf5(lua_State* L)
{
  static const luaL_Reg fns[] = {{"h5_write", l_h5_write}, {"h5_read", l_h5_read}, {NULL, NULL}};
  luaL_setfuncs(L, fns, 0);
}
