// tablegen: the offline generator of granflow's coefficient tables (Savage 1998 §2.2).
//   tablegen point  --phi DEG --method exact|cubature|montecarlo|sobol ...   one JSON object
//   tablegen table  (--phi-min A --phi-max B (--step S | --per-octave M) | --phi LIST) -o FILE.h5
//   tablegen verify FILE.h5                                                  checks, summary
//   tablegen average --phi DEG --mean-xy X [--mean-xx X --mean-yy X]          (2.32) at finite <e>/eps
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "granflow/AtomicFile.hpp"
#include "granflow/CoefficientsJson.hpp"
#include "granflow/Error.hpp"
#include "granflow/FrictionAngle.hpp"
#include "granflow/Hdf5File.hpp"
#include "granflow/Version.hpp"
#include "granflow/tablegen/GaussianAverage.hpp"
#include "granflow/tablegen/PhiGrid.hpp"
#include "granflow/tablegen/TableVerify.hpp"
#include "granflow/tablegen/TableWriter.hpp"

using namespace granflow;
using namespace granflow::tablegen;
using json = nlohmann::ordered_json;

namespace {

json point_json(const CoefficientEstimate& r, const EstimateOptions& o) {
    json j = coefficients_json(r.phi_deg, to_string(r.method), r.value, r.error, r.derived_error, r.evaluations);
    j["error_kind"] = (r.method == Method::MonteCarlo || r.method == Method::Sobol) ? "standard error"
                                                                                      : "absolute error bound";
    j["converged"] = r.converged;
    j["jacobian"] = json::array();
    j["jacobian_error"] = json::array();
    for (int i = 0; i < 3; ++i) {
        j["jacobian"].push_back({r.jacobian[jidx(i, 0)], r.jacobian[jidx(i, 1)], r.jacobian[jidx(i, 2)]});
        j["jacobian_error"].push_back(
            {r.jacobian_error[jidx(i, 0)], r.jacobian_error[jidx(i, 1)], r.jacobian_error[jidx(i, 2)]});
    }
    if (r.method == Method::Cubature) {
        j["rel_tol"] = o.cubature.rel_tol;
        j["scheme"] = to_string(o.cubature.scheme);
        j["algorithm"] = to_string(o.cubature.algorithm);
    }
    if (r.method == Method::MonteCarlo || r.method == Method::Sobol) {
        j["samples"] = o.montecarlo.samples;
        j["seed"] = o.montecarlo.seed;
    }
    return j;
}

// A one-line progress bar on a terminal; silent otherwise.
class Progress {
public:
    explicit Progress(const char* what) : what_(what), tty_(::isatty(2)), t0_(clock::now()) {}
    void operator()(std::size_t done, std::size_t total) {
        if (!tty_) return;
        const int width = 40, fill = static_cast<int>(width * done / total);
        const double s = std::chrono::duration<double>(clock::now() - t0_).count();
        std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu  %.1f s", what_, fill, "========================================",
                     width - fill, "", done, total, s);
        if (done == total) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    }

private:
    using clock = std::chrono::steady_clock;
    const char* what_;
    bool tty_;
    clock::time_point t0_;
};

// Options as the user typed them; integers stay signed so that "-5" is refused, not wrapped.
struct Args {
    std::string phi, method, scheme = to_string(CubatureScheme::SphereBulkGraded);
    std::string algorithm = to_string(CubatureAlgorithm::P);
    double rel_tol = 1e-12, abs_tol = 0;
    long long max_evaluations = 20000000, samples = 1000000, seed = 1998, shifts = 16, threads = 0, rows = 7;
    double phi_min = NAN, phi_max = NAN, step = NAN;
    long long per_octave = 0;
    std::string phi_list, out, table = GRANFLOW_DEFAULT_TABLE;
};

std::size_t count_in(long long v, const char* key, long long lo, long long hi) {
    if (v < lo || v > hi) throw make_error(key, " = ", v, " is outside the allowed range [", lo, ", ", hi, "]");
    return static_cast<std::size_t>(v);
}

double number(const std::string& text, const char* key, const char* allowed) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || *end != '\0')
        throw make_error(key, " = '", text, "' is not a number; allowed: ", allowed);
    return v;
}

