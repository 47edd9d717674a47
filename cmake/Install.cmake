# cmake --install: the libraries, the public headers under include/granflow, the shipped tables
# in share/granflow (where DataFiles.cpp looks at run time), the CMake package
# (find_package(granflow): targets granflow::runtime and, unless GRANFLOW_RUNTIME_ONLY,
# granflow::solvers) and granflow.pc for pkg-config.
include(CMakePackageConfigHelpers)

set(granflow_targets granflow_runtime)
set(granflow_header_dirs ${PROJECT_SOURCE_DIR}/runtime/include/)
if(NOT GRANFLOW_RUNTIME_ONLY)
  list(APPEND granflow_targets granflow_solvers)
  list(APPEND granflow_header_dirs ${PROJECT_SOURCE_DIR}/solvers/include/)
endif()
install(TARGETS ${granflow_targets} EXPORT granflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${granflow_header_dirs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${GRANFLOW_DEFAULT_TABLE} ${GRANFLOW_DEFAULT_FULL_TABLE} DESTINATION ${GRANFLOW_INSTALL_DATADIR})

set(granflow_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/granflow)
# What granflow::solvers links that a consumer must find (a runtime-only package asks for none).
set(GRANFLOW_CONFIG_SOLVERS_DEPENDENCIES "")
if(NOT GRANFLOW_RUNTIME_ONLY)
  set(GRANFLOW_CONFIG_SOLVERS_DEPENDENCIES "find_dependency(nlohmann_json 3.11)\n")
  if(NOT GRANFLOW_TOML_HEADER_ONLY)
    string(APPEND GRANFLOW_CONFIG_SOLVERS_DEPENDENCIES "find_dependency(tomlplusplus)\n")
  endif()
endif()
install(EXPORT granflowTargets NAMESPACE granflow:: DESTINATION ${granflow_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/granflowConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/granflowConfig.cmake INSTALL_DESTINATION ${granflow_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granflowConfig.cmake ${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake
        DESTINATION ${granflow_cmake_dir})

# pkg-config: static libraries, so Libs carries what they link (HDF5's libraries by path, as
# find_package(HDF5) gave them).
set(granflow_pc_libs "-lgranflow_runtime")
set(granflow_pc_requires "gsl")
if(NOT GRANFLOW_RUNTIME_ONLY)
  set(granflow_pc_libs "-lgranflow_solvers ${granflow_pc_libs} -lnettle")
  if(NOT GRANFLOW_TOML_HEADER_ONLY)
    set(granflow_pc_libs "${granflow_pc_libs} -ltomlplusplus")
  endif()
  set(granflow_pc_requires "${granflow_pc_requires} nlohmann_json")
endif()
foreach(lib IN LISTS HDF5_C_LIBRARIES)
  if(IS_ABSOLUTE "${lib}")
    string(APPEND granflow_pc_libs " ${lib}")
  else()
    string(APPEND granflow_pc_libs " -l${lib}")
  endif()
endforeach()
string(APPEND granflow_pc_libs " -lmvec")
file(RELATIVE_PATH granflow_pc_up "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(${PROJECT_SOURCE_DIR}/cmake/granflow.pc.in ${PROJECT_BINARY_DIR}/granflow.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/granflow.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
