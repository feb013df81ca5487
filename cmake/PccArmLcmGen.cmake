# Included by the arm-none-eabi builds (firmware/arm/, firmware/qemu/): sets root (the source
# tree) and gen_dir, and generates there the message types the plan store, the runtime loop and
# the loopback transport use — lcm-gen without the publish/subscribe functions, and LCM's
# header-only lcm_coretypes.h beside them: gen_c (sources), gen_h (headers), target
# pcc_lcm_arm_gen.
get_filename_component(root ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
find_program(LCM_GEN lcm-gen REQUIRED)
find_file(LCM_CORETYPES lcm/lcm_coretypes.h PATHS /usr/include /usr/local/include
  NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(pcc_arm_lcm_types plan_header_t plan_knot_t actuator_cmd_t joint_state_t rt_status_t task_offset_t)
list(TRANSFORM pcc_arm_lcm_types PREPEND ${root}/lcm_types/ OUTPUT_VARIABLE pcc_arm_lcm_files)
list(TRANSFORM pcc_arm_lcm_files APPEND .lcm)
list(TRANSFORM pcc_arm_lcm_types PREPEND ${gen_dir}/pcc_ OUTPUT_VARIABLE pcc_arm_lcm_base)
list(TRANSFORM pcc_arm_lcm_base APPEND .c OUTPUT_VARIABLE gen_c)
list(TRANSFORM pcc_arm_lcm_base APPEND .h OUTPUT_VARIABLE gen_h)
list(APPEND gen_h ${gen_dir}/lcm/lcm_coretypes.h)
add_custom_command(
  OUTPUT ${gen_c} ${gen_h}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}/lcm
  COMMAND ${CMAKE_COMMAND} -E copy ${LCM_CORETYPES} ${gen_dir}/lcm/lcm_coretypes.h
  COMMAND ${LCM_GEN} -c --c-no-pubsub --c-cpath ${gen_dir} --c-hpath ${gen_dir} ${pcc_arm_lcm_files}
  DEPENDS ${pcc_arm_lcm_files}
  COMMENT "lcm-gen: message types for arm-none-eabi")
add_custom_target(pcc_lcm_arm_gen DEPENDS ${gen_c} ${gen_h})
