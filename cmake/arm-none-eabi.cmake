# Cross toolchain: arm-none-eabi-gcc (Debian gcc-arm-none-eabi, newlib) for a Cortex-M4F with
# hard float. The FPU is single precision (fpv4-sp-d16); the model core computes in double, so
# every double operation is a software (libgcc) call on this target.
set(PCC_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(PCC_ARM_LINK_FLAGS "--specs=nano.specs --specs=nosys.specs -nostartfiles")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
