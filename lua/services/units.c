/* core.units_to_si and core.units_check: quantities with units ("5 mm",
 * "120 N/um") converted to SI numbers with UDUNITS-2. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <udunits2.h>

#include "ns_lua.h"

/* the unit system is read once; udunits' parser keeps global state, so every
 * call into it holds the lock */
static pthread_once_t units_once = PTHREAD_ONCE_INIT;
static pthread_mutex_t units_lock = PTHREAD_MUTEX_INITIALIZER;
static ut_system* units_system = NULL;

static void units_init(void)
{
  ut_set_error_message_handler(ut_ignore);
  units_system = ut_read_xml(NULL);
  if (!units_system) return;
  /* "deg" is common in datasheets but not in the database */
  ut_unit* degree = ut_parse(units_system, "arc_degree", UT_ASCII);
  if (degree) {
    ut_map_symbol_to_unit("deg", UT_ASCII, degree);
    ut_free(degree);
  }
}

/* returns the unit system, or NULL when the XML database cannot be read */
static ut_system* get_system(void)
{
  pthread_once(&units_once, units_init);
  return units_system;
}

/* the longest text we parse; a unit string longer than this is an error */
enum { UNIT_TEXT_MAX = 256 };

/* copies s without leading and trailing white space into out (size UNIT_TEXT_MAX);
 * returns 0 if it does not fit */
static int trim_copy(const char* s, size_t n, char* out)
{
  while (n > 0 && isspace((unsigned char)*s)) s++, n--;
  while (n > 0 && isspace((unsigned char)s[n - 1])) n--;
  if (n >= UNIT_TEXT_MAX) return 0;
  memcpy(out, s, n);
  out[n] = 0;
  return 1;
}

/* length of a decimal number [-+]?(digits[.digits]|.digits)([eE][-+]?digits)? at s, or 0 */
static size_t scan_number(const char* s)
{
  size_t i = 0, digits = 0;
  if (s[i] == '-' || s[i] == '+') i++;
  while (isdigit((unsigned char)s[i])) i++, digits++;
  if (s[i] == '.') {
    i++;
    while (isdigit((unsigned char)s[i])) i++, digits++;
  }
  if (digits == 0) return 0;
  if (s[i] == 'e' || s[i] == 'E') {
    size_t j = i + 1, e = 0;
    if (s[j] == '-' || s[j] == '+') j++;
    while (isdigit((unsigned char)s[j])) j++, e++;
    if (e > 0) i = j;
  }
  return i;
}

/* true when s starts with a spelled-out non-finite number (nan, inf) */
static int starts_nonfinite(const char* s)
{
  if (*s == '-' || *s == '+') s++;
  if (*s == '.') s++;
  return strncmp(s, "nan", 3) == 0 || strncmp(s, "NaN", 3) == 0 || strncmp(s, "NAN", 3) == 0 ||
         strncmp(s, "inf", 3) == 0 || strncmp(s, "Inf", 3) == 0 || strncmp(s, "INF", 3) == 0;
}

/* parses a unit string under the lock; NULL with *status on failure */
static ut_unit* parse_unit(ut_system* sys, const char* text, ut_status* status)
{
  pthread_mutex_lock(&units_lock);
  ut_unit* u = ut_parse(sys, text, UT_UTF8);
  *status = ut_get_status();
  pthread_mutex_unlock(&units_lock);
  return u;
}

/* writes the unit's definition in base units ("m-1.kg.s-2") into buf */
static void unit_definition(const ut_unit* u, char* buf, size_t size)
{
  pthread_mutex_lock(&units_lock);
  int n = ut_format(u, buf, size, UT_ASCII | UT_DEFINITION);
  pthread_mutex_unlock(&units_lock);
  if (n < 0 || (size_t)n >= size) snprintf(buf, size, "?");
}

/* names of the usual dimensions, by their base-unit definition */
static const char* const dimension_names[][2] = {{"m", "length"},
                                                 {"kg", "mass"},
                                                 {"s", "time"},
                                                 {"K", "temperature"},
                                                 {"A", "electric current"},
                                                 {"rad", "angle"},
                                                 {"1", "dimensionless number"},
                                                 {"s-1", "frequency"},
                                                 {"m.s-1", "velocity"},
                                                 {"m.s-2", "acceleration"},
                                                 {"m.s-3", "jerk"},
                                                 {"m.kg.s-2", "force"},
                                                 {"m2.kg.s-2", "moment (or energy)"},
                                                 {"kg.s-2", "stiffness"},
                                                 {"kg.s-1", "damping"},
                                                 {"m-1.kg.s-2", "pressure"},
                                                 {"m2.kg", "moment of inertia"},
                                                 {"m2", "area"},
                                                 {"m3", "volume"},
                                                 {"m-1.kg.s-1", "viscosity"},
                                                 {"m2.kg.s-2.rad-1", "rotational stiffness"},
                                                 {"m2.kg.s-1.rad-1", "rotational damping"},
                                                 {"m-3.kg", "density"},
                                                 {"m2.kg.s-3", "power"},
                                                 {"m3.s-1", "volume flow"},
                                                 {"s-1.rad", "angular velocity"},
                                                 {"kg.s-1.rad-1", "rotational damping"},
                                                 {"m.kg.s-1", "momentum"}};

