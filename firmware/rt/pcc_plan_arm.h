/* The arm block of a plan header (format 4): the planner writes every field pcc_arm_crc32
 * covers, so a runtime whose arm differs from the plan's can name the field, not only the CRC.
 * The plan store decides by name and CRC alone; the host's plan loaders (file, stream) add the
 * field to its refusal. Not part of the microcontroller images, whose plan is linked in. */
#ifndef PCC_PLAN_ARM_H
#define PCC_PLAN_ARM_H

#include "pcc_arm.h"
#include "pcc_plan_header_t.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sets the header's arm_name (name cut to 31 characters), arm_crc32, n_joints and arm block from
 * arm. */
void pcc_plan_header_set_arm(pcc_plan_header_t *h, const pcc_arm_t *arm, const char *name);

/* The header's arm block as an arm of h->n_joints joints (1..PCC_MAX_JOINTS, else
 * PCC_RT_ERR_DIMS), its derived VSA constants not set. */
int pcc_plan_header_arm(const pcc_plan_header_t *h, pcc_arm_t *arm);

/* PCC_RT_OK when the plan was made for this arm: its arm block matches its own arm_crc32 (else
 * PCC_RT_ERR_CRC, a damaged header), equals arm field by field and the names agree (else
 * PCC_RT_ERR_ARM). why (cap bytes) gets the first difference, e.g. "link 2 length: plan 0.43,
 * arm file 0.44", or "the same parameters, another name". */
int pcc_plan_header_check_arm(const pcc_plan_header_t *h, const pcc_arm_t *arm, const char *name,
                              char *why, int cap);

/* After the plan store refused the LCM-encoded header buf (len bytes) with PCC_RT_ERR_ARM: appends
 * ": " and the first difference to why (cap bytes, NUL-terminated), if the header decodes. */
void pcc_plan_arm_explain(char *why, int cap, const void *buf, int len, const pcc_arm_t *arm, const char *name);

#ifdef __cplusplus
}
#endif

#endif /* PCC_PLAN_ARM_H */
