/* Servo control (docs/MODEL.md §4.5, docs/SERVO.md): the gain rule, the compile-time
 * checks, the measurement, and the continuous and sampled PID laws. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ns_element.h"
#include "ns_compile.h"
#include "ns_sim.h"

const char* ns_servo_axis_name(int i)
{
  static const char* const names[NS_SERVO_AXES] = {"x", "y", "θz"};
  return i >= 0 && i < NS_SERVO_AXES ? names[i] : "?";
}

/* N(jω) of a notch: magnitude and phase (rad) */
static void notch_response(const ns_notch* n, double w, double* mag, double* ph)
{
  double wn = 2 * NS_PI * n->f_hz, re = wn * wn - w * w;
  double iz = 2 * n->zeta_z * wn * w, ip = 2 * n->zeta_p * wn * w;
  *mag = sqrt((re * re + iz * iz) / (re * re + ip * ip));
  *ph = atan2(iz, re) - atan2(ip, re);
}

int ns_servo_design(double plant, double bandwidth_hz, double pm_rad, double beta, int nnotch, const ns_notch* notch,
                    double* kp, double* ki, double* kd, double* tau_s, ns_error* err)
{
  if (!(plant > 0) || !(bandwidth_hz > 0) || !(pm_rad > 0) || !(beta > 0) || !isfinite(plant) ||
      !isfinite(bandwidth_hz) || !isfinite(beta))
    return ns_error_set(err, NS_EINVAL, "servo", NAN,
                        "servo gain rule: plant, bandwidth, phase margin and integrator ratio must be positive");
  double wc = 2 * NS_PI * bandwidth_hz, nmag = 1.0, nph = 0.0;
  for (int i = 0; i < nnotch; i++) {
    double mg, ph;
    notch_response(&notch[i], wc, &mg, &ph);
    nmag *= mg, nph += ph;
  }
  double phi = pm_rad + atan(1.0 / beta) - nph;
  if (!(phi < 0.5 * NS_PI - 1e-3))
    return ns_error_set(err, NS_EINVAL, "servo", NAN,
                        "servo gain rule: phase margin %.1f° plus the integrator's lag %.1f° and the notches' %.1f° "
                        "needs a lead of 90° or more",
                        pm_rad * 180 / NS_PI, atan(1.0 / beta) * 180 / NS_PI, -nph * 180 / NS_PI);
  double sa = sin(phi), alpha = (1 + sa) / (1 - sa);
  double wi = wc / beta, wz = wc / sqrt(alpha), wp = wc * sqrt(alpha);
  /* |1 + ω_i/jω_c| = √(1 + 1/β²), |lead(jω_c)| = √α, |P(jω_c)| = 1/(m ω_c²) */
  double K = plant * wc * wc / (sqrt(alpha) * sqrt(1 + 1 / (beta * beta)) * nmag);
  double tau = 1 / wp;
  /* series → parallel: numerator K (s + ω_i)(1 + s/ω_z) over s (1 + τ s) */
  *ki = K * wi;
  *kp = K * (1 + wi / wz - wi / wp);
  *kd = K / wz - *kp * tau;
  *tau_s = tau;
  return NS_OK;
}

/* assigned motors along motion axis a (0 = x, 1 = y) */
static int count_motors(const ns_model* m, int a)
{
  int n = 0;
  for (int k = 0; k < m->nelement; k++) {
    ns_motor mo;
    if (ns_element_motor(&m->element[k], &mo) && mo.axis == a) n++;
  }
  return n;
}

/* the continuous controller's step before the element loop: its command
 * from its states, and their rates */
static int servo_step(const ns_model* m, ns_data* d, const double* x, double* xdot)
{
  if (!x) return 0;
  return ns_servo_continuous(m, d, x + m->servo.state0, xdot ? xdot + m->servo.state0 : NULL);
}

/* rigid-body mass moved along axis a, or (a = 2) the x group's yaw inertia
 * about its nominal CoM */
