# Authentication of the command path (docs/security.md): key files, authenticated LCM messages
# (HMAC-SHA256) and signed plans (Ed25519, SHA-256 hash chain over the knots), on libsodium.
# Host code (C11): linked by pcc-rt's host adapters, pcc-sim and pcc-plan; the freestanding
# runtime modules do not use it.
add_library(pcc_auth STATIC pcc_key_file.c pcc_msg_auth.c pcc_plan_sign.c)
target_include_directories(pcc_auth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_auth PUBLIC pcc_lcm_types pcc_rt_freestanding PRIVATE PkgConfig::SODIUM)
target_compile_options(pcc_auth PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)

add_executable(pcc-keygen pcc_keygen_main.c)
target_link_libraries(pcc-keygen PRIVATE pcc_auth PkgConfig::SODIUM)
target_compile_options(pcc-keygen PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)

file(GLOB auth_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
add_executable(auth_tests ${auth_tests})
target_link_libraries(auth_tests PRIVATE pcc_auth pcc_rt_freestanding PkgConfig::SODIUM GTest::gtest_main)
target_compile_options(auth_tests PRIVATE ${PCC_WARNINGS})
gtest_discover_tests(auth_tests TEST_PREFIX "auth." DISCOVERY_TIMEOUT 60)
