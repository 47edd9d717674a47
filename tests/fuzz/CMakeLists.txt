# libFuzzer targets (issue 12), built only with GRANFLOW_BUILD_FUZZ=ON and clang (scripts/fuzz):
#   fuzz_scene   parse_scene(text, "fuzz", {})       seeds: corpus/scene/ and scenes/
#   fuzz_set     parse_scene("", "fuzz", {override}) seeds: corpus/set/
#   fuzz_table   CoefficientTable::load(file), FullAverageTable::load(file)
#                                                    seeds: corpus/table/ and the generated ones
# Every project target is compiled with -fsanitize=fuzzer-no-link (top-level CMakeLists.txt), so
# the fuzzer sees the project's coverage; these link libFuzzer's main with -fsanitize=fuzzer.
foreach(target scene set table)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scene PRIVATE granflow_solvers)
target_link_libraries(fuzz_set PRIVATE granflow_solvers)
target_link_libraries(fuzz_table PRIVATE granflow_runtime)

# The table seeds, made from the shipped table at build time (never committed as binaries).
set(table_seeds ${PROJECT_BINARY_DIR}/fuzz-seeds/table)
add_custom_command(OUTPUT ${table_seeds}/small-load.h5
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make-table-seeds ${GRANFLOW_DEFAULT_TABLE}
          ${GRANFLOW_DEFAULT_FULL_TABLE} ${table_seeds}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make-table-seeds ${GRANFLOW_DEFAULT_TABLE} ${GRANFLOW_DEFAULT_FULL_TABLE}
  COMMENT "fuzz_table seeds from ${GRANFLOW_DEFAULT_TABLE}")
add_custom_target(fuzz_table_seeds DEPENDS ${table_seeds}/small-load.h5)
add_dependencies(fuzz_table fuzz_table_seeds)
