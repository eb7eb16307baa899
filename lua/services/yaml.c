/* core.load_yaml: reads one YAML document into Lua tables with libyaml's event
 * API, with source marks for every key and value, and hard limits on size,
 * nesting depth and alias expansion. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <yaml.h>

#include "ns_lua.h"

enum {
  YAML_MAX_BYTES = 16 * 1024 * 1024, /* 16 MiB, checked before parsing */
  YAML_MAX_DEPTH = 256,              /* nested mappings and sequences */
  YAML_MAX_ALIAS_NODES = 1000000     /* nodes visited through aliases, in total */
};

/* the address of this byte is core.null */
static const char null_sentinel = 0;

/* one load: owned resources live here so that the caller frees them whatever
 * way the protected build ends */
typedef struct {
  yaml_parser_t parser;
  int parser_live;
  yaml_event_t event;
  int event_live;
  const char* file;
  const unsigned char* buf;
  size_t len;
  int marks;    /* stack index of the marks table */
  int anchors;  /* stack index of anchor name -> value */
  int counts;   /* stack index of anchor name -> node count (or false while open) */
  size_t nodes; /* nodes built so far, alias expansions included */
  size_t expanded;
  int depth;
} ycx;

static int line_of(const yaml_mark_t* m) { return (int)m->line + 1; }
static int col_of(const yaml_mark_t* m) { return (int)m->column + 1; }

/* raises "FILE:LINE:COL: <formatted>" */
static int raise_at(lua_State* L, ycx* cx, const yaml_mark_t* m, const char* what)
{
  lua_pushfstring(L, "%s:%d:%d: %s", cx->file, line_of(m), col_of(m), what);
  return lua_error(L);
}

/* 1-based line and column (in characters) of a byte offset into the input */
static void offset_to_linecol(const ycx* cx, size_t off, int* line, int* col)
{
  int l = 1, c = 1;
  if (off > cx->len) off = cx->len;
  for (size_t i = 0; i < off; i++) {
    unsigned char b = cx->buf[i];
    if (b == '\n' || (b == '\r' && (i + 1 >= cx->len || cx->buf[i + 1] != '\n'))) {
      l++;
      c = 1;
    } else if ((b & 0xC0) != 0x80 && b != '\r') {
      c++;
    }
  }
  *line = l;
  *col = c;
}

/* turns the parser's error state into a one-line Lua error */
static int raise_parser_error(lua_State* L, ycx* cx)
{
  yaml_parser_t* p = &cx->parser;
  const char* problem = p->problem ? p->problem : "unknown error";
  switch (p->error) {
  case YAML_MEMORY_ERROR:
    lua_pushfstring(L, "%s: out of memory while parsing", cx->file);
    return lua_error(L);
  case YAML_READER_ERROR: {
    int line, col;
    char what[64];
    offset_to_linecol(cx, p->problem_offset, &line, &col);
    if (p->problem_value >= 0)
      snprintf(what, sizeof what, "byte 0x%02X at offset %lu", (unsigned)p->problem_value,
               (unsigned long)p->problem_offset);
    else snprintf(what, sizeof what, "at offset %lu", (unsigned long)p->problem_offset);
    lua_pushfstring(L, "%s:%d:%d: %s (%s; the file must be UTF-8 text without NUL)", cx->file, line, col, problem,
                    what);
    return lua_error(L);
  }
  default:
    if (p->context)
      lua_pushfstring(L, "%s:%d:%d: %s (%s started at %d:%d)", cx->file, line_of(&p->problem_mark),
                      col_of(&p->problem_mark), problem, p->context, line_of(&p->context_mark),
                      col_of(&p->context_mark));
    else lua_pushfstring(L, "%s:%d:%d: %s", cx->file, line_of(&p->problem_mark), col_of(&p->problem_mark), problem);
    return lua_error(L);
  }
}

