#include "pcc_supervisor.h"

void pcc_sup_cfg_default(pcc_sup_cfg_t *cfg) {
  if (cfg == 0) return;
  cfg->stale_ticks = 20;
  cfg->resume_ticks = 100;
  cfg->fault_ticks = 1000;
}

int pcc_supervisor_init(pcc_supervisor_t *sup, const pcc_sup_cfg_t *cfg) {
  if (sup == 0 || cfg == 0 || cfg->stale_ticks < 1 || cfg->resume_ticks < 1 ||
      cfg->fault_ticks < 1) {
    return PCC_RT_ERR_ARG;
  }
  sup->cfg = *cfg;
  sup->state = PCC_SUP_INIT;
  sup->reason = PCC_SUP_REASON_NONE;
  sup->stale = 0;
  sup->good = 0;
  sup->in_state = 0;
  sup->time_in_state_us = 0;
  sup->transitions = 0;
  return PCC_RT_OK;
}

static void enter(pcc_supervisor_t *sup, pcc_sup_state_t s, pcc_sup_reason_t why) {
  sup->state = s;
  if (why != PCC_SUP_REASON_NONE) sup->reason = why;
  sup->in_state = 0;
  sup->time_in_state_us = 0;
  sup->good = 0;
  sup->transitions++;
}

int pcc_supervisor_process(pcc_supervisor_t *sup, const pcc_sup_input_t *in, int64_t dt_us) {
  if (sup == 0 || in == 0 || dt_us < 0) return PCC_RT_ERR_ARG;
  if (in->fresh_state) {
    sup->stale = 0;
  } else if (sup->stale < INT32_MAX) {
    sup->stale++;
  }
  sup->in_state++;
  sup->time_in_state_us += dt_us;
  const int clean = in->fresh_state && in->bad_frames == 0 && !in->tick_failed && !in->refused;
  switch (sup->state) {
    case PCC_SUP_INIT:
      if (clean) enter(sup, PCC_SUP_RUN, PCC_SUP_REASON_NONE);
      break;
    case PCC_SUP_RUN:
      if (in->tick_failed) {
        enter(sup, PCC_SUP_HOLD, PCC_SUP_REASON_TICK);
      } else if (in->bad_frames > 0) {
        enter(sup, PCC_SUP_HOLD, PCC_SUP_REASON_BAD_FRAME);
      } else if (in->refused) {
        enter(sup, PCC_SUP_HOLD, PCC_SUP_REASON_REFUSED);
      } else if (sup->stale >= sup->cfg.stale_ticks) {
        enter(sup, PCC_SUP_HOLD, PCC_SUP_REASON_STALE);
      }
      break;
    case PCC_SUP_HOLD:
      /* the plant's clock is not the runtime's: a tick without a new state, its neighbour with
       * two, is jitter, not a lost link; resume after resume_ticks ticks with a recent state */
      sup->good = sup->stale <= PCC_SUP_RESUME_MAX_AGE && in->bad_frames == 0 && !in->tick_failed && !in->refused
                      ? sup->good + 1
                      : 0;
      if (sup->good >= sup->cfg.resume_ticks) {
        enter(sup, PCC_SUP_RUN, PCC_SUP_REASON_NONE);
      } else if (sup->in_state >= sup->cfg.fault_ticks) {
        enter(sup, PCC_SUP_FAULT, PCC_SUP_REASON_HOLD_TIMEOUT);
      }
      break;
    case PCC_SUP_FAULT:
      break;
  }
  return (int)sup->state;
}
