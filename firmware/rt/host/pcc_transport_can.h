/* SocketCAN backend of the transport table (docs/can.md, "Transport"). The runtime's LCM-encoded
 * messages are carried as the CAN protocol's frames:
 *   send(PCC_ACTUATOR_CMD)  the pcc.actuator_cmd_t's tick and phi as the command frames, SYNC first
 *   send(PCC_RT_STATUS)     the runtime's heartbeat (supervisor state, reason) every hb_period_us
 *                           of the status's utime and at once when state or reason change
 *   poll()                  at most PCC_CAN_POLL_FRAMES frames into the receiver (pcc_can_rx);
 *                           every complete state is delivered as a pcc.joint_state_t on
 *                           PCC_CH_JOINT_STATE; the receiver's time advances one period per poll
 * poll() returns a negative pcc_rt_err_t (which the runtime counts as a bad frame: HOLD) when, in
 * this call, the receiver counted a fault that docs/can.md marks HOLD (bad length, checksum,
 * repeated, reordered, mixed, heartbeat timeout, peer fault, emergency), a read failed, or the
 * controller is bus-off or error passive. Bus-off lasts until an error frame reports the
 * controller restarted (CAN_ERR_RESTARTED), error passive until error active again
 * (CAN_ERR_CRTL_ACTIVE) or a restart; a controller that never comes back keeps the runtime in
 * HOLD and, after the supervisor's fault_ticks, FAULT. send() never blocks: a full transmit
 * queue (EAGAIN, ENOBUFS) drops the frame and counts it; any other write error is
 * PCC_RT_ERR_IO. No heap; every buffer is in the context.
 * With a key (pcc_transport_can_set_key, CAN FD only) the SYNC carries freshness and a truncated
 * HMAC-SHA256 (libsodium) and only states that verify are delivered; forged, replayed and stale
 * ones are counted (auth_refused) and, like lost frames, do not HOLD by themselves. */
#ifndef PCC_TRANSPORT_CAN_H
#define PCC_TRANSPORT_CAN_H

#include <stdint.h>

#include "pcc_arm.h"
#include "pcc_can_rx.h"
#include "pcc_can_secoc.h"
#include "pcc_can_socket.h"
#include "pcc_transport.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_CAN_POLL_FRAMES = 64 };

/* Opens the link's descriptor: SocketCAN by default (pcc_can_socket_open); tests hand in one
 * end of a socketpair. Returns the descriptor or -errno. */
typedef int (*pcc_can_open_fn)(void *user, const char *iface, pcc_can_mode_t mode, pcc_can_role_t role);

/* Every fault and every frame, counted. */
typedef struct {
  int64_t frames_tx, frames_rx;   /* frames written, protocol frames read */
  int64_t tx_drop;                /* frames dropped by a full transmit queue */
  int64_t tx_err;                 /* writes that failed otherwise */
  int64_t rx_err;                 /* reads that failed */
  int64_t encode_err;             /* commands the codec refused (range, non-finite) */
  int64_t heartbeats_tx;
  int64_t states;                 /* complete states delivered */
  int64_t err_frames;             /* error frames received */
  int64_t bus_off, err_passive;   /* error frames reporting bus-off / error passive */
  int64_t restarted;              /* error frames reporting a restart or error active */
  int64_t other_frames;           /* extended, remote or short frames */
  int64_t hold_polls;             /* polls that returned a HOLD fault */
  int64_t auth_refused;           /* frames refused by MAC or freshness (rx.stats.auth_*) */
} pcc_can_link_stats_t;

/* Freshness source of the authenticated frames, microseconds; default CLOCK_REALTIME. */
typedef uint64_t (*pcc_can_fv_clock_fn)(void *user);

typedef struct {
  /* set by pcc_transport_can_init, may be changed before open() */
  pcc_can_rx_cfg_t rx_cfg;
  int64_t hb_period_us;          /* default 100000 */
  pcc_can_open_fn open_fn;       /* default: SocketCAN */
  void *open_user;
  pcc_can_fv_clock_fn fv_clock;  /* default: CLOCK_REALTIME in microseconds */
  void *fv_clock_user;
  /* set by pcc_transport_can_set_key */
  uint8_t key[PCC_CAN_SECOC_KEY_LEN];
  const char *key_error;         /* why set_key refused, for the command line */
  uint64_t fv_next;              /* the next freshness value at least */
  /* state */
  int fd;
  int open_errno;                /* errno of a failed open() */
  uint8_t bus_off, passive;      /* the controller's reported state */
  pcc_can_rx_t rx;
  int64_t last_hold;
  unsigned hb_counter;
  int hb_sent, hb_state, hb_reason;
  int64_t hb_utime;
  pcc_can_link_stats_t stats;
  pcc_can_errframe_t last_err;
  pcc_can_frame_t frames[PCC_CAN_MAX_FRAMES];
  uint8_t buf[PCC_TRANSPORT_MAX_FRAME];
} pcc_transport_can_t;

/* Runtime role for an arm at period_us: classic or FD, the arm's n_p and VSA profiles,
 * heartbeat timeout 250 ms, heartbeat period 100 ms, SocketCAN. */
int pcc_transport_can_init(pcc_transport_can_t *t, const pcc_arm_t *arm, pcc_can_mode_t mode, int64_t period_us);

/* Authenticates the link with the 32-byte shared key (HMAC-SHA256 truncated to 8 bytes,
 * docs/can.md "Security"): the SYNC sent with freshness max(last + 1, clock) and MAC, the state
 * accepted only if it verifies. Call after init, before open(). PCC_RT_ERR_ARG with t->key_error
 * set when the link is classic CAN (8-byte frames have no room for a MAC), the arm has more
 * than 6 joints (no room in 64 bytes), it is open already, or an argument is NULL;
 * PCC_RT_ERR_IO if libsodium does not initialise. */
int pcc_transport_can_set_key(pcc_transport_can_t *t, const uint8_t key[PCC_CAN_SECOC_KEY_LEN]);

/* The receiver's freshness reference at open(): the clock minus this (2^30 us, 17.9 min), so a
 * peer whose clock is at most that far off is accepted from its first frame. */
uint64_t pcc_transport_can_fv_skew_us(void);

/* ctx is a pcc_transport_can_t; open()'s url is the interface name (e.g. vcan0). */
extern const pcc_transport_ops_t pcc_transport_can_ops;

#ifdef __cplusplus
}
#endif

#endif /* PCC_TRANSPORT_CAN_H */
