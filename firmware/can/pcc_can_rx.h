/* Receiver of the CAN protocol for one side of the bus (docs/can.md, "Receiver"):
 * checks every frame (identifier, length, checksum, sequence counter), counts every fault,
 * assembles the cyclic frames of one tick into a whole message, and supervises the peers'
 * heartbeats.
 *   runtime role: consumes the plant's state frames, heartbeats and emergencies; a complete
 *                 state has pcc.joint_state_t's semantics, with q_c = q_c(phi_c) of the arm's
 *                 VSA, tau = (phi_p - q_p) / q_c (the spring) and q_dot by the difference to the
 *                 previous state; seq is the sample count, utime = seq period_us.
 *   plant role:   consumes the runtime's command frames, heartbeat and emergencies; a complete
 *                 command has tick = the runtime's tick count (from the counter).
 * Frames of the own direction are counted as ignored. No heap, no clock: the elapsed time comes
 * in through pcc_can_rx_process(). */
#ifndef PCC_CAN_RX_H
#define PCC_CAN_RX_H

#include <stdint.h>

#include "pcc_can_codec.h"
#include "pcc_can_e2e.h"
#include "pcc_can_secoc.h"
#include "pcc_vsa.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { PCC_CAN_ROLE_RUNTIME = 0, PCC_CAN_ROLE_PLANT = 1 } pcc_can_role_t;

/* What an accepted frame completed (pcc_can_rx_frame's non-negative results). */
typedef enum {
  PCC_CAN_RX_NONE = 0,      /* accepted or ignored; nothing complete yet */
  PCC_CAN_RX_STATE = 1,     /* rx->state is a new complete joint state */
  PCC_CAN_RX_CMD = 2,       /* rx->cmd is a new complete command */
  PCC_CAN_RX_HEARTBEAT = 3, /* rx->hb */
  PCC_CAN_RX_EMCY = 4       /* rx->emcy */
} pcc_can_rx_event_t;

typedef struct {
  pcc_can_cfg_t can;
  pcc_can_role_t role;
  int64_t period_us;       /* tick of the cyclic frames, > 0 */
  int64_t hb_timeout_us;   /* a peer silent this long after a heartbeat is a fault; 0: off */
  pcc_vsa_t vsa[PCC_MAX_JOINTS]; /* runtime role: every joint's VSA, pcc_vsa_init() done */
  /* can.auth = 1: the peer's SYNC or STATE must verify (pcc_can_secoc.h) */
  pcc_can_secoc_t secoc;   /* the MAC function, required with can.auth */
  uint64_t fv_start;       /* freshness reference before the first frame: frames need more */
  uint64_t fv_window;      /* accepted step of the freshness, 1..2^32; 0: 2^31 */
} pcc_can_rx_cfg_t;

/* Fault counters. hold counts the faults that should lead the runtime's supervisor to HOLD:
 * bad_dlc, bad_crc, repeated, reordered, mixed, hb_timeout, peer_fault and emcy. The others
 * are counted only: an unknown identifier belongs to another device, a lost frame leaves its
 * tick without a fresh message (stale-state detection acts on that), resync follows a
 * silence that was stale already, and an authentication refusal (auth_mac, auth_fresh) is
 * never applied and leaves the state to go stale: a forger must not stop the arm by it. */
typedef struct {
  int64_t accepted;    /* frames that passed every check */
  int64_t ignored;     /* valid frames of the own direction */
  int64_t unknown_id;
  int64_t bad_dlc;     /* known identifier, wrong length or classic/FD format */
  int64_t bad_crc;
  int64_t repeated;
  int64_t reordered;
  int64_t lost;        /* frames missing in the counter sequences */
  int64_t mixed;       /* cyclic frame of another tick than the one being assembled */
  int64_t incomplete;  /* ticks given up before all their frames arrived */
  int64_t resync;      /* sequences restarted after more than M/2 silent ticks */
  int64_t hb_timeout;  /* peers whose heartbeats stopped */
  int64_t peer_fault;  /* peers whose heartbeat left (NMT operational, state INIT or RUN) */
  int64_t emcy;        /* emergencies other than error reset */
  int64_t auth_mac;    /* authenticated frames whose MAC differs (forged, another key) */
  int64_t auth_fresh;  /* authenticated frames replayed, older or beyond the window */
  int64_t hold;
} pcc_can_rx_stats_t;

typedef struct {
  pcc_can_seq_t hb_seq, emcy_seq;
  uint8_t hb_seen, hb_healthy, hb_timed_out;
  int64_t hb_age_us;
} pcc_can_peer_t;

typedef struct {
  pcc_can_rx_cfg_t cfg;
  pcc_can_peer_t peer[PCC_MAX_JOINTS];
  pcc_can_seq_t seq[PCC_CAN_MAX_FRAMES];   /* per cyclic frame (block or joint) */
  int64_t seq_age_us[PCC_CAN_MAX_FRAMES];
  /* the tick being assembled */
  uint8_t asm_active, asm_counter;
  uint16_t asm_have;
  double asm_q_p[PCC_MAX_JOINTS], asm_phi_p[PCC_MAX_JOINTS], asm_phi_c[PCC_MAX_JOINTS];
  /* the last complete tick */
  uint8_t have_last, last_counter;
  int64_t sample, since_us;
  double last_q[PCC_MAX_Q];
  uint64_t fv_last;    /* freshness of the last authenticated frame accepted */
  /* results */
  pcc_can_state_t state;
  pcc_can_cmd_t cmd;
  pcc_can_heartbeat_t hb;
  pcc_can_emcy_t emcy;
  pcc_can_rx_stats_t stats;
} pcc_can_rx_t;

int pcc_can_rx_init(pcc_can_rx_t *rx, const pcc_can_rx_cfg_t *cfg);
/* One received frame: a pcc_can_rx_event_t, or a negative pcc_can_err_t when it was refused
 * (every refusal is counted in rx->stats). */
int pcc_can_rx_frame(pcc_can_rx_t *rx, const pcc_can_frame_t *f);
/* Advances the receiver's time by dt_us (once per tick); returns the heartbeat timeouts. */
int pcc_can_rx_process(pcc_can_rx_t *rx, int64_t dt_us);

#ifdef __cplusplus
}
#endif

#endif /* PCC_CAN_RX_H */