static double plant_of(const ns_model* m, int a)
{
  int mask = a == NS_SERVO_Y ? NS_RIDES_Y : NS_RIDES_X;
  double mass = 0, c[2] = {0, 0};
  for (int i = 0; i < m->nbody; i++) {
    const ns_body* b = &m->body[i];
    if (!(b->rides & mask)) continue;
    mass += b->mass_kg;
    c[0] += b->mass_kg * b->r0[0];
    c[1] += b->mass_kg * b->r0[1];
  }
  if (a != NS_SERVO_THZ || !(mass > 0)) return mass;
  c[0] /= mass, c[1] /= mass;
  double J = 0;
  for (int i = 0; i < m->nbody; i++) {
    const ns_body* b = &m->body[i];
    if (!(b->rides & mask)) continue;
    double dx = b->r0[0] - c[0], dy = b->r0[1] - c[1];
    J += b->J[8] + b->mass_kg * (dx * dx + dy * dy);
  }
  return J;
}

int ns_servo_check_spec(const ns_servo* sv, ns_error* err)
{
  if (sv->mode == NS_SERVO_NONE) return NS_OK;
  if (sv->mode != NS_SERVO_CONTINUOUS && sv->mode != NS_SERVO_SAMPLED)
    return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo: unknown mode %d", (int)sv->mode);
  if (sv->source != NS_SERVO_MEAS_IFM && sv->source != NS_SERVO_MEAS_TRUE)
    return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo: unknown measurement source %d", (int)sv->source);
  if (sv->mode == NS_SERVO_SAMPLED && (!(sv->rate_hz > 0) || !isfinite(sv->rate_hz)))
    return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo: the sampled controller needs a positive rate");
  int non = 0;
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    const ns_servo_axis* x = &sv->axis[a];
    if (!x->on) continue;
    non++;
    const char* an = ns_servo_axis_name(a);
    if (x->nnotch < 0 || x->nnotch > NS_SERVO_NOTCH_MAX)
      return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo on axis %s: at most %d notches", an, NS_SERVO_NOTCH_MAX);
    for (int i = 0; i < x->nnotch; i++) {
      const ns_notch* n = &x->notch[i];
      if (!(n->f_hz > 0) || !(n->zeta_z >= 0) || !(n->zeta_p > 0) || !isfinite(n->f_hz) || !isfinite(n->zeta_z) ||
          !isfinite(n->zeta_p))
        return ns_error_set(err, NS_EINVAL, "servo", NAN,
                            "servo on axis %s: notch %d needs a frequency > 0, ζ_z ≥ 0 and ζ_p > 0", an, i + 1);
      if (sv->mode == NS_SERVO_SAMPLED && !(n->f_hz < 0.5 * sv->rate_hz))
        return ns_error_set(
            err, NS_EINVAL, "servo", NAN,
            "servo on axis %s: notch at %g Hz is not below the Nyquist frequency %g Hz of the servo rate", an, n->f_hz,
            0.5 * sv->rate_hz);
    }
  }
  if (non == 0) return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo: no axis is controlled");
  return NS_OK;
}

