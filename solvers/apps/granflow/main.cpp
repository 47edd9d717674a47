// granflow: the user's command.
//   granflow coefficients --phi DEG [--source table|exact] [--table FILE]
//   granflow coefficients --phi DEG --mean-xy M [--source table|direct] [--full-table FILE]
//   granflow shear --scene FILE [--set section.key=value ...] [--out DIR] [--no-plot]
//   granflow chute --scene FILE [--set ...] [--out DIR] [--sample-eta LIST] [--points N] [--max-points N] [--no-plot]
//   granflow figures [--out DIR] [--table FILE] [--full-table FILE] [--no-plot]
//   granflow closures --scene FILE [--set ...] --nu LIST [--T LIST]
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <optional>
#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>

#include "granflow/io/DataFiles.hpp"
#include "granflow/io/TableReader.hpp"
#include "granflow/tables/CoefficientSource.hpp"
#include "granflow/averaging/CoefficientsJson.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/model/FrictionAngle.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/averaging/FullAverage.hpp"
#include "granflow/Version.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/app/Figures.hpp"
#include "granflow/app/Scene.hpp"
#include "granflow/app/Shear.hpp"
#include "granflow/app/Writers.hpp"
#include "SweepCommand.hpp"
#include "granflow/io/AtomicFile.hpp"

extern char** environ;

using namespace granflow;

namespace {

// A usage error: the option's value is wrong (exit code 2).
template <class... Parts>
Error usage_error(const Parts&... parts) {
    return Error(concat(parts...), Error::Kind::BadInput);
}

// A whole string as one double, or a BadInput `key = 'text'` that says why not: not a number, or a
// number beyond a double's range (strtod's ERANGE: 1e-400 would otherwise read as 0, 1e400 as inf).
double to_double(const std::string& text, const std::string& key, const std::string& allowed) {
    auto refuse = [&](const char* problem) { return BadInput(key, "'" + text + "'", allowed, {}, problem); };
    if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) throw refuse("is not a number");
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0') throw refuse("is not a number");
    if (errno == ERANGE)
        throw refuse(std::fabs(x) > 1 ? "overflows a double (magnitude at most 1.8e308)"
                                      : "underflows a double (magnitude 0 or at least 2.2e-308)");
    return x;
}

// The keys `tablegen point` prints beyond the coefficient set: the kind of error, convergence,
// and the first-order response with its error.
void add_response(nlohmann::ordered_json& j, const Coefficients& v, const Coefficients& e, const char* kind) {
    j["error_kind"] = kind;
    j["converged"] = true;
    const Jacobian J = jacobian_from(v), E = jacobian_error_from(e);
    j["jacobian"] = nlohmann::ordered_json::array();
    j["jacobian_error"] = nlohmann::ordered_json::array();
    for (int i = 0; i < 3; ++i) {
        j["jacobian"].push_back({J[jidx(i, 0)], J[jidx(i, 1)], J[jidx(i, 2)]});
        j["jacobian_error"].push_back({E[jidx(i, 0)], E[jidx(i, 1)], E[jidx(i, 2)]});
    }
}

// Where the shipped tables are looked for when no path is given (DataFiles.hpp).
const std::string kTableSearch = "found at run time: $GRANFLOW_TABLE, else share/granflow beside this program";
const std::string kFullTableSearch = "found at run time: $GRANFLOW_FULL_TABLE, else share/granflow beside this program";

// A table path that names no table file is a BadInput of the library's "table": the option typed.
template <class F>
auto as_option(const char* option, F&& load) {
    try {
        return load();
    } catch (BadInput& e) {
        if (e.key() == "table") e.rename(option);
        throw;
    }
}

