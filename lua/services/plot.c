/* core.plot: declarative figures (subplot grid, line series, shaded x-intervals, bars, markers, legends) drawn
 * with PLplot's cairo driver to PNG, SVG or PDF. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <plplot.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ns_lua.h"

typedef struct rgba {
  int r, g, b;
  double a;
} rgba;

typedef struct series {
  int n;
  double *x, *y;
  rgba c;
  double width;
  int style;  /* PLplot line style 1..8 */
  int symbol; /* 0: line; else a plpoin code, points only */
  const char* label;
} series;

typedef struct band {
  double x0, x1;
  rgba c;
  const char* label;
} band;

typedef struct mark {
  double x, y;
  rgba c;
  const char* label;
} mark;

typedef struct bars {
  int ncat, nser;
  const char** cats;
  const char** labels;
  rgba* colors;
  double* v; /* nser × ncat, series-major */
} bars;

typedef struct panel {
  const char *title, *xlabel, *ylabel;
  const char* note; /* a line of text in the middle of the panel (e.g. why it has no curve) */
  double xlim[2], ylim[2];
  int has_xlim, has_ylim, legend;
  int xlog, ylog;     /* logarithmic axes: data, limits, shades and marks are taken as log10 */
  int xticks, yticks; /* 0: the axis has no ticks and no numbers (a panel without data) */
  int ns, nb, nm;
  series* s;
  band* b;
  mark* m;
  bars bar;
} panel;

typedef struct figure {
  const char *file, *device, *title;
  FILE* out; /* the open temporary the figure is drawn into */
  int width, height, rows, cols, np;
  int legend_band; /* 1: panel 1's legend in one row at the bottom of the figure */
  double font;
  panel* p;
} figure;

static const char* const palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

/* ---- reading the spec (every check happens here, before PLplot starts) ---- */

/* the anchor table (stack index 2) keeps every buffer and string alive */
static void* buffer(lua_State* L, size_t bytes)
{
  void* p = lua_newuserdatauv(L, bytes ? bytes : 1, 0);
  memset(p, 0, bytes ? bytes : 1);
  lua_rawseti(L, 2, (lua_Integer)luaL_len(L, 2) + 1);
  return p;
}

static int perr(lua_State* L, const char* where, const char* what)
{
  return luaL_error(L, "plot: %s: %s", where, what);
}

/* a copy of s with '#' doubled (PLplot's escape character) */
static const char* escape(lua_State* L, const char* s, size_t n)
{
  char* d = buffer(L, 2 * n + 1);
  for (size_t i = 0, j = 0; i < n; i++) {
    if (s[i] == '#') d[j++] = '#';
    d[j++] = s[i];
  }
  return d;
}

/* a string field, escaped; NULL when absent */
static const char* text_field(lua_State* L, int t, const char* key, const char* where)
{
  lua_getfield(L, t, key);
  const char* out = NULL;
  if (!lua_isnil(L, -1)) {
    if (lua_type(L, -1) != LUA_TSTRING) perr(L, where, lua_pushfstring(L, "'%s' must be a string", key));
    size_t n;
    const char* s = lua_tolstring(L, -1, &n);
    out = escape(L, s, n);
  }
  lua_pop(L, 1);
  return out;
}

static double num_field(lua_State* L, int t, const char* key, double def, double lo, double hi, const char* where)
{
  lua_getfield(L, t, key);
  double v = def;
  if (!lua_isnil(L, -1)) {
    if (!lua_isnumber(L, -1)) perr(L, where, lua_pushfstring(L, "'%s' must be a number", key));
    v = lua_tonumber(L, -1);
    if (!(v >= lo && v <= hi)) perr(L, where, lua_pushfstring(L, "'%s' must lie in [%f, %f]", key, lo, hi));
  }
  lua_pop(L, 1);
  return v;
}

