/* Description of a planar serial arm with a primary actuator and a VSA at every joint. Lengths
 * are normalized by the reach L, weights by the arm's total weight f_g (thesis sec. 2.5). */
#ifndef PCC_ARM_H
#define PCC_ARM_H

#include <stdint.h>

#include "pcc_types.h"
#include "pcc_vsa.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int n_joints;                          /* n_p, 1..PCC_MAX_JOINTS */
  double link_length[PCC_MAX_JOINTS];    /* l_i > 0, normalized by L */
  double link_weight[PCC_MAX_JOINTS];    /* weight of link i >= 0, normalized by f_g */
  double com_fraction[PCC_MAX_JOINTS];   /* mass centre of link i as a fraction of l_i, [0, 1] */
  int gravity_on;                        /* 0: horizontal plane, no gravity load */
  double gravity_dir_W[2];               /* unit direction of gravity in the base frame */
  double qp_min[PCC_MAX_JOINTS];         /* kinematic joint limits, rad; may be -inf / +inf */
  double qp_max[PCC_MAX_JOINTS];
  pcc_vsa_t vsa[PCC_MAX_JOINTS];         /* compliance limits are vsa[i].qc_min / qc_max */
} pcc_arm_t;

/* Validates every field and derives the VSA constants (calls pcc_vsa_init). Returns the first
 * problem found; *bad_joint (may be NULL) names its joint, -1 if not joint specific. */
int pcc_arm_init(pcc_arm_t *arm, int *bad_joint);

/* Joint limits in q order, [qp_min..., qc_min...] and [qp_max..., qc_max...]. */
void pcc_arm_q_limits(const pcc_arm_t *arm, double *q_min, double *q_max);

/* CRC-32 of the fields that define the model (not of padding), to match a plan with an arm. */
uint32_t pcc_arm_crc32(const pcc_arm_t *arm);

#ifdef __cplusplus
}
#endif

#endif /* PCC_ARM_H */