int run_coefficients(const std::string& phi_text, const std::string& source, const std::string& table,
                     bool table_given) {
    const double phi = to_double(phi_text, "--phi", concat("[", kPhiMinDeg, ", ", kPhiMaxDeg, "] deg"));
    check_phi(phi, "--phi");
    const auto kind = CoefficientSource::parse_kind(source);
    nlohmann::ordered_json j;
    if (kind == CoefficientSource::Kind::Exact) {
        if (table_given) throw usage_error("--table does not apply to --source exact");
        const auto e = exact_coefficients(phi);
        j = coefficients_json(phi, "exact", e.value, e.error, propagate_bound(e.value, e.error), e.evaluations);
        add_response(j, e.value, e.error, "absolute error bound");
    } else {
        const auto s = as_option("--table", [&] { return CoefficientSource::table(table); });
        const auto& t = *s.table_or_null();
        if (!(phi >= t.phi_min() && phi <= t.phi_max()))
            throw usage_error("--phi = ", phi, " is outside the table's grid [", t.phi_min(), ", ", t.phi_max(),
                             "] deg of '", t.path(), "'; tables are never extrapolated (use --source exact)");
        Coefficients v, e;
        s.evaluate(std::span<const double>(&phi, 1), std::span<Coefficients>(&v, 1), std::span<Coefficients>(&e, 1));
        j = coefficients_json(phi, "table", v, e, propagate_bound(v, e), 1);
        add_response(j, v, e, "estimate: table error bound plus interpolation estimate");
        j["table"] = t.path();
        j["table_generator_version"] = t.provenance().generator_version;
        j["interpolation_degree"] = t.interpolant().degree();
    }
    std::cout << j.dump(2) << "\n";
    return 0;
}

// How the summary line names the closure (model.average).
const char* closure_name(const granflow::solvers::Scene& s) {
    return s.average == granflow::solvers::Scene::Average::Full ? "full average (2.32)" : "first order (2.36)-(2.39)";
}

// The full average (2.32) along e_xy at m = <e_xy>/eps (docs/full-average.md), from the shipped
// full-average table or by direct cubature: the keys of `tablegen average`.
int run_full_average(const std::string& phi_text, double m, const std::string& source, const std::string& full_table) {
    const double phi = to_double(phi_text, "--phi", concat("[", kPhiMinDeg, ", ", kPhiMaxDeg, "] deg"));
    check_phi(phi, "--phi");
    if (!(m >= 0 && m <= 1e6)) throw usage_error("--mean-xy = ", m, " is outside the allowed range [0, 1e6]; <e_xy>/eps");
    nlohmann::ordered_json j{{"phi_deg", phi}, {"mean_over_eps", {{"xx", 0.0}, {"yy", 0.0}, {"xy", m}}}};
    double H, deficit, diss, E, eH, ed, eg, eE;
    if (source == "direct") {
        const tablegen::FullAveragePoint pt{phi, {0, 0, m}};
        const auto r = tablegen::full_average(std::span<const tablegen::FullAveragePoint>(&pt, 1),
                                              tablegen::Method::Cubature).front();
        H = r.H[2], deficit = r.H_xy_deficit, diss = r.dissipation, E = r.E_Delta;
        eH = r.H_error[2], ed = r.H_xy_deficit_error, eg = r.dissipation_error, eE = r.E_Delta_error;
        j["method"] = "cubature";
        j["error_kind"] = "bound (truncation estimate plus rounding)";
    } else if (source == "table") {
        const std::string path = find_full_table(full_table);
        const FullAverageTable t = as_option("--full-table", [&] { return FullAverageTable::load(path); });
        if (!(phi >= t.phi_min() && phi <= t.phi_max()))
            throw usage_error("--phi = ", phi, " is outside the full-average table's range [", t.phi_min(), ", ",
                              t.phi_max(), "] deg; use --source direct");
        const FullAverageValues v = t.at(phi, m);
        H = v.H_xy, deficit = v.yield_deficit, diss = v.dissipation, E = v.E_Delta;
        // What the table states and its load checked: 1e-10, the shipped table's tested accuracy
        // (FullTable.TheShippedTableMatches...), or its leave-one-out tolerance if larger.
        const double rel = t.stated_error();
        eH = rel * std::fabs(H), ed = rel * deficit, eg = rel * diss, eE = rel * E;
        j["method"] = "table";
        j["error_kind"] = concat(rel, " relative: the table's stated interpolation accuracy (1e-10 tested against direct "
                                      "cubature, or its leave-one-out tolerance if larger; checked at load)");
        j["table"] = path;
    } else {
        throw usage_error("--source = '", source, "' with --mean-xy: allowed table, direct (the full average has no "
                          "closed form)");
    }
    j["sigma_over_a"] = {{"xx", -1.0}, {"yy", -1.0}, {"xy", H}};
    j["sigma_over_a_error"] = {{"xx", 0.0}, {"yy", 0.0}, {"xy", eH}};
    j["mean_Delta_over_eps"] = E, j["mean_Delta_over_eps_error"] = eE;
    j["yield_deficit_xy"] = deficit, j["yield_deficit_xy_error"] = ed;
    j["dissipation_over_a_eps"] = diss, j["dissipation_over_a_eps_error"] = eg;
    std::cout << j.dump(2) << "\n";
    return 0;
}

