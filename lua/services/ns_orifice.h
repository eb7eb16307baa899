/* Lumped physical model of an orifice-fed circular aerostatic pad: isentropic
 * orifice flow balanced against laminar radial film flow (docs/PARAMETERS.md). */
#ifndef NS_ORIFICE_H
#define NS_ORIFICE_H

#include "ns_error.h"

/* A circular pad with a feed pocket of radius r0 at its centre, fed through
 * n_orifice orifices of diameter d_orifice from the supply. SI units. */
typedef struct ns_orifice_pad {
  double R_o_m;        /* pad outer radius */
  double r0_m;         /* feed (pocket) radius, 0 < r0 < R_o */
  double d_orifice_m;  /* orifice diameter */
  int n_orifice;       /* orifices feeding the pocket (≥ 1) */
  double p_supply_Pa;  /* supply pressure, gauge (> 0) */
  double p_ambient_Pa; /* ambient pressure, absolute (> 0) */
  double mu_Pas;       /* air viscosity */
  double T_K;          /* air temperature */
  double Cd;           /* orifice discharge coefficient, (0, 1] */
  double kappa;        /* isentropic exponent, > 1 */
  double R_gas;        /* specific gas constant, J/(kg·K) */
} ns_orifice_pad;

/* The pad's state at one gap. */
typedef struct ns_orifice_point {
  double h_m;      /* gap */
  double p_d_Pa;   /* pocket pressure, absolute */
  double mdot_kgs; /* mass flow (orifice = film) */
  double W_N;      /* load: ∫(p − p_a) dA over the pad */
  double k_Npm;    /* stiffness −dW/dh (analytic, implicit differentiation) */
  int choked;      /* 1 when p_d/p_s is below the critical ratio */
} ns_orifice_point;

/* Fills p with the docs/PARAMETERS.md worked example: R_o = 20 mm, r0 = 2 mm, one
 * 0.10 mm orifice, 5 bar(g), p_a = 101325 Pa, μ = 1.81e-5 Pa·s, T = 293 K,
 * C_d = 0.8, κ = 1.4, R = 287 J/(kg·K). */
void ns_orifice_defaults(ns_orifice_pad* p);

/* Checks every parameter; NS_EINVAL with a message naming the first bad one
 * (e.g. "p_supply: supply pressure ... must exceed ambient"). */
int ns_orifice_check(const ns_orifice_pad* p, ns_error* err);

/* Solves the flow balance for the pocket pressure at gap h_m (> 0) by
 * bisection on [p_a, p_a + p_s] and fills out. Returns NS_OK or NS_EINVAL.
 * Allocation-free; pure. */
int ns_orifice_eval(const ns_orifice_pad* p, double h_m, ns_orifice_point* out, ns_error* err);

/* Film pressure (absolute, Pa) at radius r_m for pocket pressure p_d_Pa:
 * p_d inside r0, p(r)² = p_d² − (p_d² − p_a²) ln(r/r0)/ln(R_o/r0) on the land,
 * p_a beyond R_o. */
double ns_orifice_pressure(const ns_orifice_pad* p, double p_d_Pa, double r_m);

/* Orifice mass flow (kg/s) for pocket pressure p_d_Pa, with its derivative
 * d(mdot)/dp_d (may be NULL); choked below the critical ratio
 * (2/(κ+1))^(κ/(κ−1)) = 0.528 for κ = 1.4. */
double ns_orifice_flow(const ns_orifice_pad* p, double p_d_Pa, double* dm_dpd);

#endif
