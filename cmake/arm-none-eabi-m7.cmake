# Cross toolchain: arm-none-eabi-gcc (Debian gcc-arm-none-eabi, newlib) for a Cortex-M7 with the
# double-precision FPU (fpv5-d16), as QEMU's mps2-an500 board emulates it: the model core's
# doubles run in hardware. newlib's rdimon start-up and semihosting for stdio (firmware/qemu/).
set(PCC_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
set(PCC_ARM_LINK_FLAGS "--specs=rdimon.specs")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
