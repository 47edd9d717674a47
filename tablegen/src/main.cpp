// tablegen: the offline generator of granflow's coefficient tables (Savage 1998 §2.2).
//   tablegen point  --phi DEG --method exact|cubature|montecarlo|sobol ...   one JSON object
//   tablegen table  (--phi-min A --phi-max B (--step S | --per-octave M) | --phi LIST) -o FILE.h5
//   tablegen verify FILE.h5                                                  checks, summary
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "granflow/AtomicFile.hpp"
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

json coefficients_json(const Coefficients& c, const DerivedErrors* d) {
    json j;
    j["A"] = c.A;
    j["A_normal"] = c.A_normal;
    j["B"] = c.B;
    j["D"] = c.D;
    j["zeta_over_mu"] = d ? d->zeta_over_mu : c.zeta_over_mu();
    j["stress_ratio"] = d ? d->stress_ratio : c.stress_ratio();
    return j;
}

json point_json(const CoefficientEstimate& r, const EstimateOptions& o) {
    json j = {{"phi_deg", r.phi_deg}, {"method", to_string(r.method)}};
    json v = coefficients_json(r.value, nullptr);
    j.update(v);
    j["error"] = coefficients_json(r.error, &r.derived_error);
    j["error_kind"] = (r.method == Method::MonteCarlo || r.method == Method::Sobol) ? "standard error"
                                                                                      : "absolute error bound";
    j["evaluations"] = r.evaluations;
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

void add_cubature_options(CLI::App* c, CubatureOptions& o, std::string& scheme, std::string& algorithm) {
    c->add_option("--rel-tol", o.rel_tol, "cubature relative tolerance, [1e-12, 0.1]")->capture_default_str();
    c->add_option("--max-evaluations", o.max_evaluations, "cubature evaluation budget per phi")->capture_default_str();
    c->add_option("--scheme", scheme, "cubature scheme: r3, sphere-shear-axis, sphere-bulk-axis, sphere-bulk-graded")
        ->capture_default_str();
    c->add_option("--algorithm", algorithm, "cubature rule: p (pcubature) or h (hcubature)")->capture_default_str();
}

std::vector<TableRow> compute_rows(const std::vector<double>& phi, EstimateOptions o, bool progress) {
    Progress bar("tablegen");
    const std::size_t n = phi.size();
    // One progress count over the three methods: cubature and Monte Carlo dominate.
    std::size_t offset = 0;
    if (progress) o.progress = [&](std::size_t d, std::size_t) { bar(offset + d, 2 * n); };
    auto cub = estimate(phi, Method::Cubature, o);
    offset = n;
    auto mc = estimate(phi, Method::MonteCarlo, o);
    o.progress = nullptr;
    auto ex = estimate(phi, Method::Exact, o);
    std::vector<TableRow> rows(n);
    for (std::size_t i = 0; i < n; ++i) rows[i] = {cub[i], mc[i], ex[i]};
    return rows;
}

int run_point(double phi, const std::string& method, EstimateOptions& o, const std::string& scheme,
              const std::string& algorithm) {
    o.cubature.scheme = parse_scheme(scheme);
    o.cubature.algorithm = parse_algorithm(algorithm);
    const Method m = parse_method(method);
    const auto r = estimate(std::span<const double>(&phi, 1), m, o).front();
    std::cout << point_json(r, o).dump(2) << "\n";
    return 0;
}

struct TableArgs {
    double phi_min = NAN, phi_max = NAN, step = NAN;
    int per_octave = 0;
    std::string phi_list, out, scheme = to_string(CubatureScheme::SphereBulkGraded);
    std::string algorithm = to_string(CubatureAlgorithm::P);
};

int run_table(TableArgs& a, EstimateOptions& o) {
    TableSettings s;
    std::vector<double> phi;
    const bool range = !std::isnan(a.phi_min) || !std::isnan(a.phi_max);
    if (!a.phi_list.empty()) {
        if (range || !std::isnan(a.step) || a.per_octave)
            throw make_error("--phi cannot be combined with --phi-min, --phi-max, --step or --per-octave");
        phi = parse_phi_list(a.phi_list);
    } else {
        if (std::isnan(a.phi_min) || std::isnan(a.phi_max))
            throw make_error("a grid needs --phi-min and --phi-max (with --step or --per-octave), or --phi LIST");
        if (std::isnan(a.step) == (a.per_octave == 0))
            throw make_error("give exactly one of --step S and --per-octave M with --phi-min/--phi-max");
        if (a.per_octave) {
            phi = per_octave_grid(a.phi_min, a.phi_max, a.per_octave);
            s.grid = "per-octave";
            s.grid_per_octave = a.per_octave;
        } else {
            phi = uniform_grid(a.phi_min, a.phi_max, a.step);
            s.grid = "uniform";
            s.grid_step = a.step;
        }
    }
    o.cubature.scheme = parse_scheme(a.scheme);
    o.cubature.algorithm = parse_algorithm(a.algorithm);
    validate(o.cubature);
    validate(o.montecarlo, Method::MonteCarlo);
    if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
    AtomicFile probe(a.out);  // refuses a missing directory before any work
    install_signal_cleanup();
    const auto t0 = std::chrono::steady_clock::now();
    auto rows = compute_rows(phi, o, true);
    s.cubature = o.cubature;
    s.montecarlo = o.montecarlo;
    s.threads = o.threads;
    s.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_table(a.out, rows, s);
    std::size_t bad_c = 0, bad_m = 0;
    for (const auto& r : rows) {
        const auto c = cross_check(r);
        bad_c += !c.cubature_ok();
        bad_m += !c.montecarlo_ok();
    }
    // Quiet unless on a terminal; a failed cross-check is always reported.
    if (::isatty(2) || bad_c > 0)
        std::fprintf(stderr, "tablegen: wrote %s: %zu angles in [%g, %g] deg, %.1f s on %u threads; "
                     "cross-check failures: cubature %zu, Monte Carlo (>%g sigma) %zu\n",
                     a.out.c_str(), phi.size(), phi.front(), phi.back(), s.elapsed_seconds, o.threads, bad_c,
                     kMonteCarloSigmas, bad_m);
    return bad_c == 0 ? 0 : 3;
}

// The allowed range of each numeric option, for errors CLI11 raises before our own checks.
const std::pair<const char*, const char*> kRanges[] = {
    {"--phi", "angles in [0.01, 90] deg"}, {"--phi-min", "[0.01, 90] deg"}, {"--phi-max", "[0.01, 90] deg"},
    {"--step", "(0, phi_max - phi_min] deg"}, {"--per-octave", "[1, 1024]"}, {"--rel-tol", "[1e-12, 0.1]"},
    {"--max-evaluations", "[1000, 2^64)"}, {"--samples", "[100, 1e10]"}, {"--mc-samples", "[100, 1e10]"},
    {"--seed", "[0, 2^64)"}, {"--shifts", "[2, 1024]"}, {"--threads", "[0, 2^32) (0: all cores)"},
    {"--rows", "[0, 2^64)"}};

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

}  // namespace

