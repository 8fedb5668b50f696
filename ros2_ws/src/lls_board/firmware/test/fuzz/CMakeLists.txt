# The firmware's fuzz driver (fuzz_firmware.c), a host program built with gcc's
# AddressSanitizer and UBSan over its own copy of the firmware sources it fuzzes:
#
#   cmake -S ros2_ws/src/lls_board/firmware/test/fuzz -B ros2_ws/build_firmware/fuzz
#   cmake --build ros2_ws/build_firmware/fuzz
#   ros2_ws/build_firmware/fuzz/fuzz_firmware --corpus ros2_ws/src/lls_board/firmware/test/fuzz/corpus
#   ros2_ws/build_firmware/fuzz/fuzz_firmware --decoder 1e6 --plans 1e6
#
# (benchmarks/fuzz_firmware.py does all of it.) The sources are listed, not
# globbed: the driver needs the codec and the validator only, and does not
# depend on the rest of the core building.
#
# LLS_FUZZ_SANITIZE=OFF builds the same driver without sanitizers (e.g. for
# gcov); with clang, LLS_FUZZ_LIBFUZZER=ON builds a libFuzzer target of the
# same entry point (LLVMFuzzerTestOneInput) instead.
cmake_minimum_required(VERSION 3.16)
project(lls_firmware_fuzz C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

option(LLS_FUZZ_SANITIZE "build with -fsanitize=address,undefined,float-cast-overflow" ON)
option(LLS_FUZZ_LIBFUZZER "clang only: a libFuzzer target instead of the driver's main" OFF)

get_filename_component(LLS_FW_DEFAULT_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
# Another firmware tree (e.g. a copy with a bug planted, to see the driver catch it).
set(LLS_FW_DIR "${LLS_FW_DEFAULT_DIR}" CACHE PATH "the firmware whose sources are fuzzed")
set(LLS_FUZZ_FIRMWARE_SOURCES
  "${LLS_FW_DIR}/src/cobs.c"
  "${LLS_FW_DIR}/src/crc32.c"
  "${LLS_FW_DIR}/src/framing.c"
  "${LLS_FW_DIR}/src/plan.c"
  "${LLS_FW_DIR}/src/protocol.c")

# The board's state machine (its receive path), when the firmware has one.
if(EXISTS "${LLS_FW_DIR}/include/lls_fw/board.h" AND EXISTS "${LLS_FW_DIR}/src/board.c")
  list(APPEND LLS_FUZZ_FIRMWARE_SOURCES "${LLS_FW_DIR}/src/board.c" "${LLS_FW_DIR}/src/servo.c")
  set(LLS_FUZZ_BOARD ON)
else()
  set(LLS_FUZZ_BOARD OFF)
endif()
message(STATUS "fuzz_firmware: board target ${LLS_FUZZ_BOARD}")

# Every object, the firmware's as much as the driver's, is instrumented; a
# sanitizer report aborts the run (exit status non-zero) at the first error.
set(LLS_FUZZ_OPT -O2 CACHE STRING "the optimisation level of the driver and the firmware's sources")
set(LLS_FUZZ_FLAGS -g ${LLS_FUZZ_OPT} -fno-omit-frame-pointer -ffp-contract=off)
if(LLS_FUZZ_SANITIZE)
  list(APPEND LLS_FUZZ_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
endif()
if(LLS_FUZZ_LIBFUZZER)
  list(APPEND LLS_FUZZ_FLAGS -fsanitize=fuzzer)
endif()

add_executable(fuzz_firmware fuzz_firmware.c ${LLS_FUZZ_FIRMWARE_SOURCES})
target_include_directories(fuzz_firmware PRIVATE "${LLS_FW_DIR}/include")
target_compile_options(fuzz_firmware PRIVATE ${LLS_FUZZ_FLAGS} -Wall -Wextra -Wdouble-promotion -Wshadow
                       -Wstrict-prototypes)
# The driver itself warning-free; the firmware's sources are held to -Werror by their own build.
set_source_files_properties(fuzz_firmware.c PROPERTIES COMPILE_OPTIONS -Werror)
if(LLS_FUZZ_LIBFUZZER)
  target_compile_definitions(fuzz_firmware PRIVATE LLS_FUZZ_LIBFUZZER)
endif()
if(LLS_FUZZ_BOARD)
  target_compile_definitions(fuzz_firmware PRIVATE LLS_FUZZ_BOARD)
endif()
target_link_options(fuzz_firmware PRIVATE ${LLS_FUZZ_FLAGS})
target_link_libraries(fuzz_firmware PRIVATE m)
