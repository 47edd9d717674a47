#include "granflow/solvers/SimpleShear.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "granflow/AtomicFile.hpp"
#include "granflow/Error.hpp"
#include "granflow/FrictionAngle.hpp"
#include "granflow/Hdf5File.hpp"

namespace granflow::solvers {

namespace {

constexpr double kMinRate = 1e-9, kMaxRate = 1e8;
constexpr int kMaxPoints = 10000;
// The balance (3.1) holds to rounding on a verified solution: a few ulp of mu (du/dy)^2.
constexpr double kEnergyTolerance = 1e-12;

[[noreturn]] void out_of_range(const Scene& s, const std::string& key, double v, const std::string& range) {
    throw make_error(s.where(key), ": ", key, " = ", v, " is outside the allowed range ", range);
}

std::string interval(double lo, double hi) { return concat("[", lo, ", ", hi, ")"); }

void check_sweep(const Scene& s, const char* key, const Sweep& w, double lo, double hi, const std::string& range) {
    if (!(w.min >= lo && w.max < hi) && !(hi == kMaxRate && w.min >= lo && w.max <= hi))
        throw make_error(s.where(key), ": ", key, " = [", w.min, ", ", w.max, ", ", w.points, "] must lie in ", range);
}

const char* const kColumns[] = {"nu",           "shear_rate", "T",           "a_Pa",
                                "shear_stress_Pa", "normal_stress_Pa", "stress_ratio", "exy_over_eps"};

std::vector<double> column(const std::vector<ShearState>& v, int c) {
    std::vector<double> out;
    for (const auto& s : v) {
        const double x[] = {s.nu, s.shear_rate, s.T, s.a, s.shear_stress, s.a, s.stress_ratio, s.exy_over_eps};
        out.push_back(c < 8 ? x[c] : s.kinetic_stress_ratio);
    }
    return out;
}

// A sweep as CSV and HDF5, columns as in kColumns (+ kinetic_stress_ratio with a restitution).
void write_sweep(const std::string& stem, const std::vector<ShearState>& v, bool kinetic, const Scene& s,
                 std::vector<std::string>& files) {
    const int nc = kinetic ? 9 : 8;
    std::ostringstream csv;
    csv << std::setprecision(17);
    for (int c = 0; c < nc; ++c) csv << (c ? "," : "") << (c < 8 ? kColumns[c] : "kinetic_stress_ratio");
    csv << "\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
        for (int c = 0; c < nc; ++c) csv << (c ? "," : "") << column(v, c)[i];
        csv << "\n";
    }
    write_text_atomically(stem + ".csv", csv.str());
    files.push_back(stem + ".csv");
    AtomicFile h(stem + ".h5");
    {
        Hdf5File f = Hdf5File::create(h.temp_path());
        for (int c = 0; c < nc; ++c) f.write(c < 8 ? kColumns[c] : "kinetic_stress_ratio", column(v, c));
        f.set_attribute("scene", s.source);
        f.set_attribute("phi_deg", s.material.phi_deg);
        f.set_attribute("rho_s_kg_m3", s.material.rho_s);
        f.set_attribute("d_m", s.material.d);
        f.set_attribute("nu0", s.material.nu0);
        f.set_attribute("nu_inf", s.material.nu_inf);
        f.set_attribute("a0_Pa", s.material.a0);
        f.set_attribute("beta", s.model.beta_mode == ModelOptions::Beta::Kinetic ? std::string("kinetic (2.52)")
                                                                                  : concat(s.model.beta));
        f.set_attribute("units", std::string("shear_rate 1/s, T m^2/s^2, stresses Pa, the rest dimensionless"));
        f.set_attribute("paper", std::string("Savage 1998 §3, (3.2)-(3.5)"));
        f.close();
    }
    h.commit();
    files.push_back(stem + ".h5");
}

}  // namespace

double kinetic_stress_ratio(double G, double e) {
    const double b = 1.0 + 1.0 / G;
    return std::sqrt(8.0 * (1.0 - e) / std::numbers::pi) * G * std::sqrt(1.0 + 0.125 * std::numbers::pi * b * b) /
           (1.0 + 2.0 * G);
}

