cmake_minimum_required(VERSION 3.16)
project(lls_board C)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)   # -O2 (firmware/CMakeLists.txt), as on the board; empty would be -O0
endif()

find_package(ament_cmake REQUIRED)
find_package(ament_cmake_python REQUIRED)

# The firmware's portable core, built for this host as liblls_firmware.so
# (the Cortex-M7 build of the same sources: scripts/build_firmware.sh).
add_subdirectory(firmware)
install(TARGETS lls_firmware LIBRARY DESTINATION lib)
install(DIRECTORY firmware/include/ DESTINATION include)

# The ctypes binding (lls_board/), which finds the library through the ament index.
ament_python_install_package(${PROJECT_NAME})

# For packages that link the firmware on the host (lls_plant: the sim's closed loop in C).
ament_export_include_directories(include)
ament_export_libraries(lls_firmware)

ament_package()
