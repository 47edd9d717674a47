// Scenes: defaults, every key documented, overrides, and an error naming the key, the value and
// the allowed range for unknown keys, wrong types and values out of range.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../common/TestSupport.hpp"
#include "granflow/app/Scene.hpp"
#include "granflow/app/Shear.hpp"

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
                 "material.rho_s = \"heavy\" is not a number; allowed: (0, 1e6] kg/m^3");
    expect_error([] { parse("[model]\nbeta = \"big\"\n"); }, "model.beta = \"big\" is not a number in (0, inf) or \"kinetic\"");
    expect_error([] { parse("[model]\ncoefficients = \"tabel\"\n"); }, "model.coefficients = \"tabel\" is not one of");
    expect_error([] { parse("[model]\nradial_distribution = 2\n"); }, "model.radial_distribution = 2 is not a string");
    expect_error([] { parse("[shear]\nsweep_nu = [0.76, 0.89]\n"); }, "shear.sweep_nu = [0.76, 0.89] is not [min, max, points]");
    expect_error([] { parse("[shear\nnu = 1\n"); }, "scene 't.toml' is not valid TOML");
    expect_error([] { parse("", {"shear.nu"}); }, "--set 'shear.nu' must be section.key=value");
    expect_error([] { parse("", {"shear.speed=3"}); }, "--set shear.speed=3: unknown key 'shear.speed'");
    expect_error([] { load_scene("/nonexistent.toml"); }, "'/nonexistent.toml' cannot be read");
}

TEST(Scene, NumbersTomlCannotHoldAreOutOfRangeNotMalformed) {
    // toml++ refuses integers beyond 64 bits and floats beyond a double: numbers, out of range.
    expect_error([] { parse("[chute]\nhalf_width_d = 99999999999999999999\n"); },
                 "scene 't.toml': chute.half_width_d = 1e+20 is outside the allowed range (0, 1e5]");
    expect_error([] { parse("", {"chute.half_width_d=-1_000_000_000_000_000_000_000"}); },
                 "--set chute.half_width_d=-1_000_000_000_000_000_000_000: chute.half_width_d = -1e+21 is outside");
    expect_error([] { parse("", {"shear.sweep_nu=[0.76, 0.89, 99999999999999999999]"}); },
                 "shear.sweep_nu = [0.76, 0.89, 1e+20] is not [min, max, points] with min < max and an integer");
    expect_error([] { parse("[material]\nd = 0.005\na0 = 1e400 # Pa\n"); },
                 "scene 't.toml': material.a0 = 1e400 overflows a double; allowed: a number a double can hold");
    // The literal kept is the one at the value's place, also after a rewrite earlier on its line.
    expect_error([] { parse("[shear]\ncompare_phi_deg = [99999999999999999999, 1e-400]\n"); },
                 "shear.compare_phi_deg = 1e-400 underflows a double");
    // A large number that fits is taken as it is (model.beta has no upper bound), and words stay words.
    EXPECT_EQ(parse("", {"model.beta=99999999999999999999"}).model.beta, 1e20);
    expect_error([] { parse("", {"chute.g=12abc"}); }, "chute.g = \"12abc\" is not a number");
}

TEST(Scene, AnEmptySceneFileIsRefusedAndACommentRunsTheDefaults) {
    test::TempDir t;
    std::ofstream(t.path / "empty.toml").close();
    std::ofstream(t.path / "blank.toml") << "\n  \r\n";
    std::ofstream(t.path / "comment.toml") << "# every key at its default\n";
    expect_error([&] { load_scene((t.path / "empty.toml").string()); },
                 "is empty (zero bytes); to run every key at its default on purpose, give a scene with a comment only");
    expect_error([&] { load_scene((t.path / "blank.toml").string()); }, "holds only white space");
    const Scene s = load_scene((t.path / "comment.toml").string());
    EXPECT_EQ(s.material.phi_deg, Scene().material.phi_deg);
    EXPECT_EQ(s.chute.half_width_d, Scene().chute.half_width_d);
    EXPECT_TRUE(s.origin.empty());
}

