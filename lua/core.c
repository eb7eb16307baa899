/* The nanostage.core Lua module: the kernel and the I/O helpers, as one table,
 * assembled from parts that are modules of their own. */
#include "ns_lua.h"

/* The parts, each a table of its own in core.parts (core.parts.units, ...)
 * and all their functions in core itself. The pure ones touch no file, no
 * process and no state shared between callers: only those may be handed to a
 * template (lua/nanostage/template.lua keeps the list it allows). */
typedef void (*nslua_register_fn)(lua_State* L);
static const struct part {
  const char* name;
  nslua_register_fn reg[3];
} parts[] = {
    {"units", {nslua_register_units}},     /* pure */
    {"laws", {nslua_register_laws}},       /* pure */
    {"metrics", {nslua_register_metrics}}, /* pure */
    {"yaml", {nslua_register_yaml}},       /* reads files */
    {"model", {nslua_register_description, nslua_register_kernel, nslua_register_linear}}, /* run:write_csv */
    {"fit", {nslua_register_fit}}, /* a grid map reads its file */
    {"fs", {nslua_register_fs}},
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
    for (int k = 0; k < 3 && parts[i].reg[k]; k++) parts[i].reg[k](L);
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
  return 1;
}

void nslua_open_package(lua_State* L, const char* root)
{
  lua_getglobal(L, "package");
  lua_pushfstring(L, "%s/lua/?.lua;%s/lua/?/init.lua;", root, root);
  lua_getfield(L, -2, "path");
  lua_concat(L, 2);
  lua_setfield(L, -2, "path");
  lua_getfield(L, -1, "preload");
  lua_pushcfunction(L, luaopen_nanostage_core);
  lua_setfield(L, -2, "nanostage.core");
  lua_pop(L, 2);
  lua_pushstring(L, root);
  lua_setglobal(L, "NANOSTAGE_ROOT");
}
