# The `granflow` command: coefficient queries now; the solvers of §3 and §4 join it.
add_executable(granflow src/main.cpp)
target_link_libraries(granflow PRIVATE granflow_runtime CLI11::CLI11 nlohmann_json::nlohmann_json)
