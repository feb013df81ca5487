/* VSA compliance profiles: joint compliance q_c as a function of the VSA actuator position
 * phi_c, and the inverse h_c (2.25). Both kinds are strictly increasing on [phi_min, phi_max]. */
#ifndef PCC_VSA_H
#define PCC_VSA_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PCC_VSA_EXPONENTIAL = 0, /* q_c = c0 exp(xi phi_c), (2.26)-(2.27) */
  PCC_VSA_LINEAR = 1       /* q_c = qc_min + (phi_c - phi_min) (qc_max - qc_min) / (phi_max - phi_min) */
} pcc_vsa_kind_t;

/* One joint's VSA. Set kind and the four limits, then call pcc_vsa_init to derive the constants. */
typedef struct {
  pcc_vsa_kind_t kind;
  double phi_min; /* rad */
  double phi_max; /* rad */
  double qc_min;  /* normalized compliance at phi_min, > 0 for the exponential kind */
  double qc_max;  /* normalized compliance at phi_max */
  double xi;      /* derived, exponential: ln(qc_max / qc_min) / (phi_max - phi_min) [1/rad] */
  double c0;      /* derived, exponential: qc_min exp(-xi phi_min) */
} pcc_vsa_t;

/* Checks the limits and derives xi, c0. With phi in [0, pi/2] and q_c in [0.001, 10] this gives
 * xi = ln(1e4) / (pi/2) = 5.8635 and c0 = 0.001 (the thesis rounds xi to 5.86). */
int pcc_vsa_init(pcc_vsa_t *vsa);

/* phi_c = h_c(q_c), (2.27). PCC_ERR_DOMAIN if q_c <= 0 (exponential). */
int pcc_vsa_phi(const pcc_vsa_t *vsa, double q_c, double *phi_c);
/* d h_c / d q_c, the diagonal entry of J_phi_cc (2.30). */
int pcc_vsa_dphi_dqc(const pcc_vsa_t *vsa, double q_c, double *dphi);
/* d2 h_c / d q_c2 (-1 / (xi q_c^2) exponential, 0 linear). */
int pcc_vsa_d2phi_dqc2(const pcc_vsa_t *vsa, double q_c, double *d2phi);
/* q_c(phi_c), (2.26). */
double pcc_vsa_qc(const pcc_vsa_t *vsa, double phi_c);

#ifdef __cplusplus
}
#endif

#endif /* PCC_VSA_H */
