/* The plan stream received over LCM (LCM allocates when it is opened). */
#define _POSIX_C_SOURCE 200809L

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pcc_plan_stream_lcm.h"

#include "pcc_channels.h"
#include "pcc_plan_arm.h"

enum {
  /* LCM's default of 30 waiting messages per subscription: a receiver descheduled for a while
   * would drop knots. The ring refuses what it cannot hold anyway. */
  STREAM_QUEUE = 10000,
  /* kernel socket buffer for udpm (bytes), for while LCM's receive thread is not scheduled */
  STREAM_RCVBUF = 2097152
};

static const char kLcmDefaultUrl[] = "udpm://239.255.76.67:7667?ttl=0";

static void on_frame(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  pcc_plan_stream_lcm_t *sl = (pcc_plan_stream_lcm_t *)user;
  if (sl->ps->state == PCC_STREAM_COMPLETE || sl->ps->state == PCC_STREAM_FAILED) return;
  if (sl->verify != 0) {
    const int r = pcc_plan_verify_frame(sl->verify, channel, rbuf->data, (int)rbuf->data_size);
    if (r == PCC_VERIFY_ERR) {
      (void)pcc_plan_stream_refuse(sl->ps, PCC_RT_ERR_AUTH, sl->verify->why);
      return;
    }
    if (r == PCC_VERIFY_TAKEN) return;
  }
  pcc_plan_stream_frame(sl->ps, channel, rbuf->data, (int)rbuf->data_size);
  if (sl->ps->state == PCC_STREAM_FAILED && sl->ps->err == PCC_RT_ERR_ARM && strcmp(channel, PCC_CH_PLAN_HEADER) == 0) {
    pcc_plan_arm_explain(sl->ps->why, (int)sizeof sl->ps->why, rbuf->data, (int)rbuf->data_size, sl->ps->store->arm,
                         sl->ps->store->arm_name);
  }
}

static int64_t now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* The URL LCM would use, with a larger socket buffer for udpm unless the URL sets one. */
static void stream_url(const char *url, char *out, size_t cap) {
  if (url == 0) url = getenv("LCM_DEFAULT_URL");
  if (url == 0 || url[0] == '\0') url = kLcmDefaultUrl;
  if (strncmp(url, "udpm://", 7) != 0 || strstr(url, "recv_buf_size") != 0) {
    snprintf(out, cap, "%s", url);
    return;
  }
  snprintf(out, cap, "%s%crecv_buf_size=%d", url, strchr(url, '?') ? '&' : '?', STREAM_RCVBUF);
}

int pcc_plan_stream_lcm_open(pcc_plan_stream_lcm_t *sl, pcc_plan_stream_t *ps, pcc_plan_verify_t *verify,
                             const char *url) {
  if (sl == 0 || ps == 0 || ps->store == 0) return PCC_RT_ERR_ARG;
  memset(sl, 0, sizeof *sl);
  sl->ps = ps;
  sl->verify = verify;
  char full[512];
  stream_url(url, full, sizeof full);
  lcm_t *lcm = lcm_create(full);
  if (lcm == 0) {
    snprintf(sl->why, sizeof sl->why, "plan stream: cannot open LCM '%.100s'", full);
    return PCC_RT_ERR_IO;
  }
  lcm_subscription_t *h = lcm_subscribe(lcm, PCC_CH_PLAN_HEADER, on_frame, sl);
  lcm_subscription_t *g = lcm_subscribe(lcm, PCC_CH_PLAN_SIGNATURE, on_frame, sl);
  lcm_subscription_t *k = lcm_subscribe(lcm, PCC_CH_PLAN_KNOT, on_frame, sl);
  if (h == 0 || g == 0 || k == 0) {
    lcm_destroy(lcm);
    snprintf(sl->why, sizeof sl->why, "plan stream: cannot subscribe on LCM '%.100s'", full);
    return PCC_RT_ERR_IO;
  }
  lcm_subscription_set_queue_capacity(h, STREAM_QUEUE);
  lcm_subscription_set_queue_capacity(k, STREAM_QUEUE);
  sl->lcm = lcm;
  return PCC_RT_OK;
}

int pcc_plan_stream_lcm_wait(pcc_plan_stream_lcm_t *sl, int (*ready)(void *user), void *user,
                             int64_t timeout_ms) {
  if (sl == 0 || sl->lcm == 0 || ready == 0 || timeout_ms < 1) return PCC_RT_ERR_ARG;
  pcc_plan_stream_t *ps = sl->ps;
  int64_t seen = ps->progress, deadline = now_ms() + timeout_ms;
  /* bounded: the deadline moves on only with progress (a header or a knot taken), of which
   * there are at most knot_count + 1 */
  while ((ps->state == PCC_STREAM_WAIT_HEADER || ps->state == PCC_STREAM_LOADING) && !ready(user)) {
    const int64_t left = deadline - now_ms();
    if (left <= 0) return pcc_plan_stream_timeout(ps, timeout_ms);
    if (lcm_handle_timeout((lcm_t *)sl->lcm, (int)left) < 0) {
      snprintf(sl->why, sizeof sl->why, "plan stream: LCM failed while receiving");
      return PCC_RT_ERR_IO;
    }
    if (ps->progress != seen) {
      seen = ps->progress;
      deadline = now_ms() + timeout_ms;
    }
  }
  return ps->state == PCC_STREAM_FAILED ? ps->err : PCC_RT_OK;
}

int pcc_plan_stream_lcm_poll(pcc_plan_stream_lcm_t *sl, int max_frames) {
  if (sl == 0 || sl->lcm == 0) return 0;
  int handled = 0;
  while (handled < max_frames && lcm_handle_timeout((lcm_t *)sl->lcm, 0) > 0) handled++;
  return handled;
}

void pcc_plan_stream_lcm_close(pcc_plan_stream_lcm_t *sl) {
  if (sl != 0 && sl->lcm != 0) lcm_destroy((lcm_t *)sl->lcm);
  if (sl != 0) sl->lcm = 0;
}
