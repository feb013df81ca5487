/* The LCM channel of every pcc message type: the one list the planner's plan export, the runtime
 * and the simulator name their channels from (C and C++; no LCM needed to include it). */
#ifndef PCC_CHANNELS_H
#define PCC_CHANNELS_H

#define PCC_CH_PLAN_HEADER "PCC_PLAN_HEADER"   /* pcc.plan_header_t, first event of a plan */
#define PCC_CH_PLAN_SIGNATURE "PCC_PLAN_SIGNATURE" /* pcc.plan_signature_t, second event of a signed plan */
#define PCC_CH_PLAN_KNOT "PCC_PLAN_KNOT"       /* pcc.plan_knot_t, the knots in order */
#define PCC_CH_JOINT_STATE "PCC_JOINT_STATE"   /* pcc.joint_state_t, plant to runtime */
#define PCC_CH_TASK_OFFSET "PCC_TASK_OFFSET"   /* pcc.task_offset_t, to the runtime */
#define PCC_CH_ACTUATOR_CMD "PCC_ACTUATOR_CMD" /* pcc.actuator_cmd_t, runtime to plant */
#define PCC_CH_RT_STATUS "PCC_RT_STATUS"       /* pcc.rt_status_t, one per tick */
#define PCC_CH_PROBE_RESULT "PCC_PROBE_RESULT" /* pcc.probe_result_t, compliance probe */
#define PCC_CH_SIM_CONTACT "PCC_SIM_CONTACT"   /* pcc.sim_contact_t, simulator contact */

#endif /* PCC_CHANNELS_H */
