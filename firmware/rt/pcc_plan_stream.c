#include "pcc_plan_stream.h"

#include <stdio.h>
#include <string.h>

int pcc_plan_stream_init(pcc_plan_stream_t *ps, pcc_plan_store_t *store) {
  if (ps == 0 || store == 0) return PCC_RT_ERR_ARG;
  memset(ps, 0, sizeof *ps);
  ps->store = store;
  if (store->arm == 0 || store->have_header) return PCC_RT_ERR_ORDER;
  (void)pcc_plan_store_set_ring(store);
  ps->state = PCC_STREAM_WAIT_HEADER;
  return PCC_RT_OK;
}

/* The store's reasons start "plan: "; a streamed plan's say "plan stream: ". */
static int fail(pcc_plan_stream_t *ps, int err) {
  const char *why = ps->store->why;
  if (strncmp(why, "plan: ", 6) == 0) why += 6;
  snprintf(ps->why, sizeof ps->why, "plan stream: %s", why);
  ps->err = err;
  ps->state = PCC_STREAM_FAILED;
  return ps->state;
}

int pcc_plan_stream_frame(pcc_plan_stream_t *ps, const char *channel, const void *buf, int len) {
  if (ps == 0 || ps->store == 0) return PCC_RT_ERR_ARG;
  if (ps->state == PCC_STREAM_COMPLETE || ps->state == PCC_STREAM_FAILED) return ps->state;
  if (channel == 0 || buf == 0 || len < 0) {
    ps->other_frames++;
    return ps->state;
  }
  pcc_plan_store_t *st = ps->store;
  if (strcmp(channel, PCC_CH_PLAN_HEADER) == 0) {
    if (ps->state != PCC_STREAM_WAIT_HEADER) {
      snprintf(st->why, sizeof st->why, "plan: a second header after %lld of %lld knots",
               (long long)st->loaded, (long long)st->knot_count);
      return fail(ps, PCC_RT_ERR_ORDER);
    }
    const int err = pcc_plan_store_header(st, buf, len);
    if (err != PCC_RT_OK) return fail(ps, err);
    ps->progress++;
    ps->state = PCC_STREAM_LOADING;
    return ps->state;
  }
  if (strcmp(channel, PCC_CH_PLAN_KNOT) != 0) {
    ps->other_frames++;
    return ps->state;
  }
  if (ps->state == PCC_STREAM_WAIT_HEADER) {
    ps->early_knots++;
    return ps->state;
  }
  int err = pcc_plan_store_knot(st, buf, len);
  if (err != PCC_RT_OK) return fail(ps, err);
  ps->progress++;
  if (st->loaded == st->knot_count) {
    err = pcc_plan_store_finish(st);
    if (err != PCC_RT_OK) return fail(ps, err);
    ps->state = PCC_STREAM_COMPLETE;
  }
  return ps->state;
}

int pcc_plan_stream_refuse(pcc_plan_stream_t *ps, int err, const char *why) {
  if (ps == 0 || ps->store == 0 || why == 0 || err >= 0) return PCC_RT_ERR_ARG;
  if (ps->state == PCC_STREAM_FAILED) return ps->err;
  snprintf(ps->store->why, sizeof ps->store->why, "%s", why);
  (void)fail(ps, err);
  return err;
}

int pcc_plan_stream_timeout(pcc_plan_stream_t *ps, int64_t timeout_ms) {
  if (ps == 0 || ps->store == 0 || timeout_ms < 0) return PCC_RT_ERR_ARG;
  if (ps->state == PCC_STREAM_COMPLETE) return PCC_RT_OK;
  if (ps->state == PCC_STREAM_FAILED) return ps->err;
  pcc_plan_store_t *st = ps->store;
  /* seconds without %g: the cross build's snprintf has integers only */
  char secs[32];
  const long long whole = (long long)(timeout_ms / 1000), ms = (long long)(timeout_ms % 1000);
  if (ms == 0) {
    snprintf(secs, sizeof secs, "%lld", whole);
  } else if (ms % 100 == 0) {
    snprintf(secs, sizeof secs, "%lld.%lld", whole, ms / 100);
  } else if (ms % 10 == 0) {
    snprintf(secs, sizeof secs, "%lld.%02lld", whole, ms / 10);
  } else {
    snprintf(secs, sizeof secs, "%lld.%03lld", whole, ms);
  }
  if (ps->state == PCC_STREAM_WAIT_HEADER) {
    snprintf(st->why, sizeof st->why, "no plan header within %s s (%lld knots without one ignored)",
             secs, (long long)ps->early_knots);
  } else {
    snprintf(st->why, sizeof st->why, "stopped at knot %lld of %lld (nothing for %s s)",
             (long long)st->loaded, (long long)st->knot_count, secs);
  }
  fail(ps, PCC_RT_ERR_TRUNCATED);
  return PCC_RT_ERR_TRUNCATED;
}
