#include "pcc_can_types.h"

const char *pcc_can_strerror(int err) {
  switch (err) {
    case PCC_CAN_OK: return "ok";
    case PCC_CAN_ERR_ARG: return "bad argument";
    case PCC_CAN_ERR_RANGE: return "value outside the field's range";
    case PCC_CAN_ERR_NONFINITE: return "non-finite value";
    case PCC_CAN_ERR_ID: return "unknown identifier";
    case PCC_CAN_ERR_DLC: return "wrong length or format";
    case PCC_CAN_ERR_CRC: return "checksum mismatch";
    case PCC_CAN_ERR_REPEATED: return "repeated frame";
    case PCC_CAN_ERR_REORDERED: return "reordered frame";
    case PCC_CAN_ERR_MIXED: return "frame of another tick";
    case PCC_CAN_ERR_MAC: return "authentication failed";
    case PCC_CAN_ERR_FRESHNESS: return "replayed or stale frame";
    default: return "unknown error";
  }
}
