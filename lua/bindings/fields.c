/* The small table readers of the generator and bearing-tool bindings (fit.c,
 * orifice.c, map.c, vibration.c): a field or a sequence of numbers, checked,
 * with nil, message on bad data (ns_lua.h). */
#include <limits.h>
#include <math.h>
#include <stdlib.h>

#include "ns_lua.h"

/* t[key] as a number (default def when absent); 0, or −1 with a message pushed */
int nslua_get_num(lua_State* L, int t, const char* ctx, const char* key, double def, double* out)
{
  int ty = lua_getfield(L, t, key);
  if (ty == LUA_TNIL) {
    lua_pop(L, 1);
    if (isnan(def)) {
      lua_pushfstring(L, "%s: '%s' is required", ctx, key);
      return -1;
    }
    *out = def;
    return 0;
  }
  int ok;
  *out = lua_tonumberx(L, -1, &ok);
  lua_pop(L, 1);
  if (!ok || !isfinite(*out)) {
    lua_pushfstring(L, "%s: '%s' must be a finite number", ctx, key);
    return -1;
  }
  return 0;
}

/* like get_num, for a whole number in [lo, hi] (a count or a seed: a
 * value outside its C type is refused, not wrapped) */
int nslua_get_whole(lua_State* L, int t, const char* ctx, const char* key, double def, lua_Integer lo, lua_Integer hi,
                    double* out)
{
  if (nslua_get_num(L, t, ctx, key, def, out)) return -1;
  if (*out != floor(*out) || *out < (double)lo || *out > (double)hi) {
    lua_pushfstring(L, "%s: '%s' must be a whole number in %I .. %I", ctx, key, lo, hi);
    return -1;
  }
  return 0;
}

/* the numbers of the sequence at index t into a fresh array (caller frees);
 * raw reads, so no metamethod can raise while the array is held */
double* nslua_get_array(lua_State* L, int t, const char* ctx, int* n)
{
  size_t len = lua_rawlen(L, t);
  if (len > INT_MAX / sizeof(double)) {
    lua_pushfstring(L, "%s: too many numbers (%I)", ctx, (lua_Integer)len);
    return NULL;
  }
  *n = (int)len;
  double* a = malloc(((size_t)*n + 1) * sizeof(double));
  if (!a) {
    lua_pushfstring(L, "%s: out of memory", ctx);
    return NULL;
  }
  for (int i = 0; i < *n; i++) {
    int ok;
    lua_rawgeti(L, t, i + 1);
    a[i] = lua_tonumberx(L, -1, &ok);
    lua_pop(L, 1);
    if (!ok || !isfinite(a[i])) {
      free(a);
      lua_pushfstring(L, "%s[%d] is not a finite number", ctx, i + 1);
      return NULL;
    }
  }
  return a;
}
