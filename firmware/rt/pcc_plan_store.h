/* Plan store: the knots of a compact plan (docs/plan_format.md) in a fixed pool given at init,
 * validated while they are added. A plan file is loaded whole before the first tick; a
 * streamed plan fills the pool as a ring while it plays, and the player releases the knots it
 * has passed (pcc_plan_store_release), so a plan longer than the pool plays. Each knot is kept
 * packed with the plan's own dimensions, stride = 1 + 3 (n_q + m_x) doubles:
 *   [s, q, dq/ds, d2q/ds2, x, dx/ds, d2x/ds2].
 * pcc_plan_store_eval() is what a tick calls: a bounded search and the quintic Hermite
 * interpolant (pcc_hermite.h), no heap. */
#ifndef PCC_PLAN_STORE_H
#define PCC_PLAN_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "pcc_arm.h"
#include "pcc_rt_types.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PCC_PLAN_WHY_LEN = 256,
  PCC_PLAN_NEXT_LEN = 32, /* the chain hash a knot of a signed plan carries */
  PCC_PLAN_MAX_STRIDE = 1 + 3 * (PCC_MAX_Q + PCC_MAX_X) /* doubles per knot, largest arm */
};

typedef struct {
  /* what the runtime expects (init) */
  const pcc_arm_t *arm;
  char arm_name[32];
  int m_p;
  int64_t dt_us;
  double *pool;
  size_t pool_len;
  int ring;               /* 1: streamed; the pool is a ring (pcc_plan_store_set_ring) */
  /* from the header */
  int have_header;
  int n_q, m_x, stride;
  int64_t knot_count;
  int periodic;           /* the knots hold one pass, s in [0, 1], played any number of times */
  double s_end;           /* s of the last knot */
  int64_t turns;          /* passes played by default */
  double pass_s, ramp_s, duration_s, cost;
  double winding[PCC_MAX_Q];
  int homotopy_class;
  double interp_position, interp_compliance, interp_joint; /* the planner's error budget */
  uint32_t crc_expected;
  int64_t capacity;       /* knots the pool holds */
  /* loading */
  int64_t loaded;         /* knots taken */
  int64_t first;          /* the oldest knot held; those before were released (ring) */
  double s_last;          /* s of the newest knot */
  uint32_t crc;
  int complete;           /* every knot taken, count and CRC match */
  char why[PCC_PLAN_WHY_LEN]; /* the reason of the last refusal, one line */
} pcc_plan_store_t;

/* arm must have passed pcc_arm_init; arm_name is the name the plan must carry; m_p 2 or 3;
 * dt_us the runtime tick the plan must have been checked for; pool the storage (doubles). */
int pcc_plan_store_init(pcc_plan_store_t *st, const pcc_arm_t *arm, const char *arm_name, int m_p,
                        int64_t dt_us, double *pool, size_t pool_len);

/* Before the header: the pool becomes a ring for a streamed plan (knots may be released, a
 * plan with more knots than the pool is taken; a periodic one must still fit whole). */
int pcc_plan_store_set_ring(pcc_plan_store_t *st);

/* The LCM-encoded pcc.plan_header_t: version, dimensions, arm name and CRC, tick, time law,
 * size. */
int pcc_plan_store_header(pcc_plan_store_t *st, const void *buf, int len);

/* The next LCM-encoded pcc.plan_knot_t: its own CRC, index without gap, s increasing, finite
 * values; a periodic plan's last knot is its first plus the winding. Its bytes enter the CRC
 * over the knots. PCC_RT_ERR_FULL when the ring holds no free knot (the stream is too far
 * ahead). */
int pcc_plan_store_knot(pcc_plan_store_t *st, const void *buf, int len);

/* After the last knot: count and CRC against the header; then complete. */
int pcc_plan_store_finish(pcc_plan_store_t *st);

/* Whether the header came and s_req lies within the knots held (or all arrived). */
int pcc_plan_store_covers(const pcc_plan_store_t *st, double s_req);

/* The interpolant at path coordinate s in [0, s_end]: q, dq/ds, d2q/ds2 (n_q each) and x,
 * dx/ds, d2x/ds2 (m_x each) into v (3 (n_q + m_x) doubles, that order). *hint is the segment
 * of the last call (start with 0): playback moves forward, so the search starts there.
 * PCC_RT_ERR_DRY if a streamed plan has not arrived as far as s; PCC_RT_ERR_ORDER before the
 * header or when s lies before the knots held. */
int pcc_plan_store_eval(const pcc_plan_store_t *st, double s, int64_t *hint, double *v);

/* Ring: frees the knots before knot i (the player will not go back there). No effect on a
 * whole plan or a periodic one. */
void pcc_plan_store_release(pcc_plan_store_t *st, int64_t i);

/* A knot in its wire format (lcm_types/plan_knot_t.lcm), written by hand as it is read:
 * fingerprint, index, s, n_v, the n_v values, n_next and next (the PCC_PLAN_NEXT_LEN bytes at
 * next, or none when next is NULL), and the CRC-32 of those bytes. Returns the length
 * (31 + 8 n_v + n_next), or PCC_RT_ERR_ARG when buf holds fewer bytes or n_v is outside
 * [1, 3 (16 + 9)]. The store takes knots with or without next (it does not check signatures:
 * the host's plan reader does, pcc_plan_sign.h). */
int pcc_plan_knot_encode(uint8_t *buf, int cap, int64_t index, double s, const double *v, int n_v,
                         const uint8_t *next);

/* The PCC_PLAN_NEXT_LEN bytes of next in an encoded knot, or NULL when buf is not a knot of
 * that layout (length, n_v and n_next disagree, or n_next is 0). */
const uint8_t *pcc_plan_knot_next(const void *buf, int len);

/* Knot i's packed values, NULL unless it is held. */
const double *pcc_plan_store_knot_at(const pcc_plan_store_t *st, int64_t i);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_STORE_H */
