#pragma once
// The closures of Savage (1998) §2.2: yield size a, viscosities, conductivity and dissipation,
// as one small function per equation (namespace closures) and a batch evaluator (Closures)
// whose coefficients A, B, D are resolved once per material.
//
// Units: nu [-], T = <c^2>/2 [m^2/s^2] (disks), rho_s [kg/m^3], d [m], a, a0 [Pa],
// mu, zeta, k [Pa s], gamma [W/m^3], eps [1/s].
//
// Domain policy (checked at the batch boundary, never in the hot loop):
//   nu0 <= nu < nu_inf   nu < nu0 would make a_v < 0 (a negative quasi-static ellipse) and is
//                        refused; nu = nu0 gives a_v = 0 (purely collisional); nu >= nu_inf is
//                        refused (a_v and G diverge).
//   T >= 0               T < 0 is refused. T = 0 is the rate-independent limit: a = a_v, gamma = 0,
//                        mu = zeta = k = +infinity.
//   NaN anywhere is refused. Every refusal is an Error naming the index, value and range.
#include <cmath>
#include <numbers>
#include <span>
#include <string>

#include "granflow/CoefficientSource.hpp"
#include "granflow/Coefficients.hpp"

namespace granflow {

namespace closures {

/// (2.46) Savage 1998: G = nu g(nu) = nu (16 - 7 nu) / (16 (1 - nu/nu_inf)^2) [-].
inline double G_savage(double nu, double nu_inf) {
    const double r = nu_inf - nu;  // (1 - nu/nu_inf) nu_inf, one division in all
    return nu * (16.0 - 7.0 * nu) * (nu_inf * nu_inf) / (16.0 * r * r);
}
/// dG/dnu of (2.46) [-].
inline double dG_savage_dnu(double nu, double nu_inf) {
    const double r = 1.0 - nu / nu_inf;
    return (16.0 - 14.0 * nu) / (16.0 * r * r) + nu * (16.0 - 7.0 * nu) * 2.0 / (nu_inf * 16.0 * r * r * r);
}
/// (2.45) Jenkins 1987a: G = nu (16 - 7 nu) / (16 (1 - nu)^2) [-].
inline double G_jenkins(double nu) { return G_savage(nu, 1.0); }

/// (2.43): a_v = a0 log((nu_inf - nu0)/(nu_inf - nu)) [Pa].
inline double a_v(double nu, double nu0, double nu_inf, double a0) {
    return a0 * (std::log(nu_inf - nu0) - std::log(nu_inf - nu));  // the first log is loop-invariant
}
/// (2.44): a_T = rho_s nu (1 + 2G) T [Pa].
inline double a_T(double nu, double T, double rho_s, double G) { return rho_s * nu * (1.0 + 2.0 * G) * T; }
/// (2.47): a = a_v + a_T [Pa].
inline double a(double a_v, double a_T) { return a_v + a_T; }

/// (2.48): strain-rate fluctuation eps = beta sqrt(T)/d [1/s].
inline double eps(double beta, double T, double d) { return beta * std::sqrt(T) / d; }
/// (2.49): mu = a A d / (beta sqrt(T)) [Pa s].
inline double mu(double a, double A, double d, double beta, double T) { return a * (A * d) / (beta * std::sqrt(T)); }
/// (2.37) with (2.48): zeta = a B d / (beta sqrt(T)) [Pa s].
inline double zeta(double a, double B, double d, double beta, double T) { return mu(a, B, d, beta, T); }
/// k = kappa mu [Pa s] (§2.2, after (2.53)).
inline double k(double kappa, double mu) { return kappa * mu; }
/// (2.54): gamma = a beta sqrt(T) D / d [W/m^3].
inline double gamma(double a, double beta, double T, double D, double d) { return a * beta * std::sqrt(T) * (D / d); }

/// The bracket 1 + (pi/8)(G^-2 + 2 G^-1 + 1) of (2.50) and (2.52).
inline double viscosity_bracket(double G) {
    const double g = 1.0 / G;
    return 1.0 + 0.125 * std::numbers::pi * (g * g + 2.0 * g + 1.0);
}
/// (2.50) Jenkins 1987a, disks: mu = [1 + (pi/8)(G^-2 + 2G^-1 + 1)] rho_s d nu G sqrt(T)/sqrt(pi) [Pa s].
inline double mu_kinetic(double nu, double G, double rho_s, double d, double T) {
    return viscosity_bracket(G) * rho_s * d * nu * G * std::sqrt(T) / std::sqrt(std::numbers::pi);
}
/// (2.52): beta = (1 + 2G) A sqrt(pi) / (G [1 + (pi/8)(G^-2 + 2G^-1 + 1)]) [-].
inline double beta_kinetic(double G, double A) {
    return (1.0 + 2.0 * G) * A * std::sqrt(std::numbers::pi) / (G * viscosity_bracket(G));
}
/// (2.53): k/mu = 2 [1 + (pi/4)(G^-2 + 3G^-1 + 9/4)] / [1 + (pi/8)(G^-2 + 2G^-1 + 1)] [-].
inline double kappa_kinetic(double G) {
    const double g = 1.0 / G;
    return 2.0 * (1.0 + 0.25 * std::numbers::pi * (g * g + 3.0 * g + 2.25)) / viscosity_bracket(G);
}

}  // namespace closures

/// A granular material: (phi, rho_s, d, nu0, nu_inf, a0).
struct Material {
    double phi_deg = 20.0;  ///< critical-state friction angle [deg], [0.01, 90]
    double rho_s = 1000.0;  ///< particle density [kg/m^3], (0, 1e6]
    double d = 0.005;       ///< particle diameter [m], (0, 10]
    double nu0 = 0.75;      ///< minimum solids fraction [-], [0, nu_inf)
    double nu_inf = 0.9;    ///< closest-packing solids fraction [-], (nu0, 1]
    double a0 = 10.0;       ///< reference yield size of (2.43) [Pa], >= 0
};

struct ModelOptions {
    enum class Beta { Constant, Kinetic };            ///< beta = constant, or (2.52)
    enum class Conductivity { Constant, Kinetic };    ///< kappa = constant, or (2.53)
    enum class Radial { Savage, Jenkins };            ///< G per (2.46) or (2.45)
    Beta beta_mode = Beta::Constant;
    double beta = 0.25;  ///< used when beta_mode is Constant, > 0
    Conductivity conductivity_mode = Conductivity::Constant;
    double kappa = 4.0;  ///< k/mu when conductivity_mode is Constant, > 0
    Radial radial = Radial::Savage;
};

/// The batch closures of one material. Construction validates the material and the options and
/// resolves the coefficients once; every batch call checks its inputs against the domain policy.
class Closures {
public:
    Closures(const Material& m, const ModelOptions& o, const CoefficientSource& source);

