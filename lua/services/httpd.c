/* core.httpd: a loopback HTTP server (libmicrohttpd, external polling: no
 * threads, so every request is answered by Lua on the thread that calls
 * server:step). The GUI (lua/nanostage/gui.lua) decides what each request
 * gets; this file only moves bytes, bounds request bodies and streams. */
#define _DEFAULT_SOURCE /* dirfd */
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ns_lua.h"

#define HTTPD_MT "nanostage.httpd"

typedef struct server {
  struct MHD_Daemon* d; /* NULL once closed */
  lua_State* L;         /* the state running step/close (callbacks use it) */
  int handler;          /* registry ref of the Lua handler */
  size_t max_body;      /* bytes; a longer body gets 413 without reaching Lua */
  int interrupted;      /* the handler raised "interrupted" (Ctrl-C): step re-raises */
  pid_t owner;          /* the process that started it; a forked copy never stops it */
} server;

static pid_t g_owner; /* the process that started a server (0: none yet) */

/* per request: the body so far */
typedef struct request {
  char* body;
  size_t len, cap;
  int too_large;
} request;

/* a streamed body: a Lua function giving the next chunk */
typedef struct stream {
  server* s;
  int fn;        /* registry ref */
  char* pending; /* the rest of the last chunk (malloc'd) */
  size_t len, off;
} stream;

/* adds key = value to the table on top of the stack; names lower-cased,
 * values with their length (a %00 in a query stays in the value) */
static enum MHD_Result add_value(void* cls, enum MHD_ValueKind kind, const char* key, size_t key_size,
                                 const char* value, size_t value_size)
{
  (void)kind;
  lua_State* L = cls;
  if (!key) return MHD_YES;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (size_t i = 0; i < key_size; i++) luaL_addchar(&b, (char)(key[i] >= 'A' && key[i] <= 'Z' ? key[i] + 32 : key[i]));
  luaL_pushresult(&b);
  lua_pushlstring(L, value ? value : "", value ? value_size : 0);
  lua_rawset(L, -3);
  return MHD_YES;
}

static enum MHD_Result queue_text(struct MHD_Connection* c, unsigned status, const char* text)
{
  struct MHD_Response* r = MHD_create_response_from_buffer(strlen(text), (void*)text, MHD_RESPMEM_MUST_COPY);
  if (!r) return MHD_NO;
  MHD_add_response_header(r, "Content-Type", "text/plain; charset=utf-8");
  enum MHD_Result ok = MHD_queue_response(c, status, r);
  MHD_destroy_response(r);
  return ok;
}

static ssize_t stream_read(void* cls, uint64_t pos, char* buf, size_t max)
{
  (void)pos;
  stream* st = cls;
  if (st->off >= st->len) {
    lua_State* L = st->s->L;
    free(st->pending);
    st->pending = NULL;
    st->len = st->off = 0;
    lua_rawgeti(L, LUA_REGISTRYINDEX, st->fn);
    if (lua_pcall(L, 0, 1, 0) != LUA_OK) {
      const char* msg = lua_tostring(L, -1);
      if (msg && strstr(msg, "interrupted")) st->s->interrupted = 1;
      lua_pop(L, 1);
      return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    if (!lua_isstring(L, -1)) {
      lua_pop(L, 1);
      return MHD_CONTENT_READER_END_OF_STREAM;
    }
    size_t n;
    const char* s = lua_tolstring(L, -1, &n);
    if (n > 0 && (st->pending = malloc(n))) {
      memcpy(st->pending, s, n);
      st->len = n;
    }
    lua_pop(L, 1);
    if (st->len == 0) return 0; /* nothing yet: asked again at the next poll */
  }
  size_t n = st->len - st->off < max ? st->len - st->off : max;
  memcpy(buf, st->pending + st->off, n);
  st->off += n;
  return (ssize_t)n;
}

static void stream_free(void* cls)
{
  stream* st = cls;
  luaL_unref(st->s->L, LUA_REGISTRYINDEX, st->fn);
  free(st->pending);
  free(st);
}

/* calls the handler with the request table; queues its answer */
static enum MHD_Result answer(server* s, struct MHD_Connection* c, const char* url, const char* method, request* rq)
{
  lua_State* L = s->L;
  int top = lua_gettop(L);
  lua_rawgeti(L, LUA_REGISTRYINDEX, s->handler);
  lua_createtable(L, 0, 5);
  lua_pushstring(L, method);
  lua_setfield(L, -2, "method");
  lua_pushstring(L, url);
  lua_setfield(L, -2, "path");
  lua_newtable(L);
  MHD_get_connection_values_n(c, MHD_HEADER_KIND, add_value, L);
  lua_setfield(L, -2, "headers");
  lua_newtable(L);
  MHD_get_connection_values_n(c, MHD_GET_ARGUMENT_KIND, add_value, L);
  lua_setfield(L, -2, "args");
  lua_pushlstring(L, rq->body ? rq->body : "", rq->len);
  lua_setfield(L, -2, "body");
  if (lua_pcall(L, 1, 3, 0) != LUA_OK) {
    const char* msg = lua_tostring(L, -1);
    if (msg && strstr(msg, "interrupted")) s->interrupted = 1;
    else fprintf(stderr, "nanostage gui: %s %s: %s\n", method, url, msg ? msg : "(error object is not a string)");
    lua_settop(L, top);
    return queue_text(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "internal error\n");
  }
  unsigned status = (unsigned)luaL_optinteger(L, top + 1, 200);
  struct MHD_Response* r = NULL;
  if (lua_isfunction(L, top + 3)) {
    stream* st = calloc(1, sizeof *st);
    if (st) {
      st->s = s;
      lua_pushvalue(L, top + 3);
      st->fn = luaL_ref(L, LUA_REGISTRYINDEX);
      r = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 16 * 1024, stream_read, st, stream_free);
      if (!r) stream_free(st);
    }
  } else {
    size_t n = 0;
    const char* body = lua_isstring(L, top + 3) ? lua_tolstring(L, top + 3, &n) : "";
    r = MHD_create_response_from_buffer(n, (void*)body, MHD_RESPMEM_MUST_COPY);
  }
  if (!r) {
    lua_settop(L, top);
    return MHD_NO;
  }
  if (lua_istable(L, top + 2)) {
    lua_pushnil(L);
    while (lua_next(L, top + 2)) {
      if (lua_type(L, -2) == LUA_TSTRING && lua_isstring(L, -1))
        MHD_add_response_header(r, lua_tostring(L, -2), lua_tostring(L, -1));
      lua_pop(L, 1);
    }
  }
  lua_settop(L, top);
  enum MHD_Result ok = MHD_queue_response(c, status, r);
  MHD_destroy_response(r);
  return ok;
}