// Library errors name fields (rel_tol = ...); the command names its options (--rel-tol = ...).
[[noreturn]] void rethrow_with_options(const Error& e, const std::vector<std::pair<std::string, std::string>>& names) {
    std::string m = e.what();
    for (const auto& [field, option] : names)
        if (m.rfind(field + " = ", 0) == 0) throw Error(option + m.substr(field.size()));
    throw e;
}

EstimateOptions options_from(const Args& a, const CLI::App* cmd) {
    EstimateOptions o;
    o.cubature.rel_tol = a.rel_tol;
    o.cubature.abs_tol = a.abs_tol;
    o.cubature.max_evaluations = count_in(a.max_evaluations, "--max-evaluations", 1000, 1'000'000'000'000LL);
    o.cubature.scheme = parse_scheme(a.scheme);
    o.cubature.algorithm = parse_algorithm(a.algorithm);
    o.montecarlo.samples = count_in(a.samples, cmd->get_name() == "table" ? "--mc-samples" : "--samples", 100,
                                    10'000'000'000LL);
    o.montecarlo.seed = count_in(a.seed, "--seed", 0, std::numeric_limits<long long>::max());
    o.montecarlo.shifts = count_in(a.shifts, "--shifts", 2, 1024);
    o.threads = static_cast<unsigned>(count_in(a.threads, "--threads", 0, 1024));
    if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
    try {
        validate(o.cubature);
    } catch (const Error& e) {
        rethrow_with_options(e, {{"rel_tol", "--rel-tol"}, {"abs_tol", "--abs-tol"}, {"algorithm", "--algorithm"}});
    }
    return o;
}

void add_cubature_options(CLI::App* c, Args& a) {
    c->add_option("--rel-tol", a.rel_tol, "cubature relative tolerance, [1e-12, 0.1]")->capture_default_str();
    c->add_option("--abs-tol", a.abs_tol, "cubature absolute tolerance, [0, 1); 0: relative only")->capture_default_str();
    c->add_option("--max-evaluations", a.max_evaluations, "cubature evaluation budget per phi, [1000, 1e12]")
        ->capture_default_str();
    c->add_option("--scheme", a.scheme, "cubature scheme: r3, sphere-shear-axis, sphere-bulk-axis, sphere-bulk-graded")
        ->capture_default_str();
    c->add_option("--algorithm", a.algorithm, "cubature rule: p (pcubature) or h (hcubature)")->capture_default_str();
}

std::vector<TableRow> compute_rows(const std::vector<double>& phi, EstimateOptions o) {
    Progress bar("tablegen");
    const std::size_t n = phi.size();
    // One progress count over the two costly methods.
    std::size_t offset = 0;
    o.progress = [&](std::size_t d, std::size_t) { bar(offset + d, 2 * n); };
    auto cub = estimate(phi, Method::Cubature, o);
    offset = n;
    auto mc = estimate(phi, Method::MonteCarlo, o);
    o.progress = nullptr;
    auto ex = estimate(phi, Method::Exact, o);
    std::vector<TableRow> rows(n);
    for (std::size_t i = 0; i < n; ++i) rows[i] = {cub[i], mc[i], ex[i]};
    return rows;
}

int run_point(const Args& a, const CLI::App* cmd) {
    const double phi = number(a.phi, "--phi", "[0.01, 90] deg");
    check_phi(phi, "--phi");
    const Method m = parse_method(a.method);
    // Options of another method are an error, not silently ignored.
    const bool cub = m == Method::Cubature, mc = m == Method::MonteCarlo || m == Method::Sobol;
    for (const char* opt : {"--rel-tol", "--abs-tol", "--max-evaluations", "--scheme", "--algorithm"})
        if (!cub && cmd->count(opt)) throw make_error(opt, " does not apply to --method ", a.method);
    for (const char* opt : {"--samples", "--seed"})
        if (!mc && cmd->count(opt)) throw make_error(opt, " does not apply to --method ", a.method);
    if (m != Method::Sobol && cmd->count("--shifts")) throw make_error("--shifts applies to --method sobol only");
    EstimateOptions o = options_from(a, cmd);
    try {
        if (mc) validate(o.montecarlo, m);
    } catch (const Error& e) {
        rethrow_with_options(e, {{"samples", "--samples"}, {"shifts", "--shifts"}});
    }
    const auto r = estimate(std::span<const double>(&phi, 1), m, o).front();
    json j = point_json(r, o);
    if (!r.converged) {
        j["error_kind"] = "estimate only: the cubature did not converge within --max-evaluations; not a bound";
        std::cout << j.dump(2) << "\n";
        std::cerr << "tablegen: warning: cubature did not reach --rel-tol " << a.rel_tol << " within "
                  << a.max_evaluations << " evaluations; its error is not a bound\n";
        return 3;
    }
    std::cout << j.dump(2) << "\n";
    return 0;
}

int run_table(const Args& a, const CLI::App* cmd) {
    TableSettings s;
    std::vector<double> phi;
    const bool range = cmd->count("--phi-min") || cmd->count("--phi-max");
    const bool step = cmd->count("--step") > 0, octave = cmd->count("--per-octave") > 0;
    if (cmd->count("--phi")) {
        if (range || step || octave)
            throw make_error("--phi cannot be combined with --phi-min, --phi-max, --step or --per-octave");
        phi = parse_phi_list(a.phi_list);
        s.grid = "list";
    } else {
        if (!cmd->count("--phi-min") || !cmd->count("--phi-max"))
            throw make_error("a grid needs --phi-min and --phi-max (with --step or --per-octave), or --phi LIST");
        if (step == octave) throw make_error("give exactly one of --step S and --per-octave M with --phi-min/--phi-max");
        if (octave) {
            const int m = static_cast<int>(count_in(a.per_octave, "--per-octave", 1, 1024));
            phi = per_octave_grid(a.phi_min, a.phi_max, m);
            s.grid = "per-octave";
            s.grid_per_octave = m;
        } else {
            phi = uniform_grid(a.phi_min, a.phi_max, a.step);
            s.grid = "uniform";
            s.grid_step = a.step;
        }
    }
    EstimateOptions o = options_from(a, cmd);
    try {
        validate(o.montecarlo, Method::MonteCarlo);
    } catch (const Error& e) {
        rethrow_with_options(e, {{"samples", "--mc-samples"}});
    }
    // The temporary exists from here on: an unwritable destination fails now, and an interrupted
    // run removes it.
    install_signal_cleanup();
    AtomicFile out(a.out);
    const auto t0 = std::chrono::steady_clock::now();
    const auto rows = compute_rows(phi, o);
    s.cubature = o.cubature;
    s.montecarlo = o.montecarlo;
    s.threads = o.threads;
    s.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::size_t bad_m = 0;
    std::vector<double> bad_c;
    for (const auto& r : rows) {
        const auto c = cross_check(r);
        if (!c.cubature_ok()) bad_c.push_back(r.exact.phi_deg);
        bad_m += !c.montecarlo_ok();
    }
    if (!bad_c.empty()) {
        // A table whose cubature disagrees with the exact values is not written at all.
        std::cerr << "tablegen: error: at " << bad_c.size() << " angle(s), first phi_deg = " << bad_c.front()
                  << ", the cubature disagrees with the exact value beyond its error estimate or did not converge "
                     "(raise --max-evaluations or --rel-tol); no table written\n";
        return 3;
    }
    write_table_file(out.temp_path(), rows, s);
    out.commit();
    if (::isatty(2))
        std::fprintf(stderr,
                     "tablegen: wrote %s: %zu angles in [%g, %g] deg, %.1f s on %u threads; Monte Carlo rows beyond "
                     "%g sigma: %zu\n",
                     a.out.c_str(), phi.size(), phi.front(), phi.back(), s.elapsed_seconds, o.threads,
                     kMonteCarloSigmas, bad_m);
    return 0;
}

// The allowed range of each numeric option, for the conversion errors CLI11 raises itself.
const std::pair<const char*, const char*> kRanges[] = {
    {"--phi-min", "[0.01, 90] deg"}, {"--phi-max", "[0.01, 90] deg"}, {"--step", "(0, phi_max - phi_min] deg"},
    {"--per-octave", "[1, 1024]"}, {"--rel-tol", "[1e-12, 0.1]"}, {"--abs-tol", "[0, 1)"},
    {"--max-evaluations", "[1000, 1e12]"}, {"--samples", "[100, 1e10]"}, {"--mc-samples", "[100, 1e10]"},
    {"--seed", "[0, 2^63)"}, {"--shifts", "[2, 1024]"}, {"--threads", "[0, 1024] (0: all cores)"},
    {"--rows", "[0, 100000]"}};

int report_parse_error(const CLI::App& app, const CLI::ParseError& e) {
    const std::string m = e.what();
    const std::string tag = "Could not convert: ";
    if (m.rfind(tag, 0) == 0) {
        const std::string key = m.substr(tag.size(), m.find(' ', tag.size()) - tag.size());
        for (const auto& [k, range] : kRanges)
            if (key == k) {
                std::cerr << "tablegen: error: " << m.substr(tag.size()) << " is not a number; allowed: " << range << "\n";
                return 2;
            }
    }
    return app.exit(e);
}

int run_verify(const Args& a);

// (2.32) in full at a finite mean strain rate, by Monte Carlo, beside its first-order value.
int run_average(const Args& a, const double mean[3]) {
    const double phi = number(a.phi, "--phi", "[0.01, 90] deg");
    check_phi(phi, "--phi");
    MonteCarloOptions o;
    o.samples = count_in(a.samples, "--samples", 100, 10'000'000'000LL);
    o.seed = count_in(a.seed, "--seed", 0, std::numeric_limits<long long>::max());
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(mean[k]) || std::fabs(mean[k]) > 1e6)
            throw make_error(k == 0 ? "--mean-xx" : k == 1 ? "--mean-yy" : "--mean-xy", " = ", mean[k],
                             " is outside the allowed range [-1e6, 1e6] (units of eps)");
    const auto r = mean_stress_average(phi, std::span<const double>(&mean[0], 1), std::span<const double>(&mean[1], 1),
                                       std::span<const double>(&mean[2], 1), o)
                       .front();
    const auto c = estimate(std::span<const double>(&phi, 1), Method::Exact).front().value;
    // First order, (2.36) with the full response: sigma/a = -delta + J <e>/eps.
    const double ekk = mean[0] + mean[1], dif = mean[0] - mean[1];
    json j = {{"phi_deg", phi}, {"mean_over_eps", {mean[0], mean[1], mean[2]}}, {"samples", o.samples}};
    j["sigma_over_a"] = {{"xx", r.sxx}, {"yy", r.syy}, {"xy", r.sxy}};
    j["stderr"] = {{"xx", r.sxx_err}, {"yy", r.syy_err}, {"xy", r.sxy_err}};
    j["first_order"] = {{"xx", -1 + c.B * ekk + c.A_normal * dif},
                        {"yy", -1 + c.B * ekk - c.A_normal * dif},
                        {"xy", 2 * c.A * mean[2]}};
    std::cout << j.dump(2) << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"tablegen: coefficient tables of Savage (1998) by cubature, Monte Carlo and Carlson's integrals"};
    app.set_version_flag("--version", std::string(kGitDescribe));
    app.require_subcommand(1);
    Args a;

    auto* point = app.add_subcommand("point", "one phi by one method; prints one JSON object");
    point->add_option("--phi", a.phi, "critical-state friction angle [deg], [0.01, 90]")->required();
    point->add_option("--method", a.method, "exact | cubature | montecarlo | sobol")->required();
    add_cubature_options(point, a);
    point->add_option("--samples", a.samples, "Monte Carlo / Sobol samples, [100, 1e10]")->capture_default_str();
    point->add_option("--seed", a.seed, "random seed, [0, 2^63)")->capture_default_str();
    point->add_option("--shifts", a.shifts, "Sobol random shifts, [2, 1024]")->capture_default_str();

    auto* table = app.add_subcommand("table", "a table over a phi grid, written atomically to HDF5");
    table->add_option("--phi-min", a.phi_min, "grid start [deg]");
    table->add_option("--phi-max", a.phi_max, "grid end [deg]");
    table->add_option("--step", a.step, "uniform grid step [deg]");
    table->add_option("--per-octave", a.per_octave, "graded grid: phi_min, 2^k (1 + j/M) between, phi_max");
    table->add_option("--phi", a.phi_list, "comma-separated, strictly increasing angles [deg]");
    add_cubature_options(table, a);
    table->add_option("--mc-samples", a.samples, "Monte Carlo samples per phi, [100, 1e10]")->capture_default_str();
    table->add_option("--seed", a.seed, "Monte Carlo base seed, [0, 2^63)")->capture_default_str();
    table->add_option("--threads", a.threads, "worker threads, [0, 1024] (0: all cores)")->capture_default_str();
    table->add_option("-o,--output", a.out, "output file (.h5)")->required();

    auto* verify = app.add_subcommand("verify", "check a table and regenerate some of its rows; prints a summary");
    verify->add_option("table", a.table, "table file")->capture_default_str();
    verify->add_option("--rows", a.rows, "rows to regenerate and compare, [0, 100000]")->capture_default_str();
    verify->add_option("--threads", a.threads, "worker threads, [0, 1024] (0: all cores)")->capture_default_str();

    auto* average = app.add_subcommand("average", "the full average (2.32) at a finite mean strain rate, by Monte Carlo");
    double mean[3] = {0, 0, 0};
    average->add_option("--phi", a.phi, "critical-state friction angle [deg], [0.01, 90]")->required();
    average->add_option("--mean-xx", mean[0], "<e_xx>/eps")->capture_default_str();
    average->add_option("--mean-yy", mean[1], "<e_yy>/eps")->capture_default_str();
    average->add_option("--mean-xy", mean[2], "<e_xy>/eps")->capture_default_str();
    average->add_option("--samples", a.samples, "Monte Carlo samples, [100, 1e10]")->capture_default_str();
    average->add_option("--seed", a.seed, "random seed, [0, 2^63)")->capture_default_str();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return report_parse_error(app, e);
    }
    try {
        if (*point) return run_point(a, point);
        if (*table) return run_table(a, table);
        if (*verify) return run_verify(a);
        if (*average) return run_average(a, mean);
    } catch (const std::exception& e) {
        std::cerr << "tablegen: error: " << e.what() << "\n";
        return 2;
    }
    return 0;
}

