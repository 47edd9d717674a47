# The solvers (§3 simple shear, §4 vertical chute) and the `granflow` command.
find_package(tomlplusplus REQUIRED)
# SHA-256 of the table in every output's record: GNU Nettle (found in the top CMakeLists.txt; no
# start-up cost, where OpenSSL 3's first digest spends 1.3 ms loading its provider).
add_library(granflow_solvers STATIC src/Chute.cpp src/ChuteContinuation.cpp src/ChuteGrid.cpp src/ChuteNewton.cpp src/ChuteResidual.cpp src/ChuteSolver.cpp src/ChuteRefinement.cpp src/ChuteSampling.cpp src/ChuteControl.cpp src/FiguresExperiment.cpp src/Figures.cpp src/Record.cpp src/Scene.cpp
  src/SimpleShear.cpp src/SweepFiles.cpp src/Sweeps.cpp src/Writers.cpp)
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

add_executable(granflow src/main.cpp src/SweepCommand.cpp)
# granflow_tablegen: `coefficients --mean-xy --source direct` integrates the full average itself.
target_link_libraries(granflow PRIVATE granflow_solvers granflow_tablegen CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(granflow PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(granflow PRIVATE GRANFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