static enum MHD_Result on_request(void* cls, struct MHD_Connection* c, const char* url, const char* method,
                                  const char* version, const char* data, size_t* size, void** con_cls)
{
  (void)version;
  server* s = cls;
  request* rq = *con_cls;
  if (!rq) { /* the headers are in: the body (if any) follows in later calls */
    rq = calloc(1, sizeof *rq);
    if (!rq) return MHD_NO;
    *con_cls = rq;
    return MHD_YES;
  }
  if (*size > 0) {
    if (!rq->too_large && rq->len + *size > s->max_body) {
      rq->too_large = 1;
      free(rq->body);
      rq->body = NULL;
      rq->len = rq->cap = 0;
    }
    if (!rq->too_large) {
      if (rq->len + *size > rq->cap) {
        size_t cap = rq->cap ? rq->cap : 4096;
        while (cap < rq->len + *size) cap *= 2;
        char* b = realloc(rq->body, cap);
        if (!b) return MHD_NO;
        rq->body = b;
        rq->cap = cap;
      }
      memcpy(rq->body + rq->len, data, *size);
      rq->len += *size;
    }
    *size = 0;
    return MHD_YES;
  }
  if (rq->too_large) return queue_text(c, MHD_HTTP_CONTENT_TOO_LARGE, "request body too large\n");
  return answer(s, c, url, method, rq);
}

static void on_completed(void* cls, struct MHD_Connection* c, void** con_cls, enum MHD_RequestTerminationCode t)
{
  (void)cls, (void)c, (void)t;
  request* rq = *con_cls;
  if (rq) {
    free(rq->body);
    free(rq);
    *con_cls = NULL;
  }
}

/* core.httpd{handler = fn, port = N (0: any free), max_body = bytes,
 * max_connections = n} -> server | nil, message. Listens on 127.0.0.1 only.
 * handler(req) -> status, headers, body: req = {method, path (decoded),
 * headers (lower-case names), args (query, decoded), body}; body is a string,
 * or a function returning the next chunk ("" for nothing yet, nil at the end)
 * for a streamed answer (server-sent events). The handler runs inside
 * server:step. */
static int l_httpd(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_getfield(L, 1, "handler");
  luaL_argcheck(L, lua_isfunction(L, -1), 1, "handler must be a function");
  lua_getfield(L, 1, "port");
  lua_Integer port = luaL_optinteger(L, -1, 0);
  luaL_argcheck(L, port >= 0 && port <= 65535, 1, "port must be 0..65535");
  lua_getfield(L, 1, "max_body");
  lua_Integer max_body = luaL_optinteger(L, -1, 1 << 20);
  lua_getfield(L, 1, "max_connections");
  lua_Integer max_conn = luaL_optinteger(L, -1, 64);
  lua_pop(L, 3);
  server* s = lua_newuserdatauv(L, sizeof *s, 0);
  memset(s, 0, sizeof *s);
  s->handler = LUA_NOREF;
  luaL_setmetatable(L, HTTPD_MT);
  lua_pushvalue(L, -2);
  s->handler = luaL_ref(L, LUA_REGISTRYINDEX);
  s->max_body = (size_t)(max_body > 0 ? max_body : 0);
  struct sockaddr_in addr;
  memset(&addr, 0, sizeof addr);
  addr.sin_family = AF_INET;
  addr.sin_port = htons((uint16_t)port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  s->L = L;
  s->owner = g_owner = getpid();
  s->d = MHD_start_daemon(MHD_USE_ERROR_LOG, (uint16_t)port, NULL, NULL, on_request, s, MHD_OPTION_SOCK_ADDR,
                          (struct sockaddr*)&addr, MHD_OPTION_NOTIFY_COMPLETED, on_completed, s,
                          MHD_OPTION_CONNECTION_LIMIT, (unsigned)max_conn, MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)120,
                          MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)256 * 1024, MHD_OPTION_END);
  if (!s->d) {
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot listen on 127.0.0.1:%d (in use? %s)", (int)port, strerror(errno));
    return 2;
  }
  return 1;
}