// Runs a plotting script of the data directory (share/granflow/scripts beside this program, the
// build tree's or the installed one: DataFiles.hpp) with Debian's python, without a shell. It writes
// into the output set's staging folder, so a failed plot leaves nothing behind.
void plot(const std::string& script, std::vector<std::string> args) {
    args.insert(args.begin(), {"/usr/bin/python3", data_dir() + "/scripts/" + script});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    int status = 0;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc == 0) set_cleanup_child(pid);  // a SIGTERM now stops the plot before it cleans up
    const bool waited = rc == 0 && waitpid(pid, &status, 0) >= 0;
    set_cleanup_child(0);
    if (!waited || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw Error(concat("plotting with ", args[1], " failed; nothing was written (use --no-plot for the data alone)"));
}

// Stages the PNG of each CSV in `pngs` that the set holds and draws them with `script`.
void plot_staged(OutputSet& files, const std::string& script, const std::vector<std::pair<std::string, std::string>>& pngs,
                 std::vector<std::string> args) {
    bool any = false;
    for (const auto& [csv, png] : pngs) {
        const auto staged = std::filesystem::path(files.staging()) / csv;
        if (!std::filesystem::exists(staged)) continue;
        files.stage(png);
        args.push_back(staged.string());
        any = true;
    }
    if (any) plot(script, args);
}

// What the command prints: the files, in the order written.
void print_files(const std::string& out, const OutputSet& files) {
    std::printf("wrote %s (", out.c_str());
    const auto paths = files.paths();
    for (std::size_t i = 0; i < paths.size(); ++i)
        std::printf("%s%s", i ? ", " : "", std::filesystem::path(paths[i]).lexically_relative(out).c_str());
    std::printf(")\n");
}

