# The model core: C11, freestanding, no heap, no I/O, no globals.
set(PCC_CORE_SOURCES
  pcc_actuator.c pcc_arm.c pcc_compliance.c pcc_crc32.c pcc_kinematics.c pcc_linalg.c
  pcc_qp.c pcc_sns.c pcc_vsa.c pcc_wpinv.c)
add_library(pcc_core STATIC ${PCC_CORE_SOURCES})
target_include_directories(pcc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(pcc_core PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)
target_link_libraries(pcc_core PUBLIC m)

# The same sources built freestanding and linked without libc into one relocatable object;
# the test below checks that the only external symbols are math functions.
add_library(pcc_core_freestanding OBJECT ${PCC_CORE_SOURCES})
target_include_directories(pcc_core_freestanding PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(pcc_core_freestanding PRIVATE ${PCC_WARNINGS} -ffreestanding -fno-builtin
  -fno-stack-protector -fno-pic -O2)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/pcc_core_freestanding.o
  COMMAND ${CMAKE_LINKER} -r -nostdlib -o ${CMAKE_CURRENT_BINARY_DIR}/pcc_core_freestanding.o
          $<TARGET_OBJECTS:pcc_core_freestanding>
  DEPENDS pcc_core_freestanding $<TARGET_OBJECTS:pcc_core_freestanding>
  COMMAND_EXPAND_LISTS)
add_custom_target(pcc_core_freestanding_obj ALL
  DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/pcc_core_freestanding.o)
add_test(NAME core_freestanding_symbols
  COMMAND ${CMAKE_SOURCE_DIR}/tests/check_freestanding.sh
          ${CMAKE_CURRENT_BINARY_DIR}/pcc_core_freestanding.o)

file(GLOB core_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(core_tests ${core_tests})
target_link_libraries(core_tests PRIVATE pcc_core Eigen3::Eigen GTest::gtest_main)
target_compile_options(core_tests PRIVATE ${PCC_WARNINGS})
gtest_discover_tests(core_tests TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
