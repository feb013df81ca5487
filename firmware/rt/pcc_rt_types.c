#include "pcc_rt_types.h"

const char *pcc_rt_strerror(int err) {
  switch (err) {
    case PCC_RT_OK: return "ok";
    case PCC_RT_ERR_ARG: return "bad argument";
    case PCC_RT_ERR_ORDER: return "call out of order";
    case PCC_RT_ERR_DECODE: return "message does not decode";
    case PCC_RT_ERR_VERSION: return "format version differs";
    case PCC_RT_ERR_DIMS: return "dimensions differ";
    case PCC_RT_ERR_ARM: return "arm differs";
    case PCC_RT_ERR_RATE: return "plan tick differs from the runtime tick";
    case PCC_RT_ERR_FULL: return "plan larger than the store";
    case PCC_RT_ERR_GAP: return "gap in the knots";
    case PCC_RT_ERR_NONFINITE: return "non-finite value";
    case PCC_RT_ERR_TRUNCATED: return "truncated";
    case PCC_RT_ERR_CRC: return "CRC mismatch";
    case PCC_RT_ERR_CORE: return "model core error";
    case PCC_RT_ERR_IO: return "transport error";
    case PCC_RT_ERR_DRY: return "streamed plan not there yet";
    case PCC_RT_ERR_AUTH: return "signature refused";
    default: return "unknown error";
  }
}

char *pcc_rt_printable(char *dst, int cap, const char *src, int max) {
  int n = 0;
  for (; n + 1 < cap && n < max && src[n] != '\0'; ++n) {
    const unsigned char c = (unsigned char)src[n];
    dst[n] = c >= 0x20 && c < 0x7f ? (char)c : '?';
  }
  dst[n] = '\0';
  return dst;
}