void validate_shear(const Scene& s) {
    const double lo = s.material.nu0, hi = s.material.nu_inf;
    if (!(s.shear.nu >= lo && s.shear.nu < hi)) out_of_range(s, "shear.nu", s.shear.nu, "[nu0, nu_inf) = " + interval(lo, hi));
    if (!(s.shear.shear_rate >= kMinRate && s.shear.shear_rate <= kMaxRate))
        out_of_range(s, "shear.shear_rate", s.shear.shear_rate, "[1e-9, 1e8] 1/s");
    if (s.shear.restitution && !(*s.shear.restitution > 0 && *s.shear.restitution <= 1))
        out_of_range(s, "shear.restitution", *s.shear.restitution, "(0, 1]");
    if (s.shear.sweep_nu) check_sweep(s, "shear.sweep_nu", *s.shear.sweep_nu, lo, hi, "[nu0, nu_inf) = " + interval(lo, hi));
    if (s.shear.sweep_shear_rate)
        check_sweep(s, "shear.sweep_shear_rate", *s.shear.sweep_shear_rate, kMinRate, kMaxRate, "[1e-9, 1e8] 1/s");
    for (double p : s.shear.compare_phi_deg)
        if (!(p >= kPhiMinDeg && p <= kPhiMaxDeg)) out_of_range(s, "shear.compare_phi_deg", p, "[0.01, 90] deg");
    for (double e : s.shear.compare_restitution)
        if (!(e > 0 && e <= 1)) out_of_range(s, "shear.compare_restitution", e, "(0, 1]");
    if ((!s.shear.compare_phi_deg.empty() || !s.shear.compare_restitution.empty()) && !s.shear.sweep_nu)
        throw make_error(s.where(s.shear.compare_phi_deg.empty() ? "shear.compare_restitution" : "shear.compare_phi_deg"),
                         ": shear.compare_phi_deg and shear.compare_restitution need shear.sweep_nu");
}

namespace {
Closures closures_from(const Scene& s, const CoefficientSource& source) {
    try {
        return Closures(s.material, s.model, source);
    } catch (const Error& e) {
        throw make_error(s.where("material.phi_deg"), ": material.phi_deg = ", s.material.phi_deg, ": ", e.what());
    }
}
}  // namespace

Closures shear_closures(const Scene& s) { return closures_from(s, scene_source(s, kA | kD)); }

std::vector<ShearState> solve_simple_shear(const Closures& c, std::span<const double> nu,
                                           std::span<const double> rate, std::optional<double> restitution) {
    const std::size_t n = nu.size();
    if (rate.size() != n)
        throw make_error("solve_simple_shear: shear_rate.size() = ", rate.size(), " but nu.size() = ", n, " is required");
    for (std::size_t i = 0; i < n; ++i)
        if (!(rate[i] >= kMinRate && rate[i] <= kMaxRate))
            throw make_error("shear_rate[", i, "] = ", rate[i], " is outside the allowed range [1e-9, 1e8] 1/s");
    const double A = c.coefficients().A, D = c.coefficients().D, d = c.material().d;
    std::vector<double> beta(n), G(n), T(n), a(n), mu(n), k(n), gamma(n);
    c.beta(nu, beta);
    c.G(nu, G);
    // (3.2): T^(1/2) = (d/beta)(A/D)^(1/2) du/dy.
    for (std::size_t i = 0; i < n; ++i) {
        const double s = d / beta[i] * std::sqrt(A / D) * rate[i];
        T[i] = s * s;
        if (!(std::isfinite(T[i]) && T[i] > 0))
            throw make_error("simple shear at nu = ", nu[i], ", shear_rate = ", rate[i], " 1/s: T = ", T[i],
                             " m^2/s^2 from (3.2) is not a positive finite number (d = ", d, " m, beta = ", beta[i], ")");
    }
    c.evaluate(nu, T, a, mu, k, gamma);
    std::vector<ShearState> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        ShearState& s = out[i];
        s.nu = nu[i];
        s.shear_rate = rate[i];
        s.T = T[i];
        s.a = a[i];
        s.shear_stress = mu[i] * rate[i];  // (3.3): sigma_xy = mu du/dy
        s.stress_ratio = s.shear_stress / a[i];
        s.exy_over_eps = 0.5 * rate[i] * d / (beta[i] * std::sqrt(T[i]));  // <e_xy> = (du/dy)/2, eps (2.48)
        s.energy_residual = (mu[i] * rate[i] * rate[i] - gamma[i]) / gamma[i];  // (3.1)
        if (restitution) s.kinetic_stress_ratio = kinetic_stress_ratio(G[i], *restitution);
        if (!(std::fabs(s.energy_residual) <= kEnergyTolerance))
            throw make_error("simple shear at nu = ", nu[i], ", shear_rate = ", rate[i], " 1/s: the energy balance (3.1) "
                             "is off by ", s.energy_residual, " relative (T = ", T[i], "); the state is not returned");
    }
    return out;
}

