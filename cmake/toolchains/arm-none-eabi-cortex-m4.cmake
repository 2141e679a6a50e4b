# Bare-metal build for a Cortex-M4F (single-precision FPU, hard-float ABI, Thumb-2), run under
# qemu-system-arm's mps2-an386 machine. Used by firmware/CMakeLists.txt (scripts/firmware_test.sh,
# docs/embedded.md); the rest is arm-none-eabi-cortex-m.cmake's.
set(LBMPC_CORTEX_M_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(LBMPC_FIRMWARE_MACHINE mps2-an386)
set(LBMPC_FIRMWARE_CPU Cortex-M4F)
set(LBMPC_FIRMWARE_DOUBLE_FPU OFF)  # fpv4-sp: double arithmetic is libgcc's software routines
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-cortex-m.cmake)