/* writes "a mass" or "of dimension m2.kg.s-3" for a unit into buf */
static void describe_dimension(const ut_unit* u, char* buf, size_t size)
{
  char def[128];
  unit_definition(u, def, sizeof def);
  /* drop a leading scale ("100000 m-1.kg.s-2") and an offset ("K @ 273.15") */
  const char* d = def;
  const char* sp = strchr(def, ' ');
  if (sp && (isdigit((unsigned char)def[0]) || def[0] == '-' || def[0] == '.')) d = sp + 1;
  char* at = strstr(def, " @");
  if (at) *at = 0;
  for (size_t i = 0; i < sizeof dimension_names / sizeof dimension_names[0]; i++) {
    if (strcmp(d, dimension_names[i][0]) == 0) {
      const char* name = dimension_names[i][1];
      snprintf(buf, size, "%s %s", strchr("aeiou", name[0]) ? "an" : "a", name);
      return;
    }
  }
  snprintf(buf, size, "of dimension %s", d);
}

static const char* status_word(ut_status s) { return s == UT_SYNTAX ? "invalid unit" : "unknown unit"; }

/* core.units_to_si(text, target) -> number | nil, message.
 * text: a decimal number followed by a UDUNITS-2 unit ("5 mm", "120 N/um",
 * "20 degC"); a bare number only when target is "1". target: the unit of the
 * result, e.g. "m", "N/m", "1". Non-finite numbers are errors. */
static int l_units_to_si(lua_State* L)
{
  size_t tn, gn;
  const char* text_in = luaL_checklstring(L, 1, &tn);
  const char* target_in = luaL_checklstring(L, 2, &gn);
  char text[UNIT_TEXT_MAX], target[UNIT_TEXT_MAX], defs[2][160];
  ut_status st;

  ut_system* sys = get_system();
  if (!sys) {
    luaL_pushfail(L);
    lua_pushliteral(L, "cannot read the UDUNITS-2 unit database (ut_read_xml failed; is "
                       "UDUNITS2_XML_PATH right?)");
    return 2;
  }
  if (!trim_copy(text_in, tn, text) || memchr(text_in, 0, tn)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' is not a quantity (too long or contains NUL)", NSLUA_EXCERPT_OF(text_in));
    return 2;
  }
  if (!trim_copy(target_in, gn, target) || memchr(target_in, 0, gn)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "invalid target unit '%s'", target_in);
    return 2;
  }

  /* the number */
  size_t nlen = scan_number(text);
  if (nlen == 0) {
    luaL_pushfail(L);
    if (starts_nonfinite(text)) lua_pushfstring(L, "'%s' is not a finite number", text);
    else lua_pushfstring(L, "'%s' is not a quantity (expected a number with a unit, e.g. '5 mm')", text);
    return 2;
  }
  char num[UNIT_TEXT_MAX];
  memcpy(num, text, nlen);
  num[nlen] = 0;
  /* lua_stringtonumber, unlike strtod, does not depend on the C locale */
  if (lua_stringtonumber(L, num) == 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' is not a quantity (bad number)", text);
    return 2;
  }
  double value = (double)lua_tonumber(L, -1);
  lua_pop(L, 1);
  if (!isfinite(value)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' is not a finite number (out of range)", text);
    return 2;
  }
  const char* rest = text + nlen;
  while (isspace((unsigned char)*rest)) rest++;

  /* the target */
  ut_unit* to = parse_unit(sys, target, &st);
  if (!to) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s '%s' (target unit)", status_word(st), target);
    return 2;
  }
  if (*rest == 0) {
    ut_free(to);
    if (strcmp(target, "1") == 0) {
      lua_pushnumber(L, value);
      return 1;
    }
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' has no unit; expected a quantity in %s", text, target);
    return 2;
  }

  /* the unit, converted */
  ut_unit* from = parse_unit(sys, rest, &st);
  if (!from) {
    ut_free(to);
    luaL_pushfail(L);
    lua_pushfstring(L, "%s '%s' in '%s'", status_word(st), rest, text);
    return 2;
  }
  pthread_mutex_lock(&units_lock);
  cv_converter* cv = ut_are_convertible(from, to) ? ut_get_converter(from, to) : NULL;
  double si = cv ? cv_convert_double(cv, value) : 0.0;
  if (cv) cv_free(cv);
  pthread_mutex_unlock(&units_lock);
  if (!cv) {
    describe_dimension(from, defs[0], sizeof defs[0]);
    describe_dimension(to, defs[1], sizeof defs[1]);
    ut_free(from);
    ut_free(to);
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot convert '%s' to %s (incompatible dimensions: '%s' is %s, '%s' is %s)", text, target,
                    rest, defs[0], target, defs[1]);
    return 2;
  }
  ut_free(from);
  ut_free(to);
  if (!isfinite(si)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "'%s' is out of range in %s", text, target);
    return 2;
  }
  lua_pushnumber(L, si);
  return 1;
}

/* core.units_check(unit) -> true | nil, message: whether UDUNITS-2 knows the unit. */
static int l_units_check(lua_State* L)
{
  size_t n;
  const char* in = luaL_checklstring(L, 1, &n);
  char text[UNIT_TEXT_MAX];
  ut_status st;
  ut_system* sys = get_system();
  if (!sys) {
    luaL_pushfail(L);
    lua_pushliteral(L, "cannot read the UDUNITS-2 unit database (ut_read_xml failed)");
    return 2;
  }
  if (!trim_copy(in, n, text) || memchr(in, 0, n) || text[0] == 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "invalid unit '%s'", in);
    return 2;
  }
  ut_unit* u = parse_unit(sys, text, &st);
  if (!u) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s '%s'", status_word(st), text);
    return 2;
  }
  ut_free(u);
  lua_pushboolean(L, 1);
  return 1;
}

/* sets units_to_si and units_check in the table on top of the stack */
void nslua_register_units(lua_State* L)
{
  lua_pushcfunction(L, l_units_to_si);
  lua_setfield(L, -2, "units_to_si");
  lua_pushcfunction(L, l_units_check);
  lua_setfield(L, -2, "units_check");
}