int ns_model_compile_servo(ns_model* m, ns_error* err)
{
  ns_servo* sv = &m->servo;
  int rc = ns_servo_check_spec(sv, err);
  if (rc || sv->mode == NS_SERVO_NONE) return rc;
  if (m->op_marker < 0)
    return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo: the model has no operating point to control");
  if (sv->mode == NS_SERVO_SAMPLED) {
    if (sv->rate_hz > m->settings.sample_rate_hz * (1 + 1e-12))
      return ns_error_set(err, NS_EINVAL, "servo", NAN,
                          "servo: rate %g Hz is above the sample rate %g Hz (the interferometer data rate); "
                          "lower the servo rate or raise solver.sample_rate",
                          sv->rate_hz, m->settings.sample_rate_hz);
  }
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    ns_servo_axis* x = &sv->axis[a];
    if (!x->on) continue;
    const char* an = ns_servo_axis_name(a);
    /* motors: x and y need one along their axis, θz two x motors or more */
    int nm = count_motors(m, a == NS_SERVO_Y ? 1 : 0);
    if (a != NS_SERVO_THZ && nm == 0)
      return ns_error_set(err, NS_EINVAL, "servo", NAN,
                          "servo on axis %s: the model has no motor along %s (an actuator with source 'assign')", an,
                          an);
    if (a == NS_SERVO_THZ && nm < 2)
      return ns_error_set(err, NS_EINVAL, "servo", NAN,
                          "servo on axis θz: the yaw moment is steered by two x motors or more, the model has %d", nm);
    /* the measurement */
    x->meas_row = -1;
    if (sv->source == NS_SERVO_MEAS_IFM) {
      int dof = a == NS_SERVO_THZ ? 5 : a;
      for (int r = 0; m->solver.n && r < m->solver.disp.n_dof; r++)
        if (m->solver.disp.dof[r] == dof) x->meas_row = r;
      if (x->meas_row < 0)
        return ns_error_set(err, NS_EINVAL, "servo", NAN,
                            "servo on axis %s measured by the interferometers: the displacement solver does not "
                            "measure %s (use measured = true_pose, or add the channels)",
                            an, an);
    }
    x->plant = plant_of(m, a);
    if (x->bandwidth_hz > 0) {
      ns_error e;
      if (ns_servo_design(x->plant, x->bandwidth_hz, x->phase_margin_rad, x->integrator_ratio, x->nnotch, x->notch,
                          &x->kp, &x->ki, &x->kd, &x->tau_s, &e))
        return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo on axis %s: %s", an, e.msg);
    }
    if (!isfinite(x->kp) || !isfinite(x->ki) || !isfinite(x->kd) || !isfinite(x->tau_s) || x->tau_s < 0)
      return ns_error_set(err, NS_EINVAL, "servo", NAN, "servo on axis %s: gains must be finite and τ ≥ 0", an);
    if (x->kd != 0 && !(x->tau_s > 0))
      return ns_error_set(err, NS_EINVAL, "servo", NAN,
                          "servo on axis %s: a derivative gain needs a filter time constant τ > 0", an);
    if (!(x->bound > 0)) x->bound = a == NS_SERVO_THZ ? 1e-3 : 1e-4;
  }
  double sd[2], sdd[2];
  ns_trajectory_eval(&m->traj, 0.0, sv->s0, sd, sdd);
  sv->state0 = m->nstate;
  if (sv->mode == NS_SERVO_CONTINUOUS) {
    m->nstate += NS_SERVO_STATES * NS_SERVO_AXES;
    return ns_model_add_step(m, servo_step, err);
  }
  return NS_OK;
}

int ns_servo_error(const ns_model* m, ns_data* d, double e[3])
{
  const ns_servo* sv = &m->servo;
  if (sv->source == NS_SERVO_MEAS_TRUE) {
    double me[6];
    ns_motion_errors(m, d, me);
    e[0] = -me[0], e[1] = -me[1], e[2] = -me[5];
    return NS_OK;
  }
  double mv[6];
  int rc = ns_sensors_read(m, d, d->servo_ML, mv, NULL);
  if (rc) return rc;
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    int r = sv->axis[a].meas_row;
    double ref = a < 2 ? d->s[a] - sv->s0[a] : 0.0;
    e[a] = r >= 0 ? ref - mv[r] : 0.0;
  }
  return NS_OK;
}

int ns_servo_continuous(const ns_model* m, ns_data* d, const double* xs, double* xsdot)
{
  double e[3];
  int rc = ns_servo_error(m, d, e);
  if (rc) return rc;
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    const ns_servo_axis* x = &m->servo.axis[a];
    const double z = xs[NS_SERVO_STATES * a], w = xs[NS_SERVO_STATES * a + 1];
    double de = x->tau_s > 0 ? (e[a] - w) / x->tau_s : 0.0;
    double v = x->on ? x->kp * e[a] + x->ki * z + x->kd * de : 0.0;
    d->servo_e[a] = e[a];
    if (xsdot) {
      double* f = xsdot + NS_SERVO_STATES * a;
      for (int j = 0; j < NS_SERVO_STATES; j++) f[j] = 0.0;
      f[0] = x->on ? e[a] : 0.0;
      f[1] = x->on ? de : 0.0;
    }
    /* notches in series: q̈ + a1 q̇ + ω² q = v, output v + (b1 − a1) q̇ */
    for (int i = 0; x->on && i < x->nnotch; i++) {
      const ns_notch* n = &x->notch[i];
      const double* q = xs + NS_SERVO_STATES * a + 2 + 2 * i;
      double wn = 2 * NS_PI * n->f_hz, a1 = 2 * n->zeta_p * wn, b1 = 2 * n->zeta_z * wn;
      if (xsdot) {
        double* f = xsdot + NS_SERVO_STATES * a + 2 + 2 * i;
        f[0] = q[1];
        f[1] = v - a1 * q[1] - wn * wn * q[0];
      }
      v += (b1 - a1) * q[1];
    }
    d->servo_u[a] = v;
  }
  return NS_OK;
}

