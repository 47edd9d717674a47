#pragma once
// The JSON form of a coefficient query, shared by `tablegen point` and `granflow coefficients`:
// phi_deg, method, A, A_normal, B, D, zeta_over_mu, stress_ratio, error{same keys}, evaluations.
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

}  // namespace granflow
