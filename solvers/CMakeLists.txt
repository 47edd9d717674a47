# The solvers (§3 simple shear, §4 vertical chute) and the `granflow` command.
find_package(tomlplusplus REQUIRED)
# SHA-256 of the table in every output's record: GNU Nettle (found in the top CMakeLists.txt; no
# start-up cost, where OpenSSL 3's first digest spends 1.3 ms loading its provider).
add_library(granflow_solvers STATIC
  src/problems/shear/SimpleShear.cpp
  src/problems/chute/ChuteContinuation.cpp
  src/problems/chute/ChuteControl.cpp
  src/problems/chute/ChuteGrid.cpp
  src/problems/chute/ChuteRefinement.cpp
  src/problems/chute/ChuteResidual.cpp
  src/problems/chute/ChuteSampling.cpp
  src/problems/chute/ChuteSolver.cpp
  src/app/Chute.cpp
  src/app/Figures.cpp
  src/app/FiguresExperiment.cpp
  src/app/Problems.cpp
  src/app/Record.cpp
  src/app/Scene.cpp
  src/app/Shear.cpp
  src/app/SweepFiles.cpp
  src/app/Sweeps.cpp
  src/app/Writers.cpp)
add_library(granflow::solvers ALIAS granflow_solvers)
add_dependencies(granflow_solvers granflow_version)
set_target_properties(granflow_solvers PROPERTIES EXPORT_NAME solvers)
target_include_directories(granflow_solvers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                            PRIVATE ${PROJECT_BINARY_DIR}/generated)
# Header-only Eigen is a build-time need only; nettle and toml++ are linked by name once installed.
# toml++ compiled in from its headers (GRANFLOW_TOML_HEADER_ONLY) is a build-time need only too.
if(GRANFLOW_TOML_HEADER_ONLY)
  set(granflow_toml $<BUILD_INTERFACE:tomlplusplus::tomlplusplus>)
else()
  set(granflow_toml tomlplusplus::tomlplusplus)
endif()
target_link_libraries(granflow_solvers PUBLIC granflow_runtime nlohmann_json::nlohmann_json
                      PRIVATE ${granflow_toml} $<BUILD_INTERFACE:Eigen3::Eigen> $<BUILD_INTERFACE:PkgConfig::NETTLE>
                              $<INSTALL_INTERFACE:nettle>)

add_executable(granflow apps/granflow/main.cpp apps/granflow/Cli.cpp apps/granflow/CoefficientsCommand.cpp
                        apps/granflow/ShearCommand.cpp apps/granflow/ChuteCommand.cpp apps/granflow/FiguresCommand.cpp
                        apps/granflow/ClosuresCommand.cpp apps/granflow/SweepCommand.cpp)
# granflow_tablegen: `coefficients --mean-xy --source direct` integrates the full average itself.
target_link_libraries(granflow PRIVATE granflow_solvers granflow_tablegen CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(granflow PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(granflow PRIVATE GRANFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