int run_shear_command(const std::string& scene, const std::vector<std::string>& sets, const std::string& out,
                      bool no_plot) {
    const auto s = solvers::load_scene(scene, sets);
    const auto r = solvers::run_shear(s);
    OutputSet files(out);
    solvers::write_shear(files, r, solvers::make_record(s, "granflow shear", "shear"));
    if (!no_plot) {
        const auto& m = s.material;
        const std::string beta = s.model.beta_mode == ModelOptions::Beta::Kinetic ? "kinetic (2.52)" : concat(s.model.beta);
        const std::string caption = concat("phi = ", m.phi_deg, " deg, rho_s = ", m.rho_s, " kg/m^3, d = ", m.d,
                                           " m, nu0 = ", m.nu0, ", nu_inf = ", m.nu_inf, ", a0 = ", m.a0,
                                           " Pa, beta = ", beta, "; scene ", s.source);
        plot_staged(files, "plot-shear",
                    {{"fig07-stress-ratio.csv", "fig07-stress-ratio.png"},
                     {"shear-sweep-rate.csv", "shear-stress-vs-rate.png"},
                     {"shear-sweep-nu.csv", "shear-stress-vs-nu.png"}},
                    {"--caption", caption});
    }
    files.commit();
    const auto& st = r.state;
    std::printf("simple shear, phi = %g deg, nu = %g, du/dy = %g 1/s (%s coefficients, %s)\n", s.material.phi_deg, st.nu,
                st.shear_rate, s.coefficients == CoefficientSource::Kind::Exact ? "exact" : "table",
                closure_name(s));
    std::printf("  T = %.6g m^2/s^2   |sigma_xy| = %.6g Pa   a = -sigma_yy = %.6g Pa   ratio = %.6f   <e_xy>/eps = %.4f\n",
                st.T, st.shear_stress, st.a, st.stress_ratio, st.exy_over_eps);
    if (s.shear.restitution)
        std::printf("  kinetic theory at e_r = %g: ratio = %.6f\n", *s.shear.restitution, st.kinetic_stress_ratio);
    print_files(out, files);
    return 0;
}

// A comma-separated list of numbers; a BadInput names the option and the entry, "--T[2]".
std::vector<double> parse_list(const std::string& list, const char* option, const std::string& allowed) {
    if (list.empty()) throw usage_error(option, " is empty; allowed: ", allowed);
    std::vector<double> v;
    for (std::size_t from = 0, comma = 0; comma != std::string::npos; from = comma + 1) {  // "1," has an empty 2nd entry
        comma = list.find(',', from);
        v.push_back(to_double(list.substr(from, comma - from), concat(option, "[", v.size(), "]"), allowed));
    }
    return v;
}

// Every closure of §2 at the scene's material, at each (nu, T), as JSON: what a CFD code would
// call, and the beta (2.52) and k/mu (2.53) of kinetic theory beside the scene's choice.
int run_closures_command(const std::string& scene, const std::vector<std::string>& sets, const std::string& nu_list,
                         const std::string& T_list) {
    const auto s = solvers::load_scene(scene, sets);
    std::vector<double> nu = parse_list(nu_list, "--nu", "a comma-separated list of solids fractions in [nu0, nu_inf)");
    std::vector<double> T =
        parse_list(T_list, "--T", concat("a comma-separated list of temperatures in ", Closures::kReportedTRange));
    const bool one_T = T.size() == 1;
    if (one_T) T.assign(nu.size(), T.front());
    if (T.size() != nu.size())
        throw usage_error("--T has ", T.size(), " entries and --nu ", nu.size(), "; give one T or one per nu");
    const CoefficientSource source = solvers::scene_source(s, kA | kB | kD);
    Closures c = [&] {
        try {
            return Closures(s.material, s.model, source);
        } catch (Error& e) {
            e.add_context(s.where("material.phi_deg"));
            throw;
        }
    }();
    const std::size_t n = nu.size();
    std::vector<double> G(n), av(n), aT(n), a(n), mu(n), zeta(n), k(n), gamma(n), beta(n), kappa(n);
    // The library's reported policy (Closures.hpp), under the options' names: JSON holds no
    // infinity, and Python's granflow.closures refuses the same states with the same reasons.
    auto as_options = [&](BadInput& e) {
        if (e.key().starts_with("nu[")) e.rename("--nu" + e.key().substr(2));
        else if (e.key().starts_with("T[")) e.rename(one_T ? std::string("--T[0]") : "--T" + e.key().substr(1));
    };
    try {
        c.check_reported(nu, T);
        c.G(nu, G);
        c.a_v(nu, av);
        c.a_T(nu, T, aT);
        c.evaluate(nu, T, a, mu, k, gamma);
        c.zeta(nu, T, zeta);
        c.beta(nu, beta);
        c.kappa(nu, kappa);
        // a, mu, k, gamma first, as evaluate_checked orders them: Python names the same closure
        Closures::check_finite(nu, T, {{"a", a}, {"mu", mu}, {"k", k}, {"gamma", gamma}, {"a_T", aT}, {"zeta", zeta}});
    } catch (BadInput& e) {
        as_options(e);
        throw;
    }
    nlohmann::ordered_json j;
    j["scene"] = s.source;
    j["phi_deg"] = s.material.phi_deg;
    j["A"] = c.coefficients().A;
    j["B"] = c.coefficients().B;
    j["D"] = c.coefficients().D;
    j["states"] = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < n; ++i)
        j["states"].push_back({{"nu", nu[i]}, {"T_m2_s2", T[i]}, {"G", G[i]}, {"a_v_Pa", av[i]}, {"a_T_Pa", aT[i]},
                               {"a_Pa", a[i]}, {"mu_Pa_s", mu[i]}, {"zeta_Pa_s", zeta[i]}, {"k_Pa_s", k[i]},
                               {"gamma_W_m3", gamma[i]}, {"beta", beta[i]}, {"k_over_mu", kappa[i]},
                               {"beta_2_52", closures::beta_kinetic(G[i], c.coefficients().A)},
                               {"k_over_mu_2_53", closures::kappa_kinetic(G[i])}});
    std::cout << j.dump(2) << "\n";
    return 0;
}