ShearOutputs run_shear(const Scene& s, const std::string& dir) {
    validate_shear(s);
    // Everything is solved and verified first; only then is anything written, so a failed run
    // leaves the output directory as it was.
    // One source for the state, the sweeps and Figure 7: the table is read once.
    const CoefficientSource source = scene_source(s, kA | kD);
    const Closures c = closures_from(s, source);
    ShearOutputs out;
    const double nu = s.shear.nu, rate = s.shear.shear_rate;
    const auto& rest = s.shear.restitution;
    out.state = solve_simple_shear(c, std::span<const double>(&nu, 1), std::span<const double>(&rate, 1), rest).front();
    std::vector<ShearState> by_nu, by_rate;
    if (s.shear.sweep_nu) {
        const auto v = s.shear.sweep_nu->values(false);
        by_nu = solve_simple_shear(c, v, std::vector<double>(v.size(), rate), rest);
    }
    if (s.shear.sweep_shear_rate) {
        const auto r = s.shear.sweep_shear_rate->values(true);
        by_rate = solve_simple_shear(c, std::vector<double>(r.size(), nu), r, rest);
    }
    std::string fig7;
    if (!s.shear.compare_phi_deg.empty() || !s.shear.compare_restitution.empty()) {
        // Figure 7: (3.5) at each phi (flat in nu), and the kinetic theory at each e_r, over sweep_nu.
        const auto v = s.shear.sweep_nu->values(false);
        std::ostringstream csv;
        csv << std::setprecision(17) << "nu";
        for (double p : s.shear.compare_phi_deg) csv << concat(",savage_phi", p);
        for (double e : s.shear.compare_restitution) csv << concat(",kinetic_e", e);
        csv << "\n";
        std::vector<double> ratio;
        for (double p : s.shear.compare_phi_deg) {
            Material m = s.material;
            m.phi_deg = p;
            const Closures cp(m, s.model, source);
            ratio.push_back(solve_simple_shear(cp, v, std::vector<double>(v.size(), rate)).front().stress_ratio);
        }
        std::vector<double> G(v.size());
        c.G(v, G);
        for (std::size_t i = 0; i < v.size(); ++i) {
            csv << v[i];
            for (double r : ratio) csv << "," << r;
            for (double e : s.shear.compare_restitution) csv << "," << kinetic_stress_ratio(G[i], e);
            csv << "\n";
        }
        fig7 = csv.str();
    }

    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir))
        throw make_error("--out '", dir, "': cannot create the output directory (", ec.message(), ")");
    const auto base = std::filesystem::path(dir);
    if (!by_nu.empty()) write_sweep((base / "shear-sweep-nu").string(), by_nu, rest.has_value(), s, out.files);
    if (!by_rate.empty()) write_sweep((base / "shear-sweep-rate").string(), by_rate, rest.has_value(), s, out.files);
    if (!fig7.empty()) {
        write_text_atomically((base / "fig07-stress-ratio.csv").string(), fig7);
        out.files.push_back((base / "fig07-stress-ratio.csv").string());
    }

    nlohmann::ordered_json j;
    const auto& st = out.state;
    const auto& m = s.material;
    j["scene"] = s.source;
    j["material"] = {{"phi_deg", m.phi_deg}, {"rho_s", m.rho_s}, {"d", m.d}, {"nu0", m.nu0}, {"nu_inf", m.nu_inf},
                     {"a0", m.a0}};
    j["model"] = {{"coefficients", s.coefficients == CoefficientSource::Kind::Exact ? "exact" : "table"},
                  {"beta", s.model.beta_mode == ModelOptions::Beta::Kinetic ? nlohmann::ordered_json("kinetic")
                                                                             : nlohmann::ordered_json(s.model.beta)},
                  {"radial_distribution", s.model.radial == ModelOptions::Radial::Savage ? "savage" : "jenkins"}};
    if (s.coefficients == CoefficientSource::Kind::Table) j["model"]["table"] = s.table;
    j["A"] = c.coefficients().A;
    j["D"] = c.coefficients().D;
    j["nu"] = st.nu;
    j["shear_rate"] = st.shear_rate;
    j["T"] = st.T;
    j["shear_stress_Pa"] = st.shear_stress;
    j["normal_stress_Pa"] = st.a;
    j["stress_ratio"] = st.stress_ratio;
    j["exy_over_eps"] = st.exy_over_eps;
    j["energy_residual"] = st.energy_residual;
    if (rest) {
        j["restitution"] = *rest;
        j["kinetic_stress_ratio"] = st.kinetic_stress_ratio;
    }
    j["files"] = out.files;
    write_text_atomically((base / "summary.json").string(), j.dump(2) + "\n");
    out.files.push_back((base / "summary.json").string());
    return out;
}

}  // namespace granflow::solvers
