add_executable(pcc-bench-sns sns_bench.cc)
target_link_libraries(pcc-bench-sns PRIVATE pcc_core)
target_compile_options(pcc-bench-sns PRIVATE ${PCC_WARNINGS})

add_executable(pcc-bench-roadmap roadmap_bench.cc)
target_link_libraries(pcc-bench-roadmap PRIVATE pcc_report)
target_compile_options(pcc-bench-roadmap PRIVATE ${PCC_WARNINGS})

add_executable(pcc-bench-sns-random sns_random_bench.cc)
target_link_libraries(pcc-bench-sns-random PRIVATE pcc_core)
target_compile_options(pcc-bench-sns-random PRIVATE ${PCC_WARNINGS})

add_executable(pcc-bench-auth auth_bench.cc)
target_link_libraries(pcc-bench-auth PRIVATE pcc_auth pcc_lcm_types PkgConfig::SODIUM)
target_compile_options(pcc-bench-auth PRIVATE ${PCC_WARNINGS})
