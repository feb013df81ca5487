/* Reads a plan LCM log into a plan store (at init; the LCM log reader allocates). */
#ifndef PCC_PLAN_FILE_H
#define PCC_PLAN_FILE_H

#include "pcc_plan_sign.h"
#include "pcc_plan_store.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Header on PCC_PLAN_HEADER, then (a signed plan) its PCC_PLAN_SIGNATURE, then the knots on
 * PCC_PLAN_KNOT; anything else is refused. A signature is not checked here (see below).
 * On failure st->why holds the one-line reason. */
int pcc_plan_file_load(pcc_plan_store_t *st, const char *path);

/* The same, every event checked by verify first (initialized with the trusted keys,
 * pcc_plan_sign.h): an unsigned plan, an untrusted signer or any changed byte is refused with
 * PCC_RT_ERR_AUTH before the knot reaches the store. */
int pcc_plan_file_load_verified(pcc_plan_store_t *st, const char *path, pcc_plan_verify_t *verify);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_FILE_H */
