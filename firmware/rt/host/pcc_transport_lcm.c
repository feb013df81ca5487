#include <lcm/lcm.h>

#include "pcc_transport_lcm.h"

static void on_frame(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  pcc_transport_lcm_t *t = (pcc_transport_lcm_t *)user;
  int len = (int)rbuf->data_size;
  if (t->auth != 0) {
    len = pcc_msg_auth_open(t->auth, channel, rbuf->data, len, pcc_msg_auth_now_us());
    if (len < 0) return; /* counted in t->auth */
  }
  t->delivered++;
  if (t->deliver) t->deliver(t->user, channel, rbuf->data, len);
}

static int lcm_open(void *ctx, const char *url) {
  pcc_transport_lcm_t *t = (pcc_transport_lcm_t *)ctx;
  if (t == 0) return PCC_RT_ERR_ARG;
  t->lcm = lcm_create(url);
  if (t->lcm == 0) return PCC_RT_ERR_IO;
  if (lcm_subscribe(t->lcm, PCC_CH_JOINT_STATE, on_frame, t) == 0 ||
      lcm_subscribe(t->lcm, PCC_CH_TASK_OFFSET, on_frame, t) == 0) {
    lcm_destroy(t->lcm);
    t->lcm = 0;
    return PCC_RT_ERR_IO;
  }
  return PCC_RT_OK;
}

static int lcm_poll(void *ctx, pcc_transport_deliver_fn deliver, void *user) {
  pcc_transport_lcm_t *t = (pcc_transport_lcm_t *)ctx;
  if (t == 0 || t->lcm == 0) return PCC_RT_ERR_ARG;
  t->deliver = deliver;
  t->user = user;
  t->delivered = 0;
  for (int i = 0; i < PCC_TRANSPORT_MAX_POLL; ++i) {
    const int r = lcm_handle_timeout(t->lcm, 0);
    if (r < 0) return PCC_RT_ERR_IO;
    if (r == 0) break;
  }
  t->deliver = 0;
  return t->delivered;
}

static int lcm_send(void *ctx, const char *channel, const void *buf, int len) {
  pcc_transport_lcm_t *t = (pcc_transport_lcm_t *)ctx;
  if (t == 0 || t->lcm == 0 || buf == 0 || len < 0) return PCC_RT_ERR_ARG;
  if (t->auth != 0) {
    len = pcc_msg_auth_seal(t->auth, channel, buf, len, pcc_msg_auth_now_us(), t->sealed, (int)sizeof t->sealed);
    if (len < 0) return PCC_RT_ERR_ARG;
    buf = t->sealed;
  }
  return lcm_publish(t->lcm, channel, buf, (unsigned)len) == 0 ? PCC_RT_OK : PCC_RT_ERR_IO;
}

static void lcm_close(void *ctx) {
  pcc_transport_lcm_t *t = (pcc_transport_lcm_t *)ctx;
  if (t && t->lcm) lcm_destroy(t->lcm);
  if (t) t->lcm = 0;
}

const pcc_transport_ops_t pcc_transport_lcm_ops = {"lcm", lcm_open, lcm_poll, lcm_send, lcm_close};
