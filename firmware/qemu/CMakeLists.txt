# The runtime for a Cortex-M7 with the double FPU, run in QEMU's mps2-an500 board
# (tools/firmware_qemu.sh, toolchain cmake/arm-none-eabi-m7.cmake): the model core and the
# freestanding runtime modules of firmware/rt/ (as firmware/arm/ builds them for the M4F), the
# configuration of an arm file as C (PCC_QEMU_CONFIG_C, from pcc-rt-config-c) and a plan LCM log
# linked in (PCC_QEMU_PLAN), its knots loaded into a pool of PCC_QEMU_POOL_DOUBLES (the script
# sizes it: knots x (1 + 3 (n_q + m_x))) and played for PCC_QEMU_TICKS ticks.
cmake_minimum_required(VERSION 3.16)
project(pcc_qemu LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

set(PCC_QEMU_CONFIG_C "" CACHE FILEPATH "the arm's configuration as C (pcc-rt-config-c)")
set(PCC_QEMU_PLAN "" CACHE FILEPATH "the plan LCM log to link in")
set(PCC_QEMU_TICKS 100 CACHE STRING "ticks to play")
set(PCC_QEMU_POOL_DOUBLES 4864 CACHE STRING "plan store pool, doubles (default: 64 knots of the largest arm)")
if(NOT EXISTS "${PCC_QEMU_CONFIG_C}" OR NOT EXISTS "${PCC_QEMU_PLAN}")
  message(FATAL_ERROR "set PCC_QEMU_CONFIG_C and PCC_QEMU_PLAN to existing files")
endif()

# root, gen_dir, gen_c: the message types for this target
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/PccArmLcmGen.cmake)

# the same source flags as the M4F build (firmware/arm/), contraction of a * b + c into one
# fused instruction off, so the doubles are those of the host's build
set(PCC_QEMU_FLAGS -O2 -ffp-contract=off -fno-common -ffunction-sections -fdata-sections -Wall -Wextra
  -Werror)
file(GLOB core_sources CONFIGURE_DEPENDS ${root}/firmware/core/*.c)
set(rt_sources pcc_rt_types.c pcc_tick.c pcc_supervisor.c pcc_input_limits.c pcc_plan_store.c pcc_plan_player.c
  pcc_plan_stream.c pcc_runtime.c pcc_transport_loop.c)
list(TRANSFORM rt_sources PREPEND ${root}/firmware/rt/)

add_executable(pcc_qemu.elf qemu_main.c startup.c ${core_sources} ${rt_sources} ${gen_c}
  ${PCC_QEMU_CONFIG_C})
target_include_directories(pcc_qemu.elf PRIVATE ${root}/firmware/core ${root}/firmware/rt
  ${root}/lcm_types)
target_include_directories(pcc_qemu.elf SYSTEM PRIVATE ${gen_dir})
target_compile_options(pcc_qemu.elf PRIVATE ${PCC_QEMU_FLAGS})
add_dependencies(pcc_qemu.elf pcc_lcm_arm_gen)
set_source_files_properties(${gen_c} ${PCC_QEMU_CONFIG_C} PROPERTIES COMPILE_OPTIONS "-w")
target_compile_definitions(pcc_qemu.elf PRIVATE PCC_QEMU_PLAN=${PCC_QEMU_PLAN}
  PCC_QEMU_TICKS=${PCC_QEMU_TICKS} PCC_QEMU_POOL_DOUBLES=${PCC_QEMU_POOL_DOUBLES})
set_source_files_properties(qemu_main.c PROPERTIES OBJECT_DEPENDS ${PCC_QEMU_PLAN})
target_link_options(pcc_qemu.elf PRIVATE -T ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld -Wl,--gc-sections
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/pcc_qemu.map)
target_link_libraries(pcc_qemu.elf PRIVATE m)
