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

constexpr double kMaxRate = 1e8;
constexpr int kMaxPoints = 10000;
// The balance (3.1) holds to rounding on a verified solution: a few ulp of mu (du/dy)^2.
constexpr double kEnergyTolerance = 1e-12;

[[noreturn]] void out_of_range(const Scene& s, const std::string& key, double v, const std::string& range) {
    throw make_error("scene '", s.source, "': ", key, " = ", v, " is outside the allowed range ", range);
}

void check_sweep(const Scene& s, const char* key, const Sweep& w, double lo, double hi, bool lo_open,
                 const std::string& range) {
    const bool lo_ok = lo_open ? w.min > lo : w.min >= lo;
    if (!(lo_ok && w.min < hi)) out_of_range(s, std::string(key) + "[0]", w.min, range);
    if (!(w.max > w.min && w.max <= hi) || (hi == s.material.nu_inf && !(w.max < hi)))
        out_of_range(s, std::string(key) + "[1]", w.max, "(" + std::to_string(w.min) + ", " + range.substr(range.find(',') + 2));
    if (w.points < 2 || w.points > kMaxPoints)
        out_of_range(s, std::string(key) + "[2]", w.points, "[2, " + std::to_string(kMaxPoints) + "] points");
}

std::string interval(double lo, double hi) {
    std::ostringstream os;
    os << "[" << lo << ", " << hi << ")";
    return os.str();
}

