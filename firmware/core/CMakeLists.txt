# The model core: C11, freestanding, no heap, no I/O, no globals.
set(PCC_CORE_SOURCES
  pcc_actuator.c pcc_arm.c pcc_compliance.c pcc_range_space.c pcc_crc32.c pcc_dynamics.c pcc_hermite.c pcc_kinematics.c pcc_linalg.c
  pcc_qp.c pcc_sns.c pcc_time_law.c pcc_vsa.c pcc_wpinv.c)
add_library(pcc_core STATIC ${PCC_CORE_SOURCES})
target_include_directories(pcc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(pcc_core PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)
target_link_libraries(pcc_core PUBLIC m)

# The same sources built freestanding and linked without libc into one relocatable object;
# the test checks that the only external symbols are math functions.
pcc_freestanding_check(core_freestanding ${PCC_CORE_SOURCES})

file(GLOB core_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(core_tests ${core_tests})
target_link_libraries(core_tests PRIVATE pcc_core Eigen3::Eigen GTest::gtest_main)
target_compile_options(core_tests PRIVATE ${PCC_WARNINGS})
gtest_discover_tests(core_tests TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
