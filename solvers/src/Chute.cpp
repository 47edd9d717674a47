#include "granflow/solvers/Chute.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <array>

#include "granflow/AtomicFile.hpp"
#include "granflow/Closures.hpp"
#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"

namespace granflow::solvers {

namespace {

[[noreturn]] void refuse(const Scene& s, const std::string& key, double v, const std::string& range) {
    throw make_error(s.where(key), ": ", key, " = ", v, " is outside the allowed range ", range);
}

// The first distance from the wall where f(eta) crosses `level`, linearly between nodes.
double crossing(const ChuteSolution& s, const std::vector<double>& f, double level) {
    const double b = s.y.back();
    for (std::size_t i = s.y.size() - 1; i-- > 0;) {
        const double f1 = f[i + 1], f0 = f[i];
        if ((f1 - level) * (f0 - level) <= 0 && f0 != f1) {
            const double y = s.y[i + 1] + (level - f1) / (f0 - f1) * (s.y[i] - s.y[i + 1]);
            return b - y;
        }
    }
    return b;  // never crosses inside the half-width: the layer fills it
}

double interp(const std::vector<double>& y, const std::vector<double>& f, double at) {
    const auto it = std::upper_bound(y.begin(), y.end(), at);
    const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - y.begin() - 1, 0), y.size() - 2);
    const double t = (at - y[i]) / (y[i + 1] - y[i]);
    return f[i] + t * (f[i + 1] - f[i]);
}

}  // namespace

ChuteProblem chute_problem(const Scene& s) {
    const auto& c = s.chute;
    const auto& m = s.material;
    const double dmax = std::atan(std::sin(m.phi_deg * std::numbers::pi / 180)) * 180 / std::numbers::pi;
    if (!(c.wall_friction_deg <= dmax + 1e-12))
        refuse(s, "chute.wall_friction_deg", c.wall_friction_deg, concat("(0, arctan(sin phi)] = (0, ", dmax, "] deg"));
    if (!(c.nu_wall > m.nu0 && c.nu_wall < c.nu_center))
        refuse(s, "chute.nu_wall", c.nu_wall, concat("(nu0, nu_center) = (", m.nu0, ", ", c.nu_center, ")"));
    if (!(c.nu_center < m.nu_inf))
        refuse(s, "chute.nu_center", c.nu_center, concat("(nu_wall, nu_inf) = (", c.nu_wall, ", ", m.nu_inf, ")"));
    ChuteProblem p;
    p.phi_deg = m.phi_deg;
    const CoefficientSource source = scene_source(s, kA | kD);
    try {
        p.coefficients = source.at(m.phi_deg);
    } catch (const Error& e) {
        throw make_error(s.where("material.phi_deg"), ": material.phi_deg = ", m.phi_deg, ": ", e.what());
    }
    p.rho_s = m.rho_s, p.d = m.d, p.nu0 = m.nu0, p.nu_inf = m.nu_inf;
    p.half_width_d = c.half_width_d, p.wall_friction_deg = c.wall_friction_deg;
    p.nu_wall = c.nu_wall, p.nu_center = c.nu_center, p.g = c.g;
    p.beta = s.model.beta, p.kappa = s.model.kappa;
    p.beta_kinetic = s.model.beta_mode == ModelOptions::Beta::Kinetic;
    p.kappa_kinetic = s.model.conductivity_mode == ModelOptions::Conductivity::Kinetic;
    p.jenkins = s.model.radial == ModelOptions::Radial::Jenkins;
    return p;
}

BoundaryLayers boundary_layers(const ChuteSolution& s) {
    const double uc = s.u_minus_us.front(), nuw = s.nu.back(), nuc = s.nu.front();
    return {crossing(s, s.u_minus_us, 0.99 * uc), crossing(s, s.nu, nuw + 0.99 * (nuc - nuw)),
            crossing(s, s.T, 0.01 * s.T_wall)};
}

std::vector<ChuteSample> sample(const ChuteSolution& s, const std::vector<double>& eta) {
    const double b = s.y.back();
    std::vector<ChuteSample> out;
    for (double e : eta) {
        if (!(e >= 0 && e <= b))
            throw make_error("--sample-eta: eta = ", e, " m is outside the channel [0, ", b, "] m (0 is the wall)");
        const double y = b - e;
        out.push_back({e, interp(s.y, s.u_minus_us, y), interp(s.y, s.T, y), interp(s.y, s.nu, y)});
    }
    return out;
}

