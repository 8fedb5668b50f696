cmake_minimum_required(VERSION 3.16)
project(lls_plant C)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)   # -O2 below; an empty build type would be -O0
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

find_package(ament_cmake REQUIRED)
find_package(ament_cmake_python REQUIRED)
find_package(lls_board REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# MuJoCo's C library and headers, as the mujoco Python wheel ships them: the
# same libmujoco the Python bindings load, so both step one mjModel/mjData.
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
  OUTPUT_VARIABLE MUJOCO_PY_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE mujoco_found)
if(NOT mujoco_found EQUAL 0)
  message(FATAL_ERROR "lls_plant needs the mujoco Python package for ${Python3_EXECUTABLE}")
endif()
file(GLOB MUJOCO_LIBRARY "${MUJOCO_PY_DIR}/libmujoco.so*")
if(NOT MUJOCO_LIBRARY)
  message(FATAL_ERROR "no libmujoco.so in ${MUJOCO_PY_DIR}")
endif()
list(GET MUJOCO_LIBRARY 0 MUJOCO_LIBRARY)

add_library(lls_plant SHARED src/plant.c src/closed_loop.c src/hypot2.c)
set_target_properties(lls_plant PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                      INSTALL_RPATH "${MUJOCO_PY_DIR}" BUILD_RPATH "${MUJOCO_PY_DIR}")
target_include_directories(lls_plant PRIVATE include ${lls_board_INCLUDE_DIRS} "${MUJOCO_PY_DIR}/include")
# The same doubles as the Python model it replaced: no fused multiply-adds.
target_compile_options(lls_plant PRIVATE -Wall -Wextra -Werror -ffp-contract=off)
target_link_libraries(lls_plant PRIVATE ${lls_board_LIBRARIES} "${MUJOCO_LIBRARY}" m)
install(TARGETS lls_plant LIBRARY DESTINATION lib)

ament_python_install_package(${PROJECT_NAME})
ament_package()
