// Scenes: defaults, every key documented, overrides, and an error naming the key, the value and
// the allowed range for unknown keys, wrong types and values out of range.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../common/TestSupport.hpp"
#include "granflow/solvers/Scene.hpp"
#include "granflow/solvers/SimpleShear.hpp"

using namespace granflow;
using namespace granflow::solvers;
using test::expect_error;

namespace {
Scene parse(const std::string& text, const std::vector<std::string>& sets = {}) {
    return parse_scene(text, "t.toml", sets);
}
}  // namespace

TEST(Scene, DefaultsAreThePapersMaterial) {
    const Scene s = parse("");
    EXPECT_EQ(s.material.phi_deg, 20.0);
    EXPECT_EQ(s.material.rho_s, 1000.0);
    EXPECT_EQ(s.material.d, 0.005);
    EXPECT_EQ(s.material.nu0, 0.75);
    EXPECT_EQ(s.material.nu_inf, 0.9);
    EXPECT_EQ(s.model.beta, 0.25);
    EXPECT_EQ(s.model.kappa, 4.0);
    EXPECT_EQ(s.coefficients, CoefficientSource::Kind::Table);
    EXPECT_EQ(s.chute.wall_friction_deg, 18.88);
    EXPECT_NO_THROW(validate_shear(s));
}

TEST(Scene, EveryKeyIsDocumented) {
    std::ifstream in(std::string(GRANFLOW_SOURCE_DIR) + "/docs/scenes.md");
    std::stringstream doc;
    doc << in.rdbuf();
    for (const auto& k : scene_keys()) {
        const auto key = k.substr(k.find('.') + 1);
        EXPECT_NE(doc.str().find("| `" + key + "` |"), std::string::npos) << k << " is not in docs/scenes.md";
    }
}

TEST(Scene, ValuesAndOverrides) {
    const Scene s = parse(R"([material]
phi_deg = 25
[model]
beta = "kinetic"
coefficients = "exact"
radial_distribution = "jenkins"
[shear]
sweep_nu = [0.76, 0.89, 14]
)",
                          {"shear.nu=0.87", "model.conductivity_ratio=kinetic", "shear.compare_phi_deg=[20, 25]",
                           "model.coefficients=table"});
    EXPECT_EQ(s.material.phi_deg, 25.0);  // an integer is a number
    EXPECT_EQ(s.model.beta_mode, ModelOptions::Beta::Kinetic);
    EXPECT_EQ(s.model.conductivity_mode, ModelOptions::Conductivity::Kinetic);
    EXPECT_EQ(s.model.radial, ModelOptions::Radial::Jenkins);
    EXPECT_EQ(s.coefficients, CoefficientSource::Kind::Table);  // the override wins
    EXPECT_EQ(s.shear.nu, 0.87);
    ASSERT_TRUE(s.shear.sweep_nu);
    EXPECT_EQ(s.shear.sweep_nu->points, 14);
    EXPECT_EQ(s.shear.sweep_nu->values(false).back(), 0.89);
    EXPECT_EQ(s.shear.compare_phi_deg, (std::vector<double>{20, 25}));
}

TEST(Scene, UnknownKeysAndWrongTypesAreErrors) {
    expect_error([] { parse("[shear]\nrate = 3\n"); },
                 "scene 't.toml': unknown key 'shear.rate'; the keys of [shear] are: nu, shear_rate, restitution");
    expect_error([] { parse("[solver]\nx = 1\n"); }, "unknown section [solver]");
    expect_error([] { parse("nu = 0.8\n"); }, "'nu' must be a section ([nu]), not a value");
    expect_error([] { parse("[material]\nrho_s = \"heavy\"\n"); },
                 "material.rho_s = \"heavy\" is not a number; allowed: (0, inf) kg/m^3");
    expect_error([] { parse("[model]\nbeta = \"big\"\n"); }, "model.beta = \"big\" is not a number in (0, inf) or \"kinetic\"");
    expect_error([] { parse("[model]\ncoefficients = \"tabel\"\n"); }, "model.coefficients = \"tabel\" is not one of");
    expect_error([] { parse("[model]\nradial_distribution = 2\n"); }, "model.radial_distribution = 2 is not a string");
    expect_error([] { parse("[shear]\nsweep_nu = [0.76, 0.89]\n"); }, "shear.sweep_nu = [0.76, 0.89] is not [min, max, points]");
    expect_error([] { parse("[shear\nnu = 1\n"); }, "scene 't.toml' is not valid TOML");
    expect_error([] { parse("", {"shear.nu"}); }, "--set 'shear.nu' must be section.key=value");
    expect_error([] { parse("", {"shear.speed=3"}); }, "scene '--set shear.speed=3': unknown key 'shear.speed'");
    expect_error([] { load_scene("/nonexistent.toml"); }, "scene '/nonexistent.toml': cannot be read");
}

TEST(Scene, RangesAreCheckedForTheProblemRun) {
    auto bad = [](const std::string& set, const std::string& says) {
        expect_error([&] { validate_shear(parse("", {set})); }, says);
    };
    bad("material.rho_s=0", "scene 't.toml': material.rho_s = 0 is outside the allowed range (0, inf) kg/m^3");
    bad("material.d=-1", "material.d = -1 is outside");
    bad("material.phi_deg=95", "material.phi_deg = 95 is outside the allowed range [0.01, 90] deg");
    bad("material.nu0=0.95", "material.nu0 = 0.95 is outside the allowed range [0, nu_inf = 0.9)");
    bad("model.beta=-1", "model.beta = -1 is outside the allowed range (0, inf)");
    bad("shear.nu=0.95", "shear.nu = 0.95 is outside the allowed range [nu0, nu_inf) = [0.75, 0.9)");
    bad("shear.shear_rate=0", "shear.shear_rate = 0 is outside the allowed range (0, 1e8] 1/s");
    bad("shear.restitution=1.5", "shear.restitution = 1.5 is outside the allowed range (0, 1]");
    bad("shear.sweep_nu=[0.7, 0.8, 10]", "shear.sweep_nu[0] = 0.7 is outside the allowed range [nu0, nu_inf)");
    bad("shear.sweep_nu=[0.8, 0.9, 10]", "shear.sweep_nu[1] = 0.9 is outside");
    bad("shear.sweep_nu=[0.8, 0.85, 1]", "shear.sweep_nu[2] = 1 is outside the allowed range [2, 10000] points");
    bad("shear.sweep_shear_rate=[0, 10, 5]", "shear.sweep_shear_rate[0] = 0 is outside the allowed range (0, 1e8] 1/s");
    bad("shear.compare_phi_deg=[20, 100]", "shear.compare_phi_deg = 100 is outside the allowed range [0.01, 90] deg");
    bad("shear.compare_restitution=[0.8]", "need shear.sweep_nu");
    // The chute section is not the shear problem's business: an out-of-range wall friction is fine here.
    EXPECT_NO_THROW(validate_shear(parse("", {"chute.wall_friction_deg=80"})));
}
