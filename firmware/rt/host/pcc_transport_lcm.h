/* LCM transport (host): the runtime's frames published and received with liblcm on the
 * channels of pcc_channels.h (subscribes PCC_JOINT_STATE and PCC_TASK_OFFSET). With auth set
 * (pcc_msg_auth.h) every frame sent is sealed and every frame received must open: one that
 * does not is counted in auth->refused and never delivered, so a stream of forgeries is, to
 * the runtime, silence. */
#ifndef PCC_TRANSPORT_LCM_H
#define PCC_TRANSPORT_LCM_H

#include "pcc_msg_auth.h"
#include "pcc_transport.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ctx of pcc_transport_lcm_ops; open's url is the LCM provider URL (NULL: LCM's default). */
struct _lcm_t;
typedef struct {
  struct _lcm_t *lcm;
  pcc_transport_deliver_fn deliver;
  void *user;
  int delivered;
  pcc_msg_auth_t *auth;  /* NULL: plain LCM */
  uint8_t sealed[PCC_TRANSPORT_MAX_FRAME + PCC_AUTH_TRAILER_LEN];
} pcc_transport_lcm_t;
extern const pcc_transport_ops_t pcc_transport_lcm_ops;

#ifdef __cplusplus
}
#endif

#endif /* PCC_TRANSPORT_LCM_H */
