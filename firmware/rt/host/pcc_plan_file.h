/* Reads a plan LCM log into a plan store (at init; the LCM log reader allocates). */
#ifndef PCC_PLAN_FILE_H
#define PCC_PLAN_FILE_H

#include "pcc_plan_store.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Header on PCC_PLAN_HEADER, then the knots on PCC_PLAN_KNOT; anything else is refused.
 * On failure st->why holds the one-line reason. */
int pcc_plan_file_load(pcc_plan_store_t *st, const char *path);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_FILE_H */
