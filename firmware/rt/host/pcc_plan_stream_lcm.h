/* The plan stream (pcc_plan_stream.h) received over LCM on an instance of its own (host; LCM
 * allocates when it is opened): a bounded wait for the start, then a non-blocking poll in every
 * tick while the plan plays. */
#ifndef PCC_PLAN_STREAM_LCM_H
#define PCC_PLAN_STREAM_LCM_H

#include <stdint.h>

#include "pcc_plan_sign.h"
#include "pcc_plan_stream.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  void *lcm;              /* lcm_t */
  pcc_plan_stream_t *ps;
  pcc_plan_verify_t *verify; /* NULL, or every frame is checked against the trusted keys first */
  char why[PCC_PLAN_WHY_LEN + 16];
} pcc_plan_stream_lcm_t;

/* Subscribes PCC_PLAN_HEADER, PCC_PLAN_SIGNATURE and PCC_PLAN_KNOT for ps. verify: NULL, or a
 * verifier with the trusted keys (pcc_plan_sign.h), which checks each frame before ps takes it:
 * a refusal ends the stream with PCC_RT_ERR_AUTH. PCC_RT_ERR_IO (line in sl->why) when LCM
 * cannot be opened. */
int pcc_plan_stream_lcm_open(pcc_plan_stream_lcm_t *sl, pcc_plan_stream_t *ps, pcc_plan_verify_t *verify,
                             const char *url);

/* Handles frames until ready(user) says go, the stream is complete or refused, or nothing new
 * arrived for timeout_ms (the header within timeout_ms of the call, then each knot within
 * timeout_ms of the one before). Returns PCC_RT_OK, or a negative reason with the line in
 * ps->why (sl->why for PCC_RT_ERR_IO). */
int pcc_plan_stream_lcm_wait(pcc_plan_stream_lcm_t *sl, int (*ready)(void *user), void *user,
                             int64_t timeout_ms);

/* Handles at most max_frames frames already received, without waiting; returns how many. */
int pcc_plan_stream_lcm_poll(pcc_plan_stream_lcm_t *sl, int max_frames);

void pcc_plan_stream_lcm_close(pcc_plan_stream_lcm_t *sl);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_STREAM_LCM_H */
