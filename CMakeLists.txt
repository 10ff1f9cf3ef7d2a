cmake_minimum_required(VERSION 3.13.4)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
deal_ii_initialize_cached_variables()
project(plydem LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

option(PLYDEM_NATIVE "Compile the deal.II-free hot kernels for the host CPU (-march=native)" ON)

set(PLYDEM_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

file(GLOB_RECURSE PLYDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/source/*/*.cc)
add_library(plydem_lib STATIC ${PLYDEM_SOURCES})
target_include_directories(plydem_lib PUBLIC ${CMAKE_SOURCE_DIR}/include)
# Checkpoints are HDF5 files written with the high-level API of the HDF5 that deal.II
# is built with (its include directory comes with deal.II's target).
find_library(PLYDEM_HDF5_HL NAMES hdf5_hl
             HINTS /usr/lib/x86_64-linux-gnu/hdf5/openmpi/lib /usr/lib/x86_64-linux-gnu/hdf5/openmpi
             REQUIRED)
# Fibre-aligned ply meshes are made through the Gmsh API (the Gmsh deal.II is built with).
find_library(PLYDEM_GMSH NAMES gmsh REQUIRED)
target_link_libraries(plydem_lib Eigen3::Eigen ${PLYDEM_HDF5_HL} ${PLYDEM_GMSH})
target_compile_options(plydem_lib PRIVATE ${PLYDEM_WARNINGS})
# INCLUDE in a scene may reach the scenes shipped under prm/.
target_compile_definitions(plydem_lib PRIVATE PLYDEM_PRM_DIR="${CMAKE_SOURCE_DIR}/prm")
deal_ii_setup_target(plydem_lib)

# The explicit-step kernels include no deal.II header, so they may be compiled for
# the host CPU without changing the ABI of any deal.II type.
file(GLOB PLYDEM_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/source/*/*_kernel.cc)
set_source_files_properties(${PLYDEM_KERNELS} PROPERTIES COMPILE_OPTIONS "-O3;-ffast-math;-fno-finite-math-only")
if(PLYDEM_NATIVE)
  set_property(SOURCE ${PLYDEM_KERNELS} APPEND PROPERTY COMPILE_OPTIONS "-march=native")
endif()
# The update of v and u goes through its vector or its scalar path depending on where a
# range of dofs begins (a thread's, a rank's): the same IEEE operations in the same
# order in both, so that a dof's motion does not depend on the split.
set_property(SOURCE ${CMAKE_SOURCE_DIR}/source/solver/update_kernel.cc APPEND PROPERTY
             COMPILE_OPTIONS "-fno-fast-math;-ffp-contract=off")

add_executable(plydem source/main.cc)
target_link_libraries(plydem plydem_lib)
target_compile_options(plydem PRIVATE ${PLYDEM_WARNINGS})
deal_ii_setup_target(plydem)

add_executable(plydem_bench bench/bench_step.cc)
target_link_libraries(plydem_bench plydem_lib)
deal_ii_setup_target(plydem_bench)

enable_testing()
add_subdirectory(tests)
