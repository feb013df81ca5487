# pcc-sim: the software-in-the-loop plant (rigid links, elastic VSA joints, actuators), its
# environment (walls, crank), the simulated clock and the LCM node.
add_library(pcc_sim STATIC plant.cc environment.cc simulator.cc sim_lcm.cc sim_can.cc link_loss.cc)
target_include_directories(pcc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_sim PUBLIC pcc_core pcc_model pcc_rt pcc_auth pcc_lcm_types Eigen3::Eigen yaml-cpp PkgConfig::LCM
  PRIVATE PkgConfig::SODIUM)
target_compile_options(pcc_sim PRIVATE ${PCC_WARNINGS})

add_executable(pcc-sim sim_main.cc)
target_link_libraries(pcc-sim PRIVATE pcc_sim)
target_compile_options(pcc-sim PRIVATE ${PCC_WARNINGS})

file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(sim_tests ${sim_tests})
target_link_libraries(sim_tests PRIVATE pcc_sim pcc_rt GTest::gtest_main)
target_compile_options(sim_tests PRIVATE ${PCC_WARNINGS})
# The closed-loop tests play the shipped block task's 10 s plan, made at test time by pcc-plan.
set(sim_fixture_dir ${CMAKE_BINARY_DIR}/sim_fixtures)
set(sim_plan ${sim_fixture_dir}/block_3r.lcm)
file(MAKE_DIRECTORY ${sim_fixture_dir})
add_test(NAME sim.make_plan COMMAND pcc-plan instantaneous ${CMAKE_SOURCE_DIR}/tasks/block_3r.yaml --out ${sim_plan})
set_tests_properties(sim.make_plan PROPERTIES FIXTURES_SETUP sim_plan)
# The feedforward tests play plans that start and stop at rest (`--ramp 1`).
add_test(NAME sim.make_ramped_crank_plan COMMAND pcc-plan global ${CMAKE_SOURCE_DIR}/tasks/crank_3r_gamma2.yaml
  --ramp 1 --out ${sim_fixture_dir}/crank_ramped.lcm)
add_test(NAME sim.make_ramped_block_plan COMMAND pcc-plan instantaneous ${CMAKE_SOURCE_DIR}/tasks/block_3r.yaml
  --ramp 1 --out ${sim_fixture_dir}/block_ramped.lcm)
set_tests_properties(sim.make_ramped_crank_plan sim.make_ramped_block_plan PROPERTIES FIXTURES_SETUP sim_plan)
target_compile_definitions(sim_tests PRIVATE PCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" PCC_SIM_FIXTURES="${sim_fixture_dir}"
  PCC_RT_PLAN="${sim_plan}" PCC_RT_TASK="${CMAKE_SOURCE_DIR}/tasks/block_3r.yaml"
  PCC_RT_ARM_CONFIG="${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml")
gtest_discover_tests(sim_tests TEST_PREFIX "sim." DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  PROPERTIES FIXTURES_REQUIRED sim_plan)

# pcc-rt and pcc-sim as processes on LCM multicast inside a private network namespace.
add_test(NAME sim.rt_and_sim_in_netns
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/sim_namespace_test.sh ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_BINARY_DIR}/rt_fixtures/block_3r_2s.yaml ${CMAKE_BINARY_DIR}/rt_fixtures/block_3r_2s.lcm
    ${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml ${CMAKE_BINARY_DIR}/sim_netns)
set_tests_properties(sim.rt_and_sim_in_netns PROPERTIES FIXTURES_REQUIRED rt_plan SKIP_RETURN_CODE 77 TIMEOUT 30)

# Runs that must end where a reference run (pcc-sim and pcc-rt --plan, recorded by lcm-logger)
# ends: the recorded commands played into a fresh pcc-sim, and the plan streamed to
# pcc-rt --plan-stream.
foreach(mode replay stream)
  add_test(NAME sim.log_${mode}_in_netns
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/log_playback_test.sh ${mode} ${CMAKE_BINARY_DIR}/bin
      ${CMAKE_BINARY_DIR}/rt_fixtures/block_3r_2s.yaml ${CMAKE_BINARY_DIR}/rt_fixtures/block_3r_2s.lcm
      ${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml ${CMAKE_BINARY_DIR}/sim_log_${mode}
      ${CMAKE_SOURCE_DIR})
  set_tests_properties(sim.log_${mode}_in_netns PROPERTIES FIXTURES_REQUIRED rt_plan SKIP_RETURN_CODE 77
    TIMEOUT 60)
endforeach()
