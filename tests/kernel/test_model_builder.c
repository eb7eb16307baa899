/* The checked model-builder API (kernel/include/ns_model.h): each setter
 * checks its input and the model's state, and the run's part (trajectory,
 * servo) can be replaced on a compiled model without compiling it again.
 *
 * The model: a 5 kg carriage riding x on one pad over a wavy floor (the pad
 * tabulates the floor along the trajectory, kernel/src/pad.c) with a motor
 * along x. Compiled once, it runs four (trajectory, servo) pairs in turn;
 * every run must equal, bit for bit, the run of a model compiled afresh with
 * that pair: the recording's states, motion errors and motor forces. A
 * setter that left the pad's table of the previous trajectory, the servo's
 * states or its command step behind would differ (or read past the table). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "ns_elements.h"
#include "ns_sim.h"
#include "ns_vibration.h"

#define H0 10e-6 /* m */

/* trajectory 0: +20 mm at 0.25 m/s; 1: −15 mm at 0.1 m/s (longer, other breakpoints) */
static void trajectory(ns_trajectory* tr, int which)
{
  ns_segment seg[3] = {
      {.kind = NS_SEG_DWELL, .duration_s = 0.01},
      {.kind = NS_SEG_MOVE,
       .axis = 0,
       .distance_m = which ? -0.015 : 0.02,
       .vmax = which ? 0.1 : 0.25,
       .amax = 5.0,
       .role = NS_ROLE_SCAN},
      {.kind = NS_SEG_DWELL, .duration_s = 0.01},
  };
  ns_error err;
  CHECK(ns_trajectory_build(tr, seg, 3, 0.0, &err) == NS_OK);
}

/* servo 0: none (open loop); 1: continuous on x, 40 Hz by the gain rule, on the true pose */
static void servo(ns_servo* sv, int which)
{
  memset(sv, 0, sizeof *sv);
  if (!which) return;
  sv->mode = NS_SERVO_CONTINUOUS;
  sv->source = NS_SERVO_MEAS_TRUE;
  sv->axis[NS_SERVO_X] = (ns_servo_axis){.on = 1, .bandwidth_hz = 40, .phase_margin_rad = 0.8, .integrator_ratio = 10};
}

/* the model up to (not including) its trajectory, servo and compile */
static ns_model* build(void)
{
  ns_error err;
  ns_model* m = ns_model_create();
  double J[9] = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01}, r0[3] = {0, 0, H0 + 0.02}, o[3] = {0, 0, 0}, u[3] = {1, 0, 0},
         n[3] = {0, 0, 1};
  int b = ns_model_add_body(m, "carriage", 5.0, J, r0, NS_RIDES_X, &err);
  ns_pose T;
  ns_pose_identity(&T);
  T.p[0] = 0.031, T.p[1] = -0.017, T.p[2] = -0.02;
  int face = ns_model_add_marker(m, "pad_face", b, &T, &err);
  ns_pose_identity(&T);
  int com = ns_model_add_marker(m, "com", b, &T, &err);
  int sf = ns_model_add_surface(m, "floor", NS_GROUND, o, u, n, &err);
  ns_map map = {0};
  const double amp[2] = {0.5e-6, 0.2e-6}, lam[2] = {2e-3, 3e-3}, ang[2] = {0.5, -1.1}, ph[2] = {0.3, 2.0};
  CHECK(ns_map_waviness(&map, 2, amp, lam, ang, ph, &err) == NS_OK);
  CHECK_MSG(ns_model_set_surface_map(m, sf, &map, &err) == NS_OK, "%s", err.msg);
  CHECK(map.kind == NS_MAP_NONE); /* moved into the model */
  ns_pad_params p = {0};
  p.marker = face, p.surface = sf, p.h0_m = H0, p.hmin_m = 1e-6, p.c_Nspm = 1e4;
  p.load.kind = NS_LOAD_LINEAR, p.load.f0_N = 0, p.load.k0_Npm = 1e8, p.load.hr_m = H0;
  CHECK(ns_add_pad(m, "pad", &p, &err) >= 0);
  ns_actuator_params ap = {0};
  ap.marker = com, ap.stator = NS_GROUND, ap.dir[0] = 1, ap.axis = 0, ap.source = NS_ACT_ASSIGN;
  CHECK(ns_add_actuator(m, "motor_x", &ap, &err) >= 0);
  CHECK(ns_model_set_operating_point(m, face, &err) == NS_OK);
  ns_settings s = m->settings;
  s.integrator = NS_BDF_DENSE, s.sample_rate_hz = 2e3;
  CHECK(ns_model_set_settings(m, &s, &err) == NS_OK);
  return m;
}

