# What the arm-none-eabi toolchain files share (cmake/arm-none-eabi.cmake for the Cortex-M4F,
# cmake/arm-none-eabi-m7.cmake for the Cortex-M7): Debian's gcc-arm-none-eabi with newlib;
# each sets PCC_ARM_CPU_FLAGS and PCC_ARM_LINK_FLAGS before including this.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_SIZE arm-none-eabi-size)
set(CMAKE_NM arm-none-eabi-nm)
set(CMAKE_C_FLAGS_INIT "${PCC_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${PCC_ARM_CPU_FLAGS} ${PCC_ARM_LINK_FLAGS}")
# try_compile cannot link a bare-metal executable without a reset handler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