int run_chute_command(const std::string& scene, const std::vector<std::string>& sets, const std::string& out,
                      const std::string& eta, long long points, long long max_points, bool no_plot) {
    if (points < 17 || points > 200001 || points % 2 == 0)
        throw BadInput("--points", static_cast<double>(points), "odd integers in [17, 200001]",
                       "the extrapolation's coarser and finer meshes, ceil(N/2) and 2N - 1 points, share the nodes "
                       "of N only for odd N");
    if (max_points < points || max_points > 1000001)
        throw BadInput("--max-points", static_cast<double>(max_points), concat("[--points = ", points, ", 1000001]"));
    const auto s = solvers::load_scene(scene, sets);
    const std::vector<double> eta_d =
        eta.empty() ? std::vector<double>{} : parse_list(eta, "--sample-eta", "a comma-separated list of eta/d in [0, b/d]");
    const auto r = solvers::run_chute(s, eta_d, static_cast<int>(points), static_cast<int>(max_points));
    OutputSet files(out);
    solvers::write_chute(files, r, solvers::make_record(s, "granflow chute", "chute"));
    if (!no_plot) {
        const auto& m = s.material;
        const std::string caption =
            concat("phi = ", m.phi_deg, " deg, delta = ", s.chute.wall_friction_deg, " deg, b = ", s.chute.half_width_d,
                   " d, d = ", m.d, " m, rho_s = ", m.rho_s, " kg/m^3, nu0 = ", m.nu0, ", nu_inf = ", m.nu_inf,
                   ", nu_w = ", r.problem.chute.nu_wall, ", nu_c = ", r.run.solution.nu_center, ", beta = ", s.model.beta,
                   ", k/mu = ", s.model.kappa);
        const std::string png = files.stage("chute-profiles.png");
        plot("plot-chute", {"--caption", caption, "--output", png,
                            (std::filesystem::path(files.staging()) / "profile.csv").string()});
    }
    files.commit();
    const auto& sol = r.run.solution;
    const double d = s.material.d;
    std::printf("vertical chute, phi = %g deg, b = %g d, delta = %g deg, nu_w = %.10g, nu_c = %.10g (%s)\n",
                s.material.phi_deg, s.chute.half_width_d, s.chute.wall_friction_deg, r.problem.chute.nu_wall,
                sol.nu_center, closure_name(s));
    if (s.chute.closure == solvers::ChuteClosure::A0)
        std::printf("  closure \"a0\": a0 = %g Pa given, nu_c follows (nu_inf - nu_c = %.3g)\n", s.material.a0,
                    s.material.nu_inf - sol.nu_center);
    if (r.flux_solves > 0)
        std::printf("  control \"mass_flux\": %g kg/(m s) asked, nu_w found in %d solves\n", r.target_mass_flux,
                    r.flux_solves);
    if (!std::isnan(sol.slip_velocity))
        std::printf("  slip \"%s\": u_s = %.6g m/s   mass flux = %.6g kg/(m s)   mean velocity = %.6g m/s\n",
                    solvers::slip_law_name(s.chute.slip.law), sol.slip_velocity, sol.mass_flux, sol.mean_velocity);
    std::printf("  a = %.6g Pa   a0 = %.6g Pa   nu_mean = %.6f   T_w = %.6g m^2/s^2   du/dy_w = %.6g 1/s\n", sol.a, sol.a0,
                sol.nu_mean, sol.T_wall, sol.dudy_wall);
    std::printf("  u_c - u_s = %.6g m/s   layers: u %.3g d, nu %.3g d, T %.3g d\n", sol.u_minus_us.front(),
                r.run.layers.u / d, r.run.layers.nu / d, r.run.layers.T / d);
    std::string levels;
    for (int n : r.run.levels) levels += (levels.empty() ? "" : ", ") + std::to_string(n);
    std::printf("  %zu points (order %d from %s): estimated relative error %.1e <= rel_tol %.0e (bound %.1e), %d "
                "Newton iterations\n",
                sol.y.size(), r.run.order, levels.c_str(), r.run.error_estimate, s.chute.rel_tol, r.run.error_bound,
                sol.iterations);
    print_files(out, files);
    return 0;
}

