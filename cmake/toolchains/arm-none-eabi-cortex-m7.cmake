# Bare-metal build for a Cortex-M7 with a double-precision FPU (FPv5-D16, hard-float ABI, Thumb-2;
# Debian's gcc-arm-none-eabi has the multilib thumb/v7e-m+dp/hard for it), run under
# qemu-system-arm's mps2-an500 machine (Arm's MPS2 with the AN500 image). Used by
# firmware/CMakeLists.txt (scripts/firmware_test.sh m7, docs/embedded.md); the rest is
# arm-none-eabi-cortex-m.cmake's.
set(LBMPC_CORTEX_M_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(LBMPC_FIRMWARE_MACHINE mps2-an500)
set(LBMPC_FIRMWARE_CPU Cortex-M7)
set(LBMPC_FIRMWARE_DOUBLE_FPU ON)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-cortex-m.cmake)
