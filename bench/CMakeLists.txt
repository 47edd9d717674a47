# The shipped tables by name, for the benchmarks (the libraries find them at run time instead).
add_library(granflow_bench_paths INTERFACE)
target_compile_definitions(granflow_bench_paths INTERFACE GRANFLOW_DEFAULT_TABLE="${GRANFLOW_DEFAULT_TABLE}"
                                                          GRANFLOW_DEFAULT_FULL_TABLE="${GRANFLOW_DEFAULT_FULL_TABLE}")
add_executable(bench_coefficients bench_coefficients.cpp)
target_link_libraries(bench_coefficients PRIVATE granflow_bench_paths granflow_tablegen benchmark::benchmark)
add_executable(bench_runtime bench_runtime.cpp)
target_link_libraries(bench_runtime PRIVATE granflow_bench_paths granflow_runtime benchmark::benchmark)
set_source_files_properties(bench_runtime.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE granflow_bench_paths granflow_solvers benchmark::benchmark)
add_executable(bench_full_average bench_full_average.cpp)
target_link_libraries(bench_full_average PRIVATE granflow_bench_paths granflow_tablegen benchmark::benchmark)
