#include "granflow/solvers/SimpleShear.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "granflow/Error.hpp"
#include "granflow/FrictionAngle.hpp"

namespace granflow::solvers {

namespace {

constexpr double kMinRate = 1e-9, kMaxRate = 1e8;
constexpr int kMaxPoints = 10000;
// The balance (3.1) holds to rounding on a verified solution: a few ulp of mu (du/dy)^2.
constexpr double kEnergyTolerance = 1e-12;

[[noreturn]] void out_of_range(const Scene& s, const std::string& key, double v, const std::string& range) {
    BadInput e(key, v, range);
    e.add_context(s.where(key));
    throw e;
}

std::string interval(double lo, double hi) { return concat("[", lo, ", ", hi, ")"); }

// The batch's sizes agree and every rate is in range.
void check_rates(std::span<const double> nu, std::span<const double> rate) {
    if (rate.size() != nu.size())
        throw make_error("solve_simple_shear: shear_rate.size() = ", rate.size(), " but nu.size() = ", nu.size(),
                         " is required");
    for (std::size_t i = 0; i < rate.size(); ++i)
        if (!(rate[i] >= kMinRate && rate[i] <= kMaxRate))
            throw BadInput(concat("shear_rate[", i, "]"), rate[i], "[1e-9, 1e8] 1/s");
}

void check_sweep(const Scene& s, const char* key, const Sweep& w, double lo, double hi, const std::string& range) {
    if (!(w.min >= lo && w.max < hi) && !(hi == kMaxRate && w.min >= lo && w.max <= hi))
        throw Error(concat(s.where(key), ": ", key, " = [", w.min, ", ", w.max, ", ", w.points, "] must lie in ", range),
                    Error::Kind::BadInput);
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
        throw Error(concat(s.where(s.shear.compare_phi_deg.empty() ? "shear.compare_restitution" : "shear.compare_phi_deg"),
                           ": shear.compare_phi_deg and shear.compare_restitution need shear.sweep_nu"),
                    Error::Kind::BadInput);
}

namespace {
Closures closures_from(const Scene& s, const CoefficientSource& source) {
    try {
        return Closures(s.material, s.model, source);
    } catch (BadInput& e) {
        e.add_context(s.where(e.key()));
        throw;
    } catch (Error& e) {
        e.add_context(concat(s.where("material.phi_deg"), ": material.phi_deg = ", s.material.phi_deg));
        throw;
    }
}
}  // namespace

Closures shear_closures(const Scene& s) { return closures_from(s, scene_source(s, kA | kD)); }

std::vector<ShearState> solve_simple_shear(const Closures& c, std::span<const double> nu,
                                           std::span<const double> rate, std::optional<double> restitution) {
    const std::size_t n = nu.size();
    check_rates(nu, rate);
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
        s.exy_over_eps = c.model().exy_over_eps(nu[i], T[i], rate[i]);  // <e_xy> = (du/dy)/2, eps (2.48)
        s.energy_residual = (mu[i] * rate[i] * rate[i] - gamma[i]) / gamma[i];  // (3.1)
        if (restitution) s.kinetic_stress_ratio = kinetic_stress_ratio(G[i], *restitution);
        if (!(std::fabs(s.energy_residual) <= kEnergyTolerance))
            throw make_error("simple shear at nu = ", nu[i], ", shear_rate = ", rate[i], " 1/s: the energy balance (3.1) "
                             "is off by ", s.energy_residual, " relative (T = ", T[i], "); the state is not returned");
    }
    return out;
}

std::vector<ShearState> solve_simple_shear(const Closures& c, const ShearClosure& sc, std::span<const double> nu,
                                           std::span<const double> rate, std::optional<double> restitution) {
    if (!sc.is_full()) return solve_simple_shear(c, nu, rate, restitution);
    const std::size_t n = nu.size();
    check_rates(nu, rate);
    // Production equals dissipation, both exact: B(m) = E_Delta - 4 H_xy m = 0 fixes m, which does
    // not depend on nu, the rate or beta; then T^(1/2) = d (du/dy)/(2 beta m), sigma_xy = a H_xy(m).
    const double m = sc.simple_shear_m(), d = c.material().d;
    const ShearPoint pt = sc.at_m(m);
    std::vector<double> beta(n), G(n), T(n), a(n), mu(n), k(n), gamma(n);
    c.beta(nu, beta);
    c.G(nu, G);
    for (std::size_t i = 0; i < n; ++i) {
        const double s = d * rate[i] / (2 * beta[i] * m);
        T[i] = s * s;
        if (!(std::isfinite(T[i]) && T[i] > 0))
            throw make_error("simple shear at nu = ", nu[i], ", shear_rate = ", rate[i], " 1/s: T = ", T[i],
                             " m^2/s^2 from T^1/2 = d (du/dy)/(2 beta m) is not a positive finite number");
    }
    c.evaluate(nu, T, a, mu, k, gamma);  // a(nu, T) (2.47); mu and gamma are first order, not used
    std::vector<ShearState> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        ShearState& s = out[i];
        s.nu = nu[i], s.shear_rate = rate[i], s.T = T[i], s.a = a[i];
        s.shear_stress = a[i] * pt.h;
        s.stress_ratio = pt.h;
        s.exy_over_eps = m;
        // (3.1) in full: sigma_xy du/dy against gamma = a eps (E_Delta - 2 H_xy m), eps = beta T^1/2/d.
        const double eps = beta[i] * std::sqrt(T[i]) / d, production = s.shear_stress * rate[i];
        const double dissipation = a[i] * eps * (pt.B + 2 * pt.h * m);
        s.energy_residual = (production - dissipation) / dissipation;
        if (restitution) s.kinetic_stress_ratio = kinetic_stress_ratio(G[i], *restitution);
        if (!(std::fabs(s.energy_residual) <= kEnergyTolerance))
            throw make_error("simple shear (full average) at nu = ", nu[i], ", shear_rate = ", rate[i],
                             " 1/s: the energy balance is off by ", s.energy_residual, " relative (m = ", m,
                             "); the state is not returned");
    }
    return out;
}

