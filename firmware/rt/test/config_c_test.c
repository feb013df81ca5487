/* pcc-rt-config-c against the arm file it was made from: the generated pcc_target_config (built
 * from arms/anthropomorphic_3r.yaml at build time) fills a pcc_rt_config_t equal byte for byte,
 * padding aside, to the one pcc_rt_arm_file_load reads. usage: rt_config_c_test ARM.yaml */
#include <stdio.h>
#include <string.h>

#include "pcc_rt_arm_file.h"

void pcc_target_config(pcc_rt_config_t *cfg);

static int same(const void *a, const void *b, size_t n, const char *what) {
  if (memcmp(a, b, n) == 0) return 1;
  fprintf(stderr, "rt_config_c_test: %s differs\n", what);
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 2) return 2;
  static pcc_rt_config_t file, gen;
  char why[256];
  if (pcc_rt_arm_file_load(argv[1], &file, why, (int)sizeof why) != PCC_RT_OK) {
    fprintf(stderr, "rt_config_c_test: %s\n", why);
    return 1;
  }
  pcc_target_config(&gen);
  if (pcc_arm_init(&gen.arm, 0) != PCC_OK) return 1; /* the derived VSA constants, as the target does */
  const pcc_arm_t *a = &file.arm, *b = &gen.arm;
  const pcc_tick_cfg_t *t = &file.tick, *u = &gen.tick;
  int ok = strcmp(file.name, gen.name) == 0 && file.has_dynamics == gen.has_dynamics;
  ok = ok && a->n_joints == b->n_joints && a->gravity_on == b->gravity_on;
  ok = ok && same(a->link_length, b->link_length, sizeof a->link_length, "link_length");
  ok = ok && same(a->link_weight, b->link_weight, sizeof a->link_weight, "link_weight");
  ok = ok && same(a->com_fraction, b->com_fraction, sizeof a->com_fraction, "com_fraction");
  ok = ok && same(a->gravity_dir_W, b->gravity_dir_W, sizeof a->gravity_dir_W, "gravity_dir_W");
  ok = ok && same(a->qp_min, b->qp_min, sizeof a->qp_min, "qp_min");
  ok = ok && same(a->qp_max, b->qp_max, sizeof a->qp_max, "qp_max");
  for (int i = 0; i < a->n_joints && ok; ++i) {
    ok = a->vsa[i].kind == b->vsa[i].kind && a->vsa[i].phi_min == b->vsa[i].phi_min &&
         a->vsa[i].phi_max == b->vsa[i].phi_max && a->vsa[i].qc_min == b->vsa[i].qc_min &&
         a->vsa[i].qc_max == b->vsa[i].qc_max && a->vsa[i].xi == b->vsa[i].xi && a->vsa[i].c0 == b->vsa[i].c0;
  }
  ok = ok && t->m_p == u->m_p && t->weight == u->weight && t->gain == u->gain && t->null_gain == u->null_gain;
  ok = ok && same(t->qd_max, u->qd_max, sizeof t->qd_max, "qd_max");
  ok = ok && same(t->phi_min, u->phi_min, sizeof t->phi_min, "phi_min");
  ok = ok && same(t->phi_max, u->phi_max, sizeof t->phi_max, "phi_max");
  ok = ok && same(t->phi_rate, u->phi_rate, sizeof t->phi_rate, "phi_rate");
  ok = ok && t->feedforward == u->feedforward && t->min_compliance == u->min_compliance;
  ok = ok && same(&t->inertia, &u->inertia, sizeof t->inertia, "inertia");
  ok = ok && t->joint_damping == u->joint_damping && t->actuator_lag_s == u->actuator_lag_s;
  ok = ok && u->arm == &gen.arm;
  ok = ok && pcc_arm_crc32(a) == pcc_arm_crc32(b);
  printf("rt_config_c_test: %s\n", ok ? "equal" : "DIFFERENT");
  return ok ? 0 : 1;
}
