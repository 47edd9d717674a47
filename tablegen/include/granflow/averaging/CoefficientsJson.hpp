#pragma once
// The JSON forms shared by tablegen and granflow: a coefficient query (`tablegen point`,
// `granflow coefficients`: phi_deg, method, A, A_normal, B, D, zeta_over_mu, stress_ratio,
// error{same keys}, evaluations) and the values of a full average (`tablegen average`,
// `granflow coefficients --mean-xy`).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "granflow/model/Coefficients.hpp"

namespace granflow {

inline nlohmann::ordered_json coefficients_json(double phi_deg, const std::string& method, const Coefficients& v,
                                                const Coefficients& e, const DerivedErrors& de,
                                                std::size_t evaluations) {
    auto keys = [](nlohmann::ordered_json& j, const Coefficients& c, double zeta_over_mu, double stress_ratio) {
        j["A"] = c.A;
        j["A_normal"] = c.A_normal;
        j["B"] = c.B;
        j["D"] = c.D;
        j["zeta_over_mu"] = zeta_over_mu;
        j["stress_ratio"] = stress_ratio;
    };
    nlohmann::ordered_json j = {{"phi_deg", phi_deg}, {"method", method}};
    keys(j, v, v.zeta_over_mu(), v.stress_ratio());
    nlohmann::ordered_json err;
    keys(err, e, de.zeta_over_mu, de.stress_ratio);
    j["error"] = err;
    j["evaluations"] = evaluations;
    return j;
}

/// The full average (2.32) at one mean, in units of a and eps, with an error for each value.
struct FullAverageJson {
    double H[3], H_error[3];           ///< (sigma + a I)/a: xx, yy, xy
    double E_Delta, E_Delta_error;     ///< <Delta>/eps
    double deficit, deficit_error;     ///< sin(phi) - sigma_xy/a, integrated as such
    double dissipation, dissipation_error;  ///< gamma/(a eps)
};

/// Adds the full average's values to `j` in the order both tools print them: sigma_over_a,
/// mean_Delta_over_eps, yield_deficit_xy, dissipation_over_a_eps, each followed by its _error.
inline void add_full_average_json(nlohmann::ordered_json& j, const FullAverageJson& v) {
    j["sigma_over_a"] = {{"xx", v.H[0] - 1}, {"yy", v.H[1] - 1}, {"xy", v.H[2]}};
    j["sigma_over_a_error"] = {{"xx", v.H_error[0]}, {"yy", v.H_error[1]}, {"xy", v.H_error[2]}};
    j["mean_Delta_over_eps"] = v.E_Delta, j["mean_Delta_over_eps_error"] = v.E_Delta_error;
    j["yield_deficit_xy"] = v.deficit, j["yield_deficit_xy_error"] = v.deficit_error;
    j["dissipation_over_a_eps"] = v.dissipation, j["dissipation_over_a_eps_error"] = v.dissipation_error;
}

}  // namespace granflow
