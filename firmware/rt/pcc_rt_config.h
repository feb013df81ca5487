/* The runtime's arm configuration as plain data: the arm the plans are made for and the tick's
 * settings. Filled once before the first tick; on the host from an arm file (arms/NAME.yaml,
 * docs/arm_format.md) by host/pcc_rt_arm_file.h, on a target from whatever it stores. */
#ifndef PCC_RT_CONFIG_H
#define PCC_RT_CONFIG_H

#include "pcc_input_limits.h"
#include "pcc_tick.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_RT_ARM_NAME_LEN = 32 };

typedef struct {
  char name[PCC_RT_ARM_NAME_LEN]; /* arm name the plan must carry */
  pcc_arm_t arm;
  pcc_tick_cfg_t tick;  /* tick.arm points at arm above once filled */
  int has_dynamics;     /* a dynamics section was given (the DYNAMIC feedforward needs it) */
  pcc_input_limits_t limits; /* what the runtime takes from outside (runtime.input_limits) */
} pcc_rt_config_t;

#ifdef __cplusplus
}
#endif

#endif /* PCC_RT_CONFIG_H */
