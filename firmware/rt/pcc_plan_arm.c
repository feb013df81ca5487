#include "pcc_plan_arm.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pcc_rt_types.h"

void pcc_plan_header_set_arm(pcc_plan_header_t *h, const pcc_arm_t *arm, const char *name) {
  memset(h->arm_name, 0, sizeof h->arm_name);
  const size_t len = strlen(name);
  memcpy(h->arm_name, name, len < sizeof h->arm_name ? len : sizeof h->arm_name - 1u);
  h->arm_crc32 = (int32_t)pcc_arm_crc32(arm);
  h->n_joints = arm->n_joints;
  h->arm_gravity_on = arm->gravity_on ? 1 : 0;
  for (int k = 0; k < 2; ++k) h->arm_gravity_dir[k] = arm->gravity_on ? arm->gravity_dir_W[k] : 0.0;
  for (int i = 0; i < PCC_MAX_JOINTS; ++i) {
    const int on = i < arm->n_joints;
    h->arm_link_length[i] = on ? arm->link_length[i] : 0.0;
    h->arm_link_weight[i] = on ? arm->link_weight[i] : 0.0;
    h->arm_com_fraction[i] = on ? arm->com_fraction[i] : 0.0;
    h->arm_qp_min[i] = on ? arm->qp_min[i] : 0.0;
    h->arm_qp_max[i] = on ? arm->qp_max[i] : 0.0;
    h->arm_vsa_kind[i] = on ? (int8_t)arm->vsa[i].kind : 0;
    h->arm_phi_min[i] = on ? arm->vsa[i].phi_min : 0.0;
    h->arm_phi_max[i] = on ? arm->vsa[i].phi_max : 0.0;
    h->arm_qc_min[i] = on ? arm->vsa[i].qc_min : 0.0;
    h->arm_qc_max[i] = on ? arm->vsa[i].qc_max : 0.0;
  }
}

int pcc_plan_header_arm(const pcc_plan_header_t *h, pcc_arm_t *arm) {
  memset(arm, 0, sizeof *arm);
  if (h->n_joints < 1 || h->n_joints > PCC_MAX_JOINTS) return PCC_RT_ERR_DIMS;
  arm->n_joints = h->n_joints;
  arm->gravity_on = h->arm_gravity_on ? 1 : 0;
  arm->gravity_dir_W[0] = h->arm_gravity_dir[0];
  arm->gravity_dir_W[1] = h->arm_gravity_dir[1];
  for (int i = 0; i < arm->n_joints; ++i) {
    arm->link_length[i] = h->arm_link_length[i];
    arm->link_weight[i] = h->arm_link_weight[i];
    arm->com_fraction[i] = h->arm_com_fraction[i];
    arm->qp_min[i] = h->arm_qp_min[i];
    arm->qp_max[i] = h->arm_qp_max[i];
    arm->vsa[i].kind = h->arm_vsa_kind[i] == 1 ? PCC_VSA_LINEAR : PCC_VSA_EXPONENTIAL;
    arm->vsa[i].phi_min = h->arm_phi_min[i];
    arm->vsa[i].phi_max = h->arm_phi_max[i];
    arm->vsa[i].qc_min = h->arm_qc_min[i];
    arm->vsa[i].qc_max = h->arm_qc_max[i];
  }
  return PCC_RT_OK;
}

/* Bit for bit, as the CRC sees them: -0 differs from 0; a NaN (never in an arm file) from all. */
static int same(double a, double b) { return a == b && signbit(a) == signbit(b); }

/* "WHAT: plan A, arm file B", the values with 6 digits unless those agree (then 17). */
static int differs(char *why, int cap, const char *what, int joint, double plan, double mine) {
  char a[32], b[32], label[48];
  (void)snprintf(a, sizeof a, "%.6g", plan);
  (void)snprintf(b, sizeof b, "%.6g", mine);
  if (strcmp(a, b) == 0) {
    (void)snprintf(a, sizeof a, "%.17g", plan);
    (void)snprintf(b, sizeof b, "%.17g", mine);
  }
  if (joint > 0) (void)snprintf(label, sizeof label, what, joint);
  else (void)snprintf(label, sizeof label, "%s", what);
  (void)snprintf(why, (size_t)cap, "%s: plan %s, arm file %s", label, a, b);
  return PCC_RT_ERR_ARM;
}

static const char *vsa_kind_name(pcc_vsa_kind_t k) { return k == PCC_VSA_LINEAR ? "linear" : "exponential"; }

