/* Plan stream: a plan arriving as messages (the plan log played live, e.g. by lcm-logplayer)
 * taken into a plan store used as a ring, with the store's own checks, so a streamed plan is
 * refused for what a plan file is refused for. It plays while it arrives: every knot carries
 * its own CRC and index, so a knot is checked before it is used; the CRC over all knots is
 * checked when the last one came (COMPLETE). The player releases the knots it passed, so the
 * plan may be longer than the pool. Frames come from the caller (over LCM:
 * host/pcc_plan_stream_lcm.h); no clock, no heap (knots are decoded into the pool). */
#ifndef PCC_PLAN_STREAM_H
#define PCC_PLAN_STREAM_H

#include <stdint.h>

#include "pcc_channels.h"
#include "pcc_plan_store.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PCC_STREAM_WAIT_HEADER = 0,
  PCC_STREAM_LOADING = 1,
  PCC_STREAM_COMPLETE = 2, /* every knot arrived, count and CRC match */
  PCC_STREAM_FAILED = 3    /* refused; why holds the line, err the reason */
} pcc_plan_stream_state_t;

typedef struct {
  pcc_plan_store_t *store;
  int state;
  int err;
  int64_t progress;      /* header and knots taken; a waiting caller restarts its timer on growth */
  int64_t early_knots;   /* knots before any header: ignored (a stream joined late) */
  int64_t other_frames;  /* frames on other channels: ignored */
  char why[PCC_PLAN_WHY_LEN + 16]; /* "plan stream: " and the store's reason, one line */
} pcc_plan_stream_t;

/* store must have passed pcc_plan_store_init and hold nothing yet; it becomes a ring. */
int pcc_plan_stream_init(pcc_plan_stream_t *ps, pcc_plan_store_t *store);

/* One received frame; returns the stream state. A second header is refused (one start, one
 * plan: a second header means a second or restarted publisher). Frames after COMPLETE or FAILED
 * change nothing. */
int pcc_plan_stream_frame(pcc_plan_stream_t *ps, const char *channel, const void *buf, int len);

/* Ends the stream as FAILED with err and the line "plan stream: " why (a host check refused a
 * frame, e.g. its signature). Returns err. */
int pcc_plan_stream_refuse(pcc_plan_stream_t *ps, int err, const char *why);

/* Ends a wait that timed out: FAILED with PCC_RT_ERR_TRUNCATED and the line "plan stream: no
 * plan header within S s (...)" or "plan stream: stopped at knot k of N (...)". Returns the
 * error, or PCC_RT_OK if the stream was already complete. */
int pcc_plan_stream_timeout(pcc_plan_stream_t *ps, int64_t timeout_ms);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_STREAM_H */
