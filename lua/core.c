/* The nanostage.core Lua module: the kernel and the I/O helpers, as one table. */
#include "ns_lua.h"

int luaopen_nanostage_core(lua_State* L)
{
  lua_newtable(L);
  nslua_register_yaml(L);
  nslua_register_units(L);
  nslua_register_description(L);
  nslua_register_kernel(L);
  nslua_register_linear(L);
  nslua_register_fs(L);
  nslua_register_fit(L);
  nslua_register_bench(L);
  nslua_register_metrics(L);
  nslua_register_proc(L);
  nslua_register_plot(L);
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
