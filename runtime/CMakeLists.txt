# granflow::runtime: the coefficient tables, exact coefficients, closures and the full-average
# table. Needs GSL, HDF5 and GNU Nettle (the SHA-256 of a table: TableFile.hpp).
add_library(granflow_runtime STATIC
  src/base/ErrorHandlers.cpp
  src/numerics/BlockNewton.cpp
  src/numerics/Roots.cpp
  src/io/AtomicFile.cpp
  src/io/DataFiles.cpp
  src/io/Hdf5File.cpp
  src/io/TableFile.cpp
  src/model/Coefficients.cpp
  src/model/ExactCoefficients.cpp
  src/model/FrictionAngle.cpp
  src/model/Model.cpp
  src/tables/CoefficientSource.cpp
  src/tables/CoefficientTable.cpp
  src/tables/FullAverageTable.cpp
  src/tables/PhiInterpolant.cpp
  src/tables/TableSchema.cpp
  src/closures/Closures.cpp
  src/closures/ShearClosure.cpp)
add_library(granflow::runtime ALIAS granflow_runtime)
set_target_properties(granflow_runtime PROPERTIES EXPORT_NAME runtime)
add_dependencies(granflow_runtime granflow_version)
target_compile_features(granflow_runtime PUBLIC cxx_std_20)
target_include_directories(granflow_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                            PRIVATE ${PROJECT_BINARY_DIR}/generated ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(granflow_runtime PUBLIC GSL::gsl PRIVATE ${HDF5_C_LIBRARIES} $<BUILD_INTERFACE:PkgConfig::NETTLE>
                                                               $<INSTALL_INTERFACE:nettle>)
# Where DataFiles.cpp looks for the shipped tables at run time, and their SHA-256 (private: no
# public header uses them). A changed table in tables/ configures again (CMAKE_CONFIGURE_DEPENDS).
# A table missing then (scripts/run makes one) is known by no checksum: nothing is compared.
foreach(pair "table;savage1998.h5" "full_table;full-average.h5")
  list(GET pair 0 name)
  list(GET pair 1 file)
  set(path ${PROJECT_SOURCE_DIR}/tables/${file})
  set(granflow_${name}_sha256 "")
  if(EXISTS ${path})
    file(SHA256 ${path} granflow_${name}_sha256)
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
endforeach()
set_source_files_properties(src/io/DataFiles.cpp PROPERTIES COMPILE_DEFINITIONS
  "GRANFLOW_INSTALL_DATADIR=\"${CMAKE_INSTALL_PREFIX}/${GRANFLOW_INSTALL_DATADIR}\";GRANFLOW_SOURCE_TABLES=\"${PROJECT_SOURCE_DIR}/tables\";GRANFLOW_SHIPPED_TABLE_SHA256=\"${granflow_table_sha256}\";GRANFLOW_SHIPPED_FULL_TABLE_SHA256=\"${granflow_full_table_sha256}\"")
# The closure kernel vectorises with OpenMP SIMD pragmas (no OpenMP runtime) and libmvec.
set_source_files_properties(src/closures/Closures.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
target_link_libraries(granflow_runtime PUBLIC mvec)