int run_figures_command(const std::string& out, const std::string& table, const std::string& full_table, bool no_plot) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool tty = ::isatty(2);
    auto progress = [&](int done, int total, const std::string& what) {
        if (!tty) return;
        std::fprintf(stderr, "\r\033[Kgranflow figures: [%d/%d] %s", done + (done < total ? 1 : 0), total, what.c_str());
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

constexpr const char* kExitCodes =
    "Exit codes: 0 success; 1 the run failed (no convergence, a bad table, an output that could not be written, "
    "a failed plot) and nothing was written (but a sweep that found another run's sweep.h5 in --out: its files are "
    "in the sibling folder its message names); 2 a usage error or an input out of range; 130 (143) a sweep stopped "
    "by Ctrl-C (SIGTERM), its finished cases written: finish with --resume.\n";

// Levenshtein distance, for "did you mean".
std::size_t distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

// The usage error in one line; a mistyped subcommand gets the nearest one.
std::string usage_message(const CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
    const std::string first = argc > 1 ? argv[1] : "";
    const bool known = !first.empty() && [&] {
        for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
            if (sub->get_name() == first) return true;
        return false;
    }();
    if (!first.empty() && first[0] != '-' && !known) {
        std::string best;
        std::size_t d = 3;
        for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
            if (const std::size_t k = distance(first, sub->get_name()); k < d) d = k, best = sub->get_name();
        return concat("unknown subcommand '", first, "'", best.empty() ? "" : "; did you mean '" + best + "'?",
                      " (granflow --help lists them)");
    }
    // CLI11 joins the extras with spaces, so an empty one (granflow figures "") shows as nothing.
    const auto extras = app.remaining(true);
    if (dynamic_cast<const CLI::ExtrasError*>(&e) && std::ranges::any_of(extras, &std::string::empty)) {
        std::string named;
        for (const auto& x : extras) named += (named.empty() ? "" : ", ") + (x.empty() ? "an empty argument ''" : x);
        return concat("The following argument", extras.size() > 1 ? "s were" : " was", " not expected: ", named,
                      " (granflow --help for usage)");
    }
    return concat(e.what(), " (granflow --help for usage)");
}

// Parses the command line; -1 to go on, else the exit code (0 for --help and --version).
int parse_command_line(CLI::App& app, int argc, char** argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "granflow: error: " << usage_message(app, argc, argv, e) << "\n";
        return 2;
    }
    return -1;
}