// Writes text atomically.
void write_text(const std::string& path, const std::string& text) {
    AtomicFile f(path);
    {
        std::ofstream o(f.temp_path());
        o << text;
        if (!o) throw make_error("output '", path, "': write failed");
    }
    f.commit();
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
    write_text(stem + ".csv", csv.str());
    files.push_back(stem + ".csv");
    AtomicFile h(stem + ".h5");
    {
        Hdf5File f = Hdf5File::create(h.temp_path());
        for (int c = 0; c < nc; ++c) f.write(c < 8 ? kColumns[c] : "kinetic_stress_ratio", column(v, c));
        f.set_attribute("scene", s.source);
        f.set_attribute("phi_deg", s.material.phi_deg);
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
    try {
        validate(s.material);
        validate(s.model);
    } catch (const Error& e) {
        throw make_error("scene '", s.source, "': ", e.what());
    }
    const double lo = s.material.nu0, hi = s.material.nu_inf;
    if (!(s.shear.nu >= lo && s.shear.nu < hi)) out_of_range(s, "shear.nu", s.shear.nu, "[nu0, nu_inf) = " + interval(lo, hi));
    if (!(s.shear.shear_rate > 0 && s.shear.shear_rate <= kMaxRate))
        out_of_range(s, "shear.shear_rate", s.shear.shear_rate, "(0, 1e8] 1/s");
    if (s.shear.restitution && !(*s.shear.restitution > 0 && *s.shear.restitution <= 1))
        out_of_range(s, "shear.restitution", *s.shear.restitution, "(0, 1]");
    if (s.shear.sweep_nu) check_sweep(s, "shear.sweep_nu", *s.shear.sweep_nu, lo, hi, false, "[nu0, nu_inf) = " + interval(lo, hi));
    if (s.shear.sweep_shear_rate)
        check_sweep(s, "shear.sweep_shear_rate", *s.shear.sweep_shear_rate, 0, kMaxRate, true, "(0, 1e8] 1/s");
    for (double p : s.shear.compare_phi_deg)
        if (!(p >= kPhiMinDeg && p <= kPhiMaxDeg)) out_of_range(s, "shear.compare_phi_deg", p, "[0.01, 90] deg");
    for (double e : s.shear.compare_restitution)
        if (!(e > 0 && e <= 1)) out_of_range(s, "shear.compare_restitution", e, "(0, 1]");
    if ((!s.shear.compare_phi_deg.empty() || !s.shear.compare_restitution.empty()) && !s.shear.sweep_nu)
        throw make_error("scene '", s.source, "': shear.compare_phi_deg and shear.compare_restitution need shear.sweep_nu");
}

Closures shear_closures(const Scene& s) {
    const auto source = s.coefficients == CoefficientSource::Kind::Exact ? CoefficientSource::exact()
                                                                          : CoefficientSource::table(s.table, kA | kD);
    return Closures(s.material, s.model, source);
}

std::vector<ShearState> solve_simple_shear(const Closures& c, std::span<const double> nu,
                                           std::span<const double> rate, std::optional<double> restitution) {
    const std::size_t n = nu.size();
    if (rate.size() != n)
        throw make_error("solve_simple_shear: shear_rate.size() = ", rate.size(), " but nu.size() = ", n, " is required");
    for (std::size_t i = 0; i < n; ++i)
        if (!(rate[i] > 0 && rate[i] <= kMaxRate))
            throw make_error("shear_rate[", i, "] = ", rate[i], " is outside the allowed range (0, 1e8] 1/s");
    const double A = c.coefficients().A, D = c.coefficients().D, d = c.material().d;
    std::vector<double> beta(n), G(n), T(n), a(n), mu(n), k(n), gamma(n);
    c.beta(nu, beta);
    c.G(nu, G);
    // (3.2): T^(1/2) = (d/beta)(A/D)^(1/2) du/dy.
    for (std::size_t i = 0; i < n; ++i) {
        const double s = d / beta[i] * std::sqrt(A / D) * rate[i];
        T[i] = s * s;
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
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir))
        throw make_error("--out '", dir, "': cannot create the output directory (", ec.message(), ")");
    const Closures c = shear_closures(s);
    const auto base = std::filesystem::path(dir);
    ShearOutputs out;
    const double nu = s.shear.nu, rate = s.shear.shear_rate;
    out.state = solve_simple_shear(c, std::span<const double>(&nu, 1), std::span<const double>(&rate, 1),
                                   s.shear.restitution)
                    .front();

    if (s.shear.sweep_nu) {
        const auto v = s.shear.sweep_nu->values(false);
        const std::vector<double> r(v.size(), rate);
        write_sweep((base / "shear-sweep-nu").string(), solve_simple_shear(c, v, r, s.shear.restitution),
                    s.shear.restitution.has_value(), s, out.files);
    }
    if (s.shear.sweep_shear_rate) {
        const auto r = s.shear.sweep_shear_rate->values(true);
        const std::vector<double> v(r.size(), nu);
        write_sweep((base / "shear-sweep-rate").string(), solve_simple_shear(c, v, r, s.shear.restitution),
                    s.shear.restitution.has_value(), s, out.files);
    }
    if (!s.shear.compare_phi_deg.empty() || !s.shear.compare_restitution.empty()) {
        // Figure 7: (3.5) at each phi (flat in nu), and the kinetic theory at each e_r, over sweep_nu.
        const auto v = s.shear.sweep_nu->values(false);
        const auto source = s.coefficients == CoefficientSource::Kind::Exact
                                ? CoefficientSource::exact()
                                : CoefficientSource::table(s.table, kA | kD);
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
            const std::vector<double> r(v.size(), rate);
            ratio.push_back(solve_simple_shear(cp, v, r).front().stress_ratio);
        }
        std::vector<double> G(v.size());
        c.G(v, G);
        for (std::size_t i = 0; i < v.size(); ++i) {
            csv << v[i];
            for (double r : ratio) csv << "," << r;
            for (double e : s.shear.compare_restitution) csv << "," << kinetic_stress_ratio(G[i], e);
            csv << "\n";
        }
        write_text((base / "fig07-stress-ratio.csv").string(), csv.str());
        out.files.push_back((base / "fig07-stress-ratio.csv").string());
    }

    nlohmann::ordered_json j;
    const auto& st = out.state;
    j["scene"] = s.source;
    j["phi_deg"] = s.material.phi_deg;
    j["coefficients"] = s.coefficients == CoefficientSource::Kind::Exact ? "exact" : "table";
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
    if (s.shear.restitution) {
        j["restitution"] = *s.shear.restitution;
        j["kinetic_stress_ratio"] = st.kinetic_stress_ratio;
    }
    j["files"] = out.files;
    write_text((base / "summary.json").string(), j.dump(2) + "\n");
    out.files.push_back((base / "summary.json").string());
    return out;
}

}  // namespace granflow::solvers
