/* Error records: formatting and naming. */
#include "ns_error.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int ns_error_set(ns_error* e, int code, const char* what, double t_s, const char* fmt, ...)
{
  if (!e) return code;
  e->code = code;
  e->t_s = t_s;
  snprintf(e->what, sizeof e->what, "%s", what ? what : "");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e->msg, sizeof e->msg, fmt, ap);
  va_end(ap);
  return code;
}

void ns_error_clear(ns_error* e)
{
  if (!e) return;
  memset(e, 0, sizeof *e);
  e->t_s = NAN;
}

const char* ns_error_name(int code)
{
  switch (code) {
  case NS_OK:
    return "ok";
  case NS_EINVAL:
    return "invalid argument";
  case NS_ENOMEM:
    return "out of memory";
  case NS_ETOUCHDOWN:
    return "bearing touch-down";
  case NS_ESOLVER:
    return "solver failure";
  case NS_ENONFINITE:
    return "non-finite value";
  case NS_ECANCEL:
    return "cancelled";
  case NS_ESTATE:
    return "call out of order";
  default:
    return "unknown error";
  }
}

const char* ns_error_kind(int code)
{
  switch (code) {
  case NS_OK:
    return "";
  case NS_ETOUCHDOWN:
    return "touch-down";
  case NS_ESOLVER:
  case NS_ENOMEM:
    return "solver";
  case NS_ENONFINITE:
    return "divergence";
  case NS_ECANCEL:
    return "cancelled";
  default:
    return "input";
  }
}
