# The board build of the motor firmware for QEMU's mps2-an500 (Cortex-M7):
#   lls_mps2_an500.elf      the firmware: this port (startup, HAL, main, the board's
#                           tick) + the portable core (../../src/*.c, built by
#                           ../../CMakeLists.txt); SysTick ticks, sensors stubbed
#   lls_mps2_an500_pil.elf  the same board for the processor in the loop: its tick,
#                           sensors and motors are the frames of UART1 (pil_frames.h)
#   qemu_tests/*.elf        the semihosting test programs of ../../test/qemu
# Configure with the cross toolchain (scripts/build_firmware.sh does):
#   cmake -S firmware/port/mps2_an500 -B <build> -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake
# The link fails if the firmware's flash > 64 KiB or RAM > 16 KiB (mps2_an500.ld),
# and each build prints both (size_report.cmake).
cmake_minimum_required(VERSION 3.16)
project(lls_firmware_mps2_an500 C)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "the mps2-an500 port is a cross build: configure with "
                      "-DCMAKE_TOOLCHAIN_FILE=<firmware>/cmake/arm-none-eabi.cmake")
endif()

get_filename_component(LLS_FW_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(LLS_PORT_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# The portable core, the same CMakeLists the host library is built from.
add_subdirectory("${LLS_FW_DIR}" core)
# It asks for position-independent code (for the host's shared library); on the
# board that would only add a GOT: off.
set_target_properties(lls_firmware_core PROPERTIES POSITION_INDEPENDENT_CODE OFF)

set(LLS_PORT_WARNINGS -Wall -Wextra -Werror -Wdouble-promotion -Wshadow -Wstrict-prototypes)

# lls_board_port_elf(NAME [DEFINES...]): one firmware ELF of this port, the
# board (board_main.c: the state machine per tick) on the HAL.
function(lls_board_port_elf name)
  string(REGEX REPLACE "\\.elf$" "" stem "${name}")
  add_executable(${name} startup.c hal_mps2.c main.c board_main.c ${ARGN})
  target_compile_options(${name} PRIVATE ${LLS_PORT_WARNINGS} -ffp-contract=off)
  target_include_directories(${name} PRIVATE "${LLS_PORT_DIR}")
  # The core linked whole: a strong lls_board_tick (or any other override of a weak
  # port default) in src/*.c then replaces the weak one even though nothing else
  # references its object; --gc-sections still drops every unused function.
  # newlib-nano without libgloss: no syscalls, so malloc / printf / file I/O do not
  # link on the board (there is no heap), which is the point.
  target_link_libraries(${name} PRIVATE
    -Wl,--whole-archive lls_firmware_core -Wl,--no-whole-archive m)
  target_link_options(${name} PRIVATE
    -nostartfiles --specs=nano.specs
    "-T${LLS_PORT_DIR}/mps2_an500.ld"
    "-Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${stem}.map"
    -Wl,--no-warn-rwx-segments)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS "${LLS_PORT_DIR}/mps2_an500.ld")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND "${CMAKE_COMMAND}" "-DELF=$<TARGET_FILE:${name}>" "-DSIZE=${CMAKE_SIZE}"
            -DFLASH_BUDGET=65536 -DRAM_BUDGET=16384 -P "${LLS_PORT_DIR}/size_report.cmake"
    VERBATIM)
endfunction()

# The plain port: SysTick ticks, the sensors stubbed (encoders 0, switches open).
lls_board_port_elf(lls_mps2_an500.elf)
# The processor-in-the-loop build: the tick, the sensors and the motors are the
# harness's frames on UART1 (pil_frames.h; lls_sim/board/pil.py drives it).
lls_board_port_elf(lls_mps2_an500_pil.elf pil_frames.c)
target_compile_definitions(lls_mps2_an500_pil.elf PRIVATE LLS_MPS2_PIL=1)

# The QEMU semihosting tests (they reuse startup.c with -DLLS_STARTUP_SEMIHOSTING).
add_subdirectory("${LLS_FW_DIR}/test/qemu" qemu_tests)