/* replaces the current event by the next one */
static void next_event(lua_State* L, ycx* cx)
{
  if (cx->event_live) {
    yaml_event_delete(&cx->event);
    cx->event_live = 0;
  }
  if (!yaml_parser_parse(&cx->parser, &cx->event)) raise_parser_error(L, cx);
  cx->event_live = 1;
}

/* pushes {line=, col=} or, with a value mark, {line=, col=, vline=, vcol=} */
static void push_mark(lua_State* L, const yaml_mark_t* k, const yaml_mark_t* v)
{
  lua_createtable(L, 0, 4);
  lua_pushinteger(L, line_of(k));
  lua_setfield(L, -2, "line");
  lua_pushinteger(L, col_of(k));
  lua_setfield(L, -2, "col");
  if (v) {
    lua_pushinteger(L, line_of(v));
    lua_setfield(L, -2, "vline");
    lua_pushinteger(L, col_of(v));
    lua_setfield(L, -2, "vcol");
  }
}

/* true when s[0..n) matches [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)? */
static int is_float_text(const char* s, size_t n)
{
  size_t i = 0, digits = 0;
  if (i < n && (s[i] == '-' || s[i] == '+')) i++;
  while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
  if (i < n && s[i] == '.') {
    i++;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
  }
  if (digits == 0) return 0;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    size_t e = 0;
    i++;
    if (i < n && (s[i] == '-' || s[i] == '+')) i++;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++, e++;
    if (e == 0) return 0;
  }
  return i == n;
}

/* true when s[0..n) is 0x[0-9a-fA-F]+ or 0o[0-7]+; the value goes to *out */
static int is_radix_int(const char* s, size_t n, lua_Integer* out)
{
  unsigned base;
  lua_Unsigned v = 0;
  if (n < 3 || s[0] != '0') return 0;
  if (s[1] == 'x') base = 16;
  else if (s[1] == 'o') base = 8;
  else return 0;
  for (size_t i = 2; i < n; i++) {
    unsigned d;
    char c = s[i];
    if (c >= '0' && c <= '9') d = (unsigned)(c - '0');
    else if (base == 16 && c >= 'a' && c <= 'f') d = (unsigned)(c - 'a' + 10);
    else if (base == 16 && c >= 'A' && c <= 'F') d = (unsigned)(c - 'A' + 10);
    else return 0;
    if (d >= base) return 0;
    if (v > (~(lua_Unsigned)0 >> 4)) return 0; /* would overflow: leave it a string */
    v = v * base + d;
  }
  *out = (lua_Integer)v;
  return 1;
}

static int is_one_of(const char* s, const char* const* list)
{
  for (; *list; list++)
    if (strcmp(s, *list) == 0) return 1;
  return 0;
}

/* pushes a plain scalar resolved by the YAML 1.2 core schema */
static void push_plain(lua_State* L, const char* s, size_t n)
{
  static const char* const nulls[] = {"", "~", "null", "Null", "NULL", NULL};
  static const char* const trues[] = {"true", "True", "TRUE", NULL};
  static const char* const falses[] = {"false", "False", "FALSE", NULL};
  static const char* const infs[] = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", NULL};
  static const char* const ninfs[] = {"-.inf", "-.Inf", "-.INF", NULL};
  static const char* const nans[] = {".nan", ".NaN", ".NAN", NULL};
  lua_Integer iv;
  if (strlen(s) != n) { /* an escaped NUL cannot occur in a plain scalar, but be safe */
    lua_pushlstring(L, s, n);
  } else if (is_one_of(s, nulls)) {
    lua_pushlightuserdata(L, (void*)&null_sentinel);
  } else if (is_one_of(s, trues)) {
    lua_pushboolean(L, 1);
  } else if (is_one_of(s, falses)) {
    lua_pushboolean(L, 0);
  } else if (is_one_of(s, infs)) {
    lua_pushnumber(L, (lua_Number)HUGE_VAL);
  } else if (is_one_of(s, ninfs)) {
    lua_pushnumber(L, -(lua_Number)HUGE_VAL);
  } else if (is_one_of(s, nans)) {
    lua_pushnumber(L, (lua_Number)NAN);
  } else if (is_radix_int(s, n, &iv)) {
    lua_pushinteger(L, iv);
  } else if (is_float_text(s, n) && lua_stringtonumber(L, s) != 0) {
    /* pushed by lua_stringtonumber: an integer when it fits, else a float */
  } else {
    lua_pushlstring(L, s, n);
  }
}

