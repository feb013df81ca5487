# libFuzzer targets (docs/fuzzing.md). With PCC_FUZZ=ON (a clang build of its own, made by
# run_fuzz.sh in <build>/fuzz) every project source is built with ASan and UBSan and each
# target links libFuzzer. In the normal build only the ctest tests are defined: fuzz.build
# configures and builds that clang build, fuzz.<target> replays the target's regression inputs
# and runs it briefly from its seed corpus with a fixed seed; all skip when clang is missing.
set(PCC_FUZZ_TARGETS plan_file plan_store runtime can task_yaml rt_config auth)

if(PCC_FUZZ)
  foreach(t ${PCC_FUZZ_TARGETS})
    add_executable(fuzz_${t} ${t}_fuzz.cc)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_compile_options(fuzz_${t} PRIVATE ${PCC_WARNINGS})
    target_compile_definitions(fuzz_${t} PRIVATE
      PCC_FUZZ_ARM_CONFIG="${CMAKE_SOURCE_DIR}/arms/anthropomorphic_3r.yaml")
  endforeach()
  target_link_libraries(fuzz_plan_file PRIVATE pcc_rt)
  target_link_libraries(fuzz_plan_store PRIVATE pcc_rt)
  target_link_libraries(fuzz_runtime PRIVATE pcc_rt)
  target_link_libraries(fuzz_can PRIVATE pcc_can pcc_rt)
  target_link_libraries(fuzz_task_yaml PRIVATE pcc_model)
  target_link_libraries(fuzz_rt_config PRIVATE pcc_rt)
  target_link_libraries(fuzz_auth PRIVATE pcc_auth pcc_rt_freestanding)
  list(TRANSFORM PCC_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE fuzz_bins)
  add_custom_target(fuzz_targets DEPENDS ${fuzz_bins})
else()
  set(fuzz_script ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
  set(fuzz_dir ${CMAKE_BINARY_DIR}/fuzz)
  add_test(NAME fuzz.build COMMAND sh ${fuzz_script} build ${CMAKE_SOURCE_DIR} ${fuzz_dir})
  set_tests_properties(fuzz.build PROPERTIES FIXTURES_SETUP fuzz_bins SKIP_RETURN_CODE 77
    TIMEOUT 900)
  foreach(t ${PCC_FUZZ_TARGETS})
    add_test(NAME fuzz.${t} COMMAND sh ${fuzz_script} check ${CMAKE_SOURCE_DIR} ${fuzz_dir} ${t})
    set_tests_properties(fuzz.${t} PROPERTIES FIXTURES_REQUIRED fuzz_bins SKIP_RETURN_CODE 77
      TIMEOUT 120)
  endforeach()
endif()
