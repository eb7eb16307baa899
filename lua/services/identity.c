/* core.hash and core.versions: what identifies a result (the versions of the
 * kernel and its libraries; a stable hash of a text, e.g. a description). */
#include <stdio.h>
#include <sundials/sundials_version.h>
#include <yaml.h>

#include "ns_lua.h"

/* core.hash(s) → 16 hex digits of the 64-bit FNV-1a hash of s */
static int l_hash(lua_State* L)
{
  size_t n;
  const unsigned char* s = (const unsigned char*)luaL_checklstring(L, 1, &n);
  unsigned long long h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; i++) h = (h ^ s[i]) * 1099511628211ULL;
  char buf[17];
  snprintf(buf, sizeof buf, "%016llx", h);
  lua_pushstring(L, buf);
  return 1;
}

/* core.versions() → the versions of the kernel and its libraries */
static int l_versions(lua_State* L)
{
  char sun[32];
  SUNDIALSGetVersion(sun, (int)sizeof sun);
  lua_createtable(L, 0, 4);
  lua_pushliteral(L, NS_VERSION), lua_setfield(L, -2, "nanostage");
  lua_pushstring(L, sun), lua_setfield(L, -2, "sundials");
  lua_pushstring(L, yaml_get_version_string()), lua_setfield(L, -2, "libyaml");
  lua_pushliteral(L, LUA_RELEASE), lua_setfield(L, -2, "lua");
  return 1;
}

void nslua_register_identity(lua_State* L)
{
  lua_pushcfunction(L, l_hash), lua_setfield(L, -2, "hash");
  lua_pushcfunction(L, l_versions), lua_setfield(L, -2, "versions");
}
