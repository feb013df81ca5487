/* The CAN protocol of pcc (docs/can.md, can/pcc.dbc, can/pcc_fd.dbc): frame, identifiers,
 * modes, the decoded messages and the error enum shared by the codec, the receiver and the
 * bus-load model. Freestanding: fixed sizes, no heap, no I/O.
 *
 * Nodes: the runtime is node PCC_CAN_NODE_RT. On classic CAN every joint drive is a node
 * (1..n_p) and sends its own state frame; on CAN FD one arm controller (node PCC_CAN_NODE_ARM)
 * sends the state of all joints in one frame. The runtime's SYNC frame marks the tick and
 * carries the command (classic: the first block, FD: all of it). */
#ifndef PCC_CAN_TYPES_H
#define PCC_CAN_TYPES_H

#include <stdint.h>

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PCC_CAN_CLASSIC = 0, /* 8-byte frames at 1 Mbit/s, one state frame per joint */
  PCC_CAN_FD = 1       /* one FD frame per direction and tick */
} pcc_can_mode_t;

enum {
  PCC_CAN_ID_SYNC = 0x080,      /* runtime: tick marker and command (block 0) */
  PCC_CAN_ID_EMCY = 0x080,      /* + node: emergency */
  PCC_CAN_ID_STATE = 0x180,     /* + node: joint state (classic: node = joint; FD: the arm) */
  PCC_CAN_ID_CMD = 0x200,       /* + block (classic, block 1..5): further command blocks */
  PCC_CAN_ID_HEARTBEAT = 0x700, /* + node: heartbeat */
  PCC_CAN_NODE_RT = 0x7F,       /* the runtime */
  PCC_CAN_NODE_ARM = 1,         /* FD: the arm controller */

  PCC_CAN_FLAG_BRS = 0x01, /* FD bit-rate switch (SocketCAN CANFD_BRS) */
  PCC_CAN_FLAG_FD = 0x04,  /* FD frame (SocketCAN CANFD_FDF) */

  PCC_CAN_MAX_LEN = 64,
  PCC_CAN_JOINTS_PER_BLOCK = 3,                            /* classic command block */
  PCC_CAN_MAX_BLOCKS = 2 * ((PCC_MAX_JOINTS + 2) / 3),     /* 6 for 8 joints */
  PCC_CAN_MAX_FRAMES = PCC_MAX_JOINTS > PCC_CAN_MAX_BLOCKS ? PCC_MAX_JOINTS : PCC_CAN_MAX_BLOCKS
};

/* Mirrors SocketCAN's struct canfd_frame (id without flags, len in bytes). */
typedef struct {
  uint32_t id;  /* 11-bit identifier */
  uint8_t len;  /* classic 0..8; FD 0..8, 12, 16, 20, 24, 32, 48, 64 */
  uint8_t flags;
  uint8_t data[PCC_CAN_MAX_LEN];
} pcc_can_frame_t;

/* The part of pcc.actuator_cmd_t that travels: phi = [phi_p; phi_c] of n_q = 2 n_p entries. */
typedef struct {
  int64_t tick;
  int32_t n_q;
  double phi[PCC_MAX_Q];
} pcc_can_cmd_t;

/* pcc.joint_state_t's fields. On the wire: q_p, phi_p, phi_c; the receiver derives the rest. */
typedef struct {
  int64_t utime;
  int64_t seq;
  int32_t n_q;
  double q[PCC_MAX_Q];     /* [q_p; q_c] */
  double q_dot[PCC_MAX_Q];
  double phi[PCC_MAX_Q];   /* [phi_p; phi_c] */
  double tau[PCC_MAX_JOINTS];
} pcc_can_state_t;

/* CANopen NMT states carried by the heartbeat. */
typedef enum {
  PCC_CAN_NMT_BOOTUP = 0x00,
  PCC_CAN_NMT_STOPPED = 0x04,
  PCC_CAN_NMT_OPERATIONAL = 0x05,
  PCC_CAN_NMT_PREOPERATIONAL = 0x7F
} pcc_can_nmt_t;

typedef struct {
  uint8_t node;
  uint8_t nmt;     /* pcc_can_nmt_t */
  uint8_t state;   /* supervisor (drive) state, pcc.rt_status_t STATE_*: 0..15 */
  uint8_t reason;  /* supervisor reason (pcc_sup_reason_t), 0 none */
} pcc_can_heartbeat_t;