// Runs a command; every error is one line on stderr and an exit code (kExitCodes).
int reporting_errors(const std::function<int()>& command) {
    try {
        return command();
    } catch (BadInput& e) {
        // The library names its parameters; the user typed options.
        const std::pair<const char*, const char*> options[] = {
            {"scene", "--scene"}, {"sample_eta_d", "--sample-eta"}, {"output folder", "--out"}, {"source", "--source"}};
        for (const auto& [param, option] : options)
            if (e.key() == param) e.rename(option);
        std::cerr << "granflow: error: " << e.what() << "\n";
        return 2;
    } catch (const Error& e) {
        std::cerr << "granflow: error: " << e.what() << "\n";
        return e.kind() == Error::Kind::BadInput ? 2 : 1;
    } catch (const std::exception& e) {
        std::cerr << "granflow: error: " << e.what() << "\n";
        return 1;
    }
}

// A table option given as "": left out, it means the shipped table, and "" must not quietly mean
// the same (--scene "" and --out "" are refused where they are read).
void refuse_empty_path(const CLI::App* sub, const char* option, const std::string& value, const char* what) {
    if (sub->count(option) > 0 && value.empty())
        throw BadInput(option, "''", concat(what, " (HDF5); leave ", option, " out for the shipped one"), {},
                       "is an empty path");
}

}  // namespace

