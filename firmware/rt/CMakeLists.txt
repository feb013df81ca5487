# The runtime pcc-rt (C11) on the model core, in two parts:
#   firmware/rt/       freestanding modules, no OS: plan store, plan player, plan stream decoding, tick,
#                      supervisor, runtime loop, transport ops table, loopback transport, types
#                      (library pcc_rt_freestanding; also cross-built, firmware/arm/)
#   firmware/rt/host/  host adapters: LCM and SocketCAN transports, plan file, plan stream over
#                      LCM, the arm file reader (C++, the planner's model layer) and pcc-rt's main
#                      (library pcc_rt: the freestanding modules plus these; what programs link)
set(PCC_RT_CORE_SOURCES pcc_rt_types.c pcc_tick.c pcc_supervisor.c)
add_library(pcc_rt_freestanding STATIC ${PCC_RT_CORE_SOURCES}
  pcc_input_limits.c pcc_plan_arm.c pcc_plan_player.c pcc_plan_store.c pcc_plan_stream.c pcc_runtime.c pcc_transport_loop.c)
target_include_directories(pcc_rt_freestanding PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_rt_freestanding PUBLIC pcc_core pcc_lcm_types m)
target_compile_options(pcc_rt_freestanding PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)

add_subdirectory(host)

# The tick and the supervisor built freestanding with the model core: no heap, no I/O.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/firmware/core/*.c)
pcc_freestanding_check(rt_tick_freestanding ${PCC_RT_CORE_SOURCES} ${core_sources})

# Stack use of the tick path (tools/stack_usage.py, docs/runtime.md): the model core and the
# runtime modules a tick runs through, compiled with the runtime's optimization and per-function stack
# sizes and call graphs (-fstack-usage -fcallgraph-info=su, GCC >= 10), never sanitized.
if(PCC_STACK_USAGE)
  set(PCC_RT_STACK_SOURCES ${PCC_RT_CORE_SOURCES} pcc_input_limits.c pcc_plan_player.c pcc_plan_store.c pcc_runtime.c
    pcc_transport_loop.c host/pcc_transport_can.c host/pcc_can_socket.c)
  add_library(rt_stack_usage OBJECT ${PCC_RT_STACK_SOURCES} ${core_sources}
    ${CMAKE_SOURCE_DIR}/firmware/can/pcc_can_types.c ${CMAKE_SOURCE_DIR}/firmware/can/pcc_can_e2e.c
    ${CMAKE_SOURCE_DIR}/firmware/can/pcc_can_codec.c ${CMAKE_SOURCE_DIR}/firmware/can/pcc_can_rx.c
    ${CMAKE_SOURCE_DIR}/firmware/can/pcc_can_secoc.c)
  target_include_directories(rt_stack_usage PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/host)
  target_link_libraries(rt_stack_usage PRIVATE pcc_core pcc_can pcc_lcm_types)
  target_compile_options(rt_stack_usage PRIVATE ${PCC_WARNINGS} -fno-sanitize=all -fstack-usage
    -fcallgraph-info=su)
  add_dependencies(rt_stack_usage pcc_lcm_stack_usage)
  # pcc_runtime_process calls the transport through its operations table and the transport calls
  # back pcc_runtime_deliver: the indirect calls are resolved by hand (loopback and CAN transports;
  # the LCM transport is liblcm underneath, whose stack is not the project's; so is libsodium's
  # HMAC behind the CAN FD MAC and the clock behind its freshness).
  add_test(NAME firmware.stack_usage
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/stack_usage.py
      --budget 16384 --root pcc_runtime_process --root pcc_tick_process
      --indirect pcc_runtime_process=loop_poll,loop_send,can_poll,can_send
      --indirect send_command=loop_send,can_send
      --indirect loop_poll=pcc_runtime_deliver --indirect can_poll=pcc_runtime_deliver
      --indirect send_cmd=realtime_us --indirect pcc_can_secoc_protect=hmac --indirect pcc_can_secoc_verify=hmac
      ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/rt_stack_usage.dir
      ${CMAKE_BINARY_DIR}/lcm_types/CMakeFiles/pcc_lcm_stack_usage.dir)
  set_tests_properties(firmware.stack_usage PROPERTIES TIMEOUT 60)
endif()

# Tests. The plans are made at test time by pcc-plan, so no binary fixture is committed: the
# shipped block task shortened to 2 s (2001 ticks at 1 kHz), a periodic turn of the crank with
# 1 s ramps, and 30 minutes of the crank (450 passes, 2 s ramps) unrolled for the streaming test.
set(rt_fixture_dir ${CMAKE_BINARY_DIR}/rt_fixtures)
file(READ ${CMAKE_SOURCE_DIR}/tasks/block_3r.yaml block_task)
string(REPLACE "execution: {duration_s: 10, rate_hz: 1000}" "execution: {duration_s: 2, rate_hz: 1000}"
       block_task_2s "${block_task}")
