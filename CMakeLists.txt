cmake_minimum_required(VERSION 3.16)
project(pcc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PCC_WERROR "Treat warnings in project code as errors" ON)
set(PCC_WARNINGS -Wall -Wextra)
if(PCC_WERROR)
  list(APPEND PCC_WARNINGS -Werror)
endif()

# The libFuzzer build (clang, tests/fuzz/run_fuzz.sh, docs/fuzzing.md): every source with
# ASan and UBSan, the fuzz targets linked with libFuzzer.
option(PCC_FUZZ "Build the fuzz targets of tests/fuzz (clang only)" OFF)
if(PCC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The sanitizer build of the test suite (make test-sanitize, in build/sanitize):
# PCC_SANITIZE=address,undefined (or ON for that pair) adds the sanitizers to the compile and link
# flags of every target built here. UBSan findings stop the program like ASan's do.
set(PCC_SANITIZE "" CACHE STRING "Sanitizers for every project target: address,undefined, ON or empty")
if(PCC_SANITIZE MATCHES "^(ON|TRUE|YES|1)$")
  set(PCC_SANITIZE_LIST address,undefined)
elseif(PCC_SANITIZE MATCHES "^(|OFF|FALSE|NO|0)$")
  set(PCC_SANITIZE_LIST "")
elseif(PCC_SANITIZE MATCHES "^[a-z,]+$")
  set(PCC_SANITIZE_LIST ${PCC_SANITIZE})
else()
  message(FATAL_ERROR "PCC_SANITIZE=${PCC_SANITIZE}: expected a comma-separated list such as address,undefined")
endif()
if(PCC_SANITIZE_LIST)
  if(PCC_FUZZ)
    message(FATAL_ERROR "PCC_SANITIZE and PCC_FUZZ are separate builds: the fuzz build has ASan and UBSan already")
  endif()
  set(PCC_SANITIZE_FLAGS -fsanitize=${PCC_SANITIZE_LIST} -fno-omit-frame-pointer)
  if(PCC_SANITIZE_LIST MATCHES "undefined")
    list(APPEND PCC_SANITIZE_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${PCC_SANITIZE_FLAGS})
  add_link_options(${PCC_SANITIZE_FLAGS})
  # Eigen picks its allocator by __SANITIZE_ADDRESS__: one choice for every source keeps the
  # uninstrumented unit-test sources (below) and the instrumented libraries freeing what the
  # other allocated
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=0)
endif()

# The stack-use analysis of the tick path needs GCC's -fcallgraph-info (GCC >= 10).
if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND NOT CMAKE_C_COMPILER_VERSION VERSION_LESS 10)
  set(PCC_STACK_USAGE ON)
else()
  set(PCC_STACK_USAGE OFF)
  message(STATUS "firmware.stack_usage not defined: it needs GCC >= 10 (-fcallgraph-info)")
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# header-only since 5.0; the planner's model layer uses its 2D kernel and polygons
find_package(CGAL 5 REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
# HMAC-SHA256, SHA-256 and Ed25519 of the authenticated messages and signed plans (firmware/auth/)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

enable_testing()
include(${CMAKE_SOURCE_DIR}/cmake/PccFreestanding.cmake)
include(GoogleTest)

add_subdirectory(firmware/core)
add_subdirectory(firmware/can)
add_subdirectory(lcm_types)
add_subdirectory(firmware/auth)
add_subdirectory(firmware/rt)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(tests)
add_subdirectory(tests/fuzz)
add_subdirectory(tools/vcan)
# benchmarks time the optimized build; the sanitizer build leaves them out
if(NOT PCC_SANITIZE_LIST)
  add_subdirectory(bench)
endif()

# cppcheck's MISRA C 2012 addon on firmware/ (core, rt, can): fails on a finding that is not one
# of the deviations of firmware/MISRA.md; skipped without cppcheck.
add_test(NAME firmware.misra COMMAND sh ${CMAKE_SOURCE_DIR}/tools/misra.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(firmware.misra PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# In the sanitizer build the unit-test sources themselves stay uninstrumented (most of their
# compile time is Eigen reference code); every library and program they exercise is
# instrumented, and they link the sanitizer runtimes (EIGEN_MALLOC_ALREADY_ALIGNED above).
if(PCC_SANITIZE_LIST)
  foreach(t core_tests can_tests rt_tests planner_tests sim_tests)
    target_compile_options(${t} PRIVATE -fno-sanitize=all)
  endforeach()
  # the programs the tests run are instrumented: they call ASan's checks and UBSan's handlers
  add_test(NAME sanitize.instrumented COMMAND sh -c
    "for b in pcc-plan pcc-rt pcc-sim lcm_relay; do nm -D --undefined-only \"$0/$b\" | grep -q __asan_report_ && nm -D --undefined-only \"$0/$b\" | grep -q __ubsan_handle_ || { echo \"$b: not instrumented\"; exit 1; }; done"
    ${CMAKE_BINARY_DIR}/bin)
endif()

# Every target compiled from project sources has PCC_WARNINGS (-Wall -Wextra -Werror); the
# generated LCM bindings are the one exception.
include(${CMAKE_SOURCE_DIR}/cmake/PccWarnings.cmake)
pcc_check_warnings(EXEMPT pcc_lcm_types pcc_lcm_stack_usage)