TEST(Scene, RangesAreCheckedForTheProblemRun) {
    // Errors name where the value came from: the --set, or the scene file.
    auto bad = [](const std::string& set, const std::string& says) {
        expect_error([&] { validate_shear(parse("", {set})); }, "--set " + set + ": " + says);
    };
    bad("material.rho_s=0", "material.rho_s = 0 is outside the allowed range (0, 1e6] kg/m^3");
    bad("material.d=-1", "material.d = -1 is outside the allowed range (0, 10] m");
    bad("material.d=1e300", "material.d = 1e+300 is outside");
    bad("material.phi_deg=95", "material.phi_deg = 95 is outside the allowed range [0.01, 90] deg");
    bad("material.nu0=0.95", "material.nu0 = 0.95 is outside the allowed range [0, nu_inf = 0.9)");
    bad("material.nu_inf=1.5", "material.nu_inf = 1.5 is outside the allowed range (0, 1]");
    bad("material.a0=-2", "material.a0 = -2 is outside the allowed range [0, inf) Pa");
    bad("model.beta=-1", "model.beta = -1 is outside the allowed range (0, inf)");
    bad("model.conductivity_ratio=0", "model.conductivity_ratio = 0 is outside the allowed range (0, inf)");
    bad("shear.nu=0.95", "shear.nu = 0.95 is outside the allowed range [nu0, nu_inf) = [0.75, 0.9)");
    bad("shear.shear_rate=0", "shear.shear_rate = 0 is outside the allowed range [1e-9, 1e8] 1/s");
    bad("shear.shear_rate=1e-300", "shear.shear_rate = 1e-300 is outside the allowed range [1e-9, 1e8] 1/s");
    bad("shear.restitution=1.5", "shear.restitution = 1.5 is outside the allowed range (0, 1]");
    bad("shear.sweep_nu=[0.7, 0.8, 10]", "shear.sweep_nu = [0.7, 0.8, 10] must lie in [nu0, nu_inf) = [0.75, 0.9)");
    bad("shear.sweep_nu=[0.8, 0.9, 10]", "shear.sweep_nu = [0.8, 0.9, 10] must lie in");
    bad("shear.sweep_shear_rate=[1e-12, 10, 5]", "shear.sweep_shear_rate = [1e-12, 10, 5] must lie in [1e-9, 1e8] 1/s");
    bad("shear.sweep_shear_rate=[1, 1e9, 5]", "shear.sweep_shear_rate = [1, 1e+09, 5] must lie in [1e-9, 1e8] 1/s");
    bad("shear.compare_phi_deg=[20, 100]", "shear.compare_phi_deg = 100 is outside the allowed range [0.01, 90] deg");
    bad("shear.compare_restitution=[0.8]", "shear.compare_phi_deg and shear.compare_restitution need shear.sweep_nu");
    bad("chute.g=-5", "chute.g = -5 is outside the allowed range (0, 1e4] m/s^2");
    bad("chute.nu_wall=2", "chute.nu_wall = 2 is outside the allowed range (0, 1)");
    bad("chute.half_width_d=0", "chute.half_width_d = 0 is outside the allowed range (0, 1e5]");
    expect_error([] { validate_shear(parse("", {"shear.sweep_nu=[0.8, 0.85, 10]", "shear.compare_restitution=[0, 0.8]"})); },
                 "shear.compare_restitution = 0 is outside the allowed range (0, 1]");
    // A point count that is not a whole number in [2, 10000], or a sweep the wrong way round.
    expect_error([] { parse("", {"shear.sweep_nu=[0.76, 0.89, 1e20]"}); }, "an integer number of points in [2, 10000]");
    expect_error([] { parse("", {"shear.sweep_nu=[0.76, 0.89, 2.5]"}); }, "an integer number of points");
    expect_error([] { parse("", {"shear.sweep_nu=[0.89, 0.76, 10]"}); }, "with min < max");
    // From a file, the file is named.
    expect_error([] { validate_shear(parse("[shear]\nnu = 0.95\n")); }, "scene 't.toml': shear.nu = 0.95 is outside");
    // The chute's cross-checks are the chute's business: a wall friction above arctan(sin phi) is fine here.
    EXPECT_NO_THROW(validate_shear(parse("", {"chute.wall_friction_deg=80"})));
}

