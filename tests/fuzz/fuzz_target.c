/* A libFuzzer target that embeds Lua: the input goes to the driver
 * tests/fuzz/NS_FUZZ_DRIVER.lua (yaml, units or dump), which returns a
 * function of the input; a Lua error that escapes it, or one that looks like a
 * bug in our Lua code ("attempt to ..."), aborts so that libFuzzer keeps the
 * input. Crashes and sanitizer reports in the C code are found directly. */
#include <lualib.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_lua.h"

enum { FUZZ_MAX_LUA_BYTES = 512 << 20 }; /* Lua heap cap: exhaustion is a Lua error */

static size_t lua_bytes;

static void* cap_alloc(void* ud, void* ptr, size_t osize, size_t nsize)
{
  (void)ud;
  size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    free(ptr);
    lua_bytes -= old;
    return NULL;
  }
  if (nsize > old && nsize - old > FUZZ_MAX_LUA_BYTES - lua_bytes) return NULL;
  void* p = realloc(ptr, nsize);
  if (p) lua_bytes = lua_bytes - old + nsize;
  return p;
}

static lua_State* L;
static int driver_ref;

/* a Lua state with the package on its path and the driver loaded; exits on failure */
static void open_state(void)
{
  L = lua_newstate(cap_alloc, NULL);
  if (!L) abort();
  luaL_openlibs(L);
  nslua_open_package(L, NS_BUILD_PREFIX); /* the build tree is laid out as a prefix */
  lua_pushliteral(L, NS_SOURCE_ROOT "/tests/fuzz");
  lua_setglobal(L, "NS_FUZZ_DIR");
  lua_pushfstring(L, "%s/tests/fuzz/%s.lua", NS_SOURCE_ROOT, NS_FUZZ_DRIVER);
  if (luaL_loadfilex(L, lua_tostring(L, -1), "t") != LUA_OK || lua_pcall(L, 0, 1, 0) != LUA_OK ||
      !lua_isfunction(L, -1)) {
    fprintf(stderr, "fuzz_%s: cannot load the driver: %s\n", NS_FUZZ_DRIVER, lua_tostring(L, -1));
    exit(2);
  }
  driver_ref = luaL_ref(L, LUA_REGISTRYINDEX);
  lua_pop(L, 1);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  if (!L) open_state();
  lua_rawgeti(L, LUA_REGISTRYINDEX, driver_ref);
  lua_pushlstring(L, (const char*)data, size);
  int status = lua_pcall(L, 1, 0, 0);
  if (status == LUA_ERRMEM) {
    lua_pop(L, 1); /* the cap: an answer, not a bug */
  } else if (status != LUA_OK) {
    fprintf(stderr, "fuzz_%s: Lua error escaped the driver: %s\n", NS_FUZZ_DRIVER,
            lua_isstring(L, -1) ? lua_tostring(L, -1) : "(not a string)");
    abort();
  }
  lua_gc(L, LUA_GCSTEP, 0);
  return 0;
}
