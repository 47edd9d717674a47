// `granflow sweep` and `granflow merge` (docs/sweeps.md).
#include "SweepCommand.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "granflow/Error.hpp"
#include "granflow/solvers/SweepFiles.hpp"

namespace granflow::solvers {

namespace {

// Ctrl-C (or a batch system's SIGTERM) stops a sweep between cases; a second one is the usual
// signal cleanup (OutputSet's staged files removed) and death. A signal the caller ignores (nohup)
// stays ignored.
std::atomic<int> g_signal{0};
std::atomic<bool> g_stop{false};
struct sigaction g_previous_int, g_previous_term;

extern "C" void on_stop_signal(int sig) {
    if (!g_stop.exchange(true)) {
        g_signal = sig;
        return;
    }
    sigaction(SIGINT, &g_previous_int, nullptr);
    sigaction(SIGTERM, &g_previous_term, nullptr);
    raise(sig);
}

struct StopOnSignal {
    StopOnSignal() {
        g_stop = false, g_signal = 0;
        struct sigaction a {};
        a.sa_handler = on_stop_signal;
        a.sa_flags = SA_RESTART;
        sigemptyset(&a.sa_mask);
        for (auto [sig, previous] : {std::pair{SIGINT, &g_previous_int}, {SIGTERM, &g_previous_term}}) {
            sigaction(sig, nullptr, previous);
            if (previous->sa_handler != SIG_IGN) sigaction(sig, &a, nullptr);
        }
    }
    ~StopOnSignal() {
        sigaction(SIGINT, &g_previous_int, nullptr);
        sigaction(SIGTERM, &g_previous_term, nullptr);
    }
};

std::string clock_text(double s) {
    const long t = static_cast<long>(s + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    return buf;
}

// One line on a terminal, redrawn: cases done, failed, time per case and the time left.
void draw_progress(const SweepProgress& p) {
    constexpr int width = 30;
    const double f = p.total ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
    std::string bar(static_cast<std::size_t>(f * width), '#');
    bar.resize(width, '.');
    const double per = p.done ? p.elapsed_s / static_cast<double>(p.done) : 0;
    const std::string eta = p.done ? clock_text(per * static_cast<double>(p.total - p.done)) : "?";
    std::fprintf(stderr, "\r[%s] %zu/%zu cases, %zu failed, %.3g ms/case, ETA %s   ", bar.c_str(), p.done, p.total,
                 p.failed, 1e3 * per, eta.c_str());
    std::fflush(stderr);
}

void write_all(const std::string& out, const SweepFile& head, const std::vector<SweepRow>& rows) {
    OutputSet files(out);
    write_sweep(files, head, rows);
    files.commit();
}

}  // namespace

namespace {

// What makes a file's rows another sweep's than the plan's, in words.
std::string difference(const SweepFile& old, const SweepPlan& plan) {
    if (old.problem != plan.problem) return concat("the problem (", old.problem, " there, ", plan.problem, " now)");
    if (old.axes.size() != plan.axes.size()) return concat(old.axes.size(), " --vary there, ", plan.axes.size(), " now");
    for (std::size_t k = 0; k < old.axes.size(); ++k)
        if (old.axes[k].key != plan.axes[k].key || old.axes[k].values != plan.axes[k].values)
            return concat("--vary ", k + 1, " (", old.axes[k].key, " with ", old.axes[k].values.size(), " values there, ",
                          plan.axes[k].key, " with ", plan.axes[k].values.size(), " now, or other values)");
    return "the scene's text, the --set overrides, a table's contents or the granflow version";
}

// The rows of DIR/sweep.h5 to keep, and its columns; a file of another sweep is refused.
SweepFile resumed(const std::string& file, const SweepPlan& plan, const Shard& shard) {
    SweepFile old = read_sweep(file);
    if (old.shard.shard != shard.shard || old.shard.shards != shard.shards)
        throw BadInput("--shard", concat("'", shard.shard, "/", shard.shards, "'"),
                       concat("'", old.shard.shard, "/", old.shard.shards, "', the shard of '", file, "'"),
                       "--resume finishes the shard the file holds; run with --overwrite to start another there");
    if (old.fingerprint != plan.fingerprint)
        throw Error(concat("--resume: '", file, "' is from another sweep (not the same: ", difference(old, plan),
                           "); run with --overwrite to start again, or choose another --out"),
                    Error::Kind::BadInput);
    return old;
}

}  // namespace

int run_sweep_command(const SweepArgs& a) {
    const std::string text = read_scene_file(a.scene);
    std::vector<SweepAxis> axes;
    for (const auto& v : a.vary) axes.push_back(parse_vary(v));
    SweepOptions o;
    o.shard = parse_shard(a.shard);
    if (a.threads < 0 || a.threads > 1024)
        throw BadInput("--threads", static_cast<double>(a.threads), "[0, 1024]", "0 is every core");
    o.threads = a.threads;
    const SweepPlan plan = plan_sweep(a.problem, text, std::filesystem::absolute(a.scene).lexically_normal().string(),
                                      a.sets, axes);
    const std::string file = (std::filesystem::path(a.out) / "sweep.h5").string();
    SweepFile head = sweep_header(plan, o.shard);
    if (std::filesystem::exists(file) && !a.resume && !a.overwrite)
        throw Error(concat("--out '", a.out, "' holds a sweep.h5 already: --resume to finish it, --overwrite to replace it"),
                    Error::Kind::BadInput);
    if (a.resume && std::filesystem::exists(file)) {
        SweepFile old = resumed(file, plan, o.shard);
        o.done = std::move(old.rows);
        head.columns = std::move(old.columns);
    }
    { OutputSet probe_out(a.out); probe_out.stage("sweep.csv"); }  // an --out that cannot be written fails now
    const bool tty = ::isatty(STDERR_FILENO) == 1;
    if (tty) o.on_progress = draw_progress;
    o.checkpoint_s = 10;
    o.on_checkpoint = [&](const std::vector<SweepRow>& rows) { write_all(a.out, head, rows); };
    StopOnSignal guard;
    o.stop = &g_stop;
    const SweepOutcome r = run_sweep(plan, o);
    if (tty) std::fprintf(stderr, "\n");
    write_all(a.out, head, r.rows);
    std::size_t failed = 0;
    for (const auto& row : r.rows) failed += row.status != "ok";
    std::printf("sweep of %s: %zu of %zu cases (shard %d/%d: %zu ran now, %zu kept) in %.3f s on %d threads, %.3g ms per "
                "case; %zu failed\n",
                plan.problem.c_str(), r.rows.size(), plan.size(), o.shard.shard, o.shard.shards, r.ran, o.done.size(),
                r.seconds, r.threads, r.ran ? 1e3 * r.seconds / static_cast<double>(r.ran) : 0.0, failed);
    std::printf("wrote %s (sweep.h5, sweep.csv)\n", a.out.c_str());
    if (r.complete) return 0;
    std::printf("stopped before the end: rerun the same command with --resume to finish\n");
    return 128 + (g_signal ? g_signal.load() : SIGINT);
}

std::pair<CLI::App*, CLI::App*> add_sweep_commands(CLI::App& app, SweepArgs& a, MergeArgs& m) {
    auto* sw = app.add_subcommand("sweep", "a grid of chute, shear or coefficient cases in one process, on every core "
                                           "(docs/sweeps.md)");
    sw->add_option("--scene", a.scene, "scene file (TOML, docs/scenes.md)")->required();
    sw->add_option("--vary", a.vary, "KEY=a,b,c or KEY=start:stop:count[:log] (repeatable: the Cartesian product)")
        ->required();
    sw->add_option("--set", a.sets, "override a scene key for every case: section.key=value (repeatable)");
    sw->add_option("--problem", a.problem, "chute, shear or coefficients; default: the one of [chute] and [shear] the "
                                           "scene and the varied keys set keys of");
    sw->add_option("--out", a.out, "output directory: sweep.h5, sweep.csv")->capture_default_str();
    sw->add_option("--threads", a.threads, "threads, [0, 1024]; 0 is every core")->capture_default_str();
    sw->add_option("--shard", a.shard, "K/N: run the cases i with i mod N = K - 1 (join with granflow merge)")
        ->capture_default_str();
    sw->add_flag("--resume", a.resume, "keep the finished rows of --out's sweep.h5 and run the rest");
    sw->add_flag("--overwrite", a.overwrite, "replace a sweep.h5 already in --out");
    auto* mg = app.add_subcommand("merge", "join the shards of one sweep into one sweep.h5 and sweep.csv");
    mg->add_option("dirs", m.dirs, "the shards' output folders (or their sweep.h5 files)")->required();
    mg->add_option("--out", m.out, "output directory for the joined sweep")->required();
    return {sw, mg};
}

SweepCommands::SweepCommands(CLI::App& app) : commands_(add_sweep_commands(app, sweep_, merge_)) {}

int SweepCommands::run() const {
    if (*commands_.first) return run_sweep_command(sweep_);
    if (*commands_.second) return run_merge_command(merge_);
    return -1;
}

int run_merge_command(const MergeArgs& a) {
    const auto& dirs = a.dirs;
    const auto& out = a.out;
    std::vector<SweepFile> parts;
    for (const auto& d : dirs) {
        const bool is_file = std::filesystem::is_regular_file(d);
        parts.push_back(read_sweep(is_file ? d : (std::filesystem::path(d) / "sweep.h5").string()));
    }
    const SweepFile m = merge_sweeps(parts);
    write_all(out, m, m.rows);
    std::size_t failed = 0;
    for (const auto& row : m.rows) failed += row.status != "ok";
    std::printf("merged %zu folders: %zu cases, %zu failed\nwrote %s (sweep.h5, sweep.csv)\n", parts.size(), m.rows.size(),
                failed, out.c_str());
    return 0;
}

}  // namespace granflow::solvers