/* when the current node has an anchor, pushes its name and marks it open;
 * returns 1 if pushed, 0 otherwise */
static int open_anchor(lua_State* L, ycx* cx, const yaml_char_t* anchor)
{
  if (!anchor) return 0;
  lua_pushstring(L, (const char*)anchor);
  lua_pushvalue(L, -1);
  lua_pushboolean(L, 0);
  lua_rawset(L, cx->counts);
  return 1;
}

/* records the value on top of the stack under the anchor name just below it,
 * with the number of nodes built since `start`; pops the name */
static void close_anchor(lua_State* L, ycx* cx, size_t start)
{
  lua_pushvalue(L, -2);
  lua_pushvalue(L, -2);
  lua_rawset(L, cx->anchors);
  lua_pushvalue(L, -2);
  lua_pushinteger(L, (lua_Integer)(cx->nodes - start));
  lua_rawset(L, cx->counts);
  lua_remove(L, -2);
}

static void push_node(lua_State* L, ycx* cx);

/* builds a sequence or mapping from the current *_START event; pushes it */
static void push_collection(lua_State* L, ycx* cx, int is_map)
{
  yaml_mark_t start = cx->event.start_mark;
  size_t nodes0 = cx->nodes;
  int anchored =
      open_anchor(L, cx, is_map ? cx->event.data.mapping_start.anchor : cx->event.data.sequence_start.anchor);
  if (++cx->depth > YAML_MAX_DEPTH) {
    lua_pushfstring(L, "nesting deeper than %d levels (limit %d)", YAML_MAX_DEPTH, YAML_MAX_DEPTH);
    raise_at(L, cx, &start, lua_tostring(L, -1));
  }
  cx->nodes++;
  lua_newtable(L);
  int tbl = lua_gettop(L);
  lua_createtable(L, 0, 1);
  int m = lua_gettop(L);
  push_mark(L, &start, NULL);
  lua_rawseti(L, m, 0);
  lua_pushvalue(L, tbl);
  lua_pushvalue(L, m);
  lua_rawset(L, cx->marks);

  lua_Integer i = 0;
  for (;;) {
    next_event(L, cx);
    yaml_event_type_t t = cx->event.type;
    if (t == YAML_SEQUENCE_END_EVENT || t == YAML_MAPPING_END_EVENT) break;
    if (!is_map) {
      yaml_mark_t vm = cx->event.start_mark;
      push_node(L, cx);
      lua_rawseti(L, tbl, ++i);
      push_mark(L, &vm, &vm);
      lua_rawseti(L, m, i);
      continue;
    }
    /* key: a scalar, kept as its text */
    yaml_mark_t km = cx->event.start_mark;
    if (t != YAML_SCALAR_EVENT) {
      const char* found = t == YAML_ALIAS_EVENT            ? "an alias"
                          : t == YAML_SEQUENCE_START_EVENT ? "a sequence"
                                                           : "a mapping";
      lua_pushfstring(L, "mapping keys must be scalars, found %s", found);
      raise_at(L, cx, &km, lua_tostring(L, -1));
    }
    lua_pushlstring(L, (const char*)cx->event.data.scalar.value, cx->event.data.scalar.length);
    int key = lua_gettop(L);
    lua_pushvalue(L, key);
    if (lua_rawget(L, m) == LUA_TTABLE) {
      lua_getfield(L, -1, "line");
      lua_getfield(L, -2, "col");
      lua_pushfstring(L, "duplicate key '%s' (first defined at %d:%d)", lua_tostring(L, key), (int)lua_tointeger(L, -2),
                      (int)lua_tointeger(L, -1));
      raise_at(L, cx, &km, lua_tostring(L, -1));
    }
    lua_pop(L, 1);
    if (cx->event.data.scalar.anchor) cx->nodes++; /* an anchored key is a plain key to us */
    next_event(L, cx);
    yaml_mark_t vm = cx->event.start_mark;
    push_node(L, cx);
    lua_pushvalue(L, key);
    lua_insert(L, -2);
    lua_rawset(L, tbl);
    push_mark(L, &km, &vm);
    lua_setfield(L, m, lua_tostring(L, key));
    lua_settop(L, m);
  }
  cx->depth--;
  lua_settop(L, tbl);
  if (anchored) close_anchor(L, cx, nodes0);
}