TEST(Scene, EachNumberIsRefusedWithTheRangeItsCheckUses) {
    // chute.g said "(0, inf)" when it was not a number and "(0, 1e4]" when out of range.
    expect_error([] { parse("", {"chute.g=\"strong\""}); }, "(0, 1e4] m/s^2");
    expect_error([] { parse("", {"chute.g=2e4"}); }, "chute.g = 20000 is outside the allowed range (0, 1e4] m/s^2");
}

TEST(Scene, TableProblemsNameTheKey) {
    expect_error([] { shear_closures(parse("", {"model.table=/nonexistent.h5"})); },
                 "--set model.table=/nonexistent.h5: model.table = '/nonexistent.h5' does not exist; allowed: a regular, "
                 "non-empty HDF5 file");
    expect_error([] { shear_closures(parse("", {"material.phi_deg=0.005"})); }, "material.phi_deg = 0.005 is outside");
    // A relative table path in a scene file is relative to the file's folder.
    const Scene s = parse_scene("[model]\ntable = \"t.h5\"\n", "/some/where/scene.toml");
    EXPECT_EQ(s.table, "/some/where/t.h5");
}

TEST(Scene, AScenesProblemIsTheOneItsSectionsName) {
    // Issue 25 §8: a simple-shear scene given to `granflow chute` was blamed on material.a0, and
    // a chute scene given to `granflow shear` ran the shear defaults without a word.
    const Scene shear = parse("[shear]\nnu = 0.8\n");
    try {
        check_scene_problem(shear, "chute");
        ADD_FAILURE() << "a shear scene passed as a chute's";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "scene");
        EXPECT_NE(std::string(e.what()).find("'t.toml' has no [chute] section: it is a simple-shear scene (it sets "
                                             "shear.nu); allowed: a scene with a [chute] section"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("run granflow shear --scene t.toml"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(check_scene_problem(shear, "shear"));
    expect_error([] { check_scene_problem(parse("[chute]\nhalf_width_d = 10\n"), "shear"); },
                 "has no [shear] section: it is a chute scene (it sets chute.half_width_d)");
    // A key of the problem's own, from a --set or the file, makes it that problem's; a scene with
    // neither section (the defaults, a [material] only) is any problem's.
    EXPECT_NO_THROW(check_scene_problem(parse("[shear]\nnu = 0.8\n", {"chute.half_width_d=10"}), "chute"));
    EXPECT_NO_THROW(check_scene_problem(parse("[material]\nphi_deg = 25\n"), "chute"));
    EXPECT_NO_THROW(check_scene_problem(parse("[material]\nphi_deg = 25\n"), "shear"));
    // The same from the command line, exit 2 and nothing written.
    const test::TempDir d;
    for (const auto& [cmd, scene] : {std::pair{"chute", "simple-shear.toml"}, {"shear", "paper-fig9.toml"}}) {
        const auto out = d.path / cmd;
        const auto r = test::run_command(std::string(GRANFLOW_EXE) + " " + cmd + " --scene " + GRANFLOW_SOURCE_DIR +
                                         "/scenes/" + scene + " --out " + out.string());
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find("--scene = '"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(std::string("has no [") + cmd + "] section"), std::string::npos) << r.out;
        EXPECT_FALSE(std::filesystem::exists(out)) << r.out;
    }
}
