/* A run's recording: its size, bounded before the run starts, and its
 * buffers laid out in one block (the caller's, or one of its own). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ns_sim.h"

long ns_recording_samples(const ns_model* m)
{
  double n = floor(ns_trajectory_duration(&m->traj) * m->settings.sample_rate_hz + 1e-9) + 1.0;
  return n > (double)NS_REC_MAX_SAMPLES ? NS_REC_MAX_SAMPLES + 1 : (long)n;
}

static int count_actuators(const ns_model* m)
{
  int n = 0;
  for (int k = 0; k < m->nelement; k++)
    if (ns_element_motor(&m->element[k], NULL)) n++;
  return n;
}

/* the doubles per sample, and the ints and bytes beside them */
typedef struct layout {
  size_t n, nact, nchannel, nmeas, nservo, nstate;
} layout;

static layout layout_of(const ns_model* m, long n, int what)
{
  layout L = {(size_t)n,
              (size_t)count_actuators(m),
              (size_t)m->nchannel,
              (size_t)(m->solver.n ? m->solver.disp.n_dof : 0),
              (size_t)(m->servo.mode != NS_SERVO_NONE ? NS_SERVO_AXES : 0),
              (what & NS_REC_STATE) ? (size_t)m->nstate : 0};
  return L;
}

static size_t doubles_per_sample(const layout* L)
{
  return 1 + 2 + 6 + L->nact + L->nstate + L->nchannel + 2 * L->nmeas + 2 * L->nservo;
}

static size_t round8(size_t x) { return (x + 7) & ~(size_t)7; }

size_t ns_recording_sample_bytes(const ns_model* m, int what)
{
  layout L = layout_of(m, 1, what);
  return doubles_per_sample(&L) * sizeof(double) + 1;
}

static size_t bytes_of(const ns_model* m, long n, int what);

size_t ns_recording_bytes(const ns_model* m) { return ns_recording_bytes_with(m, NS_REC_STATE); }

size_t ns_recording_bytes_with(const ns_model* m, int what)
{
  long n = ns_recording_samples(m);
  return n > NS_REC_MAX_SAMPLES ? 0 : bytes_of(m, n, what);
}

size_t ns_recording_chunk_bytes(const ns_model* m, int what, int chunk)
{
  long n = ns_recording_samples(m);
  return n > NS_REC_MAX_SAMPLES || chunk < 1 ? 0 : bytes_of(m, chunk < n ? chunk : n, what);
}

static size_t bytes_of(const ns_model* m, long n, int what)
{
  layout L = layout_of(m, n, what);
  /* ≤ 5e7 samples × a few hundred doubles: far from SIZE_MAX on 64 bits */
  return round8(sizeof(ns_recording)) + L.n * doubles_per_sample(&L) * sizeof(double) + round8(L.nact * sizeof(int)) +
         round8(L.n);
}

static ns_recording* place(const ns_model* m, void* mem, int what, long cap, long total);

ns_recording* ns_recording_place(const ns_model* m, void* mem) { return ns_recording_place_with(m, mem, NS_REC_STATE); }

ns_recording* ns_recording_place_with(const ns_model* m, void* mem, int what)
{
  long n = ns_recording_samples(m);
  return n > NS_REC_MAX_SAMPLES ? NULL : place(m, mem, what, n, n);
}

ns_recording* ns_recording_place_chunk(const ns_model* m, void* mem, int what, int chunk, ns_recording_sink sink,
                                       void* user)
{
  long n = ns_recording_samples(m);
  if (n > NS_REC_MAX_SAMPLES || chunk < 1) return NULL;
  ns_recording* r = place(m, mem, what, chunk < n ? chunk : n, n);
  if (r) r->sink = sink, r->sink_user = user;
  return r;
}

int ns_recording_flush(ns_recording* r, ns_error* err)
{
  if (!r->sink || r->n == 0) return NS_OK;
  int rc = r->sink(r->sink_user, r, err);
  r->first += r->n;
  r->n = 0;
  return rc;
}

/* lays out a recording of cap samples for a run of total samples */
static ns_recording* place(const ns_model* m, void* mem, int what, long cap, long total)
{
  if (!mem) return NULL;
  long n = cap;
  layout L = layout_of(m, n, what);
  ns_recording* r = mem;
  memset(r, 0, sizeof *r);
  double* p = (double*)((char*)mem + round8(sizeof *r));
  r->t = p, p += L.n;
  r->s = p, p += 2 * L.n;
  r->e = p, p += 6 * L.n;
  r->act = p, p += L.nact * L.n;
  r->state = L.nstate ? p : NULL, p += L.nstate * L.n;
  r->ML = p, p += L.nchannel * L.n;
  r->meas = p, p += L.nmeas * L.n;
  r->em = p, p += L.nmeas * L.n;
  r->u = p, p += L.nservo * L.n;
  r->te = p, p += L.nservo * L.n;
  r->act_element = (int*)p;
  r->phase = (unsigned char*)((char*)p + round8(L.nact * sizeof(int)));
  r->cap = (int)n;
  r->total = total;
  r->nact = (int)L.nact;
  r->nchannel = (int)L.nchannel;
  r->nmeas = (int)L.nmeas;
  r->nservo = (int)L.nservo;
  for (int k = 0, j = 0; k < m->nelement; k++)
    if (ns_element_motor(&m->element[k], NULL)) r->act_element[j++] = k;
  return r;
}

ns_recording* ns_recording_create(const ns_model* m)
{
  size_t bytes = ns_recording_bytes(m);
  return bytes ? ns_recording_place(m, malloc(bytes)) : NULL;
}

void ns_recording_free(ns_recording* r) { free(r); }