namespace {

int run_verify(const Args& a) {
    const unsigned threads = static_cast<unsigned>(count_in(a.threads, "--threads", 0, 1024));
    const VerifyReport r = verify_table(a.table, count_in(a.rows, "--rows", 0, 100000),
                                        threads ? threads : std::max(1u, std::thread::hardware_concurrency()));
    std::printf("table %s\n  generator %s, created %s\n", r.path.c_str(), r.generator_version.c_str(),
                r.created_utc.c_str());
    std::printf("  %zu angles in [%g, %g] deg; cubature %s at rel_tol %g; Monte Carlo %zu samples\n", r.n_phi,
                r.phi_min, r.phi_max, r.scheme.c_str(), r.rel_tol, r.mc_samples);
    std::printf("  cubature vs exact: max relative difference %.2e, rows outside the error estimate: %zu\n",
                r.max_rel_error_vs_exact, r.cubature_failures);
    std::printf("  Monte Carlo vs exact: max |z| %.2f, rows beyond %g sigma: %zu (chance alone: %.2f)\n",
                r.max_montecarlo_z, kMonteCarloSigmas, r.montecarlo_outliers, r.expected_outliers);
    std::printf("  coefficients (stored cubature values; errors are bounds):\n");
    std::printf("    %9s %14s %14s %12s %12s %12s %10s %9s\n", "phi [deg]", "A", "A_normal", "B", "D", "zeta/mu",
                "(AD)^1/2", "max err");
    for (const auto& g : r.summary) {
        const auto& v = g.value;
        const double rel = std::max({g.error.A / v.A, g.error.A_normal / v.A_normal, g.error.B / v.B, g.error.D / v.D});
        std::printf("    %9g %14.8e %14.8e %12.10f %12.10f %12.6g %10.8f %9.1e\n", g.phi_deg, v.A, v.A_normal, v.B, v.D,
                    v.zeta_over_mu(), v.stress_ratio(), rel);
    }
    std::printf("  regenerated rows (difference from the stored row, in units of its error; <= 1 passes):\n   ");
    for (const auto& g : r.regenerated)
        std::printf(" %g deg: cubature %.1e, MC %.1e;", g.phi_deg, g.cubature_mismatch, g.montecarlo_mismatch);
    std::printf("\n");
    std::printf("verify: %s\n", r.ok() ? "PASS" : "FAIL");
    return r.ok() ? 0 : 1;
}
}  // namespace
