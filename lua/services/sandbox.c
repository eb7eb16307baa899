/* core.sandbox_call: a call under a cap on the Lua memory it may take (the
 * template sandbox, lua/nanostage/template.lua). */
#include "ns_lua.h"

/* the allocator of a capped call: the state's own allocator, refusing any
 * growth that would take the bytes held past limit (counted from the call's
 * start; what the call frees counts back) */
typedef struct cap {
  lua_Alloc f;
  void* ud;
  long long used, limit;
} cap;

static void* capped_alloc(void* ud, void* ptr, size_t osize, size_t nsize)
{
  cap* c = ud;
  long long grow = (long long)nsize - (long long)(ptr ? osize : 0);
  if (grow > 0 && c->used + grow > c->limit) return NULL; /* Lua collects, retries, then raises */
  void* p = c->f(c->ud, ptr, osize, nsize);
  if (p || nsize == 0) c->used += grow;
  return p;
}

/* core.sandbox_call(limit, what, fn, ...) -> the results of fn(...), run
 * with at most limit bytes more Lua memory than at its start (everything fn
 * runs counts, host code it calls included). An allocation past the cap
 * fails after a full collection, and the call raises "<what>: memory cap of
 * N MiB exceeded"; fn's other errors pass through if they are strings (other
 * error values become a message naming their type). fn cannot yield. */
static int l_sandbox_call(lua_State* L)
{
  lua_Integer limit = luaL_checkinteger(L, 1);
  luaL_argcheck(L, limit > 0, 1, "expected a positive number of bytes");
  const char* what = luaL_checkstring(L, 2);
  luaL_checktype(L, 3, LUA_TFUNCTION);
  cap c = {0};
  c.f = lua_getallocf(L, &c.ud);
  c.limit = limit;
  lua_setallocf(L, capped_alloc, &c);
  int st = lua_pcall(L, lua_gettop(L) - 3, LUA_MULTRET, 0);
  lua_setallocf(L, c.f, c.ud);
  if (st == LUA_ERRMEM) {
    lua_Integer mib = limit >> 20;
    if (mib << 20 == limit) return luaL_error(L, "%s: memory cap of %I MiB exceeded", what, mib);
    return luaL_error(L, "%s: memory cap of %I bytes exceeded", what, limit);
  }
  if (st != LUA_OK) {
    if (lua_type(L, -1) != LUA_TSTRING) /* a table's __tostring would run after the cap */
      return luaL_error(L, "%s: raised a %s as its error (expected a message)", what, luaL_typename(L, -1));
    return lua_error(L);
  }
  return lua_gettop(L) - 2;
}

void nslua_register_sandbox(lua_State* L) { lua_pushcfunction(L, l_sandbox_call), lua_setfield(L, -2, "sandbox_call"); }