namespace {

// Richardson extrapolation of `coarse` (P points) and `fine` (2P - 1, every interval halved), with
// the error estimate from `lo` (ceil(P/2) points). The scheme is second order with an error
// expansion in even powers of h, so (4 fine - coarse)/3 at the coarse nodes is fourth order; for
// errors b h^4, E(h1, h2) = X - b h1^2 h2^2, so
//     X - E(P, F) = (E(M, P) - E(P, F)) h_F^2 / (h_M^2 - h_F^2)     (1/15 when M - 1 = (P - 1)/2).
// The fine solve's own error |E(P, F) - F| is reported beside it as a conservative bound.
ChuteRun combine(const ChuteProblem& p, const ChuteSolution& lo, const ChuteSolution& coarse, const ChuteSolution& fine) {
    ChuteRun r;
    const double hM = 1.0 / (lo.y.size() - 1), hP = 1.0 / (coarse.y.size() - 1), hF = 1.0 / (fine.y.size() - 1);
    auto rich = [](double c, double f, double hc, double hf) { return (hc * hc * f - hf * hf * c) / (hc * hc - hf * hf); };
    ChuteSolution& x = r.solution;
    x = coarse;
    for (std::size_t i = 0; i < x.y.size(); ++i) {
        const std::size_t j = 2 * i;
        x.u_minus_us[i] = rich(coarse.u_minus_us[i], fine.u_minus_us[j], hP, hF);
        x.T[i] = std::max(0.0, rich(coarse.T[i], fine.T[j], hP, hF));
        x.s[i] = std::sqrt(x.T[i]);
        x.nu[i] = rich(coarse.nu[i], fine.nu[j], hP, hF);
        x.S[i] = rich(coarse.S[i], fine.S[j], hP, hF);
    }
    double est = 0, bound = 0;
    auto scalars = [](const ChuteSolution& s) {
        return std::array<double, 6>{s.a, s.a0, s.nu_mean, s.T_wall, s.dudy_wall, s.u_minus_us.front()};
    };
    const auto cl = scalars(lo), cc = scalars(coarse), cf = scalars(fine);
    std::array<double*, 6> dst{&x.a, &x.a0, &x.nu_mean, &x.T_wall, &x.dudy_wall, &x.u_minus_us.front()};
    for (std::size_t k = 0; k < dst.size(); ++k) {
        const double hi = rich(cc[k], cf[k], hP, hF), low = rich(cl[k], cc[k], hM, hP);
        const double scale = std::max(std::fabs(hi), 1e-300);
        est = std::max(est, std::fabs(low - hi) * hF * hF / (hM * hM - hF * hF) / scale);
        bound = std::max(bound, std::fabs(hi - cf[k]) / scale);
        *dst[k] = hi;
    }
    x.nu.back() = p.nu_wall;  // exact in every solve
    // Rounding: the Newton stopping test and the discrete sums leave about 1e-13 (measured).
    r.error_estimate = std::max(est, 1e-13);
    r.error_bound = bound;
    return r;
}

}  // namespace

ChuteRun solve_chute_extrapolated(const ChuteProblem& p, int points) {
    if (points < 16) throw make_error("chute: points = ", points, " is below the allowed minimum 16");
    // Three solves, each starting from the one before: on ceil(P/2), P and 2P - 1 points, with the
    // same grading, so h scales as 1/(N - 1) and the fine mesh halves every interval of the P mesh.
    const ChuteSolution lo = solve_chute(p, (points + 1) / 2);
    const ChuteSolution coarse = solve_chute(p, points, &lo);
    const ChuteSolution fine = solve_chute(p, 2 * points - 1, &coarse);
    ChuteRun r = combine(p, lo, coarse, fine);
    r.solution.iterations = lo.iterations + coarse.iterations + fine.iterations;
    r.layers = boundary_layers(r.solution);
    return r;
}

ChuteRun solve_chute_to_tolerance(const ChuteProblem& p, double rel_tol, int start_points, int max_points) {
    if (!(rel_tol >= 1e-12 && rel_tol <= 1e-2))
        throw make_error("chute: rel_tol = ", rel_tol, " is outside the allowed range [1e-12, 1e-2]");
    if (start_points < 16) throw make_error("chute: points = ", start_points, " is below the allowed minimum 16");
    // Each refinement doubles the intervals; the new triple (P, 2P - 1, 4P - 3) reuses two solves.
    ChuteSolution lo = solve_chute(p, (start_points + 1) / 2);
    ChuteSolution coarse = solve_chute(p, start_points, &lo);
    ChuteSolution fine = solve_chute(p, 2 * start_points - 1, &coarse);
    int iterations = lo.iterations + coarse.iterations + fine.iterations;
    for (;;) {
        ChuteRun r = combine(p, lo, coarse, fine);
        if (r.error_estimate <= rel_tol) {
            r.solution.iterations = iterations;
            r.layers = boundary_layers(r.solution);  // once, for the accepted solution
            return r;
        }
        const int next = 2 * static_cast<int>(fine.y.size()) - 1;
        if (next > max_points)
            throw make_error("chute: the estimated relative error ", r.error_estimate, " at ", coarse.y.size(),
                             " points is above chute.rel_tol = ", rel_tol, ", and the next refinement (", next,
                             " points) exceeds the limit of ", max_points, " (b/d = ", p.half_width_d, ", phi = ", p.phi_deg,
                             " deg); no profile returned. Raise chute.rel_tol or --max-points.");
        lo = std::move(coarse);
        coarse = std::move(fine);
        fine = solve_chute(p, next, &coarse);
        iterations += fine.iterations;
    }
}

