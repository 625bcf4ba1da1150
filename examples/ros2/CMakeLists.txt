# A ROS 2 (ament_cmake) package driving a kiwi robot along omnisynth's exact
# time-optimal motions: the node kiwi_cmd_vel (rclcpp; cmd_vel from
# goal_pose and odom). Without ROS 2 (no ament_cmake found) it builds only
# the ROS-free demo of the same planning code, kiwi_commands_demo, and its
# test, which omnisynth's crates/omnisynth-c/ci.sh runs:
#
#   cmake -S examples/ros2 -B build/ros2 && cmake --build build/ros2 && ctest --test-dir build/ros2
#
# In a colcon workspace: symlink or copy this directory into src/ and
# `colcon build --packages-select omnisynth_ros2` (OMNISYNTH_ROOT names the
# omnisynth checkout when the package is not inside it).
cmake_minimum_required(VERSION 3.16)
project(omnisynth_ros2 CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The omnisynth C library: built by cargo, linked as an imported static library.
get_filename_component(OMNISYNTH_DEFAULT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(OMNISYNTH_ROOT "${OMNISYNTH_DEFAULT_ROOT}" CACHE PATH "the omnisynth checkout")
find_program(CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(OMNISYNTH_TARGET_DIR "$ENV{CARGO_TARGET_DIR}")
else()
  set(OMNISYNTH_TARGET_DIR "${OMNISYNTH_ROOT}/target")
endif()
set(OMNISYNTH_STATIC_LIB "${OMNISYNTH_TARGET_DIR}/release/libomnisynth_c.a")
add_custom_target(omnisynth_cargo
  COMMAND "${CARGO}" build --release -p omnisynth-c
  WORKING_DIRECTORY "${OMNISYNTH_ROOT}"
  BYPRODUCTS "${OMNISYNTH_STATIC_LIB}"
  COMMENT "cargo build --release -p omnisynth-c"
  USES_TERMINAL)
find_package(Threads REQUIRED)
add_library(omnisynth::omnisynth STATIC IMPORTED GLOBAL)
set_target_properties(omnisynth::omnisynth PROPERTIES
  IMPORTED_LOCATION "${OMNISYNTH_STATIC_LIB}"
  INTERFACE_INCLUDE_DIRECTORIES "${OMNISYNTH_ROOT}/crates/omnisynth-c/include"
  INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS};m")
add_dependencies(omnisynth::omnisynth omnisynth_cargo)

add_executable(kiwi_commands_demo src/demo_commands.cpp)
target_include_directories(kiwi_commands_demo PRIVATE include)
target_link_libraries(kiwi_commands_demo PRIVATE omnisynth::omnisynth)
target_compile_options(kiwi_commands_demo PRIVATE -Wall -Wextra -Werror)

find_package(ament_cmake QUIET)
if(ament_cmake_FOUND)
  find_package(rclcpp REQUIRED)
  find_package(geometry_msgs REQUIRED)
  find_package(nav_msgs REQUIRED)
  find_package(tf2 REQUIRED)
  add_executable(kiwi_cmd_vel src/kiwi_cmd_vel_node.cpp)
  target_include_directories(kiwi_cmd_vel PRIVATE include)
  target_link_libraries(kiwi_cmd_vel omnisynth::omnisynth)
  ament_target_dependencies(kiwi_cmd_vel rclcpp geometry_msgs nav_msgs tf2)
  install(TARGETS kiwi_cmd_vel kiwi_commands_demo DESTINATION lib/${PROJECT_NAME})
  ament_package()
else()
  message(STATUS "ament_cmake not found: building the ROS-free demo only")
  enable_testing()
  add_test(NAME kiwi_commands_demo COMMAND kiwi_commands_demo)
endif()
