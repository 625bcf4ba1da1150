# OMPL example for omnisynth: KiwiStateSpace, KiwiMotionValidator, an RRT*
# demo and a test. Needs Debian's libompl-dev, cmake and a Rust toolchain:
#
#   cmake -S examples/ompl -B build/ompl -DCMAKE_BUILD_TYPE=Release
#   cmake --build build/ompl -j2
#   ctest --test-dir build/ompl --output-on-failure
#   build/ompl/kiwi_rrtstar 10
#   build/ompl/kiwi_bench           # distance against Reeds-Shepp and Dubins
#
# The Rust static library is built by a `cargo build` step (Debian has no
# corrosion package) and linked as an imported target.
cmake_minimum_required(VERSION 3.16)
project(omnisynth_ompl CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(ompl REQUIRED CONFIG)
find_package(Threads REQUIRED)
# Debian's omplConfig.cmake lists the boost .so links of the -dev packages,
# which libompl-dev does not pull in; libompl.so carries those dependencies
# itself, so keep only the entries that exist.
set(KIWI_OMPL_LIBRARIES "")
foreach(lib IN LISTS OMPL_LIBRARIES)
  if(NOT IS_ABSOLUTE "${lib}" OR EXISTS "${lib}")
    list(APPEND KIWI_OMPL_LIBRARIES "${lib}")
  endif()
endforeach()

get_filename_component(OMNISYNTH_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
find_program(CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(OMNISYNTH_TARGET_DIR "$ENV{CARGO_TARGET_DIR}")
else()
  set(OMNISYNTH_TARGET_DIR "${OMNISYNTH_ROOT}/target")
endif()
set(OMNISYNTH_STATIC_LIB "${OMNISYNTH_TARGET_DIR}/release/libomnisynth_c.a")

# Always ask cargo (it knows when the library is up to date).
add_custom_target(omnisynth_cargo
  COMMAND "${CARGO}" build --release -p omnisynth-c
  WORKING_DIRECTORY "${OMNISYNTH_ROOT}"
  BYPRODUCTS "${OMNISYNTH_STATIC_LIB}"
  COMMENT "cargo build --release -p omnisynth-c"
  USES_TERMINAL)

add_library(omnisynth::omnisynth STATIC IMPORTED GLOBAL)
set_target_properties(omnisynth::omnisynth PROPERTIES
  IMPORTED_LOCATION "${OMNISYNTH_STATIC_LIB}"
  INTERFACE_INCLUDE_DIRECTORIES "${OMNISYNTH_ROOT}/crates/omnisynth-c/include"
  # What Rust's std needs from the system (cargo rustc -- --print native-static-libs).
  INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS};m")
add_dependencies(omnisynth::omnisynth omnisynth_cargo)

add_library(kiwi_ompl STATIC src/KiwiStateSpace.cpp)
target_include_directories(kiwi_ompl PUBLIC include src ${OMPL_INCLUDE_DIRS})
target_link_libraries(kiwi_ompl PUBLIC omnisynth::omnisynth ${KIWI_OMPL_LIBRARIES})
target_compile_options(kiwi_ompl PRIVATE -Wall -Wextra)

add_executable(kiwi_rrtstar src/demo_rrtstar.cpp)
target_link_libraries(kiwi_rrtstar PRIVATE kiwi_ompl)

add_executable(kiwi_test src/test_kiwi.cpp)
target_link_libraries(kiwi_test PRIVATE kiwi_ompl)

# KiwiStateSpace::distance against OMPL's Reeds-Shepp and Dubins distances.
add_executable(kiwi_bench src/bench_distance.cpp)
target_link_libraries(kiwi_bench PRIVATE kiwi_ompl)

enable_testing()
add_test(NAME kiwi_ompl COMMAND kiwi_test)
set_tests_properties(kiwi_ompl PROPERTIES TIMEOUT 1200)