int main(int argc, char** argv) {
    install_signal_cleanup();  // SIGINT/SIGTERM: what is staged is removed (OutputSet)
    CLI::App app{"granflow: Savage (1998) slow dense granular flow — coefficients, simple shear, vertical chute"};
    app.set_version_flag("--version", concat("granflow ", kVersion, " (", kGitDescribe, ")"));
    app.require_subcommand(1);
    std::string table_reader = "auto";  // TableReader.hpp: where the tables' HDF5 reads run
    app.add_option("--table-reader", table_reader,
                   "where tables are read (before the command): auto (default: in this process when the file's "
                   "checksum block verified, else in a child process, so that a damaged table cannot crash or hang "
                   "granflow), child, in-process")
        ->check(CLI::IsMember({"auto", "child", "in-process"}));

    auto* coef = app.add_subcommand("coefficients", "A, A_normal, B, D, zeta/mu and (AD)^1/2 at one phi, as JSON");
    std::string phi, source = "table", table;  // empty: the shipped tables, found at run time (DataFiles.hpp)
    coef->add_option("--phi", phi, "critical-state friction angle [deg], [0.01, 90]")->required();
    coef->add_option("--source", source, "table (interpolated) or exact (Carlson)")->capture_default_str();
    coef->add_option("--table", table, "coefficient table (HDF5); default: the shipped one, " + kTableSearch);
    double mean_xy = 0;
    std::string full_table;
    coef->add_option("--mean-xy", mean_xy, "the full average (2.32) at <e_xy>/eps = M instead, [0, 1e6]");
    coef->add_option("--full-table", full_table, "full-average table (HDF5), with --mean-xy; default: the shipped one, " +
                                                     kFullTableSearch);

    auto* shear = app.add_subcommand("shear", "steady simple shear (§3): one state, sweeps, Figure 7");
    std::string scene, out = "granflow-out/shear";
    std::vector<std::string> sets;
    shear->add_option("--scene", scene, "scene file (TOML, docs/scenes.md)")->required();
    shear->add_option("--set", sets, "override a scene key: section.key=value (repeatable)");
    shear->add_option("--out", out, "output directory (created if missing)")->capture_default_str();
    bool shear_no_plot = false;
    shear->add_flag("--no-plot", shear_no_plot, "write the data only, without the PNG figures");

    auto* chute = app.add_subcommand("chute", "steady flow down a rough vertical channel (§4)");
    std::string cscene, cout_dir = "granflow-out/chute", eta;
    std::vector<std::string> csets;
    long long points = 101, max_points = 200001;
    chute->add_option("--scene", cscene, "scene file (TOML, docs/scenes.md)")->required();
    chute->add_option("--set", csets, "override a scene key: section.key=value (repeatable)");
    chute->add_option("--out", cout_dir, "output directory (created if missing)")->capture_default_str();
    chute->add_option("--sample-eta", eta,
                      "comma-separated distances from the wall, eta/d, each in [0, b/d], to sample the profiles at");
    chute->add_option("--points", points,
                      "starting grid points across the half-width, odd, [17, 200001]; refined until chute.rel_tol is met")
        ->capture_default_str();
    chute->add_option("--max-points", max_points, "the most grid points refinement may use, [--points, 1000001]")
        ->capture_default_str();
    bool chute_no_plot = false;
    chute->add_flag("--no-plot", chute_no_plot, "write the data only, without the PNG figure");

    auto* figs = app.add_subcommand("figures", "every figure of the paper with data (4-7, 9-12) and granflow's full-average "
                                               "figures (13-16): PNG and CSV");
    std::string fig_out = "granflow-out/figures", fig_table, fig_full;
    bool fig_no_plot = false;
    figs->add_option("--out", fig_out, "output directory (created if missing)")->capture_default_str();
    figs->add_option("--table", fig_table, "coefficient table (HDF5); default: the shipped one, " + kTableSearch);
    figs->add_option("--full-table", fig_full, "full-average table (HDF5), for Figures 13-16; default: " + kFullTableSearch);
    figs->add_flag("--no-plot", fig_no_plot, "write the CSV data only");

    auto* clo = app.add_subcommand("closures", "every closure of §2 (a, mu, zeta, k, gamma, beta, k/mu) at given nu, T");
    std::string clo_scene, clo_nu, clo_T = "1e-3";
    std::vector<std::string> clo_sets;
    clo->add_option("--scene", clo_scene, "scene file (TOML): its [material] and [model]")->required();
    clo->add_option("--set", clo_sets, "override a scene key: section.key=value (repeatable)");
    clo->add_option("--nu", clo_nu, "comma-separated solids fractions, [nu0, nu_inf)")->required();
    clo->add_option("--T", clo_T,
                    concat("comma-separated granular temperatures, each in ", Closures::kReportedTRange,
                           ": one, or one per nu"))
        ->capture_default_str();

    const solvers::SweepCommands sweeps(app);

    app.footer(kExitCodes);
    if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
    set_default_table_isolation(parse_isolation(table_reader, "--table-reader"));  // the program's choice
    return reporting_errors([&] {
        for (auto [sub, t, f] : {std::tuple{coef, &table, &full_table}, {figs, &fig_table, &fig_full}}) {
            refuse_empty_path(sub, "--table", *t, "a coefficient table file");
            refuse_empty_path(sub, "--full-table", *f, "a full-average table file");
        }
        if (*coef && coef->count("--mean-xy")) {
            if (coef->count("--table")) throw usage_error("--table does not apply with --mean-xy (see --full-table)");
            return run_full_average(phi, mean_xy, coef->count("--source") ? source : "table", full_table);
        }
        if (*coef && coef->count("--full-table")) throw usage_error("--full-table applies with --mean-xy only");
        if (*coef) return run_coefficients(phi, source, table, coef->count("--table") > 0);
        if (*shear) return run_shear_command(scene, sets, out, shear_no_plot);
        if (*chute) return run_chute_command(cscene, csets, cout_dir, eta, points, max_points, chute_no_plot);
        if (*figs) return run_figures_command(fig_out, fig_table, fig_full, fig_no_plot);
        if (*clo) return run_closures_command(clo_scene, clo_sets, clo_nu, clo_T);
        return std::max(sweeps.run(), 0);
    });
}