static ns_model* fresh(int traj, int serv)
{
  ns_model* m = build();
  ns_trajectory tr;
  ns_servo sv;
  ns_error err;
  trajectory(&tr, traj), servo(&sv, serv);
  CHECK(ns_model_set_trajectory(m, &tr, &err) == NS_OK);
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_OK);
  CHECK_MSG(ns_model_compile(m, &err) == NS_OK, "%s", err.msg);
  return m;
}

/* a run from rest at δ = 0 (the pad is at its design gap, no load) */
static ns_recording* run(const ns_model* m)
{
  ns_data* d = ns_data_create(m);
  double* x0 = calloc((size_t)m->nstate, sizeof *x0);
  ns_recording* r = ns_recording_create(m);
  ns_run_stats st;
  CHECK(d && x0 && r);
  int rc = ns_simulate(m, d, x0, r, &st);
  CHECK_MSG(rc == NS_OK, "%s", d->err.msg);
  free(x0);
  ns_data_free(d);
  return r;
}

/* bit-for-bit equality of two recordings of models with nstate states */
static int same(const ns_recording* a, const ns_recording* b, int nstate)
{
  size_t n = (size_t)a->n;
  return a->n == b->n && a->n > 0 && a->nservo == b->nservo &&
         !memcmp(a->state, b->state, n * (size_t)nstate * sizeof(double)) &&
         !memcmp(a->e, b->e, 6 * n * sizeof(double)) && !memcmp(a->act, b->act, n * (size_t)a->nact * sizeof(double)) &&
         !memcmp(a->u, b->u, n * (size_t)a->nservo * sizeof(double));
}

static void test_run_part_replaced(void)
{
  ns_error err;
  ns_model* m = fresh(0, 0);
  const ns_channel_ref* channels = m->channel; /* the sensors are compiled once: not reallocated */
  static const int pairs[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; i++) {
    int traj = pairs[i][0], serv = pairs[i][1];
    if (i) {
      ns_trajectory tr;
      ns_servo sv;
      trajectory(&tr, traj), servo(&sv, serv);
      CHECK_MSG(ns_model_set_trajectory(m, &tr, &err) == NS_OK, "%s", err.msg);
      CHECK_MSG(ns_model_set_servo(m, &sv, &err) == NS_OK, "%s", err.msg);
    }
    CHECK(m->compiled && m->channel == channels);
    CHECK(m->nstate == NS_BODY_STATES + (serv ? NS_SERVO_STATES * NS_SERVO_AXES : 0));
    ns_model* f = fresh(traj, serv);
    ns_recording *r1 = run(m), *r2 = run(f);
    CHECK(m->nstate == f->nstate && m->nstep == f->nstep);
    CHECK_MSG(same(r1, r2, m->nstate), "pair %d (trajectory %d, servo %d): %d and %d samples differ", i, traj, serv,
              r1->n, r2->n);
    printf("trajectory %d, servo %d: %d samples, e_z at the end %.3g m, equal to a fresh compile\n", traj, serv, r1->n,
           fabs(r1->e[6 * (r1->n - 1) + 2]));
    ns_recording_free(r1), ns_recording_free(r2);
    ns_model_free(f);
  }
  /* the two trajectories give different runs (the test would not see a stale table otherwise) */
  ns_model *a = fresh(0, 0), *b = fresh(1, 0);
  ns_recording *ra = run(a), *rb = run(b);
  CHECK(ra->n != rb->n);
  ns_recording_free(ra), ns_recording_free(rb);
  ns_model_free(a), ns_model_free(b);
  ns_model_free(m);
}

