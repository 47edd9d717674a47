cmake_minimum_required(VERSION 3.25)
project(granflow VERSION 0.1.0 LANGUAGES C CXX)

# granflow: Savage (1998) slow dense granular flow — coefficient tables, runtime closures, solvers.
# Layers: runtime/ (lightweight library) <- tablegen/ (offline tool) ; solvers/ use runtime/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GRANFLOW_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GRANFLOW_BUILD_BENCH "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# errno from libm is never read: lets sqrt inline and common subexpressions merge.
add_compile_options(-fno-math-errno)

find_package(PkgConfig REQUIRED)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
find_library(CUBATURE_LIBRARY NAMES cubature REQUIRED)
find_path(CUBATURE_INCLUDE_DIR NAMES cubature.h REQUIRED)

# The generator version (git describe), refreshed at every build, not only at configure time.
add_custom_target(granflow_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/granflow/Version.hpp
          -DFALLBACK=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/Version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/granflow/Version.hpp
  COMMENT "granflow version header")

# Where the shipped table lives: the default table for every command.
set(GRANFLOW_DEFAULT_TABLE ${CMAKE_SOURCE_DIR}/tables/savage1998.h5)

add_subdirectory(runtime)
add_subdirectory(tablegen)
add_subdirectory(solvers)

if(GRANFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRANFLOW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
