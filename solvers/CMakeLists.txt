# The solvers (§3 simple shear, §4 vertical chute) and the `granflow` command.
find_package(tomlplusplus REQUIRED)
# SHA-256 of the table in every output's record: GNU Nettle (no start-up cost; OpenSSL 3's first
# digest spends 1.3 ms loading its provider).
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
add_library(granflow_solvers STATIC src/Chute.cpp src/ChuteContinuation.cpp src/ChuteGrid.cpp src/ChuteNewton.cpp src/ChuteResidual.cpp src/ChuteSolver.cpp src/ChuteRefinement.cpp src/ChuteSampling.cpp src/Figures.cpp src/Record.cpp src/Scene.cpp
  src/SimpleShear.cpp src/Writers.cpp)
target_include_directories(granflow_solvers PUBLIC include)
target_link_libraries(granflow_solvers PUBLIC granflow_runtime PRIVATE tomlplusplus::tomlplusplus Eigen3::Eigen PkgConfig::NETTLE)

add_executable(granflow src/main.cpp)
# granflow_tablegen: `coefficients --mean-xy --source direct` integrates the full average itself.
target_link_libraries(granflow PRIVATE granflow_solvers granflow_tablegen CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(granflow PRIVATE GRANFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