file(WRITE ${rt_fixture_dir}/block_3r_2s.yaml "${block_task_2s}")
set(rt_plan ${rt_fixture_dir}/block_3r_2s.lcm)
set(rt_arm ${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml)
set(rt_crank_plan ${rt_fixture_dir}/crank_turn.lcm)
set(rt_long_plan ${rt_fixture_dir}/crank_30min.lcm)
set(rt_crank_arm ${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r_horizontal.yaml)
add_test(NAME rt.make_plan
  COMMAND sh -c "\"$1\" instantaneous \"$2\" --out \"$3\" && \
    \"$1\" global \"$4\" --ramp 1 --out \"$5\" && \
    \"$1\" global \"$4\" --turns 450 --ramp 2 --unroll --out \"$6\"" sh $<TARGET_FILE:pcc-plan>
    ${rt_fixture_dir}/block_3r_2s.yaml ${rt_plan} ${CMAKE_SOURCE_DIR}/tasks/crank_3r_gamma2.yaml ${rt_crank_plan}
    ${rt_long_plan})
set_tests_properties(rt.make_plan PROPERTIES FIXTURES_SETUP rt_plan TIMEOUT 120)

file(GLOB rt_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(rt_tests ${rt_tests})
target_link_libraries(rt_tests PRIVATE pcc_rt PkgConfig::SODIUM GTest::gtest_main)
target_compile_options(rt_tests PRIVATE ${PCC_WARNINGS})
target_compile_definitions(rt_tests PRIVATE PCC_RT_PLAN="${rt_plan}" PCC_RT_ARM_CONFIG="${rt_arm}"
  PCC_RT_CRANK_PLAN="${rt_crank_plan}" PCC_RT_LONG_PLAN="${rt_long_plan}" PCC_RT_CRANK_ARM="${rt_crank_arm}")
gtest_discover_tests(rt_tests TEST_PREFIX "rt." DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED rt_plan)

add_executable(rt_noheap_test test/noheap_test.c)
target_link_libraries(rt_noheap_test PRIVATE pcc_rt)
target_compile_options(rt_noheap_test PRIVATE ${PCC_WARNINGS})
add_test(NAME rt.tick_no_heap COMMAND rt_noheap_test ${rt_arm} ${rt_plan})
set_tests_properties(rt.tick_no_heap PROPERTIES FIXTURES_REQUIRED rt_plan)

# pcc-rt --plan-stream: lcm-logplayer streams the plan on multicast inside a private network
# namespace; whole, damaged and lossy streams.
# The two stream tests measure whether the runtime keeps pace with a stream played faster than
# real time: they run alone, as the recorded runs do, so the other tests' load is not measured.
add_test(NAME rt.plan_stream_in_netns
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/plan_stream_netns_test.sh ${CMAKE_BINARY_DIR}/bin
    ${rt_plan} ${rt_arm} ${CMAKE_BINARY_DIR}/rt_plan_stream ${CMAKE_SOURCE_DIR})
set_tests_properties(rt.plan_stream_in_netns PROPERTIES FIXTURES_REQUIRED rt_plan SKIP_RETURN_CODE 77 TIMEOUT 60
  RUN_SERIAL TRUE)

# Thirty crank turns from the periodic plan file and streamed unrolled through the 64 KiB ring,
# 10 times faster than real time, in a network namespace.
add_test(NAME rt.crank_30_turns_netns
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/crank_turns_netns_test.sh ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_SOURCE_DIR}/tasks/crank_3r_gamma2.yaml ${rt_crank_arm} ${CMAKE_BINARY_DIR}/rt_crank_turns ${CMAKE_SOURCE_DIR})
set_tests_properties(rt.crank_30_turns_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)

# pcc-rt --can on a kernel without CAN: one line and exit 1 (skipped where the kernel has CAN).
add_test(NAME rt.can_unavailable
  COMMAND sh -c "out=$(\"$1\" --can vcan0 --feedforward static --plan \"$2\" --arm \"$3\" 2>&1); rc=$?; \
    case \"$out\" in *'No such device'*|*'ticks '*) exit 77;; esac; \
    [ $rc = 1 ] && [ \"$out\" = 'pcc-rt: cannot open CAN interface vcan0: Address family not supported by protocol' ] \
    || { echo \"rc=$rc: $out\"; exit 1; }" sh $<TARGET_FILE:pcc-rt> ${rt_plan} ${rt_arm})
set_tests_properties(rt.can_unavailable PROPERTIES FIXTURES_REQUIRED rt_plan SKIP_RETURN_CODE 77 TIMEOUT 10)

# pcc-rt-config-c's C source against the arm file it comes from (generated here, at build time)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/anthropomorphic_3r_config.c
  COMMAND pcc-rt-config-c ${rt_arm} ${CMAKE_CURRENT_BINARY_DIR}/anthropomorphic_3r_config.c
  DEPENDS pcc-rt-config-c ${rt_arm})
add_executable(rt_config_c_test test/config_c_test.c ${CMAKE_CURRENT_BINARY_DIR}/anthropomorphic_3r_config.c)
target_link_libraries(rt_config_c_test PRIVATE pcc_rt)
target_compile_options(rt_config_c_test PRIVATE ${PCC_WARNINGS})
add_test(NAME rt.config_c COMMAND rt_config_c_test ${rt_arm})
