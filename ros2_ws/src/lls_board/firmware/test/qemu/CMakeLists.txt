# The firmware's test programs: each test_*.c here is a plain C program whose
# main() prints with printf and returns its status. It is built twice:
#   on the board (a subdirectory of port/mps2_an500, cross build): test_*.elf,
#     run under QEMU's mps2-an500 with semihosting (scripts/run_qemu_test.sh):
#     printf goes to QEMU's stdout, main's return value is QEMU's exit status;
#   on the host (this directory configured on its own):  test_*, plain executables.
# Both builds link the portable core (lls_firmware_core) and libm, with the same
# -O2 -ffp-contract=off, so a test can print the same digits on both.
cmake_minimum_required(VERSION 3.16)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(lls_firmware_host_tests C)
  get_filename_component(LLS_FW_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
  add_subdirectory("${LLS_FW_DIR}" core EXCLUDE_FROM_ALL)
endif()
if(NOT LLS_FW_DIR)
  get_filename_component(LLS_FW_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
endif()

set(LLS_TEST_WARNINGS -Wall -Wextra -Werror -Wdouble-promotion -Wshadow -Wstrict-prototypes)
file(GLOB LLS_QEMU_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.c")

foreach(src ${LLS_QEMU_TESTS})
  get_filename_component(name "${src}" NAME_WE)
  if(CMAKE_CROSSCOMPILING)
    set(exe "${name}.elf")
    # The port's start-up code in its semihosting variant (startup.c's header).
    add_executable(${exe} "${src}" "${LLS_FW_DIR}/port/mps2_an500/startup.c")
    target_compile_definitions(${exe} PRIVATE LLS_STARTUP_SEMIHOSTING)
    target_link_options(${exe} PRIVATE
      -nostartfiles --specs=rdimon.specs
      "-T${CMAKE_CURRENT_SOURCE_DIR}/qemu_test.ld"
      -Wl,--no-warn-rwx-segments)
    set_target_properties(${exe} PROPERTIES LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/qemu_test.ld")
  else()
    set(exe "${name}")
    add_executable(${exe} "${src}")
    target_compile_options(${exe} PRIVATE -O2 -ffp-contract=off)
  endif()
  target_compile_options(${exe} PRIVATE ${LLS_TEST_WARNINGS})
  target_include_directories(${exe} PRIVATE "${LLS_FW_DIR}/include")
  target_link_libraries(${exe} PRIVATE lls_firmware_core m)
endforeach()

# The instruction counter of benchmarks/bench_firmware.py: a QEMU TCG plugin
# (insn_count_plugin.c), a host shared object QEMU loads (-plugin), built with
# the host tests: libinsn_count_plugin.so.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(insn_count_plugin MODULE insn_count_plugin.c)
  target_compile_options(insn_count_plugin PRIVATE ${LLS_TEST_WARNINGS} -O2 -fvisibility=hidden)
endif()
