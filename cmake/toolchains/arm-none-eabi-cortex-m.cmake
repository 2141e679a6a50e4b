# What the bare-metal toolchain files share (arm-none-eabi-cortex-m4.cmake, -m7.cmake): Debian's
# gcc-arm-none-eabi and newlib (libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib), the
# program run under qemu-system-arm with semihosting, one instruction per nanosecond of virtual
# time (-icount shift=0), so that the program can count instructions with its SysTick. Each
# including file sets first:
#   LBMPC_CORTEX_M_FLAGS        the processor's -mcpu/-mfpu/-mfloat-abi
#   LBMPC_FIRMWARE_MACHINE      QEMU's machine (firmware/mps2.ld's memory map must be its)
#   LBMPC_FIRMWARE_CPU          the processor's name, as the test program prints it
#   LBMPC_FIRMWARE_DOUBLE_FPU   ON when the FPU does double precision (firmware/CMakeLists.txt
#                               refuses LBMPC_FIRMWARE_SCALAR=double without it)
foreach(_var LBMPC_CORTEX_M_FLAGS LBMPC_FIRMWARE_MACHINE LBMPC_FIRMWARE_CPU LBMPC_FIRMWARE_DOUBLE_FPU)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "arm-none-eabi-cortex-m.cmake: ${_var} is not set; use arm-none-eabi-cortex-m4.cmake or "
                        "arm-none-eabi-cortex-m7.cmake as the toolchain file")
  endif()
endforeach()
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No operating system to link a test executable against while CMake probes the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "${LBMPC_CORTEX_M_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${LBMPC_CORTEX_M_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti")
# newlib-nano, its system calls as stubs (firmware/syscalls.cpp replaces the ones that matter),
# no C start files (firmware/startup.cpp), unused sections dropped.
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,--gc-sections")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-system-arm -M ${LBMPC_FIRMWARE_MACHINE} -nographic
    -semihosting-config enable=on,target=native -icount shift=0 -kernel)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