ChuteRun run_chute(const Scene& s, const std::string& dir, const std::vector<double>& sample_eta_d, int points,
                   int max_points) {
    const ChuteProblem p = chute_problem(s);
    for (double e : sample_eta_d)
        if (!(e >= 0 && e <= p.half_width_d))
            throw make_error("--sample-eta: ", e, " is outside the allowed range [0, b/d = ", p.half_width_d, "]");
    ChuteRun r = solve_chute_to_tolerance(p, s.chute.rel_tol, points, max_points);
    std::vector<double> eta;
    for (double e : sample_eta_d) eta.push_back(e * p.d);
    const auto samples = sample(r.solution, eta);

    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir))
        throw make_error("--out '", dir, "': cannot create the output directory (", ec.message(), ")");
    const auto base = std::filesystem::path(dir);
    const auto& sol = r.solution;
    const double b = sol.y.back();
    std::ostringstream csv;
    csv << std::setprecision(17) << "eta_over_d,y_over_d,u_minus_us,T,nu\n";
    for (std::size_t i = sol.y.size(); i-- > 0;)
        csv << (b - sol.y[i]) / p.d << "," << sol.y[i] / p.d << "," << sol.u_minus_us[i] << "," << sol.T[i] << ","
            << sol.nu[i] << "\n";
    write_text_atomically((base / "profile.csv").string(), csv.str());
    r.files.push_back((base / "profile.csv").string());
    {
        AtomicFile h((base / "result.h5").string());
        {
            Hdf5File f = Hdf5File::create(h.temp_path());
            std::vector<double> eta_d;
            for (double y : sol.y) eta_d.push_back((b - y) / p.d);
            f.write("y_m", sol.y);
            f.write("eta_over_d", eta_d);
            f.write("u_minus_us_m_s", sol.u_minus_us);
            f.write("T_m2_s2", sol.T);
            f.write("nu", sol.nu);
            f.write("sigma_xy_Pa", sol.S);
            f.set_attribute("scene", s.source);
            f.set_attribute("a_Pa", sol.a);
            f.set_attribute("a0_Pa", sol.a0);
            f.set_attribute("error_estimate", r.error_estimate);
            f.set_attribute("error_bound", r.error_bound);
            f.set_attribute("paper", std::string("Savage 1998 §4, (4.4)-(4.11)"));
            f.close();
        }
        h.commit();
        r.files.push_back((base / "result.h5").string());
    }
    nlohmann::ordered_json j;
    j["scene"] = s.source;
    j["phi_deg"] = p.phi_deg;
    j["half_width_d"] = p.half_width_d;
    j["A"] = p.coefficients.A;
    j["D"] = p.coefficients.D;
    j["a_Pa"] = sol.a;
    j["a0_Pa"] = sol.a0;
    j["nu_mean"] = sol.nu_mean;
    j["T_wall"] = sol.T_wall;
    j["nu_wall"] = sol.nu.back();
    j["dudy_wall"] = sol.dudy_wall;
    // How far the first-order expansion (2.36) is pushed at the wall, where it is largest:
    // <e_xy>/eps = |du/dy| d/(2 beta sqrt(T)) (2.48); by (4.7)-(4.9) it equals tan(delta)/(2A).
    {
        const double Gw = p.jenkins ? closures::G_jenkins(p.nu_wall) : closures::G_savage(p.nu_wall, p.nu_inf);
        const double bw = p.beta_kinetic ? closures::beta_kinetic(Gw, p.coefficients.A) : p.beta;
        j["exy_over_eps_wall"] = std::fabs(sol.dudy_wall) * p.d / (2 * bw * std::sqrt(sol.T_wall));
    }
    j["u_center_minus_us"] = sol.u_minus_us.front();
    j["delta_u_d"] = r.layers.u / p.d;
    j["delta_nu_d"] = r.layers.nu / p.d;
    j["delta_T_d"] = r.layers.T / p.d;
    j["grid_points"] = sol.y.size();
    j["grid_points_fine"] = 2 * sol.y.size() - 1;
    j["grid_points_estimate"] = (sol.y.size() + 1) / 2;
    j["error_estimate"] = r.error_estimate;
    j["error_bound"] = r.error_bound;
    j["rel_tol"] = s.chute.rel_tol;
    j["iterations"] = sol.iterations;
    if (!samples.empty()) {
        j["samples"] = nlohmann::ordered_json::array();
        for (const auto& x : samples)
            j["samples"].push_back({{"eta_over_d", x.eta / p.d}, {"u_minus_us", x.u_minus_us}, {"T", x.T}, {"nu", x.nu}});
    }
    j["files"] = r.files;
    write_text_atomically((base / "summary.json").string(), j.dump(2) + "\n");
    r.files.push_back((base / "summary.json").string());
    return r;
}

}  // namespace granflow::solvers
