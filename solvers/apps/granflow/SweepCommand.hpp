#pragma once
// The `granflow sweep` and `granflow merge` commands: their options (added to granflow's app
// here) and what they run.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace granflow::solvers {

struct SweepArgs {
    std::string scene, problem, out = "granflow-out/sweep", shard = "1/1";
    std::vector<std::string> sets, vary;
    int threads = 0;
    bool resume = false, overwrite = false;
};

struct MergeArgs {
    std::vector<std::string> dirs;
    std::string out;
    bool overwrite = false;
};

/// Adds the two subcommands to `app`, their options stored in `s` and `m`; returns them.
std::pair<CLI::App*, CLI::App*> add_sweep_commands(CLI::App& app, SweepArgs& s, MergeArgs& m);

/// `granflow sweep` and `granflow merge` as granflow's main() holds them: added to the app at
/// construction; run() runs the one parsed, -1 when neither was.
class SweepCommands {
public:
    explicit SweepCommands(CLI::App& app);
    SweepCommands(const SweepCommands&) = delete;  // the app holds references to its members
    SweepCommands& operator=(const SweepCommands&) = delete;
    bool parsed() const { return static_cast<bool>(*commands_.first) || static_cast<bool>(*commands_.second); }
    int run() const;

private:
    SweepArgs sweep_;
    MergeArgs merge_;
    std::pair<CLI::App*, CLI::App*> commands_;
};

/// Exit code: 0 when every case of the shard has a row, 128 + the signal (130 for Ctrl-C, 143 for
/// SIGTERM) when a signal stopped it first. A run that finds another run's sweep.h5 in its --out
/// when it commits leaves it, writes into a sibling folder (SweepOutput) and throws an
/// OutputError naming that folder.
int run_sweep_command(const SweepArgs& a);
int run_merge_command(const MergeArgs& a);

}  // namespace granflow::solvers
