// granflow: the user's command.
//   granflow coefficients --phi DEG [--source table|exact] [--table FILE]
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>

#include "granflow/CoefficientSource.hpp"
#include "granflow/CoefficientsJson.hpp"
#include "granflow/Error.hpp"
#include "granflow/ExactCoefficients.hpp"
#include "granflow/FrictionAngle.hpp"
#include "granflow/Version.hpp"

using namespace granflow;

namespace {

int run_coefficients(const std::string& phi_text, const std::string& source, const std::string& table) {
    char* end = nullptr;
    const double phi = std::strtod(phi_text.c_str(), &end);
    if (end == phi_text.c_str() || *end != '\0')
        throw make_error("--phi = '", phi_text, "' is not a number; allowed: [", kPhiMinDeg, ", ", kPhiMaxDeg, "] deg");
    check_phi(phi, "--phi");
    const auto kind = CoefficientSource::parse_kind(source);
    nlohmann::ordered_json j;
    if (kind == CoefficientSource::Kind::Exact) {
        const auto e = exact_coefficients(phi);
        j = coefficients_json(phi, "exact", e.value, e.error, propagate_bound(e.value, e.error), e.evaluations);
    } else {
        const auto s = CoefficientSource::table(table);
        const auto& t = *s.table_or_null();
        if (!(phi >= t.phi_min() && phi <= t.phi_max()))
            throw make_error("--phi = ", phi, " is outside the table's grid [", t.phi_min(), ", ", t.phi_max(),
                             "] deg of '", t.path(), "'; tables are never extrapolated (use --source exact)");
        Coefficients v, e;
        s.evaluate(std::span<const double>(&phi, 1), std::span<Coefficients>(&v, 1), std::span<Coefficients>(&e, 1));
        j = coefficients_json(phi, "table", v, e, propagate_bound(v, e), 1);
        j["table"] = t.path();
        j["table_generator_version"] = t.provenance().generator_version;
        j["interpolation_degree"] = t.interpolant().degree();
    }
    std::cout << j.dump(2) << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"granflow: Savage (1998) slow dense granular flow — coefficients, simple shear, vertical chute"};
    app.set_version_flag("--version", std::string(kGitDescribe));
    app.require_subcommand(1);

    auto* coef = app.add_subcommand("coefficients", "A, A_normal, B, D, zeta/mu and (AD)^1/2 at one phi, as JSON");
    std::string phi, source = "table", table = GRANFLOW_DEFAULT_TABLE;
    coef->add_option("--phi", phi, "critical-state friction angle [deg], [0.01, 90]")->required();
    coef->add_option("--source", source, "table (interpolated) or exact (Carlson)")->capture_default_str();
    coef->add_option("--table", table, "coefficient table (HDF5)")->capture_default_str();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (*coef) return run_coefficients(phi, source, table);
    } catch (const std::exception& e) {
        std::cerr << "granflow: error: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
