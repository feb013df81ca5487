#include "pcc_vsa.h"

#include <math.h>

int pcc_vsa_init(pcc_vsa_t *vsa) {
  if (vsa == 0) return PCC_ERR_ARG;
  if (!isfinite(vsa->phi_min) || !isfinite(vsa->phi_max) || !isfinite(vsa->qc_min) ||
      !isfinite(vsa->qc_max)) {
    return PCC_ERR_NONFINITE;
  }
  if (!(vsa->phi_max > vsa->phi_min) || !(vsa->qc_max > vsa->qc_min)) return PCC_ERR_ARG;
  switch (vsa->kind) {
    case PCC_VSA_EXPONENTIAL:
      if (!(vsa->qc_min > 0.0)) return PCC_ERR_DOMAIN;
      vsa->xi = log(vsa->qc_max / vsa->qc_min) / (vsa->phi_max - vsa->phi_min);
      vsa->c0 = vsa->qc_min * exp(-vsa->xi * vsa->phi_min);
      return PCC_OK;
    case PCC_VSA_LINEAR:
      vsa->xi = 0.0;
      vsa->c0 = 0.0;
      return PCC_OK;
    default:
      return PCC_ERR_ARG;
  }
}

int pcc_vsa_phi(const pcc_vsa_t *vsa, double q_c, double *phi_c) {
  if (!isfinite(q_c)) return PCC_ERR_NONFINITE;
  if (vsa->kind == PCC_VSA_EXPONENTIAL) {
    if (!(q_c > 0.0)) return PCC_ERR_DOMAIN;
    *phi_c = log(q_c / vsa->c0) / vsa->xi;
  } else {
    *phi_c = vsa->phi_min +
             (q_c - vsa->qc_min) * (vsa->phi_max - vsa->phi_min) / (vsa->qc_max - vsa->qc_min);
  }
  return PCC_OK;
}

int pcc_vsa_dphi_dqc(const pcc_vsa_t *vsa, double q_c, double *dphi) {
  if (!isfinite(q_c)) return PCC_ERR_NONFINITE;
  if (vsa->kind == PCC_VSA_EXPONENTIAL) {
    if (!(q_c > 0.0)) return PCC_ERR_DOMAIN;
    *dphi = 1.0 / (vsa->xi * q_c);
  } else {
    *dphi = (vsa->phi_max - vsa->phi_min) / (vsa->qc_max - vsa->qc_min);
  }
  return PCC_OK;
}

int pcc_vsa_d2phi_dqc2(const pcc_vsa_t *vsa, double q_c, double *d2phi) {
  if (!isfinite(q_c)) return PCC_ERR_NONFINITE;
  if (vsa->kind == PCC_VSA_EXPONENTIAL) {
    if (!(q_c > 0.0)) return PCC_ERR_DOMAIN;
    *d2phi = -1.0 / (vsa->xi * q_c * q_c);
  } else {
    *d2phi = 0.0;
  }
  return PCC_OK;
}

double pcc_vsa_qc(const pcc_vsa_t *vsa, double phi_c) {
  if (vsa->kind == PCC_VSA_EXPONENTIAL) return vsa->c0 * exp(vsa->xi * phi_c);
  return vsa->qc_min +
         (phi_c - vsa->phi_min) * (vsa->qc_max - vsa->qc_min) / (vsa->phi_max - vsa->phi_min);
}