    const Material& material() const { return m_; }
    const ModelOptions& options() const { return o_; }
    /// The coefficients at the material's phi (NaN where the source did not load one).
    const Coefficients& coefficients() const { return c_; }

    /// Refuses inputs outside the domain policy (see the file comment). T may be empty.
    void check(std::span<const double> nu, std::span<const double> T = {}) const;

    /// a, mu, k and gamma together, the set a solver needs; any output may be empty to skip it.
    /// Inputs outside the domain are an Error (the outputs are then unspecified).
    void evaluate(std::span<const double> nu, std::span<const double> T, std::span<double> a, std::span<double> mu,
                  std::span<double> k, std::span<double> gamma) const;

    void G(std::span<const double> nu, std::span<double> out) const;
    void a_v(std::span<const double> nu, std::span<double> out) const;
    void a_T(std::span<const double> nu, std::span<const double> T, std::span<double> out) const;
    void a(std::span<const double> nu, std::span<const double> T, std::span<double> out) const;
    void zeta(std::span<const double> nu, std::span<const double> T, std::span<double> out) const;
    void beta(std::span<const double> nu, std::span<double> out) const;
    void kappa(std::span<const double> nu, std::span<double> out) const;
    /// a and its partial derivatives da/dnu [Pa] and da/dT [Pa s^2/m^2].
    void a_derivatives(std::span<const double> nu, std::span<const double> T, std::span<double> a,
                       std::span<double> da_dnu, std::span<double> da_dT) const;

    /// (2.36): <sigma_ij> = 2 mu <e_ij> + (zeta - mu) <e_kk> delta_ij - a delta_ij [Pa], strain rates
    /// [1/s]. With anisotropic = true the normal-stress difference uses A_normal (NOTES 4):
    /// sigma_xx - sigma_yy = 2 mu_n (e_xx - e_yy), mu_n = a A_normal d/(beta sqrt T).
    void mean_stress(std::span<const double> nu, std::span<const double> T, std::span<const double> exx,
                     std::span<const double> eyy, std::span<const double> exy, std::span<double> sxx,
                     std::span<double> syy, std::span<double> sxy, bool anisotropic = false) const;

private:
    double G_of(double nu) const {
        return o_.radial == ModelOptions::Radial::Savage ? closures::G_savage(nu, m_.nu_inf) : closures::G_jenkins(nu);
    }
    double beta_of(double G) const {
        return o_.beta_mode == ModelOptions::Beta::Constant ? o_.beta : closures::beta_kinetic(G, c_.A);
    }
    double kappa_of(double G) const {
        return o_.conductivity_mode == ModelOptions::Conductivity::Constant ? o_.kappa : closures::kappa_kinetic(G);
    }
    void need(double value, const char* name) const;
    template <bool kBetaConstant, bool kKappaConstant, bool kSavage>
    bool kernel(std::span<const double> nu, std::span<const double> T, double* __restrict a, double* __restrict mu,
                double* __restrict k, double* __restrict gamma) const;

    Material m_;
    ModelOptions o_;
    Coefficients c_;
};

/// Checks a material; an Error names the key, value and allowed range.
void validate(const Material& m);
void validate(const ModelOptions& o);

}  // namespace granflow
