add_library(granflow_runtime STATIC
  src/CoefficientTable.cpp
  src/Coefficients.cpp
  src/CoefficientSource.cpp
  src/Closures.cpp
  src/ExactCoefficients.cpp
  src/FrictionAngle.cpp
  src/FullAverageTable.cpp
  src/ShearClosure.cpp
  src/Model.cpp
  src/TableSchema.cpp
  src/Hdf5File.cpp
  src/PhiInterpolant.cpp
  src/AtomicFile.cpp)
add_dependencies(granflow_runtime granflow_version)
target_include_directories(granflow_runtime PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_include_directories(granflow_runtime PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(granflow_runtime PUBLIC GSL::gsl nlohmann_json::nlohmann_json PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(granflow_runtime PUBLIC GRANFLOW_DEFAULT_TABLE="${GRANFLOW_DEFAULT_TABLE}"
                           GRANFLOW_DEFAULT_FULL_TABLE="${GRANFLOW_DEFAULT_FULL_TABLE}")
# The closure kernel vectorises with OpenMP SIMD pragmas (no OpenMP runtime) and libmvec.
set_source_files_properties(src/Closures.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
target_link_libraries(granflow_runtime PUBLIC mvec)
