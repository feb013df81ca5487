/* Supervisor: INIT -> RUN -> HOLD -> FAULT (docs/architecture.md, runtime tick step 4).
 *   INIT  waits for the first valid joint state, then RUN.
 *   RUN   plays the plan; a stale joint state (no fresh one for stale_ticks ticks), a bad frame
 *         (malformed, out of order, non-finite), a failed tick or a run of refused inputs
 *         (pcc_input_limits.h) leads to HOLD.
 *   HOLD  pauses the plan and repeats the last safe command; resume_ticks consecutive ticks with
 *         a recent state (at most PCC_SUP_RESUME_MAX_AGE ticks old) and no bad frame return to
 *         RUN; fault_ticks ticks in HOLD lead to FAULT.
 *   FAULT latched; the last safe command is repeated.
 * Freestanding: counters only, no clock; the elapsed time comes in as dt_us. */
#ifndef PCC_SUPERVISOR_H
#define PCC_SUPERVISOR_H

#include <stdint.h>

#include "pcc_rt_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Age in ticks of the newest state that still counts towards resuming from HOLD: the plant runs
 * on its own clock, so single ticks without a new state are jitter. */
enum { PCC_SUP_RESUME_MAX_AGE = 2 };

/* Same numbers as pcc.rt_status_t STATE_*. */
typedef enum { PCC_SUP_INIT = 0, PCC_SUP_RUN = 1, PCC_SUP_HOLD = 2, PCC_SUP_FAULT = 3 } pcc_sup_state_t;

typedef enum {
  PCC_SUP_REASON_NONE = 0,
  PCC_SUP_REASON_STALE = 1,        /* joint state older than stale_ticks */
  PCC_SUP_REASON_BAD_FRAME = 2,    /* malformed, out-of-order or non-finite message */
  PCC_SUP_REASON_TICK = 3,         /* the tick refused to produce a command */
  PCC_SUP_REASON_HOLD_TIMEOUT = 4, /* HOLD lasted fault_ticks */
  PCC_SUP_REASON_PLAN_DRY = 5,     /* held by the runtime: a streamed plan has not arrived */
  PCC_SUP_REASON_REFUSED = 6       /* a run of offsets or states beyond the input limits */
} pcc_sup_reason_t;

typedef struct {
  int stale_ticks;   /* default 20 */
  int resume_ticks;  /* default 100 */
  int fault_ticks;   /* default 1000 */
} pcc_sup_cfg_t;

/* What happened since the last call. */
typedef struct {
  int fresh_state;   /* a valid joint state arrived */
  int bad_frames;    /* messages refused */
  int tick_failed;   /* the previous tick returned an error */
  int refused;       /* a run of inputs refused by the input limits (pcc_input_limits.h) */
} pcc_sup_input_t;

typedef struct {
  pcc_sup_cfg_t cfg;
  pcc_sup_state_t state;
  pcc_sup_reason_t reason;   /* why the last HOLD or FAULT was entered */
  int32_t stale;             /* ticks since the last fresh state */
  int32_t good;              /* consecutive clean ticks in HOLD */
  int32_t in_state;          /* ticks in the current state */
  int64_t time_in_state_us;
  int64_t transitions;
} pcc_supervisor_t;

void pcc_sup_cfg_default(pcc_sup_cfg_t *cfg);
int pcc_supervisor_init(pcc_supervisor_t *sup, const pcc_sup_cfg_t *cfg);
/* Advances by one tick; returns the state to act on in this tick. */
int pcc_supervisor_process(pcc_supervisor_t *sup, const pcc_sup_input_t *in, int64_t dt_us);

#ifdef __cplusplus
}
#endif

#endif /* PCC_SUPERVISOR_H */
