# The runtime's host adapters (docs/runtime.md): the LCM and SocketCAN transports, the plan file,
# the plan stream over LCM and the arm file reader, around the freestanding modules of
# firmware/rt/. The arm file is read with the planner's model layer (model/arm_file.h, C++ with
# yaml-cpp) behind an extern "C" function; everything else here is C11.
add_library(pcc_rt STATIC pcc_transport_lcm.c pcc_can_socket.c pcc_transport_can.c pcc_plan_file.c
  pcc_plan_stream_lcm.c pcc_rt_arm_file.cc)
target_include_directories(pcc_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcc_rt PUBLIC pcc_rt_freestanding pcc_can pcc_lcm_types pcc_auth PkgConfig::LCM
  PRIVATE pcc_model PkgConfig::SODIUM)
target_compile_options(pcc_rt PRIVATE ${PCC_WARNINGS}
  $<$<COMPILE_LANGUAGE:C>:-Wshadow -Wconversion -Wno-sign-conversion>)

add_executable(pcc-rt pcc_rt_main.c)
target_link_libraries(pcc-rt PRIVATE pcc_rt)
target_compile_options(pcc-rt PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)

# The configuration of an arm file as C source, for targets without a file system (firmware/qemu/)
add_executable(pcc-rt-config-c pcc_rt_config_c.c)
target_link_libraries(pcc-rt-config-c PRIVATE pcc_rt)
target_compile_options(pcc-rt-config-c PRIVATE ${PCC_WARNINGS} -Wshadow -Wconversion -Wno-sign-conversion)
