# Command-line and thesis-reproduction tests (pytest), run by ctest after the build.
foreach(t chapter2 bad_input bad_input_rt obstacle global global_kinematic traced_roadmap optimize rate_check runtime simulator lcmlog demo_report plan_stream can_dbc security check_arm)
  add_test(NAME cli.${t}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(cli.${t} PROPERTIES ENVIRONMENT "PCC_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 900)
endforeach()

# docs/tutorial.md run as written (its commands extracted from the document): its LCM run is timed
# like the other recorded runs, so it runs alone.
add_test(NAME cli.tutorial
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_tutorial.py)
set_tests_properties(cli.tutorial PROPERTIES ENVIRONMENT "PCC_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600
  RUN_SERIAL TRUE)

# A recorded run of pcc-rt and pcc-sim (lcm-logger, inside a private network namespace) and
# tools/demo_report.py on it; skipped with a reason when no namespace can be made.
add_test(NAME cli.demo_report_netns
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/demo_report_netns.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_BINARY_DIR}/demo_report_netns)
set_tests_properties(cli.demo_report_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "PCC_BUILD_DIR=${CMAKE_BINARY_DIR}")

# 60 s of the soak (make soak runs 10 min): a periodic plan played without end against pcc-sim
# over LCM in a network namespace, stopped by SIGINT at rest on a pass; memory flat, task error
# and command limits checked (tools/soak.sh).
add_test(NAME soak.netns_60s
  COMMAND sh ${CMAKE_SOURCE_DIR}/tools/soak.sh ${CMAKE_BINARY_DIR} 60 ${CMAKE_BINARY_DIR}/soak_60s)
set_tests_properties(soak.netns_60s PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)

# Cortex-M4F cross build (make firmware-arm): links, no heap, text under 64 KiB; skipped when
# arm-none-eabi-gcc is not installed.
add_test(NAME firmware_arm
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware_arm.sh ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/arm 65536)
set_tests_properties(firmware_arm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The runtime on an emulated Cortex-M7 (make firmware-qemu, tools/firmware_qemu.sh): the 2 s block
# plan played in qemu-system-arm and on the host, every command compared; skipped without
# arm-none-eabi-gcc or qemu-system-arm.
add_test(NAME firmware_qemu
  COMMAND sh ${CMAKE_SOURCE_DIR}/tools/firmware_qemu.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/qemu_test
          ${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml ${CMAKE_BINARY_DIR}/rt_fixtures/block_3r_2s.lcm 2000)
set_tests_properties(firmware_qemu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 FIXTURES_REQUIRED rt_plan)

# The cross build's heap-free snprintf, built for the host under another name, against libc's.
set(arm_snprintf ${CMAKE_SOURCE_DIR}/firmware/arm/pcc_arm_snprintf.c)
add_executable(arm_snprintf_test ${CMAKE_SOURCE_DIR}/firmware/arm/test/snprintf_test.c
  ${arm_snprintf})
set_source_files_properties(${arm_snprintf} PROPERTIES
  COMPILE_DEFINITIONS "snprintf=pcc_arm_snprintf;vsnprintf=pcc_arm_vsnprintf")
target_compile_options(arm_snprintf_test PRIVATE ${PCC_WARNINGS} -Wno-format-truncation)
add_test(NAME firmware_arm_snprintf COMMAND arm_snprintf_test)

# Fault injection over LCM (docs/reliability.md): tests/fault/lcm_relay between pcc-sim and
# pcc-rt on two multicast groups inside a private network namespace, one run per fault kind,
# checked by tests/fault/check_faults.py; report in build/fault/report.json.
add_executable(lcm_relay ${CMAKE_CURRENT_SOURCE_DIR}/fault/lcm_relay.cc)
target_link_libraries(lcm_relay PRIVATE pcc_lcm_types PkgConfig::LCM)
target_compile_options(lcm_relay PRIVATE ${PCC_WARNINGS})
add_test(NAME fault.lcm_relay
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fault_injection.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_BINARY_DIR}/fault)
set_tests_properties(fault.lcm_relay PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE
  ENVIRONMENT "PCC_BUILD_DIR=${CMAKE_BINARY_DIR}")

# CAN faults at given ticks of a running pcc-rt (error frames, repeated, old and corrupted state
# frames), run in the vcan guest by the can_faults job (tools/vcan/jobs/can_faults.sh)
add_executable(can_inject ${CMAKE_CURRENT_SOURCE_DIR}/fault/can_inject.c)
target_compile_options(can_inject PRIVATE ${PCC_WARNINGS})

# The command path under attack (docs/security.md): forged, replayed and unauthenticated messages
# and unsigned plans refused and counted, the commands those of a run without the attacker
add_test(NAME security.attacks_netns
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/security_netns.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_BINARY_DIR}/security_netns)
set_tests_properties(security.attacks_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
  ENVIRONMENT PCC_BUILD_DIR=${CMAKE_BINARY_DIR})