namespace {

// Figure 7 over sweep_nu: (3.5) at each phi (flat in nu), and the kinetic theory at each e_r.
void figure7(const Scene& s, const CoefficientSource& source, const Closures& c, ShearResult& r) {
    r.fig7_nu = s.shear.sweep_nu->values(false);
    const auto& v = r.fig7_nu;
    const std::vector<double> rate(v.size(), s.shear.shear_rate);
    for (double p : s.shear.compare_phi_deg) {
        Material m = s.material;
        m.phi_deg = p;
        const Closures cp(m, s.model, source);
        r.fig7_phi_deg.push_back(p);
        Scene sp = s;
        sp.material.phi_deg = p;
        const ShearClosure sc = scene_shear_closure(sp, cp.coefficients().A, cp.coefficients().D);
        r.fig7_savage.emplace_back(v.size(), solve_simple_shear(cp, sc, v, rate).front().stress_ratio);
    }
    std::vector<double> G(v.size());
    c.G(v, G);
    for (double e : s.shear.compare_restitution) {
        r.fig7_restitution.push_back(e);
        auto& col = r.fig7_kinetic.emplace_back();
        for (double g : G) col.push_back(kinetic_stress_ratio(g, e));
    }
}

}  // namespace

ShearResult run_shear(const Scene& s) {
    check_scene_problem(s, "shear");
    validate_shear(s);
    // One source for the state, the sweeps and Figure 7: the table is read once.
    const CoefficientSource source = scene_source(s, kA | kD);
    const Closures c = closures_from(s, source);
    ShearClosure sc = ShearClosure::first_order(c.coefficients().A, c.coefficients().D);
    try {
        sc = scene_shear_closure(s, c.coefficients().A, c.coefficients().D);
    } catch (BadInput& e) {
        e.add_context(s.where("material.phi_deg"));
        throw;
    }
    ShearResult r;
    r.average = sc.is_full() ? "full" : "first-order";
    r.coefficients = c.coefficients();
    r.restitution = s.shear.restitution;
    const double nu = s.shear.nu, rate = s.shear.shear_rate;
    r.state = solve_simple_shear(c, sc, std::span<const double>(&nu, 1), std::span<const double>(&rate, 1), r.restitution)
                  .front();
    if (s.shear.sweep_nu) {
        const auto v = s.shear.sweep_nu->values(false);
        r.by_nu = solve_simple_shear(c, sc, v, std::vector<double>(v.size(), rate), r.restitution);
    }
    if (s.shear.sweep_shear_rate) {
        const auto w = s.shear.sweep_shear_rate->values(true);
        r.by_rate = solve_simple_shear(c, sc, std::vector<double>(w.size(), nu), w, r.restitution);
    }
    if (!s.shear.compare_phi_deg.empty() || !s.shear.compare_restitution.empty()) figure7(s, source, c, r);
    return r;
}

}  // namespace granflow::solvers
