/* The samples a run records (docs/MODEL.md §5), in one block sized by the model. */
#ifndef NS_RECORDING_H
#define NS_RECORDING_H

#include <stddef.h>

#include "ns_error.h"
#include "ns_model.h"

/* Samples of one run, at the model's sample rate, from t = 0 to the
 * trajectory's end. Column arrays of length n (act: nact per sample). */
typedef struct ns_recording ns_recording;

/* A streamed recording's sink: consumes the r->n samples held (sample
 * r->first + i of the run at index i), then the recording is reused for the
 * next ones. Returns 0, or an NS_* code with err filled, which ends the run. */
typedef int (*ns_recording_sink)(void* user, const ns_recording* r, ns_error* err);

struct ns_recording {
  int n, cap, nact;       /* samples held; samples it can hold; actuators */
  long first, total;      /* the run's index of sample 0 held; the samples the trajectory needs */
  ns_recording_sink sink; /* NULL: the recording holds the whole run (cap = total) */
  void* sink_user;
  double* t;
  unsigned char* phase;
  double* s;           /* 2 per sample: ideal x, y */
  double* e;           /* 6 per sample: e_x, e_y, e_z, e_θx, e_θy, e_θz */
  double* act;         /* nact per sample: actuator forces, N, in element order */
  double* state;       /* nstate per sample; NULL when the recording was laid out without it */
  int* act_element;    /* element index of each actuator column */
  int nchannel, nmeas; /* interferometer channels; measured DOFs of the solver */
  double* ML;          /* nchannel per sample: readings (m), channels in global order */
  double* meas;        /* nmeas per sample: measured DOFs (m, rad), solver row order */
  double* em;          /* nmeas per sample: measurement-result errors (m, rad) */
  int nservo;          /* 3 with a servo, else 0 */
  double* u;           /* nservo per sample: servo commands u_x (N), u_y (N), u_θz (N·m) */
  double* te;          /* nservo per sample: the servo's error e = reference − measured (m, m, rad) */
};

/* The most samples a recording holds: 5e7 (5000 s at 10 kHz). A longer run
 * is refused before it starts (ns_recording_samples), never truncated. */
#define NS_REC_MAX_SAMPLES 50000000L

/* The samples the model's trajectory needs, floor(T·rate) + 1, as a long:
 * more than NS_REC_MAX_SAMPLES means the run cannot be recorded. */
long ns_recording_samples(const ns_model* m);

/* What a recording holds beyond the signals (t, phase, ideal position,
 * motion errors, actuator forces, sensor readings, servo commands): the full
 * state at every sample (nstate doubles a sample, 288 bytes for the H-type's
 * 36 states, about half of a sample's 588) only on request. */
enum { NS_REC_SIGNALS = 0, NS_REC_STATE = 1 };

/* Bytes of a recording of m in one block (the struct and every buffer), or 0
 * when its sample count exceeds NS_REC_MAX_SAMPLES. ns_recording_bytes is
 * ns_recording_bytes_with(m, NS_REC_STATE). */
size_t ns_recording_bytes(const ns_model* m);
size_t ns_recording_bytes_with(const ns_model* m, int what);

/* The bytes a sample takes in a recording of m holding what (NS_REC_*). */
size_t ns_recording_sample_bytes(const ns_model* m, int what);

/* Lays a recording of m out in mem: ns_recording_bytes(m) bytes, aligned for
 * double, owned by the caller (who may count it against a memory budget, as
 * the Lua glue does with a userdata); do not ns_recording_free it. NULL when
 * the sample count exceeds NS_REC_MAX_SAMPLES or mem is NULL. */
ns_recording* ns_recording_place(const ns_model* m, void* mem);
/* As ns_recording_place, holding what (NS_REC_*) in ns_recording_bytes_with(m,
 * what) bytes: without NS_REC_STATE, state is NULL. */
ns_recording* ns_recording_place_with(const ns_model* m, void* mem, int what);

/* A streamed recording: a chunk of at most chunk samples (≥ 1) in
 * ns_recording_chunk_bytes(m, what, chunk) bytes of mem, handed to sink(user,
 * r, err) whenever it is full and at the run's end (also when the run fails:
 * the samples up to the failure). NULL when mem is NULL, chunk < 1 or the run
 * exceeds NS_REC_MAX_SAMPLES. */
size_t ns_recording_chunk_bytes(const ns_model* m, int what, int chunk);
ns_recording* ns_recording_place_chunk(const ns_model* m, void* mem, int what, int chunk, ns_recording_sink sink,
                                       void* user);

/* Hands the samples held to the sink, if any, and empties the chunk
 * (ns_simulate's sample hook; 0 or the sink's code). */
int ns_recording_flush(ns_recording* r, ns_error* err);

/* As ns_recording_place in a block of its own; NULL when out of memory or
 * too long. Free with ns_recording_free (NULL is fine). */
ns_recording* ns_recording_create(const ns_model* m);
void ns_recording_free(ns_recording* r);

#endif
