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
# The libraries look for the tables in the data directory of the prefix they were configured
# with (runtime/src/io/DataFiles.cpp). `cmake --install --prefix P` to another prefix moves the
# files but not that: say so.
install(CODE "
  if(NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"${CMAKE_INSTALL_PREFIX}\")
    message(WARNING \"granflow: installing to \${CMAKE_INSTALL_PREFIX}, but the libraries were configured for \"
                    \"${CMAKE_INSTALL_PREFIX} and will look for the tables in ${CMAKE_INSTALL_PREFIX}/${GRANFLOW_INSTALL_DATADIR}. \"
                    \"Configure with -DCMAKE_INSTALL_PREFIX=\${CMAKE_INSTALL_PREFIX}, or set GRANFLOW_TABLE at run time.\")
  endif()")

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
if(GRANFLOW_RUNTIME_ONLY)
  set(GRANFLOW_CONFIG_HAS_SOLVERS FALSE)
else()
  set(GRANFLOW_CONFIG_HAS_SOLVERS TRUE)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/granflowConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/granflowConfig.cmake INSTALL_DESTINATION ${granflow_cmake_dir}
                              PATH_VARS GRANFLOW_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granflowConfig.cmake ${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake
        DESTINATION ${granflow_cmake_dir})

# pkg-config: static libraries, so Libs carries what they link (HDF5's libraries by path, as
# find_package(HDF5) gave them).
set(granflow_pc_libs "-lgranflow_runtime -lnettle")
set(granflow_pc_requires "gsl")
if(NOT GRANFLOW_RUNTIME_ONLY)
  set(granflow_pc_libs "-lgranflow_solvers ${granflow_pc_libs}")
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