/* The first field of the plan's arm p that differs from arm, in the CRC's order. */
static int first_difference(const pcc_arm_t *p, const pcc_arm_t *arm, char *why, int cap) {
  if (p->gravity_on != arm->gravity_on) {
    (void)snprintf(why, (size_t)cap, "gravity: plan %s, arm file %s", p->gravity_on ? "on" : "off",
                   arm->gravity_on ? "on" : "off");
    return PCC_RT_ERR_ARM;
  }
  if (arm->gravity_on) {
    if (!same(p->gravity_dir_W[0], arm->gravity_dir_W[0])) {
      return differs(why, cap, "gravity direction x", 0, p->gravity_dir_W[0], arm->gravity_dir_W[0]);
    }
    if (!same(p->gravity_dir_W[1], arm->gravity_dir_W[1])) {
      return differs(why, cap, "gravity direction y", 0, p->gravity_dir_W[1], arm->gravity_dir_W[1]);
    }
  }
  for (int i = 0; i < arm->n_joints; ++i) {
    const pcc_vsa_t *a = &p->vsa[i], *b = &arm->vsa[i];
    const int j = i + 1;
    if (!same(p->link_length[i], arm->link_length[i])) {
      return differs(why, cap, "link %d length", j, p->link_length[i], arm->link_length[i]);
    }
    if (!same(p->link_weight[i], arm->link_weight[i])) {
      return differs(why, cap, "link %d weight", j, p->link_weight[i], arm->link_weight[i]);
    }
    if (!same(p->com_fraction[i], arm->com_fraction[i])) {
      return differs(why, cap, "link %d com", j, p->com_fraction[i], arm->com_fraction[i]);
    }
    if (!same(p->qp_min[i], arm->qp_min[i])) {
      return differs(why, cap, "joint %d limit min", j, p->qp_min[i], arm->qp_min[i]);
    }
    if (!same(p->qp_max[i], arm->qp_max[i])) {
      return differs(why, cap, "joint %d limit max", j, p->qp_max[i], arm->qp_max[i]);
    }
    if (a->kind != b->kind) {
      (void)snprintf(why, (size_t)cap, "joint %d VSA profile: plan %s, arm file %s", j, vsa_kind_name(a->kind),
                     vsa_kind_name(b->kind));
      return PCC_RT_ERR_ARM;
    }
    if (!same(a->phi_min, b->phi_min)) return differs(why, cap, "joint %d VSA phi min", j, a->phi_min, b->phi_min);
    if (!same(a->phi_max, b->phi_max)) return differs(why, cap, "joint %d VSA phi max", j, a->phi_max, b->phi_max);
    if (!same(a->qc_min, b->qc_min)) {
      return differs(why, cap, "joint %d VSA compliance min", j, a->qc_min, b->qc_min);
    }
    if (!same(a->qc_max, b->qc_max)) {
      return differs(why, cap, "joint %d VSA compliance max", j, a->qc_max, b->qc_max);
    }
  }
  return PCC_RT_OK;
}

int pcc_plan_header_check_arm(const pcc_plan_header_t *h, const pcc_arm_t *arm, const char *name,
                              char *why, int cap) {
  if (h == 0 || arm == 0 || name == 0 || why == 0 || cap < 1) return PCC_RT_ERR_ARG;
  pcc_arm_t p;
  if (pcc_plan_header_arm(h, &p) != PCC_RT_OK || p.n_joints != arm->n_joints) {
    (void)snprintf(why, (size_t)cap, "joints: plan %d, arm file %d", (int)h->n_joints, arm->n_joints);
    return PCC_RT_ERR_DIMS;
  }
  if (pcc_arm_crc32(&p) != (uint32_t)h->arm_crc32) {
    (void)snprintf(why, (size_t)cap, "its arm block does not match its arm_crc32 %08x (damaged header)",
                   (unsigned)(uint32_t)h->arm_crc32);
    return PCC_RT_ERR_CRC;
  }
  const int err = first_difference(&p, arm, why, cap);
  if (err != PCC_RT_OK) return err;
  /* as the plan store compares them: both cut to the 31 characters the header holds */
  if (strncmp((const char *)h->arm_name, name, sizeof h->arm_name - 1u) != 0) {
    (void)snprintf(why, (size_t)cap, "the same parameters, another name");
    return PCC_RT_ERR_ARM;
  }
  return PCC_RT_OK;
}

void pcc_plan_arm_explain(char *why, int cap, const void *buf, int len, const pcc_arm_t *arm, const char *name) {
  pcc_plan_header_t h;
  if (why == 0 || cap < 1 || buf == 0 || arm == 0 || name == 0) return;
  if (pcc_plan_header_t_decode(buf, 0, len, &h) < 0) return;
  char diff[96]; /* the longest difference, two 17-digit values, fits */
  if (pcc_plan_header_check_arm(&h, arm, name, diff, (int)sizeof diff) == PCC_RT_OK) return;
  const size_t used = strlen(why);
  if (used + 2u < (size_t)cap) (void)snprintf(why + used, (size_t)cap - used, ": %s", diff);
}
