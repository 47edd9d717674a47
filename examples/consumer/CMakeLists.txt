# A program of a user's own that uses granflow: the coefficients at phi = 20 deg and the
# closures of §2 at one (nu, T). Either against an installed granflow,
#     cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
# or with granflow's source tree as a subproject (no install):
#     cmake -S examples/consumer -B build-consumer -DGRANFLOW_SOURCE_DIR=<granflow>
# -DCONSUMER_SHARED=ON links the shared library (granflow::runtime_shared) instead of the static one.
cmake_minimum_required(VERSION 3.25)
project(granflow_consumer LANGUAGES CXX)

set(GRANFLOW_SOURCE_DIR "" CACHE PATH "granflow's source tree, to build it as a subproject instead of find_package")
if(GRANFLOW_SOURCE_DIR)
  set(GRANFLOW_RUNTIME_ONLY ON CACHE BOOL "")  # this program needs granflow::runtime only
  add_subdirectory(${GRANFLOW_SOURCE_DIR} granflow EXCLUDE_FROM_ALL)
else()
  find_package(granflow 0.1 REQUIRED)
endif()

option(CONSUMER_SHARED "Link libgranflow_runtime.so (granflow::runtime_shared)" OFF)
add_executable(consumer main.cpp)
if(CONSUMER_SHARED)
  target_link_libraries(consumer PRIVATE granflow::runtime_shared)
else()
  target_link_libraries(consumer PRIVATE granflow::runtime)
endif()
