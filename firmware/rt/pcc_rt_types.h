/* Error codes and fixed sizes shared by the runtime modules (plan store, tick, supervisor,
 * transports). Every module is one struct with x_init() and, where it runs per tick,
 * x_process(x, dt_us); elapsed time is passed in, no module reads a clock. */
#ifndef PCC_RT_TYPES_H
#define PCC_RT_TYPES_H

#include <stdint.h>

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One error enum for the runtime: 0 is success, a negative value says why not. */
typedef enum {
  PCC_RT_OK = 0,
  PCC_RT_ERR_ARG = -1,       /* NULL, dimension or value outside the documented range */
  PCC_RT_ERR_ORDER = -2,     /* call out of order (knot before header, play before finish) */
  PCC_RT_ERR_DECODE = -3,    /* a message does not decode as its LCM type */
  PCC_RT_ERR_VERSION = -4,   /* plan format version differs */
  PCC_RT_ERR_DIMS = -5,      /* dimensions differ from the runtime's arm */
  PCC_RT_ERR_ARM = -6,       /* arm name or arm CRC differs from the runtime's arm */
  PCC_RT_ERR_RATE = -7,      /* the plan's tick differs from the runtime tick */
  PCC_RT_ERR_FULL = -8,      /* plan larger than the store */
  PCC_RT_ERR_GAP = -9,       /* knot index not the next one, or s not increasing */
  PCC_RT_ERR_NONFINITE = -10,/* NaN or inf in a value */
  PCC_RT_ERR_TRUNCATED = -11,/* fewer knots than the header announces */
  PCC_RT_ERR_CRC = -12,      /* CRC of a knot, or over the knots, differs */
  PCC_RT_ERR_CORE = -13,     /* the model core refused (see the tick's core_err) */
  PCC_RT_ERR_IO = -14,       /* transport could not send or receive */
  PCC_RT_ERR_DRY = -15,      /* a streamed plan has not arrived as far as the tick */
  PCC_RT_ERR_AUTH = -16      /* a plan's signature, or a message's authentication, refused */
} pcc_rt_err_t;

/* Short name of an error code, for one-line messages. */
const char *pcc_rt_strerror(int err);

/* Copies at most max bytes of src (up to its NUL) to dst (cap > 0, always terminated), each
 * byte outside printable ASCII as '?': names taken from a message or a file go into one-line
 * reasons. Returns dst. */
char *pcc_rt_printable(char *dst, int cap, const char *src, int max);

/* Bit mask helper for saturation / clamp sets (PCC_MAX_Q <= 32). */
static inline uint32_t pcc_rt_bit(int i) { return (uint32_t)1u << i; }

#ifdef __cplusplus
}
#endif

#endif /* PCC_RT_TYPES_H */
