/* Worst-case bus load of the protocol (docs/can.md, "Bus load"): the cyclic frames of every
 * tick in both directions plus every node's heartbeats (and, if asked, emergencies at their
 * inhibit limit), each frame at its longest bit stuffing, 11-bit identifiers; with bus.auth the
 * authenticated FD layout (pcc_can_secoc.h), whose frames are up to one FD length longer.
 *   classic frame of n bytes: 47 + 8 n + floor((33 + 8 n) / 4) bits (135 for n = 8)
 *   FD frame of n bytes: 34 bits at the nominal rate (SOF to BRS with up to 4 stuff bits, CRC
 *     delimiter, ACK, EOF, intermission) and, at the data rate, ESI, DLC, the data, the rest of
 *     floor((21 + 8 n) / 4) dynamic stuff bits, the stuff count and the CRC (17 bits up to 16
 *     bytes, else 21) with its fixed stuff bits (6, else 7). */
#ifndef PCC_CAN_LOAD_H
#define PCC_CAN_LOAD_H

#include "pcc_can_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double nominal_bps;     /* classic, and the FD arbitration phase; default 1e6 */
  double data_bps;        /* FD data phase (bit-rate switch); default 2e6 */
  double hb_period_s;     /* every node's heartbeat period; default 0.1; 0: none */
  double emcy_interval_s; /* every node's emergency at this interval; default 0: none */
  int auth;               /* 1: FD SYNC and STATE with freshness and MAC (12 bytes); default 0 */
} pcc_can_bus_t;

typedef struct {
  int cmd_frames, state_frames; /* cyclic frames per tick */
  int nodes;                    /* heartbeat producers: the runtime and the plant's nodes */
  double tick_bits;             /* cyclic frames of one tick, in nominal bit times */
  double frames_per_ms;         /* all frames */
  double bits_per_ms;           /* bus time per ms in nominal bit times (= bits for classic) */
  double load;                  /* fraction of the bus time */
  double frames8_per_ms;        /* bits_per_ms in worst-case 8-byte classic frames (135 bits) */
} pcc_can_load_t;

void pcc_can_bus_default(pcc_can_bus_t *bus);
/* Worst-case bits of a classic frame of len bytes (0..8); -1 otherwise. */
int pcc_can_classic_bits(int len);
/* Worst-case bits of an FD frame of a valid FD length at the nominal and at the data rate;
 * PCC_CAN_ERR_ARG for another length. */
int pcc_can_fd_bits(int len, int *nominal_bits, int *data_bits);
/* Worst-case bus time of one frame, microseconds; negative for a bad length or bus. */
double pcc_can_frame_us(int len, int fd, const pcc_can_bus_t *bus);
int pcc_can_bus_load(int n_p, double rate_hz, pcc_can_mode_t mode, const pcc_can_bus_t *bus,
                     pcc_can_load_t *out);

#ifdef __cplusplus
}
#endif

#endif /* PCC_CAN_LOAD_H */
