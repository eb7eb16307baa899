/* The nanostage host: Lua 5.4 with the nanostage package preloaded; the
 * subcommands themselves live in lua/nanostage/cli.lua. */
#include <lualib.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>

#include "ns_lua.h"

/* message handler: append a traceback to string errors */
static int traceback(lua_State* L)
{
  const char* msg = lua_tostring(L, 1);
  if (msg == NULL) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  luaL_traceback(L, L, msg, 1);
  return 1;
}

/* sets package.path so that the bundled package is found from any directory */
static void set_paths(lua_State* L)
{
  const char* root = getenv("NANOSTAGE_ROOT");
  if (!root || !*root) root = NS_SOURCE_ROOT;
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

/* runs require("nanostage.cli").main(argv) and returns its exit status */
static int pmain(lua_State* L)
{
  int argc = (int)lua_tointeger(L, 1);
  char** argv = (char**)lua_touserdata(L, 2);
  luaL_openlibs(L);
  set_paths(L);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "nanostage.cli");
  lua_call(L, 1, 1);
  lua_getfield(L, -1, "main");
  lua_createtable(L, argc, 0);
  for (int i = 1; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i);
  }
  lua_call(L, 1, 1);
  return 1;
}

static volatile int cancel_flag;

/* Ctrl-C: the running simulation stops between steps and reports it */
static void on_sigint(int sig)
{
  (void)sig;
  cancel_flag = 1;
}

int main(int argc, char** argv)
{
  signal(SIGINT, on_sigint);
  signal(SIGXFSZ, SIG_IGN); /* a file-size limit becomes a write error, not a kill */
  nslua_set_cancel(&cancel_flag);
  lua_State* L = luaL_newstate();
  if (!L) {
    fprintf(stderr, "nanostage: cannot create the Lua state (out of memory)\n");
    return 1;
  }
  lua_pushcfunction(L, traceback);
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  int status = lua_pcall(L, 2, 1, 1);
  int code = 0;
  if (status != LUA_OK) {
    fprintf(stderr, "nanostage: %s\n", lua_tostring(L, -1));
    code = 1;
  } else {
    code = lua_isinteger(L, -1) ? (int)lua_tointeger(L, -1) : 0;
  }
  lua_close(L);
  return code;
}