static server* check_open(lua_State* L)
{
  server* s = luaL_checkudata(L, 1, HTTPD_MT);
  if (!s->d) luaL_error(L, "the server is closed");
  return s;
}

/* server:port() -> the port listened on */
static int l_port(lua_State* L)
{
  server* s = check_open(L);
  const union MHD_DaemonInfo* i = MHD_get_daemon_info(s->d, MHD_DAEMON_INFO_BIND_PORT);
  lua_pushinteger(L, i ? i->port : 0);
  return 1;
}

/* server:step(ms): waits up to ms milliseconds for activity and answers what
 * is ready. A handler that raises gets 500 and its message on stderr (the
 * server goes on); "interrupted" (Ctrl-C) is raised again after answering. */
static int l_step(lua_State* L)
{
  server* s = check_open(L);
  lua_Integer ms = luaL_optinteger(L, 2, 100);
  s->L = L;
  MHD_run_wait(s->d, (int32_t)(ms < 0 ? 0 : ms));
  if (s->interrupted) {
    s->interrupted = 0;
    return luaL_error(L, "interrupted");
  }
  return 0;
}

/* server:close(): stops listening and drops every connection (idempotent) */
static int l_close(lua_State* L)
{
  server* s = luaL_checkudata(L, 1, HTTPD_MT);
  s->L = L;
  if (s->d && s->owner == getpid()) MHD_stop_daemon(s->d); /* a worker's copy is left alone */
  s->d = NULL;
  if (s->handler != LUA_NOREF) {
    luaL_unref(L, LUA_REGISTRYINDEX, s->handler);
    s->handler = LUA_NOREF;
  }
  return 0;
}

/* core.httpd_after_fork() -> n: in a worker process forked from a server,
 * closes every socket descriptor (the listening socket, the connections), so
 * the worker holds none of the server's sockets; files and pipes stay open.
 * Returns how many it closed; raises in the process that started the server
 * (or where none was started). */
static int l_after_fork(lua_State* L)
{
  if (g_owner == 0 || g_owner == getpid())
    return luaL_error(L, "httpd_after_fork: only in a worker forked from a server");
  DIR* d = opendir("/proc/self/fd");
  int n = 0;
  if (d) {
    int own = dirfd(d);
    struct dirent* e;
    while ((e = readdir(d))) {
      char* end;
      long fd = strtol(e->d_name, &end, 10);
      struct stat st;
      if (*end || end == e->d_name || fd <= 2 || fd == own) continue;
      if (fstat((int)fd, &st) == 0 && S_ISSOCK(st.st_mode) && close((int)fd) == 0) n++;
    }
    closedir(d);
  }
  lua_pushinteger(L, n);
  return 1;
}

/* core.httpd_token() -> 32 hex digits from the kernel's random source */
static int l_token(lua_State* L)
{
  unsigned char b[16];
  size_t got = 0;
  while (got < sizeof b) {
    ssize_t n = getrandom(b + got, sizeof b - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return luaL_error(L, "no random bytes for the token: %s", strerror(errno));
    got += (size_t)n;
  }
  char hex[33];
  for (size_t i = 0; i < sizeof b; i++) snprintf(hex + 2 * i, 3, "%02x", b[i]);
  lua_pushlstring(L, hex, 32);
  return 1;
}

/* sets httpd, httpd_token and httpd_after_fork in the table on top of the stack */
void nslua_register_httpd(lua_State* L)
{
  static const luaL_Reg methods[] = {{"port", l_port}, {"step", l_step}, {"close", l_close}, {NULL, NULL}};
  static const luaL_Reg fns[] = {
      {"httpd", l_httpd}, {"httpd_token", l_token}, {"httpd_after_fork", l_after_fork}, {NULL, NULL}};
  if (luaL_newmetatable(L, HTTPD_MT)) {
    luaL_newlib(L, methods);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, l_close);
    lua_setfield(L, -2, "__gc");
  }
  lua_pop(L, 1);
  luaL_setfuncs(L, fns, 0);
}
