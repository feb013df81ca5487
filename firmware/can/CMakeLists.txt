# The CAN protocol (docs/can.md): codec, receiver and bus-load model in C11, freestanding; the
# command-line codec pcc-can-codec; unit tests.
set(PCC_CAN_SOURCES pcc_can_types.c pcc_can_e2e.c pcc_can_codec.c pcc_can_secoc.c pcc_can_rx.c pcc_can_load.c)
add_library(pcc_can STATIC ${PCC_CAN_SOURCES})
target_include_directories(pcc_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_can PUBLIC pcc_core m)
target_compile_options(pcc_can PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)

# HMAC-SHA256 of the authenticated FD frames is the host's (libsodium); pcc_can takes it as a
# function pointer and stays freestanding.
add_executable(pcc-can-codec pcc_can_codec_main.c)
target_link_libraries(pcc-can-codec PRIVATE pcc_can PkgConfig::SODIUM)
target_compile_options(pcc-can-codec PRIVATE ${PCC_WARNINGS} -Wshadow)

# The codec and the receiver need nothing but math from libc (the receiver's q_c uses the
# model core's VSA profile).
file(GLOB can_core_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/firmware/core/*.c)
pcc_freestanding_check(can_freestanding ${PCC_CAN_SOURCES} ${can_core_sources})

file(GLOB can_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(can_tests ${can_tests})
target_include_directories(can_tests PRIVATE ${CMAKE_SOURCE_DIR}/firmware/core/test)
target_link_libraries(can_tests PRIVATE pcc_can PkgConfig::SODIUM Eigen3::Eigen GTest::gtest_main)
target_compile_options(can_tests PRIVATE ${PCC_WARNINGS})
gtest_discover_tests(can_tests TEST_PREFIX "can." DISCOVERY_TIMEOUT 60)
