// `granflow sweep` and `granflow merge` (docs/sweeps.md).
#include "SweepCommand.hpp"

#include "Cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "granflow/base/Error.hpp"
#include "granflow/app/SweepFiles.hpp"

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
    SweepFile old = read_sweep(file, TableIsolation::Default, "--resume");
    if (old.shard.shard != shard.shard || old.shard.shards != shard.shards)
        throw BadInput("--shard", concat("'", shard.shard, "/", shard.shards, "'"),
                       concat("'", old.shard.shard, "/", old.shard.shards, "', the shard of '", file, "'"),
                       "--resume finishes the shard the file holds; run with --overwrite to start another there");
    if (old.fingerprint != plan.fingerprint)
        throw BadInput("--resume", "'" + file + "'", "a sweep.h5 of this same sweep",
                       "run with --overwrite to start again, or choose another --out",
                       concat("is from another sweep (not the same: ", difference(old, plan), ")"));
    return old;
}

}  // namespace

namespace {

// The options checked before the scene is read.
void check_sweep_args(const SweepArgs& a) {
    if (a.resume && a.overwrite)
        throw BadInput("--overwrite", "(given with --resume)", "one of --resume and --overwrite",
                       "--resume finishes the sweep.h5 in --out, keeping its rows; --overwrite replaces it with a new sweep",
                       "asks the opposite of --resume");
    if (a.threads < 0 || a.threads > 1024)
        throw BadInput("--threads", static_cast<double>(a.threads), "[0, 1024]", "0 is every core");
}

// The error of a run whose files another run's sweep.h5 kept out of --out: where they are.
void refuse_moved(const SweepOutput& out, const std::string& what, const std::string& tail = "") {
    if (!out.moved()) return;
    throw OutputError((std::filesystem::path(out.asked()) / "sweep.h5").string(),
                      concat("another run wrote a sweep.h5 there after this one started, and only --overwrite replaces "
                             "another run's file; ",
                             what, " are in '", out.dir(), "' instead (sweep.h5, sweep.csv)", tail));
}

// A checkpoint: once it goes to another folder than the last one did, a line on stderr says so,
// so that a run killed later still has told where its rows are.
void checkpoint(SweepOutput& out, const SweepFile& head, const std::vector<SweepRow>& rows, bool tty) {
    const std::string before = out.dir();
    out.write(head, rows);
    if (out.dir() != before)
        std::fprintf(stderr, "%sgranflow: warning: another run wrote a sweep.h5 into '%s' after this sweep started; "
                     "this sweep's files go to '%s' instead\n", tty ? "\n" : "", out.asked().c_str(), out.dir().c_str());
}

}  // namespace

// A Ctrl-C (SIGTERM) while the sweep was still being planned, before its first case: say so,
// write nothing (issue 25 §8: it ended without a word), and exit as a stopped sweep does.
int stopped_before_first_case() {
    const int sig = g_signal ? g_signal.load() : SIGINT;
    std::fprintf(stderr, "granflow: stopped by %s before the sweep's first case: no case ran and nothing was written\n",
                 sig == SIGTERM ? "SIGTERM" : "Ctrl-C (SIGINT)");
    return 128 + sig;
}

int run_sweep_command(const SweepArgs& a) {
    check_sweep_args(a);
    StopOnSignal guard;  // from the start: planning a large sweep takes a while
    const std::string text = read_scene_file(a.scene);
    std::vector<SweepAxis> axes;
    for (const auto& v : a.vary) axes.push_back(parse_vary(v));
    SweepOptions o;
    o.shard = parse_shard(a.shard);
    o.threads = a.threads;
    const SweepPlan plan = plan_sweep(a.problem, text, std::filesystem::absolute(a.scene).lexically_normal().string(),
                                      a.sets, axes);
    if (g_stop) return stopped_before_first_case();
    const std::string file = (std::filesystem::path(a.out) / "sweep.h5").string();
    SweepFile head = sweep_header(plan, o.shard);
    const FileVersion there = version_of(file);  // before it is read: a later change is another run's
    if (there.exists && !a.resume && !a.overwrite)
        throw BadInput("--out", "'" + a.out + "'", "a folder without a sweep.h5; --resume to finish it, --overwrite to replace it",
                       {}, "holds a sweep.h5 already");
    if (a.resume && there.exists) {
        SweepFile old = resumed(file, plan, o.shard);
        o.done = std::move(old.rows);
        head.columns = std::move(old.columns);
    }
    { OutputSet probe_out(a.out); probe_out.stage("sweep.csv"); }  // an --out that cannot be written fails now
    SweepOutput out(a.out, there, a.overwrite);
    const bool tty = ::isatty(STDERR_FILENO) == 1;
    if (tty) o.on_progress = draw_progress;
    o.checkpoint_s = 10;
    o.on_checkpoint = [&](const std::vector<SweepRow>& rows) { checkpoint(out, head, rows, tty); };
    if (g_stop) return stopped_before_first_case();
    o.stop = &g_stop;
    const SweepOutcome r = run_sweep(plan, o);
    if (tty) std::fprintf(stderr, "\n");
    out.write(head, r.rows);
    std::size_t failed = 0;
    for (const auto& row : r.rows) failed += row.status != "ok";
    const std::size_t shard_cases = o.shard.count(plan.size());
    std::printf("sweep of %s: %zu of %zu cases (shard %d/%d: %zu ran now, %zu kept) in %.3f s on %d threads, %.3g ms per "
                "case; %zu failed\n",
                plan.problem.c_str(), r.rows.size(), plan.size(), o.shard.shard, o.shard.shards, r.ran, o.done.size(),
                r.seconds, r.threads, r.ran ? 1e3 * r.seconds / static_cast<double>(r.ran) : 0.0, failed);
    std::printf("wrote %s (sweep.h5, sweep.csv)\n", out.dir().c_str());
    refuse_moved(out, concat("this sweep's ", r.rows.size(), " of ", shard_cases, " cases"),
                 r.complete ? "" : concat("; --resume --out '", out.dir(), "' finishes it"));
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
    mg->add_option("--out", m.out, "output directory for the joined sweep (never one of the inputs)")->required();
    mg->add_flag("--overwrite", m.overwrite, "replace a sweep.h5 already in --out");
    return {sw, mg};
}

