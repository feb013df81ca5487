# Cross build for a Cortex-M4F (make firmware-arm; toolchain cmake/arm-none-eabi.cmake): the
# model core and the freestanding runtime modules of firmware/rt/ (tick, supervisor, plan store
# with its knot decoder, plan player, plan stream, the runtime loop with the loopback transport;
# not firmware/rt/host/), each object's size, and a test image that links the tick path without
# a heap.
cmake_minimum_required(VERSION 3.16)
project(pcc_arm LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

# root, gen_dir and the message types the plan store (pcc.plan_header_t; of pcc.plan_knot_t
# only its fingerprint, the knots are decoded by hand), the runtime loop and the loopback
# transport decode and encode
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/PccArmLcmGen.cmake)

# The flags of pcc_freestanding_check (cmake/PccFreestanding.cmake) and the core's warnings;
# sections per function so the image keeps only what it calls.
set(PCC_ARM_FLAGS -O2 -ffreestanding -fno-builtin -fno-stack-protector -fno-common
  -ffunction-sections -fdata-sections -Wall -Wextra -Werror -Wshadow -Wconversion
  -Wno-sign-conversion -fstack-usage -fcallgraph-info=su)
file(GLOB core_sources CONFIGURE_DEPENDS ${root}/firmware/core/*.c)
set(rt_sources pcc_rt_types.c pcc_tick.c pcc_supervisor.c pcc_input_limits.c pcc_plan_store.c pcc_plan_player.c
  pcc_plan_stream.c pcc_runtime.c pcc_transport_loop.c)
list(TRANSFORM rt_sources PREPEND ${root}/firmware/rt/)

add_library(pcc_core_arm OBJECT ${core_sources})
target_include_directories(pcc_core_arm PUBLIC ${root}/firmware/core)
target_compile_options(pcc_core_arm PRIVATE ${PCC_ARM_FLAGS})

add_library(pcc_rt_arm OBJECT ${rt_sources})
target_include_directories(pcc_rt_arm PUBLIC ${root}/firmware/rt ${root}/lcm_types)
# the generated headers and lcm_coretypes.h are not ours: no warnings from them
target_include_directories(pcc_rt_arm SYSTEM PUBLIC ${gen_dir})
target_link_libraries(pcc_rt_arm PUBLIC pcc_core_arm)
target_compile_options(pcc_rt_arm PRIVATE ${PCC_ARM_FLAGS})
add_dependencies(pcc_rt_arm pcc_lcm_arm_gen)

# generated code is not ours: no -Werror; its frames count in the runtime loop's stack
add_library(pcc_lcm_arm OBJECT ${gen_c})
target_include_directories(pcc_lcm_arm PUBLIC ${gen_dir})
target_compile_options(pcc_lcm_arm PRIVATE -O2 -ffreestanding -fno-builtin -fno-common
  -ffunction-sections -fdata-sections -w -fstack-usage -fcallgraph-info=su)

# Test image: N ticks of supervisor, plan player and tick on a static plan in a static pool;
# linking it catches every unresolved symbol.
add_executable(pcc_arm_image.elf image_main.c pcc_arm_snprintf.c $<TARGET_OBJECTS:pcc_core_arm>
  $<TARGET_OBJECTS:pcc_rt_arm> $<TARGET_OBJECTS:pcc_lcm_arm>)
target_include_directories(pcc_arm_image.elf PRIVATE ${root}/firmware/core ${root}/firmware/rt
  ${root}/lcm_types)
target_include_directories(pcc_arm_image.elf SYSTEM PRIVATE ${gen_dir})
add_dependencies(pcc_arm_image.elf pcc_lcm_arm_gen)
target_compile_options(pcc_arm_image.elf PRIVATE ${PCC_ARM_FLAGS})
target_link_options(pcc_arm_image.elf PRIVATE -Wl,--gc-sections -Wl,--entry=pcc_reset
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/pcc_arm_image.map)
target_link_libraries(pcc_arm_image.elf PRIVATE m)

# Sizes: text/data/bss of every object and the total, then of the linked image.
add_custom_target(size ALL
  COMMAND arm-none-eabi-size -t $<TARGET_OBJECTS:pcc_core_arm> $<TARGET_OBJECTS:pcc_rt_arm>
          $<TARGET_OBJECTS:pcc_lcm_arm>
  COMMAND arm-none-eabi-size $<TARGET_FILE:pcc_arm_image.elf>
  DEPENDS pcc_arm_image.elf
  COMMAND_EXPAND_LISTS VERBATIM)

# Worst-case stack of the tick and of the runtime loop around it on this target from the objects'
# call graphs (tools/stack_usage.py, docs/runtime.md), the loopback transport's calls through the
# operations table given by hand; the host figure (LCM and CAN transports) is the test
# firmware.stack_usage.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(stack_usage ALL
  COMMAND ${Python3_EXECUTABLE} ${root}/tools/stack_usage.py --budget 16384 --root pcc_tick_process
          --root pcc_supervisor_process --root pcc_runtime_process
          --indirect pcc_runtime_process=loop_poll,loop_send --indirect send_command=loop_send
          --indirect loop_poll=pcc_runtime_deliver
          ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/pcc_core_arm.dir
          ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/pcc_rt_arm.dir
          ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/pcc_lcm_arm.dir
  DEPENDS pcc_core_arm pcc_rt_arm pcc_lcm_arm
  VERBATIM)