int ns_servo_sample(const ns_model* m, ns_data* d)
{
  double e[3];
  int rc = ns_servo_error(m, d, e);
  if (rc) return rc;
  const double T = 1.0 / m->servo.rate_hz;
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    const ns_servo_axis* x = &m->servo.axis[a];
    d->servo_e[a] = e[a];
    if (!x->on) {
      d->servo_u[a] = 0.0;
      continue;
    }
    /* backward Euler: ∫e gains T e_k, the filter w_k = (w_{k−1} + (T/τ) e_k)/(1 + T/τ) */
    d->servo_z[a] += T * e[a];
    double de = 0.0;
    if (x->tau_s > 0) {
      double r = T / x->tau_s;
      d->servo_w[a] = (d->servo_w[a] + r * e[a]) / (1 + r);
      de = (e[a] - d->servo_w[a]) / x->tau_s;
    }
    double v = x->kp * e[a] + x->ki * d->servo_z[a] + x->kd * de;
    /* notches: Tustin with the frequency prewarped, direct form II transposed */
    for (int i = 0; i < x->nnotch; i++) {
      const ns_notch* n = &x->notch[i];
      double wn = 2 * NS_PI * n->f_hz, c = wn / tan(0.5 * wn * T), w2 = wn * wn;
      double bz = 2 * n->zeta_z * wn * c, bp = 2 * n->zeta_p * wn * c, c2 = c * c;
      double a0 = c2 + bp + w2, n0 = (c2 + bz + w2) / a0, n1 = (2 * w2 - 2 * c2) / a0, n2 = (c2 - bz + w2) / a0;
      double d1 = (2 * w2 - 2 * c2) / a0, d2 = (c2 - bp + w2) / a0;
      double* st = d->servo_nf[a][i];
      double y = n0 * v + st[0];
      st[0] = n1 * v - d1 * y + st[1];
      st[1] = n2 * v - d2 * y;
      v = y;
    }
    d->servo_u[a] = v;
  }
  return NS_OK;
}

int ns_servo_start(const ns_model* m, ns_data* d, double* xs)
{
  double e[3];
  int rc = ns_servo_error(m, d, e);
  if (rc) return rc;
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    d->servo_z[a] = 0.0;
    d->servo_w[a] = e[a];
    d->servo_e[a] = e[a];
    d->servo_u[a] = 0.0;
    memset(d->servo_nf[a], 0, sizeof d->servo_nf[a]);
    if (xs) {
      for (int j = 0; j < NS_SERVO_STATES; j++) xs[NS_SERVO_STATES * a + j] = 0.0;
      xs[NS_SERVO_STATES * a + 1] = m->servo.axis[a].on ? e[a] : 0.0;
    }
  }
  return NS_OK;
}

int ns_servo_check(const ns_model* m, ns_data* d, const double e[3])
{
  for (int a = 0; a < NS_SERVO_AXES; a++) {
    const ns_servo_axis* x = &m->servo.axis[a];
    if (!x->on) continue;
    if (!(fabs(e[a]) <= x->bound)) {
      int ang = a == NS_SERVO_THZ;
      /* a motor at its limit explains the growth better than the gains */
      char sat[160] = "";
      for (int k = 0; k < m->nelement; k++) {
        const ns_element* el = &m->element[k];
        ns_motor mo;
        if (!ns_element_motor(el, &mo)) continue;
        if (mo.limit_N > 0 && fabs(d->act_force[k]) >= mo.limit_N * (1 - 1e-9)) {
          snprintf(sat, sizeof sat, "; motor '%s' is saturated at its %.4g N limit", el->name, mo.limit_N);
          break;
        }
      }
      return ns_error_set(&d->err, NS_ESOLVER, "servo", d->t,
                          "servo unstable on axis %s at t = %.6f s: |e| = %.3g %s exceeds the divergence bound %.3g %s "
                          "(kp %.4g, ki %.4g, kd %.4g, τ %.3g s)%s",
                          ns_servo_axis_name(a), d->t, fabs(e[a]) * 1e6, ang ? "µrad" : "µm", x->bound * 1e6,
                          ang ? "µrad" : "µm", x->kp, x->ki, x->kd, x->tau_s, sat);
    }
  }
  return NS_OK;
}
