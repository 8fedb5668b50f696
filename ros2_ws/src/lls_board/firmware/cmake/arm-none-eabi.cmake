# CMake toolchain file: the motor board's Cortex-M7 (arm-none-eabi-gcc, newlib).
#
#   cmake -S firmware/port/mps2_an500 -B <build> \
#         -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake
# (scripts/build_firmware.sh does this.)  Debian 12:
#   apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
#
# Code generation, for every target of the tree (the portable core included):
#   -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard
#       Cortex-M7 with the double-precision FPU (FPv5-D16), doubles passed in
#       d registers. The servo's math is double: without "+dp"/fpv5-d16 every
#       double operation would be a soft-float library call. The FPU is off at
#       reset; the port's start-up code enables it (CPACR) before any FP code.
#   -ffp-contract=off
#       No fused multiply-adds: the board and the host (x86-64 SSE2, built with
#       the same flag by firmware/CMakeLists.txt) then round every operation
#       the same way and print the same doubles (test/qemu/test_fp_same.c).
#   -O2
#       Chosen over -Os: the 1 kHz loop runs double-precision math, the code is
#       far inside the 64 KiB flash budget either way, and -O2 is the level the
#       host library and the verified host == board comparison were built at
#       (docs: firmware-toolchain.md). Neither level changes a result (GCC does
#       not reassociate or contract without -ffast-math / fp-contract), only
#       speed and size. The per-configuration flags below are pinned so that
#       -DCMAKE_BUILD_TYPE=Release does not bring GCC's default -O3; MinSizeRel
#       gives -Os, to compare the sizes.
#   -ffunction-sections -fdata-sections + -Wl,--gc-sections
#       every function / object in its own section, unreferenced ones dropped
#       at link time (the core is linked whole, the linker keeps what is used).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)

set(LLS_ARM_PREFIX "arm-none-eabi-" CACHE STRING "cross tool prefix")
find_program(LLS_ARM_GCC ${LLS_ARM_PREFIX}gcc)
if(NOT LLS_ARM_GCC)
  message(FATAL_ERROR "${LLS_ARM_PREFIX}gcc not found; on Debian 12: "
                      "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm")
endif()
get_filename_component(LLS_ARM_BIN "${LLS_ARM_GCC}" DIRECTORY)
set(CMAKE_C_COMPILER "${LLS_ARM_GCC}")
set(CMAKE_ASM_COMPILER "${LLS_ARM_GCC}")
set(CMAKE_OBJCOPY "${LLS_ARM_BIN}/${LLS_ARM_PREFIX}objcopy" CACHE FILEPATH "")
set(CMAKE_SIZE "${LLS_ARM_BIN}/${LLS_ARM_PREFIX}size" CACHE FILEPATH "")

# No start-up files or syscalls at configure time: test the compiler by
# building a static library, not an executable.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(LLS_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${LLS_ARM_CPU_FLAGS} -O2 -ffp-contract=off -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${LLS_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LLS_ARM_CPU_FLAGS} -Wl,--gc-sections")

set(CMAKE_C_FLAGS_RELEASE "-O2" CACHE STRING "board C flags, Release")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g" CACHE STRING "board C flags, RelWithDebInfo")
set(CMAKE_C_FLAGS_MINSIZEREL "-Os" CACHE STRING "board C flags, MinSizeRel")
set(CMAKE_C_FLAGS_DEBUG "-Og -g" CACHE STRING "board C flags, Debug")

# Headers and libraries come from the toolchain's sysroot only; programs (the
# build's own tools) from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