/* Emergency error codes (CANopen where one fits, 0xFFxx specific to pcc). */
enum {
  PCC_CAN_EMCY_RESET = 0x0000,          /* the node's errors are cleared */
  PCC_CAN_EMCY_GENERIC = 0x1000,
  PCC_CAN_EMCY_CURRENT = 0x2310,        /* motor over-current */
  PCC_CAN_EMCY_TEMPERATURE = 0x4210,
  PCC_CAN_EMCY_HARDWARE = 0x5000,
  PCC_CAN_EMCY_SENSOR = 0x7305,         /* position sensor */
  PCC_CAN_EMCY_CAN_OVERRUN = 0x8110,    /* frames lost in the receive queue */
  PCC_CAN_EMCY_HEARTBEAT = 0x8130,      /* a peer's heartbeat timed out */
  PCC_CAN_EMCY_LENGTH = 0x8210,         /* frame of wrong length */
  PCC_CAN_EMCY_FOLLOWING = 0x8611,      /* position does not follow the command */
  PCC_CAN_EMCY_RANGE = 0xFF01,          /* command outside the actuator's range */
  PCC_CAN_EMCY_CHECKSUM = 0xFF02,       /* frames with a bad checksum */
  PCC_CAN_EMCY_SEQUENCE = 0xFF03        /* repeated, reordered or mixed frames */
};

typedef struct {
  uint8_t node;
  uint8_t joint;     /* 1..n_p, 0 for the node as a whole */
  uint16_t code;     /* PCC_CAN_EMCY_* */
  uint8_t reg;       /* CANopen error register (object 0x1001) */
  uint16_t info;     /* code specific */
} pcc_can_emcy_t;

typedef enum {
  PCC_CAN_MSG_CMD = 1,
  PCC_CAN_MSG_STATE = 2,
  PCC_CAN_MSG_HEARTBEAT = 3,
  PCC_CAN_MSG_EMCY = 4
} pcc_can_msg_kind_t;

/* One decoded frame. Bit j of a mask: the frame carries that value of joint j + 1. */
typedef struct {
  pcc_can_msg_kind_t kind;
  uint8_t node;      /* producer */
  uint8_t counter;   /* sequence counter: 4 bits classic, 8 bits FD */
  uint8_t part;      /* cyclic frames: block (command) or joint - 1 (classic state); FD 0 */
  uint16_t mask_q, mask_p, mask_c;
  double q_p[PCC_MAX_JOINTS];
  double phi_p[PCC_MAX_JOINTS];
  double phi_c[PCC_MAX_JOINTS];
  pcc_can_heartbeat_t hb;
  pcc_can_emcy_t emcy;
} pcc_can_msg_t;

/* 0 is success, a negative value says why a value or frame was refused. */
typedef enum {
  PCC_CAN_OK = 0,
  PCC_CAN_ERR_ARG = -1,       /* NULL, dimension or field outside its documented range */
  PCC_CAN_ERR_RANGE = -2,     /* a value outside the wire range: refused, never wrapped */
  PCC_CAN_ERR_NONFINITE = -3, /* NaN or inf */
  PCC_CAN_ERR_ID = -4,        /* identifier not used by this arm's protocol */
  PCC_CAN_ERR_DLC = -5,       /* wrong length or classic/FD format for the identifier */
  PCC_CAN_ERR_CRC = -6,       /* checksum differs */
  PCC_CAN_ERR_REPEATED = -7,  /* same counter as the last frame of this identifier */
  PCC_CAN_ERR_REORDERED = -8, /* counter older than the last frame of this identifier */
  PCC_CAN_ERR_MIXED = -9,     /* cyclic frame of another tick than the one being assembled */
  PCC_CAN_ERR_MAC = -10,      /* authenticated frame whose MAC differs: forged or another key */
  PCC_CAN_ERR_FRESHNESS = -11 /* authenticated frame replayed, older or beyond the window */
} pcc_can_err_t;

const char *pcc_can_strerror(int err);

/* Which frames an arm uses: the mode and the number of joints (1..PCC_MAX_JOINTS). auth = 1
 * (FD only, n_p <= 6): SYNC and STATE carry freshness and MAC (pcc_can_secoc.h). */
typedef struct {
  pcc_can_mode_t mode;
  int n_p;
  int auth;
} pcc_can_cfg_t;

/* Counter modulus: 16 classic, 256 FD. */
static inline unsigned pcc_can_counter_mod(pcc_can_mode_t mode) {
  return mode == PCC_CAN_FD ? 256u : 16u;
}

#ifdef __cplusplus
}
#endif

#endif /* PCC_CAN_TYPES_H */
