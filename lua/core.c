/* The nanostage.core Lua module: the kernel and the I/O helpers, as one table,
 * assembled from parts that are modules of their own. */
#include <string.h>

#include "ns_lua.h"

/* The parts, each a table of its own in core.parts (core.parts.units, ...)
 * and all their functions in core itself. The pure ones touch no file, no
 * process and no state shared between callers: only those may be handed to a
 * template (lua/nanostage/template.lua keeps the list it allows). */
typedef void (*nslua_register_fn)(lua_State* L);
static const struct part {
  const char* name;
  nslua_register_fn reg[5];
} parts[] = {
    {"units", {nslua_register_units}},       /* pure */
    {"laws", {nslua_register_laws}},         /* pure */
    {"metrics", {nslua_register_metrics}},   /* pure */
    {"sampling", {nslua_register_sampling}}, /* pure: GSL generators and distributions */
    {"yaml", {nslua_register_yaml}},         /* reads files */
    {"model",
     {nslua_register_description, nslua_register_model, nslua_register_run, nslua_register_linear,
      nslua_register_identity}}, /* run:write_csv */
    {"fit",
     {nslua_register_fit, nslua_register_orifice, nslua_register_map,
      nslua_register_vibration}}, /* a grid map reads its file */
    {"fs", {nslua_register_fs}},
    {"hdf5", {nslua_register_hdf5}},
    {"proc", {nslua_register_proc}},
    {"plot", {nslua_register_plot}},
    {"httpd", {nslua_register_httpd}}, /* the GUI's loopback server */
    {"bench", {nslua_register_bench}},
    {"sandbox", {nslua_register_sandbox}},
};

int luaopen_nanostage_core(lua_State* L)
{
  lua_newtable(L); /* core */
  lua_newtable(L); /* core.parts */
  for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++) {
    lua_newtable(L);
    for (size_t k = 0; k < sizeof parts[i].reg / sizeof parts[i].reg[0] && parts[i].reg[k]; k++) parts[i].reg[k](L);
    lua_pushnil(L);
    while (lua_next(L, -2)) { /* core[k] = part[k] */
      lua_pushvalue(L, -2);
      lua_insert(L, -2);
      lua_settable(L, -6);
    }
    lua_setfield(L, -2, parts[i].name);
  }
  lua_setfield(L, -2, "parts");
  lua_pushliteral(L, NS_VERSION);
  lua_setfield(L, -2, "version");
  /* the installation layout, relative to the prefix (CMakeLists.txt) */
  lua_createtable(L, 0, 3);
  lua_pushliteral(L, NS_LUADIR);
  lua_setfield(L, -2, "lua");
  lua_pushliteral(L, NS_LUACDIR);
  lua_setfield(L, -2, "lua_c");
  lua_pushliteral(L, NS_DATADIR);
  lua_setfield(L, -2, "data");
  lua_setfield(L, -2, "layout");
  return 1;
}

const char* nslua_excerpt(const char* s, nslua_excerpt_buf buf)
{
  if (strlen(s) <= NSLUA_EXCERPT) return s;
  memcpy(buf, s, NSLUA_EXCERPT);
  memcpy(buf + NSLUA_EXCERPT, "...", 4);
  return buf;
}

int nslua_checkoption(lua_State* L, int arg, const char* def, const char* const lst[])
{
  const char* name = def ? luaL_optstring(L, arg, def) : luaL_checkstring(L, arg);
  for (int i = 0; lst[i]; i++)
    if (strcmp(lst[i], name) == 0) return i;
  return luaL_argerror(L, arg, lua_pushfstring(L, "invalid option '%s'", NSLUA_EXCERPT_OF(name)));
}

/* drops the relative entries (./?.lua, ./?.so, ...) of package.path and
 * package.cpath, then puts the package directory first */
static const char SET_PATHS[] = "local dir = ...\n"
                                "local function absolute(p)\n"
                                "  local t = {}\n"
                                "  for e in p:gmatch '[^;]+' do if e:sub(1, 1) == '/' then t[#t + 1] = e end end\n"
                                "  return table.concat(t, ';')\n"
                                "end\n"
                                "package.path = dir .. '/?.lua;' .. dir .. '/?/init.lua;' .. absolute(package.path)\n"
                                "package.cpath = absolute(package.cpath)\n";

void nslua_open_package(lua_State* L, const char* prefix)
{
  if (luaL_loadbufferx(L, SET_PATHS, sizeof SET_PATHS - 1, "=(paths)", "t") != LUA_OK) lua_error(L);
  lua_pushfstring(L, "%s/" NS_LUADIR, prefix);
  lua_call(L, 1, 0);
  lua_getglobal(L, "package");
  lua_getfield(L, -1, "preload");
  lua_pushcfunction(L, luaopen_nanostage_core);
  lua_setfield(L, -2, "nanostage.core");
  lua_pop(L, 2);
}