static int hexval(char c)
{
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

static int parse_hex(const char* s, rgba* c)
{
  size_t n = strlen(s);
  if (s[0] != '#' || (n != 7 && n != 9)) return 0;
  int v[4] = {0, 0, 0, 255};
  for (size_t k = 0; k < (n - 1) / 2; k++) {
    int hi = hexval(s[1 + 2 * k]), lo = hexval(s[2 + 2 * k]);
    if (hi < 0 || lo < 0) return 0;
    v[k] = 16 * hi + lo;
  }
  c->r = v[0], c->g = v[1], c->b = v[2], c->a = v[3] / 255.0;
  return 1;
}

/* field `key`: "#rrggbb", "#rrggbbaa" or a palette index (1-based); def_index when absent */
static rgba color_field(lua_State* L, int t, const char* key, int def_index, double def_alpha, const char* where)
{
  rgba c = {0}; /* perr does not return */
  lua_getfield(L, t, key);
  if (lua_isnil(L, -1) || lua_isinteger(L, -1)) {
    lua_Integer i = lua_isnil(L, -1) ? def_index : lua_tointeger(L, -1);
    int np = (int)(sizeof palette / sizeof palette[0]);
    parse_hex(palette[(((i - 1) % np) + np) % np], &c);
    c.a = def_alpha;
  } else if (lua_type(L, -1) != LUA_TSTRING || !parse_hex(lua_tostring(L, -1), &c)) {
    perr(L, where, lua_pushfstring(L, "'%s' must be \"#rrggbb\", \"#rrggbbaa\" or a palette index", key));
  } else if (strlen(lua_tostring(L, -1)) == 7) {
    c.a = def_alpha;
  }
  lua_pop(L, 1);
  return c;
}

/* the array field `key` of numbers into a buffer (nil/false entries → NaN, a break in the line) */
static double* num_array(lua_State* L, int t, const char* key, int* n, const char* where)
{
  lua_getfield(L, t, key);
  if (!lua_istable(L, -1)) perr(L, where, lua_pushfstring(L, "'%s' must be an array of numbers", key));
  lua_Integer len = luaL_len(L, -1);
  if (len > 50000000) perr(L, where, lua_pushfstring(L, "'%s' has too many values", key));
  double* v = buffer(L, (size_t)len * sizeof(double));
  for (lua_Integer i = 1; i <= len; i++) {
    lua_rawgeti(L, -1, i);
    if (lua_isnumber(L, -1)) v[i - 1] = lua_tonumber(L, -1);
    else if (lua_isnil(L, -1) || lua_isboolean(L, -1)) v[i - 1] = NAN;
    else perr(L, where, lua_pushfstring(L, "'%s'[%d] is not a number", key, (int)i));
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  *n = (int)len;
  return v;
}

static void lim_field(lua_State* L, int t, const char* key, double* lim, int* has, const char* where)
{
  lua_getfield(L, t, key);
  int present = !lua_isnil(L, -1);
  lua_pop(L, 1);
  *has = 0;
  if (!present) return;
  int n;
  double* v = num_array(L, t, key, &n, where);
  if (n != 2 || !isfinite(v[0]) || !isfinite(v[1]) || !(v[1] > v[0]))
    perr(L, where, lua_pushfstring(L, "'%s' must be {lo, hi} with lo < hi", key));
  lim[0] = v[0], lim[1] = v[1], *has = 1;
}

/* the array field `key` of tables: its length, and each item pushed in turn to fn */
static int each_item(lua_State* L, int t, const char* key, const char* where)
{
  lua_getfield(L, t, key);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return -1;
  }
  if (!lua_istable(L, -1)) perr(L, where, lua_pushfstring(L, "'%s' must be an array of tables", key));
  return (int)luaL_len(L, -1);
}

static void read_series(lua_State* L, int t, series* s, int index, const char* where)
{
  int nx, ny;
  s->x = num_array(L, t, "x", &nx, where);
  s->y = num_array(L, t, "y", &ny, where);
  if (nx != ny) perr(L, where, lua_pushfstring(L, "x has %d values but y has %d", nx, ny));
  s->n = nx;
  s->c = color_field(L, t, "color", index, 1.0, where);
  s->width = num_field(L, t, "width", 1.5, 0.1, 20, where);
  s->style = (int)num_field(L, t, "style", 1, 1, 8, where);
  s->symbol = (int)num_field(L, t, "symbol", 0, 0, 31, where);
  s->label = text_field(L, t, "label", where);
}

static void read_bars(lua_State* L, int t, bars* b, const char* where)
{
  int nc = each_item(L, t, "categories", where);
  if (nc <= 0) perr(L, where, "bars.categories must be a non-empty array of strings");
  b->ncat = nc;
  b->cats = buffer(L, (size_t)nc * sizeof(char*));
  int ct = lua_gettop(L);
  for (int i = 1; i <= nc; i++) {
    lua_rawgeti(L, ct, i);
    if (lua_type(L, -1) != LUA_TSTRING) perr(L, where, "bars.categories must be strings");
    size_t len;
    const char* cs = lua_tolstring(L, -1, &len);
    b->cats[i - 1] = escape(L, cs, len);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
  int ns = each_item(L, t, "series", where);
  if (ns <= 0) perr(L, where, "bars.series must be a non-empty array of {label, values, color}");
  int st = lua_gettop(L);
  b->nser = ns;
  b->labels = buffer(L, (size_t)ns * sizeof(char*));
  b->colors = buffer(L, (size_t)ns * sizeof(rgba));
  b->v = buffer(L, (size_t)ns * (size_t)nc * sizeof(double));
  for (int k = 1; k <= ns; k++) {
    lua_rawgeti(L, st, k);
    if (!lua_istable(L, -1)) perr(L, where, "bars.series items must be tables");
    int it = lua_gettop(L), n;
    double* v = num_array(L, it, "values", &n, where);
    if (n != nc) perr(L, where, lua_pushfstring(L, "bars.series[%d] has %d values for %d categories", k, n, nc));
    memcpy(b->v + (size_t)(k - 1) * (size_t)nc, v, (size_t)nc * sizeof(double));
    b->labels[k - 1] = text_field(L, it, "label", where);
    b->colors[k - 1] = color_field(L, it, "color", k, 1.0, where);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

static int legend_code(lua_State* L, int t, const char* where)
{
  static const char* const names[] = {"top right", "top left", "bottom right", "bottom left", "none", NULL};
  lua_getfield(L, t, "legend");
  int code = 0;
  if (lua_isboolean(L, -1)) code = lua_toboolean(L, -1) ? 0 : 4;
  else if (!lua_isnil(L, -1)) {
    const char* s = lua_tostring(L, -1);
    code = -1;
    for (int i = 0; s && names[i]; i++)
      if (strcmp(s, names[i]) == 0) code = i;
    if (code < 0)
      perr(L, where, "'legend' must be \"top right\", \"top left\", \"bottom right\", \"bottom left\" or \"none\"");
  }
  lua_pop(L, 1);
  return code;
}

static void read_panel(lua_State* L, int t, panel* p, int index)
{
  char where[32];
  snprintf(where, sizeof where, "panels[%d]", index);
  p->title = text_field(L, t, "title", where);
  p->xlabel = text_field(L, t, "xlabel", where);
  p->ylabel = text_field(L, t, "ylabel", where);
  p->note = text_field(L, t, "note", where);
  lim_field(L, t, "xlim", p->xlim, &p->has_xlim, where);
  lim_field(L, t, "ylim", p->ylim, &p->has_ylim, where);
  p->legend = legend_code(L, t, where);

  int n = each_item(L, t, "lines", where);
  if (n > 0) {
    int lt = lua_gettop(L);
    p->ns = n;
    p->s = buffer(L, (size_t)n * sizeof(series));
    for (int k = 1; k <= n; k++) {
      lua_rawgeti(L, lt, k);
      if (!lua_istable(L, -1)) perr(L, where, "lines items must be tables {x = ..., y = ...}");
      read_series(L, lua_gettop(L), &p->s[k - 1], k, where);
      lua_pop(L, 1);
    }
  }
  if (n >= 0) lua_pop(L, 1);

  n = each_item(L, t, "shade", where);
  if (n > 0) {
    int bt = lua_gettop(L);
    p->nb = n;
    p->b = buffer(L, (size_t)n * sizeof(band));
    for (int k = 1; k <= n; k++) {
      lua_rawgeti(L, bt, k);
      int it = lua_gettop(L);
      if (!lua_istable(L, it)) perr(L, where, "shade items must be tables {x0, x1, color, label}");
      band* b = &p->b[k - 1];
      b->x0 = num_field(L, it, "x0", NAN, -HUGE_VAL, HUGE_VAL, where);
      b->x1 = num_field(L, it, "x1", NAN, -HUGE_VAL, HUGE_VAL, where);
      if (!isfinite(b->x0) || !isfinite(b->x1) || b->x1 < b->x0) perr(L, where, "shade needs finite x0 <= x1");
      b->c = color_field(L, it, "color", 8, 0.15, where);
      b->label = text_field(L, it, "label", where);
      lua_pop(L, 1);
    }
  }
  if (n >= 0) lua_pop(L, 1);

  n = each_item(L, t, "marks", where);
  if (n > 0) {
    int mt = lua_gettop(L);
    p->nm = n;
    p->m = buffer(L, (size_t)n * sizeof(mark));
    for (int k = 1; k <= n; k++) {
      lua_rawgeti(L, mt, k);
      int it = lua_gettop(L);
      if (!lua_istable(L, it)) perr(L, where, "marks items must be tables {x, y, label, color}");
      mark* m = &p->m[k - 1];
      m->x = num_field(L, it, "x", NAN, -HUGE_VAL, HUGE_VAL, where);
      m->y = num_field(L, it, "y", NAN, -HUGE_VAL, HUGE_VAL, where);
      if (!isfinite(m->x) || !isfinite(m->y)) perr(L, where, "marks need finite x and y");
      m->c = color_field(L, it, "color", 2, 1.0, where);
      m->label = text_field(L, it, "label", where);
      lua_pop(L, 1);
    }
  }
  if (n >= 0) lua_pop(L, 1);

  lua_getfield(L, t, "bars");
  if (!lua_isnil(L, -1)) {
    if (!lua_istable(L, -1)) perr(L, where, "'bars' must be a table {categories, series}");
    read_bars(L, lua_gettop(L), &p->bar, where);
  }
  lua_pop(L, 1);

  /* logarithmic axes: everything drawn in log10 (non-positive values break a line) */
  lua_getfield(L, t, "xlog");
  p->xlog = lua_toboolean(L, -1);
  lua_getfield(L, t, "ylog");
  p->ylog = lua_toboolean(L, -1);
  lua_getfield(L, t, "xticks");
  p->xticks = lua_isnil(L, -1) || lua_toboolean(L, -1);
  lua_getfield(L, t, "yticks");
  p->yticks = lua_isnil(L, -1) || lua_toboolean(L, -1);
  lua_pop(L, 4);
  if ((p->xlog || p->ylog) && p->bar.ncat) perr(L, where, "bars cannot have logarithmic axes");
  if ((p->xlog && p->has_xlim && !(p->xlim[0] > 0)) || (p->ylog && p->has_ylim && !(p->ylim[0] > 0)))
    perr(L, where, "a logarithmic axis needs positive limits");
#define LOG10(v) ((v) > 0 ? log10(v) : NAN)
  for (int k = 0; k < p->ns; k++)
    for (int i = 0; i < p->s[k].n; i++) {
      if (p->xlog) p->s[k].x[i] = LOG10(p->s[k].x[i]);
      if (p->ylog) p->s[k].y[i] = LOG10(p->s[k].y[i]);
    }
  for (int k = 0; k < p->nm; k++) {
    if (p->xlog) p->m[k].x = LOG10(p->m[k].x);
    if (p->ylog) p->m[k].y = LOG10(p->m[k].y);
  }
  for (int k = 0; k < p->nb && p->xlog; k++) p->b[k].x0 = LOG10(p->b[k].x0), p->b[k].x1 = LOG10(p->b[k].x1);
  if (p->xlog && p->has_xlim) p->xlim[0] = log10(p->xlim[0]), p->xlim[1] = log10(p->xlim[1]);
  if (p->ylog && p->has_ylim) p->ylim[0] = log10(p->ylim[0]), p->ylim[1] = log10(p->ylim[1]);
#undef LOG10
}

/* ---- drawing ----------------------------------------------------------- */

static jmp_buf plot_jmp;
static char plot_msg[256];

static int on_plexit(const char* msg)
{
  snprintf(plot_msg, sizeof plot_msg, "%s", msg ? msg : "PLplot error");
  longjmp(plot_jmp, 1);
}

static void on_plabort(const char* msg) { snprintf(plot_msg, sizeof plot_msg, "%s", msg ? msg : "PLplot error"); }

static int next_slot;
static double font_scale = 1.0;

/* a colour-map-0 slot holding c (fresh slots, so legends can refer to them) */
static int slot(rgba c)
{
  if (next_slot >= 255) next_slot = 16;
  int k = next_slot++;
  plscol0a(k, c.r, c.g, c.b, c.a);
  return k;
}

static void data_limits(const panel* p, double* x, double* y)
{
  x[0] = y[0] = HUGE_VAL, x[1] = y[1] = -HUGE_VAL;
  for (int k = 0; k < p->ns; k++)
    for (int i = 0; i < p->s[k].n; i++) {
      double a = p->s[k].x[i], b = p->s[k].y[i];
      if (!isfinite(a) || !isfinite(b)) continue;
      x[0] = fmin(x[0], a), x[1] = fmax(x[1], a), y[0] = fmin(y[0], b), y[1] = fmax(y[1], b);
    }
  for (int k = 0; k < p->nm; k++) {
    x[0] = fmin(x[0], p->m[k].x), x[1] = fmax(x[1], p->m[k].x);
    y[0] = fmin(y[0], p->m[k].y), y[1] = fmax(y[1], p->m[k].y);
  }
  if (p->bar.ncat > 0) {
    x[0] = 0.5, x[1] = p->bar.ncat + 0.5;
    y[0] = fmin(y[0], 0), y[1] = fmax(y[1], 0);
    for (int i = 0; i < p->bar.ncat * p->bar.nser; i++)
      if (isfinite(p->bar.v[i])) y[0] = fmin(y[0], p->bar.v[i]), y[1] = fmax(y[1], p->bar.v[i]);
  }
  if (!(x[1] >= x[0])) x[0] = 0, x[1] = 1;
  if (!(y[1] >= y[0])) y[0] = 0, y[1] = 1;
  if (p->ns == 0 && p->nm > 0) {
    double span = x[1] - x[0];
    x[0] -= 0.05 * span, x[1] += 0.05 * span;
  }
  if (x[1] - x[0] <= 1e-300 * (1 + fabs(x[0]))) x[0] -= 0.5 * (1 + fabs(x[0])), x[1] += 0.5 * (1 + fabs(x[1]));
  double span = y[1] - y[0];
  if (span <= 1e-12 * fmax(fabs(y[0]), fabs(y[1])) || span == 0) {
    double h = fmax(fabs(y[0]) * 0.1, 1.0);
    y[0] -= h, y[1] += h;
  } else {
    y[0] -= 0.06 * span, y[1] += 0.06 * span;
  }
}

/* the line of s, broken at non-finite points */
static void draw_series(const series* s)
{
  plcol0(slot(s->c));
  plwidth(s->width);
  pllsty(s->style);
  int i = 0;
  while (i < s->n) {
    while (i < s->n && !(isfinite(s->x[i]) && isfinite(s->y[i]))) i++;
    int j = i;
    while (j < s->n && isfinite(s->x[j]) && isfinite(s->y[j])) j++;
    if (j > i) {
      plssym(0, font_scale * 1.2);
      if (s->symbol) plpoin(j - i, s->x + i, s->y + i, s->symbol);
      else if (j - i > 1) plline(j - i, s->x + i, s->y + i);
      else plpoin(1, s->x + i, s->y + i, 1);
    }
    i = j;
  }
  pllsty(1);
  plwidth(1.0);
}

static void draw_bars(const bars* b, double y0)
{
  double group = 0.8, w = group / b->nser;
  for (int k = 0; k < b->nser; k++) {
    int col = slot(b->colors[k]);
    for (int c = 0; c < b->ncat; c++) {
      double v = b->v[(size_t)k * (size_t)b->ncat + (size_t)c];
      if (!isfinite(v)) continue;
      double xl = (c + 1) - group / 2 + k * w, xr = xl + w * 0.92;
      double bx[4] = {xl, xr, xr, xl}, by[4] = {y0, y0, v, v};
      plcol0(col);
      plfill(4, bx, by);
      plcol0(1);
      plwidth(0.5);
      double ox[5] = {xl, xr, xr, xl, xl}, oy[5] = {y0, y0, v, v, y0};
      plline(5, ox, oy);
      plwidth(1.0);
    }
  }
}

/* the legend of p's labelled items: inside its viewport, or (band) in one row centred in the current viewport */
static void draw_legend(const panel* p, int in_band)
{
  int n = 0;
  for (int k = 0; k < p->ns; k++) n += p->s[k].label != NULL;
  for (int k = 0; k < p->nb; k++) n += p->b[k].label != NULL;
  for (int k = 0; k < p->nm; k++) n += p->m[k].label != NULL;
  for (int k = 0; k < p->bar.nser; k++) n += p->bar.labels[k] != NULL;
  if (n == 0 || (p->legend == 4 && !in_band)) return;
  PLINT* ibuf = malloc((size_t)n * 8 * sizeof(PLINT));
  PLFLT* fbuf = malloc((size_t)n * 4 * sizeof(PLFLT));
  const char** sbuf = malloc((size_t)n * 2 * sizeof(char*));
  if (!ibuf || !fbuf || !sbuf) {
    free(ibuf), free(fbuf), free(sbuf);
    return;
  }
  PLINT *opt = ibuf, *tcol = ibuf + n, *bcol = ibuf + 2 * n, *bpat = ibuf + 3 * n, *lcol = ibuf + 4 * n,
        *lsty = ibuf + 5 * n, *scol = ibuf + 6 * n, *snum = ibuf + 7 * n;
  PLFLT *bsc = fbuf, *blw = fbuf + n, *lw = fbuf + 2 * n, *ssc = fbuf + 3 * n;
  const char **text = sbuf, **sym = sbuf + n;
  int i = 0;
  for (int k = 0; k < p->ns; k++)
    if (p->s[k].label) {
      opt[i] = p->s[k].symbol ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
      lcol[i] = scol[i] = slot(p->s[k].c), lsty[i] = p->s[k].style, lw[i] = p->s[k].width;
      sym[i] = "#(850)", ssc[i] = 1, snum[i] = 2;
      bcol[i] = 0, bpat[i] = 0, bsc[i] = 0, blw[i] = 0;
      text[i++] = p->s[k].label;
    }
  for (int k = 0; k < p->nb; k++)
    if (p->b[k].label) {
      rgba c = p->b[k].c;
      c.a = fmin(1.0, c.a * 2.5);
      opt[i] = PL_LEGEND_COLOR_BOX, bcol[i] = slot(c), bpat[i] = 0, bsc[i] = 0.6, blw[i] = 1;
      lcol[i] = scol[i] = 1, lsty[i] = 1, lw[i] = 1, sym[i] = "", ssc[i] = 1, snum[i] = 0;
      text[i++] = p->b[k].label;
    }
  for (int k = 0; k < p->bar.nser; k++)
    if (p->bar.labels[k]) {
      opt[i] = PL_LEGEND_COLOR_BOX, bcol[i] = slot(p->bar.colors[k]), bpat[i] = 0, bsc[i] = 0.6, blw[i] = 1;
      lcol[i] = scol[i] = 1, lsty[i] = 1, lw[i] = 1, sym[i] = "", ssc[i] = 1, snum[i] = 0;
      text[i++] = p->bar.labels[k];
    }
  for (int k = 0; k < p->nm; k++)
    if (p->m[k].label) {
      opt[i] = PL_LEGEND_SYMBOL, scol[i] = lcol[i] = slot(p->m[k].c), sym[i] = "\xe2\x97\x8f", ssc[i] = 0.7,
      snum[i] = 1;
      lsty[i] = 1, lw[i] = 1, bcol[i] = 0, bpat[i] = 0, bsc[i] = 0, blw[i] = 0;
      text[i++] = p->m[k].label;
    }
  for (int k = 0; k < n; k++) tcol[k] = 1;
  static const PLINT pos[] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                              PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  rgba bg = {255, 255, 255, 0.85};
  PLFLT lw_out, lh_out;
  plschr(0, 1.0); /* pllegend measures its text at the unscaled height */
  if (in_band)
    pllegend(&lw_out, &lh_out, PL_LEGEND_ROW_MAJOR, PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.0, 0.0, 0.03, 0, 1, 1,
             n > 3 ? 2 : 1, n > 3 ? (n + 1) / 2 : n, n, opt, 0.6, 0.85 * font_scale, 1.3, 0.0, tcol, text, bcol, bpat,
             bsc, blw, lcol, lsty, lw, scol, ssc, snum, sym);
  else
    pllegend(&lw_out, &lh_out, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             pos[p->legend] | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.01, 0.01, 0.06, slot(bg), 1, 1, 0, 0, n, opt,
             0.6, 0.85 * font_scale, 1.3, 0.0, tcol, text, bcol, bpat, bsc, blw, lcol, lsty, lw, scol, ssc, snum, sym);
  plschr(0, font_scale);
  free(ibuf), free(fbuf), free(sbuf);
}

static void draw_panel(const panel* p, double vx0, double vx1, double vy0, double vy1, double fs, int no_legend)
{
  double xl[2], yl[2];
  data_limits(p, xl, yl);
  if (p->has_xlim) xl[0] = p->xlim[0], xl[1] = p->xlim[1];
  if (p->has_ylim) yl[0] = p->ylim[0], yl[1] = p->ylim[1];
  plvpor(vx0, vx1, vy0, vy1);
  plwind(xl[0], xl[1], yl[0], yl[1]);

  /* shaded intervals under everything */
  for (int k = 0; k < p->nb; k++) {
    double a = fmax(p->b[k].x0, xl[0]), b = fmin(p->b[k].x1, xl[1]);
    if (b <= a) continue;
    double bx[4] = {a, b, b, a}, by[4] = {yl[0], yl[0], yl[1], yl[1]};
    plcol0(slot(p->b[k].c));
    plfill(4, bx, by);
  }
  /* light grid, then the frame and ticks */
  rgba grid = {200, 200, 200, 1.0};
  plcol0(slot(grid));
  plwidth(0.5);
  plbox(p->bar.ncat || !p->xticks ? "" : (p->xlog ? "gl" : "g"), 0, 0, !p->yticks ? "" : (p->ylog ? "gl" : "g"), 0, 0);
  plwidth(1.0);
  plcol0(1);
  plbox(p->bar.ncat || !p->xticks ? "bc" : (p->xlog ? "bcnstl" : "bcnst"), 0, 0,
        !p->yticks ? "bc" : (p->ylog ? "bcnstvl" : "bcnstv"), 0, 0);

  if (p->bar.ncat) {
    draw_bars(&p->bar, fmax(yl[0], fmin(0, yl[1])));
    plcol0(1);
    for (int c = 0; c < p->bar.ncat; c++) plmtex("b", 1.3, (c + 1 - xl[0]) / (xl[1] - xl[0]), 0.5, p->bar.cats[c]);
    double zx[2] = {xl[0], xl[1]}, zy[2] = {0, 0};
    if (yl[0] < 0 && yl[1] > 0) plline(2, zx, zy);
  }
  for (int k = 0; k < p->ns; k++) draw_series(&p->s[k]);
  for (int k = 0; k < p->nm; k++) {
    plcol0(slot(p->m[k].c));
    plschr(0, fs * 1.2);
    plstring(1, &p->m[k].x, &p->m[k].y, "\xe2\x97\x8f"); /* U+25CF black circle */
    plschr(0, fs);
  }

  plcol0(1);
  if (p->note) plptex(0.5 * (xl[0] + xl[1]), 0.5 * (yl[0] + yl[1]), 1, 0, 0.5, p->note);
  if (p->title) plmtex("t", 0.9, 0.5, 0.5, p->title);
  if (p->xlabel) plmtex("b", p->bar.ncat ? 2.6 : 2.9, 0.5, 0.5, p->xlabel);
  if (p->ylabel) plmtex("l", 4.4, 0.5, 0.5, p->ylabel);
  if (!no_legend) draw_legend(p, 0);
}

static void render(const figure* f)
{
  plsdev(f->device);
  plsfile(f->out);
  plspage(0, 0, f->width, f->height, 0, 0);
  plscolbg(255, 255, 255);
  plscmap0n(256);
  plinit();
  plscol0a(1, 0, 0, 0, 1.0);
  plsxax(5, 0); /* plain numbers up to 5 digits before an exponent label */
  plsyax(5, 0);
  next_slot = 16;
  font_scale = f->font;
  pladv(0);
  plvpor(0, 1, 0, 1);
  plschr(0, f->font);
  PLFLT def, ht, px0, px1, py0, py1;
  plgchr(&def, &ht);
  plgspa(&px0, &px1, &py0, &py1);
  double W = px1 - px0, H = py1 - py0; /* mm */
  double top = f->title ? 3.0 * ht / H : 0.6 * ht / H;
  double bottom = f->legend_band ? 4.0 * ht / H : 0;
  double ml = 6.0 * ht / W, mr = 1.4 * ht / W, mb = 4.0 * ht / H, mt = 2.2 * ht / H;
  for (int k = 0; k < f->np; k++) {
    int r = k / f->cols, c = k % f->cols;
    double cx0 = (double)c / f->cols, cx1 = (double)(c + 1) / f->cols;
    double span = 1 - top - bottom;
    double cy1 = bottom + span * (1 - (double)r / f->rows), cy0 = bottom + span * (1 - (double)(r + 1) / f->rows);
    draw_panel(&f->p[k], cx0 + ml, cx1 - mr, cy0 + mb, cy1 - mt, f->font, f->legend_band && k == 0);
  }
  if (f->legend_band) {
    plvpor(0.02, 0.98, 0.2 * ht / H, bottom);
    plwind(0, 1, 0, 1);
    draw_legend(&f->p[0], 1);
  }
  if (f->title) {
    plvpor(0, 1, 0, 1);
    plwind(0, 1, 0, 1);
    plcol0(1);
    plschr(0, f->font * 1.3);
    plptex(0.5, 1 - 1.6 * ht / H, 1, 0, 0.5, f->title);
  }
  plend();
}

/* core.plot(spec) -> true | nil, message. spec = {file = "x.png" | ".svg" |
 * ".pdf", width = 1600, height = 1000 (pixels), title, font = 0.6 (character
 * scale), rows = 1, cols = 1, legend = "bottom" (panel 1's legend in a row
 * below the grid), panels = {{title, xlabel, ylabel, note (a line of text in the
 * panel's middle), xlim = {lo,
 * hi}, ylim, xlog, ylog (logarithmic axes), xticks, yticks (false: no ticks, no numbers), legend = "top right" | ... |
 * "none", lines = {{x, y, label, color, width, style (1-8), symbol (plpoin code; 0 = line)}}, shade =
 * {{x0, x1, color, label}}, marks = {{x, y, label, color}}, bars =
 * {categories = {...}, series = {{label, values, color}}}}}}. Colours are
 * "#rrggbb[aa]" or palette indices; nil/false samples break a line. The
 * figure is drawn to a temporary name and renamed over file. Raises on a
 * malformed spec; returns nil, message when the file cannot be written. */
static int l_plot(lua_State* L)
{
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_settop(L, 1);
  lua_newtable(L); /* 2: anchors */
  figure f;
  memset(&f, 0, sizeof f);
  lua_getfield(L, 1, "file");
  if (lua_type(L, -1) != LUA_TSTRING) perr(L, "spec", "'file' must name a .png, .svg or .pdf file");
  f.file = lua_tostring(L, -1);
  lua_rawseti(L, 2, (lua_Integer)luaL_len(L, 2) + 1);
  const char* ext = strrchr(f.file, '.');
  if (ext && strcmp(ext, ".png") == 0) f.device = "pngcairo";
  else if (ext && strcmp(ext, ".svg") == 0) f.device = "svgcairo";
  else if (ext && strcmp(ext, ".pdf") == 0) f.device = "pdfcairo";
  else perr(L, "spec", lua_pushfstring(L, "'%s': the file must end in .png, .svg or .pdf", NSLUA_EXCERPT_OF(f.file)));
  f.title = text_field(L, 1, "title", "spec");
  f.width = (int)num_field(L, 1, "width", 1600, 100, 10000, "spec");
  f.height = (int)num_field(L, 1, "height", 1000, 100, 10000, "spec");
  f.rows = (int)num_field(L, 1, "rows", 1, 1, 12, "spec");
  f.cols = (int)num_field(L, 1, "cols", 1, 1, 12, "spec");
  f.font = num_field(L, 1, "font", 0.6, 0.1, 5.0, "spec");
  lua_getfield(L, 1, "legend");
  if (!lua_isnil(L, -1)) {
    if (lua_type(L, -1) != LUA_TSTRING || strcmp(lua_tostring(L, -1), "bottom") != 0)
      perr(L, "spec", "'legend' must be \"bottom\" (panel 1's legend in a row below the panels) or absent");
    f.legend_band = 1;
  }
  lua_pop(L, 1);
  int np = each_item(L, 1, "panels", "spec");
  if (np <= 0) perr(L, "spec", "'panels' must be a non-empty array of panel tables");
  if (np > f.rows * f.cols)
    perr(L, "spec", lua_pushfstring(L, "%d panels do not fit a %d x %d grid", np, f.rows, f.cols));
  int pt = lua_gettop(L);
  f.np = np;
  f.p = buffer(L, (size_t)np * sizeof(panel));
  for (int k = 1; k <= np; k++) {
    lua_rawgeti(L, pt, k);
    if (!lua_istable(L, -1)) perr(L, "spec", lua_pushfstring(L, "panels[%d] must be a table", k));
    read_panel(L, lua_gettop(L), &f.p[k - 1], k);
    lua_pop(L, 1);
  }

  /* draw into a temporary beside the file (lua/services/fs.c), then rename it over the file */
  const char* final = f.file;
  if (nslua_temp_new(L, final) != 1) return 2;
  int tmp = lua_gettop(L);
  int dfd = dup(nslua_temp_fd(L, tmp, NULL));
  f.out = dfd >= 0 ? fdopen(dfd, "wb") : NULL; /* PLplot closes it in plend */
  if (!f.out) {
    int e = errno;
    if (dfd >= 0) close(dfd);
    nslua_temp_discard(L, tmp);
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot write '%s': %s", NSLUA_EXCERPT_OF(final), strerror(e));
    return 2;
  }
  plot_msg[0] = 0;
  plsexit(on_plexit);
  plsabort(on_plabort);
  if (setjmp(plot_jmp) == 0) {
    render(&f);
  } else {
    nslua_temp_discard(L, tmp);
    luaL_pushfail(L);
    lua_pushfstring(L, "cannot draw '%s': %s", NSLUA_EXCERPT_OF(final), plot_msg);
    return 2;
  }
  int n = nslua_temp_commit(L, tmp);
  if (n != 3) return n;
  lua_pushboolean(L, 1);
  return 1;
}

/* sets plot in the table on top of the stack */
void nslua_register_plot(lua_State* L)
{
  lua_pushcfunction(L, l_plot);
  lua_setfield(L, -2, "plot");
}
