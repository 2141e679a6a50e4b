# Bare-metal build for a Cortex-M4F (single-precision FPU, hard-float ABI, Thumb-2) with Debian's
# gcc-arm-none-eabi and newlib (libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib). Used by
# firmware/CMakeLists.txt (scripts/firmware_test.sh, docs/embedded.md); CTest runs the firmware
# under qemu-system-arm's mps2-an386 machine with semihosting, one instruction per nanosecond of
# virtual time (-icount shift=0), so that the program can count instructions with its SysTick.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No operating system to link a test executable against while CMake probes the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(LBMPC_CORTEX_M4_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${LBMPC_CORTEX_M4_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${LBMPC_CORTEX_M4_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti")
# newlib-nano, its system calls as stubs (firmware/syscalls.cpp replaces the ones that matter),
# no C start files (firmware/startup.cpp), unused sections dropped.
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,--gc-sections")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-system-arm -M mps2-an386 -nographic
    -semihosting-config enable=on,target=native -icount shift=0 -kernel)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