/* refused input, and refused states, each with its message; the model unchanged */
static void test_setters_checked(void)
{
  ns_error err;
  ns_model* m = build();
  ns_settings s = m->settings;
  s.rtol = 0;
  CHECK(ns_model_set_settings(m, &s, &err) == NS_EINVAL && strstr(err.msg, "tolerances"));
  CHECK(m->settings.rtol == 1e-8);
  s = m->settings, s.integrator = NS_INTEGRATOR_COUNT;
  CHECK(ns_model_set_settings(m, &s, &err) == NS_EINVAL && strstr(err.msg, "unknown integrator"));
  CHECK(ns_model_set_operating_point(m, m->nmarker, &err) == NS_EINVAL && strstr(err.msg, "marker index 2"));
  CHECK(ns_model_set_metrology_body(m, 7, &err) == NS_EINVAL && strstr(err.msg, "body index 7"));
  ns_map map = {0};
  CHECK(ns_model_set_surface_map(m, 3, &map, &err) == NS_EINVAL && strstr(err.msg, "surface index 3"));
  map.kind = (ns_map_kind)42;
  CHECK(ns_model_set_surface_map(m, 0, &map, &err) == NS_EINVAL && strstr(err.msg, "unknown map kind 42"));
  CHECK(m->surface[0].map.kind == NS_MAP_WAVINESS);
  ns_vibration* v = calloc(1, sizeof *v);
  v->n[2] = 1, v->f_hz[2][0] = NAN;
  CHECK(ns_model_set_vibration(m, v, &err) == NS_EINVAL && strstr(err.msg, "direction 3")); /* v freed */
  CHECK(!m->ground_fn && !m->vibration);
  ns_trajectory tr;
  trajectory(&tr, 0);
  tr.t_s[2] = tr.t_s[1]; /* breakpoints not increasing */
  CHECK(ns_model_set_trajectory(m, &tr, &err) == NS_EINVAL && strstr(err.msg, "not a built trajectory"));
  CHECK(m->traj.npieces == 0);
  ns_servo sv;
  servo(&sv, 1);
  sv.axis[0].nnotch = 3;
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_EINVAL && strstr(err.msg, "at most 2 notches"));
  servo(&sv, 1);
  sv.axis[0].on = 0;
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_EINVAL && strstr(err.msg, "no axis is controlled"));
  CHECK(m->servo.mode == NS_SERVO_NONE);

  trajectory(&tr, 0);
  CHECK(ns_model_set_trajectory(m, &tr, &err) == NS_OK);
  v = calloc(1, sizeof *v);
  CHECK(ns_model_set_vibration(m, v, &err) == NS_OK && m->vibration == v); /* a ground at rest, owned */
  CHECK_MSG(ns_model_compile(m, &err) == NS_OK, "%s", err.msg);
  /* compiled: the structure is frozen */
  s = m->settings;
  CHECK(ns_model_set_settings(m, &s, &err) == NS_ESTATE && strstr(err.msg, "already compiled"));
  CHECK(ns_model_set_ground(m, NULL, NULL, &err) == NS_ESTATE && m->vibration == v);
  CHECK(ns_model_set_vibration(m, calloc(1, sizeof *v), &err) == NS_ESTATE); /* freed */
  CHECK(ns_model_set_operating_point(m, -1, &err) == NS_ESTATE && m->op_marker == 0);
  CHECK(ns_model_set_metrology_body(m, NS_GROUND, &err) == NS_ESTATE);
  CHECK(ns_model_set_surface_map(m, 0, &map, &err) == NS_ESTATE && strstr(err.msg, "surface map"));
  CHECK(map.kind == NS_MAP_NONE);
  /* the run's part is accepted, checked against the compiled model: a θz
   * servo needs two x motors; refused, the model keeps its servo and states */
  int nstate = m->nstate, nstep = m->nstep;
  servo(&sv, 1);
  sv.axis[NS_SERVO_THZ] = sv.axis[NS_SERVO_X];
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_EINVAL && strstr(err.msg, "two x motors"));
  CHECK(m->servo.mode == NS_SERVO_NONE && m->nstate == nstate && m->nstep == nstep && m->compiled);
  servo(&sv, 1);
  sv.mode = NS_SERVO_SAMPLED, sv.rate_hz = 5e3; /* above the 2 kHz sample rate */
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_EINVAL && strstr(err.msg, "above the sample rate"));
  CHECK(m->servo.mode == NS_SERVO_NONE && m->nstate == nstate);
  servo(&sv, 1);
  CHECK(ns_model_set_servo(m, &sv, &err) == NS_OK && m->nstate == nstate + NS_SERVO_STATES * NS_SERVO_AXES);
  CHECK(m->servo.axis[0].kp > 0); /* designed by the gain rule on the compiled model */
  ns_model_free(m);
}

int main(void)
{
  test_setters_checked();
  test_run_part_replaced();
  CHECK_DONE();
}
