// granflow figures: every figure of the paper with data, and granflow's full-average figures.
#include "Cli.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "granflow/app/Figures.hpp"
#include "granflow/io/DataFiles.hpp"

namespace granflow::cli {

namespace {

int run_figures_command(const std::string& out, const std::string& table, const std::string& full_table, bool no_plot) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool tty = ::isatty(2);
    auto progress = [&](const Progress& p) {
        if (!tty) return;
        std::fprintf(stderr, "\r\033[Kgranflow figures: [%zu/%zu] %s", p.done + (p.done < p.total ? 1 : 0), p.total,
                     p.what.c_str());
        std::fflush(stderr);
    };
    OutputSet files(out);
    const auto run = solvers::make_figures(files, table, data_dir() + "/scenes", !no_plot, progress, full_table);
    if (tty) std::fprintf(stderr, "\r\033[K");
    if (!no_plot) {
        for (const auto& f : run.figures) files.stage(f.png);
        plot("plot-figures", {(std::filesystem::path(files.staging()) / run.manifest).string()});
    }
    files.commit();
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::filesystem::path base(out);
    std::printf("Savage (1998) figures from %s, in %.1f s:\n", find_table(table).c_str(), sec);
    for (const auto& f : run.figures)
        std::printf("  Figure %2d  %s%s\n", f.number, (base / (no_plot ? f.csv : f.png)).c_str(),
                    no_plot ? "" : concat("  (data: ", f.csv, ")").c_str());
    std::printf("each scene's full outputs (summary.json, HDF5): %s/runs/; the list: %s\n", out.c_str(),
                (base / run.manifest).c_str());
    return 0;
}

class FiguresCommand final : public Command {
public:
    explicit FiguresCommand(CLI::App& app)
        : sub_(app.add_subcommand("figures", "every figure of the paper with data (4-7, 9-12) and granflow's full-average "
                                             "figures (13-16): PNG and CSV")) {
        sub_->add_option("--out", out_, "output directory (created if missing)")->capture_default_str();
        sub_->add_option("--table", table_, "coefficient table (HDF5); default: the shipped one, " + kTableSearch);
        sub_->add_option("--full-table", full_table_, "full-average table (HDF5), for Figures 13-16; default: " +
                                                          kFullTableSearch);
        sub_->add_flag("--no-plot", no_plot_, "write the CSV data only");
    }
    bool parsed() const override { return static_cast<bool>(*sub_); }
    int run() const override {
        refuse_empty_path(sub_, "--table", table_, "a coefficient table file");
        refuse_empty_path(sub_, "--full-table", full_table_, "a full-average table file");
        return run_figures_command(out_, table_, full_table_, no_plot_);
    }

private:
    CLI::App* sub_;
    std::string out_ = "granflow-out/figures", table_, full_table_;
    bool no_plot_ = false;
};

}  // namespace

std::unique_ptr<Command> figures_command(CLI::App& app) { return std::make_unique<FiguresCommand>(app); }

}  // namespace granflow::cli