SweepCommands::SweepCommands(CLI::App& app) : commands_(add_sweep_commands(app, sweep_, merge_)) {}

int SweepCommands::run() const {
    if (*commands_.first) return run_sweep_command(sweep_);
    if (*commands_.second) return run_merge_command(merge_);
    return -1;
}

namespace {

// The sweep.h5 that merge input k (from 0) names: the file itself, or the folder's sweep.h5.
std::string merge_input(const std::string& d, std::size_t k) {
    namespace fs = std::filesystem;
    auto bad = [&](const std::string& problem, const std::string& why) {
        return BadInput(concat("merge input ", k + 1), concat("'", d, "'"), "a sweep's output folder or its sweep.h5",
                        why, problem);
    };
    auto cannot = [&](const std::string& what, const std::error_code& ec) {  // what: "is" or "holds a sweep.h5 that is"
        const bool loop = ec == std::errc::too_many_symbolic_link_levels;
        return bad(concat(what, loop ? " a symbolic link loop (" : " unreadable (", ec.message(), ")"),
                   loop ? "a chain of symbolic links that leads back into itself names no file"
                        : "merge must read the sweep.h5 of each input");
    };
    std::error_code ec;
    const fs::file_status st = fs::status(d, ec);
    if (st.type() == fs::file_type::not_found) throw bad("does not exist", "merge reads the sweep.h5 of each input");
    if (ec) throw cannot("is", ec);
    if (fs::is_regular_file(st)) return d;
    if (!fs::is_directory(st)) throw bad("is neither a folder nor a file", "merge reads the sweep.h5 of each input");
    const std::string file = (fs::path(d) / "sweep.h5").string();
    const fs::file_status inner = fs::status(file, ec);
    if (inner.type() == fs::file_type::not_found)
        throw bad("is a folder without a sweep.h5", "merge joins the sweep.h5 files that granflow sweep writes");
    if (ec) throw cannot("holds a sweep.h5 that is", ec);
    if (!fs::is_regular_file(inner)) throw bad("holds a sweep.h5 that is not a file", "merge reads it as a file");
    return file;
}

// An --out whose sweep.h5 is one of the inputs: merge would replace what it reads. Refused
// whatever --overwrite says. Canonical paths see through symbolic links, equivalent() through
// hard links.
void refuse_own_input(const MergeArgs& a, const std::vector<std::string>& inputs) {
    namespace fs = std::filesystem;
    const fs::path target = fs::path(a.out) / "sweep.h5";
    std::error_code ec;
    fs::path t = fs::weakly_canonical(target, ec);
    if (ec) t = fs::absolute(target, ec).lexically_normal();
    for (std::size_t k = 0; k < inputs.size(); ++k) {
        const fs::path in = fs::canonical(inputs[k], ec);
        const bool same = (!ec && in == t) || fs::equivalent(inputs[k], target, ec);
        if (same)
            throw BadInput("--out", concat("'", a.out, "'"), "a folder whose sweep.h5 is none of the inputs",
                           "merge reads that file and would replace it, even with --overwrite: choose another --out",
                           concat("holds merge input ", k + 1, " ('", a.dirs[k], "')"));
    }
}

}  // namespace

int run_merge_command(const MergeArgs& a) {
    std::vector<std::string> inputs;
    for (std::size_t k = 0; k < a.dirs.size(); ++k) inputs.push_back(merge_input(a.dirs[k], k));
    refuse_own_input(a, inputs);
    if (version_of((std::filesystem::path(a.out) / "sweep.h5").string()).exists && !a.overwrite)
        throw BadInput("--out", "'" + a.out + "'", "a folder without a sweep.h5; --overwrite to replace it, or another --out",
                       {}, "holds a sweep.h5 already");
    std::vector<SweepFile> parts;
    for (std::size_t k = 0; k < inputs.size(); ++k)
        parts.push_back(read_sweep(inputs[k], TableIsolation::Default, concat("merge input ", k + 1)));
    const SweepFile m = merge_sweeps(parts);
    SweepOutput out(a.out, FileVersion{}, a.overwrite);  // none there when it started, or --overwrite
    out.write(m, m.rows);
    std::size_t failed = 0;
    for (const auto& row : m.rows) failed += row.status != "ok";
    std::printf("merged %zu folders: %zu cases, %zu failed\nwrote %s (sweep.h5, sweep.csv)\n", parts.size(),
                m.rows.size(), failed, out.dir().c_str());
    refuse_moved(out, concat("the merged ", m.rows.size(), " cases"));
    return 0;
}

}  // namespace granflow::solvers

namespace granflow::cli {

namespace {

// `granflow sweep` and `granflow merge`, held by main() like every other subcommand.
class SweepAndMerge final : public Command {
public:
    explicit SweepAndMerge(CLI::App& app) : commands_(app) {}
    bool parsed() const override { return commands_.parsed(); }
    int run() const override { return std::max(commands_.run(), 0); }

private:
    solvers::SweepCommands commands_;
};

}  // namespace

std::unique_ptr<Command> sweep_commands(CLI::App& app) { return std::make_unique<SweepAndMerge>(app); }

}  // namespace granflow::cli