int run_verify(const std::string& path, std::size_t nrows, unsigned threads);

int main(int argc, char** argv) {
    CLI::App app{"tablegen: coefficient tables of Savage (1998) by cubature, Monte Carlo and Carlson's integrals"};
    app.set_version_flag("--version", std::string(kGitDescribe));
    app.require_subcommand(1);

    EstimateOptions o;
    o.threads = 0;

    auto* point = app.add_subcommand("point", "one phi by one method; prints one JSON object");
    double phi = NAN;
    std::string method, pscheme = to_string(CubatureScheme::SphereBulkGraded);
    std::string palgorithm = to_string(CubatureAlgorithm::P);
    point->add_option("--phi", phi, "critical-state friction angle [deg], [0.01, 90]")->required();
    point->add_option("--method", method, "exact | cubature | montecarlo | sobol")->required();
    add_cubature_options(point, o.cubature, pscheme, palgorithm);
    point->add_option("--samples", o.montecarlo.samples, "Monte Carlo / Sobol samples")->capture_default_str();
    point->add_option("--seed", o.montecarlo.seed, "random seed")->capture_default_str();
    point->add_option("--shifts", o.montecarlo.shifts, "Sobol random shifts")->capture_default_str();

    auto* table = app.add_subcommand("table", "a table over a phi grid, written atomically to HDF5");
    TableArgs ta;
    table->add_option("--phi-min", ta.phi_min, "grid start [deg]");
    table->add_option("--phi-max", ta.phi_max, "grid end [deg]");
    table->add_option("--step", ta.step, "uniform grid step [deg]");
    table->add_option("--per-octave", ta.per_octave, "graded grid: points 2^k (1 + j/M) per octave");
    table->add_option("--phi", ta.phi_list, "comma-separated list of angles [deg]");
    add_cubature_options(table, o.cubature, ta.scheme, ta.algorithm);
    table->add_option("--mc-samples", o.montecarlo.samples, "Monte Carlo samples per phi")->capture_default_str();
    table->add_option("--seed", o.montecarlo.seed, "Monte Carlo base seed")->capture_default_str();
    table->add_option("--threads", o.threads, "worker threads (0: all cores)")->capture_default_str();
    table->add_option("-o,--output", ta.out, "output file (.h5)")->required();

    auto* verify = app.add_subcommand("verify", "check a table and regenerate some of its rows; prints a summary");
    std::string vpath = GRANFLOW_DEFAULT_TABLE;
    std::size_t vrows = 5;
    verify->add_option("table", vpath, "table file")->capture_default_str();
    verify->add_option("--rows", vrows, "rows to regenerate and compare")->capture_default_str();
    verify->add_option("--threads", o.threads, "worker threads (0: all cores)")->capture_default_str();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return report_parse_error(app, e);
    }
    try {
        if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
        if (*point) return run_point(phi, method, o, pscheme, palgorithm);
        if (*table) return run_table(ta, o);
        if (*verify) return run_verify(vpath, vrows, o.threads);
    } catch (const std::exception& e) {
        std::cerr << "tablegen: error: " << e.what() << "\n";
        return 2;
    }
    return 0;
}

int run_verify(const std::string& path, std::size_t nrows, unsigned threads) {
    const VerifyReport r = verify_table(path, nrows, threads);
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
