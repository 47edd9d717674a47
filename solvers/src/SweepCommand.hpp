#pragma once
// The `granflow sweep` and `granflow merge` commands (main.cpp parses their options).
#include <string>
#include <vector>

namespace granflow::solvers {

struct SweepArgs {
    std::string scene, problem, out, shard = "1/1";
    std::vector<std::string> sets, vary;
    int threads = 0;
    bool resume = false;
};

/// Exit code: 0 when every case of the shard has a row, 130 when a signal stopped it first.
int run_sweep_command(const SweepArgs& a);
int run_merge_command(const std::vector<std::string>& dirs, const std::string& out);

}  // namespace granflow::solvers