/* builds the node that starts at the current event; pushes its value */
static void push_node(lua_State* L, ycx* cx)
{
  luaL_checkstack(L, 12, "YAML nesting");
  yaml_event_t* ev = &cx->event;
  switch (ev->type) {
  case YAML_SCALAR_EVENT: {
    size_t nodes0 = cx->nodes;
    int anchored = open_anchor(L, cx, ev->data.scalar.anchor);
    const char* s = (const char*)ev->data.scalar.value;
    size_t n = ev->data.scalar.length;
    int plain = ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && ev->data.scalar.plain_implicit &&
                ev->data.scalar.tag == NULL;
    if (plain) push_plain(L, s, n);
    else lua_pushlstring(L, s, n);
    cx->nodes++;
    if (anchored) close_anchor(L, cx, nodes0);
    return;
  }
  case YAML_ALIAS_EVENT: {
    const char* name = (const char*)ev->data.alias.anchor;
    lua_pushstring(L, name);
    int t = lua_rawget(L, cx->counts);
    if (t == LUA_TNIL) {
      lua_pushfstring(L, "undefined alias '*%s'", name);
      raise_at(L, cx, &ev->start_mark, lua_tostring(L, -1));
    }
    if (t == LUA_TBOOLEAN) {
      lua_pushfstring(L,
                      "alias '*%s' refers to a node that contains it (recursive aliases are "
                      "not allowed)",
                      name);
      raise_at(L, cx, &ev->start_mark, lua_tostring(L, -1));
    }
    size_t count = (size_t)lua_tointeger(L, -1);
    lua_pop(L, 1);
    if (count > YAML_MAX_ALIAS_NODES - cx->expanded) {
      lua_pushfstring(L,
                      "alias '*%s' expands beyond the budget of %d nodes (limit on alias "
                      "expansion; an alias bomb?)",
                      name, YAML_MAX_ALIAS_NODES);
      raise_at(L, cx, &ev->start_mark, lua_tostring(L, -1));
    }
    cx->expanded += count;
    cx->nodes += count;
    lua_pushstring(L, name);
    lua_rawget(L, cx->anchors);
    return;
  }
  case YAML_SEQUENCE_START_EVENT:
    push_collection(L, cx, 0);
    return;
  case YAML_MAPPING_START_EVENT:
    push_collection(L, cx, 1);
    return;
  default:
    raise_at(L, cx, &ev->start_mark, "unexpected YAML event");
  }
}

