# The board firmware's portable core (servo, plans, protocol, board state machine).
#
# Host build (this file, from the lls_board package or on its own):
#   liblls_firmware.so  the core as a shared library, loaded by lls_board's ctypes binding
#                       (the simulated board, the emulator, the standalone runner, the tests).
# The Cortex-M7 build of the same sources: scripts/build_firmware.sh (cmake/arm-none-eabi.cmake).
cmake_minimum_required(VERSION 3.16)
project(lls_firmware C)

# Optimised by default, as the board build is (-O2 there): a build type left empty would be -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CROSSCOMPILING)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

# The same doubles on the host and the board: no fused multiply-adds on either.
set(LLS_FW_WARNINGS -Wall -Wextra -Werror -Wdouble-promotion -Wshadow -Wstrict-prototypes)
set(LLS_FW_FP -ffp-contract=off)

file(GLOB LLS_FW_CORE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.c")

add_library(lls_firmware_core STATIC ${LLS_FW_CORE_SOURCES})
target_include_directories(lls_firmware_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_compile_options(lls_firmware_core PRIVATE ${LLS_FW_WARNINGS} ${LLS_FW_FP})
set_target_properties(lls_firmware_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(lls_firmware_core PUBLIC m)
  add_library(lls_firmware SHARED ${LLS_FW_CORE_SOURCES})
  target_include_directories(lls_firmware PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
  target_compile_options(lls_firmware PRIVATE ${LLS_FW_WARNINGS} ${LLS_FW_FP})
  target_link_libraries(lls_firmware PRIVATE m)
endif()
