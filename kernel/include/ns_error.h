/* Error records: the kernel reports failures as values, never by printing or exiting. */
#ifndef NS_ERROR_H
#define NS_ERROR_H

enum {
  NS_OK = 0,
  NS_EINVAL = -1,     /* an argument or model parameter out of its domain */
  NS_ENOMEM = -2,     /* an allocation failed */
  NS_ETOUCHDOWN = -3, /* a bearing gap fell to or below its h_min */
  NS_ESOLVER = -4,    /* a SUNDIALS solver returned a failure flag */
  NS_ENONFINITE = -5, /* a NaN or infinity appeared in a force or state */
  NS_ECANCEL = -6,    /* the run was cancelled between steps */
  NS_ESTATE = -7      /* a call out of order (e.g. simulate before compile) */
};

/* What failed, where, and when. `what` names the object (element, body,
 * solver); t_s is the simulation time, or NaN when time does not apply. */
typedef struct ns_error {
  int code;
  double t_s;
  char what[96];
  char msg[512];
} ns_error;

/* Fills e (if non-NULL) and returns code. what may be NULL. */
int ns_error_set(ns_error* e, int code, const char* what, double t_s, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* Clears e to NS_OK. */
void ns_error_clear(ns_error* e);

/* A short stable name for a code ("touch-down", "solver failure", ...). */
const char* ns_error_name(int code);

/* The kind of failure a code is, one of "input" (EINVAL, ESTATE: the caller's
 * data or call order), "solver" (ESOLVER, ENOMEM), "touch-down", "divergence"
 * (ENONFINITE), "cancelled"; "" for NS_OK. The glue's error object carries it
 * (docs/API.md, "Errors"); "io" is the glue's own kind (files). */
const char* ns_error_kind(int code);

#endif
