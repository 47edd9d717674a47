# The three tasks of docs/tasks.md from C++, against an installed granflow:
#     cmake -S examples/tasks -B build-tasks -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-tasks
#     build-tasks/coefficients 33.3          # A, A_normal, B, D at phi = 33.3 deg
#     build-tasks/chute scenes/paper-fig9.toml [key=value ...]   # the chute for a material
#     build-tasks/layers scenes/paper-fig9.toml > layers.csv     # delta against b, 5d..200d
#     scripts/plot-sweep layers.csv --x half_width_d --y delta_u_d,delta_nu_d,delta_T_d --logx -o layers.png
cmake_minimum_required(VERSION 3.25)
project(granflow_tasks LANGUAGES CXX)
find_package(granflow 0.1 REQUIRED COMPONENTS runtime solvers)
add_executable(coefficients coefficients.cpp)
target_link_libraries(coefficients PRIVATE granflow::runtime)
foreach(task chute layers)
  add_executable(${task} ${task}.cpp)
  target_link_libraries(${task} PRIVATE granflow::solvers)
endforeach()