/* protected part of load_yaml: parses cx->buf, returns doc, marks */
static int build(lua_State* L)
{
  ycx* cx = (ycx*)lua_touserdata(L, 1);
  lua_settop(L, 0);
  lua_newtable(L); /* 1: marks, weak-keyed */
  lua_createtable(L, 0, 1);
  lua_pushliteral(L, "k");
  lua_setfield(L, -2, "__mode");
  lua_setmetatable(L, 1);
  lua_pushstring(L, cx->file);
  lua_setfield(L, 1, "file");
  lua_newtable(L); /* 2: anchors */
  lua_newtable(L); /* 3: anchor counts */
  cx->marks = 1;
  cx->anchors = 2;
  cx->counts = 3;

  if (!yaml_parser_initialize(&cx->parser)) {
    lua_pushfstring(L, "%s: out of memory (YAML parser)", cx->file);
    return lua_error(L);
  }
  cx->parser_live = 1;
  yaml_parser_set_encoding(&cx->parser, YAML_UTF8_ENCODING);
  yaml_parser_set_input_string(&cx->parser, cx->buf, cx->len);

  next_event(L, cx); /* stream start */
  next_event(L, cx);
  if (cx->event.type == YAML_STREAM_END_EVENT) {
    lua_pushfstring(L, "%s:1:1: empty file (expected one YAML document)", cx->file);
    return lua_error(L);
  }
  next_event(L, cx); /* past document start */
  push_node(L, cx);  /* 4: the document */
  next_event(L, cx); /* document end */
  next_event(L, cx);
  if (cx->event.type == YAML_DOCUMENT_START_EVENT)
    raise_at(L, cx, &cx->event.start_mark, "a second document in the file (only one document per file is allowed)");
  lua_pushvalue(L, 4);
  lua_pushvalue(L, 1);
  return 2;
}

/* core.load_yaml(path) -> doc, marks | nil, message.
 * doc: mappings are tables with string keys, sequences arrays, plain scalars
 * numbers/booleans/core.null or strings, quoted scalars strings; an alias is a
 * reference to the anchored value. marks: weak-keyed; marks[t][0] = {line,col}
 * of table t, marks[t][key] = {line,col,vline,vcol} of a key (or array index)
 * and its value, 1-based; marks.file = path. */
static int l_load_yaml(lua_State* L)
{
  const char* path = luaL_checkstring(L, 1);
  struct stat st;
  ycx cx;
  memset(&cx, 0, sizeof cx);
  cx.file = path;
  lua_settop(L, 1);

  /* the size cap comes before any reading */
  if (stat(path, &st) != 0) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: cannot open: %s", path, strerror(errno));
    return 2;
  }
  if (!S_ISREG(st.st_mode)) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: not a regular file", path);
    return 2;
  }
  if (st.st_size > YAML_MAX_BYTES) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: file too large (%I bytes; the limit is %d bytes = 16 MiB)", path, (lua_Integer)st.st_size,
                    YAML_MAX_BYTES);
    return 2;
  }

  /* the text lives in a userdata, so any error frees it */
  size_t len = (size_t)st.st_size;
  unsigned char* buf = (unsigned char*)lua_newuserdatauv(L, len + 1, 0);
  FILE* f = fopen(path, "rb");
  if (!f) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: cannot open: %s", path, strerror(errno));
    return 2;
  }
  size_t got = fread(buf, 1, len, f);
  int read_err = ferror(f) ? errno : 0;
  fclose(f);
  if (read_err) {
    luaL_pushfail(L);
    lua_pushfstring(L, "%s: cannot read: %s", path, strerror(read_err));
    return 2;
  }
  buf[got] = 0;
  cx.buf = buf;
  cx.len = got;

  lua_pushcfunction(L, build);
  lua_pushlightuserdata(L, &cx);
  int status = lua_pcall(L, 1, 2, 0);
  if (cx.event_live) yaml_event_delete(&cx.event);
  if (cx.parser_live) yaml_parser_delete(&cx.parser);
  if (status != LUA_OK) {
    if (!lua_isstring(L, -1)) {
      lua_pop(L, 1);
      lua_pushfstring(L, "%s: cannot load (error object is not a string)", path);
    }
    luaL_pushfail(L);
    lua_insert(L, -2);
    return 2;
  }
  return 2;
}

/* sets load_yaml and null in the table on top of the stack */
void nslua_register_yaml(lua_State* L)
{
  lua_pushcfunction(L, l_load_yaml);
  lua_setfield(L, -2, "load_yaml");
  lua_pushlightuserdata(L, (void*)&null_sentinel);
  lua_setfield(L, -2, "null");
}
