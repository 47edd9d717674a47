#include "granflow/solvers/Figures.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "granflow/AtomicFile.hpp"
#include "granflow/CoefficientTable.hpp"
#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"
#include "granflow/solvers/Chute.hpp"
#include "granflow/solvers/SimpleShear.hpp"

namespace granflow::solvers {

namespace fs = std::filesystem;

namespace {

// Four significant digits, for captions.
std::string g4(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw make_error("granflow figures: cannot read '", p.string(), "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The scene, with the figures' table in place of the scene's own.
Scene paper_scene(const fs::path& scenes_dir, const std::string& file, const std::string& table) {
    const fs::path p = scenes_dir / file;
    if (!fs::exists(p)) throw make_error("granflow figures: the paper's scene '", p.string(), "' is missing");
    Scene s = load_scene(p.string());
    s.table = table;
    s.origin["model.table"] = "granflow figures --table";
    return s;
}

std::string model_caption(const Scene& s) {
    const auto& m = s.material;
    return concat("φ = ", m.phi_deg, "°, ρ_s = ", m.rho_s, " kg/m³, d = ", m.d, " m, ν₀ = ", m.nu0,
                  ", ν∞ = ", m.nu_inf, ", β = ",
                  s.model.beta_mode == ModelOptions::Beta::Kinetic ? std::string("(2.52)") : concat(s.model.beta),
                  ", k/μ = ",
                  s.model.conductivity_mode == ModelOptions::Conductivity::Kinetic ? std::string("(2.53)")
                                                                                   : concat(s.model.kappa),
                  ", G (", s.model.radial == ModelOptions::Radial::Savage ? "2.46" : "2.45", ")");
}

}  // namespace

FiguresRun make_figures(const std::string& dir, const std::string& table, const std::string& scenes_dir,
                        const std::function<void(int, int, const std::string&)>& progress) {
    struct Chute {
        int number;
        const char* scene;
        const char* name;
    };
    const Chute chutes[] = {{9, "paper-fig9.toml", "fig09-chute-b10"},
                            {10, "paper-fig10.toml", "fig10-chute-b20"},
                            {11, "paper-fig11.toml", "fig11-chute-b40"},
                            {12, "paper-fig12.toml", "fig12-chute-b40-nuw0.87"}};
    const int total = 3 + 1 + 4;
    int done = 0;
    auto step = [&](const std::string& what) {
        if (progress) progress(done, total, what);
        ++done;
    };

    // The table and the scenes are checked before anything is written.
    const CoefficientTable t = CoefficientTable::load(table, kA | kB | kD);
    const auto& pv = t.provenance();
    const Hdf5File f = Hdf5File::open_read(table);
    const Scene fig7 = paper_scene(scenes_dir, "paper-fig7.toml", table);
    std::vector<Scene> chute_scenes;
    for (const auto& c : chutes) chute_scenes.push_back(paper_scene(scenes_dir, c.scene, table));

    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir))
        throw make_error("--out '", dir, "': cannot create the output directory (", ec.message(), ")");
    const fs::path base(dir);
    FiguresRun run;

    // Figures 4-6: the table's stored values at its own angles, beside its cross-checks.
    const std::vector<double> phi = f.read_double("phi_deg");
    struct Coef {
        int number;
        const char* q;
        const char* name;
        const char* title;
    };
    const Coef coefs[] = {{4, "A", "fig04-A", "Figure 4: the shear-viscosity coefficient A(φ), μ = aA/ε (2.37)"},
                          {5, "zeta_over_mu", "fig05-zeta-over-mu", "Figure 5: the viscosity ratio ζ/μ = B/A, ζ = aB/ε (2.37)"},
                          {6, "D", "fig06-D", "Figure 6: the dissipation coefficient D(φ), γ = aεD (2.39)"}};
    const std::string table_caption =
        concat("table ", fs::path(table).filename().string(), " (", pv.generator_version, "): ", pv.n_phi,
               " angles, cubature at rel_tol ", pv.rel_tol, "; Monte Carlo ", pv.mc_samples,
               " samples per angle (1 sigma bars); exact: Carlson R_D reduction (docs/carlson-reduction.md)");
    for (const auto& c : coefs) {
        step(concat("Figure ", c.number, ": ", c.q, " against phi"));
        const std::string q = c.q;
        const auto v = f.read_double(q), err = f.read_double(q + "_error"), ex = f.read_double("exact_" + q),
                   mc = f.read_double("mc_" + q), se = f.read_double("mc_" + q + "_stderr");
        for (const auto* col : {&v, &err, &ex, &mc, &se})
            if (col->size() != phi.size())
                throw make_error("granflow figures: '", table, "': the columns of ", q, " do not match phi_deg");
        std::ostringstream csv;
        csv << std::setprecision(17) << "phi_deg," << q << "," << q << "_error," << q << "_exact," << q << "_mc," << q
            << "_mc_stderr\n";
        for (std::size_t i = 0; i < phi.size(); ++i)
            csv << phi[i] << "," << v[i] << "," << err[i] << "," << ex[i] << "," << mc[i] << "," << se[i] << "\n";
        const fs::path out = base / (std::string(c.name) + ".csv");
        write_text_atomically(out.string(), csv.str());
        run.figures.push_back({c.number, c.name, "coefficient", c.title, table_caption, out.string(),
                               (base / (std::string(c.name) + ".png")).string(), q});
    }

    // Figure 7: the paper's shear scene.
    {
        step("Figure 7: stress ratio in simple shear");
        const Scene& s = fig7;
        const fs::path rd = base / "runs" / "fig07";
        run_shear(s, rd.string());
        const fs::path out = base / "fig07-stress-ratio.csv";
        write_text_atomically(out.string(), read_text(rd / "fig07-stress-ratio.csv"));
        std::string phis, ers;
        for (double p : s.shear.compare_phi_deg) phis += (phis.empty() ? "" : ", ") + concat(p);
        for (double e : s.shear.compare_restitution) ers += (ers.empty() ? "" : ", ") + concat(e);
        run.figures.push_back({7, "fig07-stress-ratio", "stress-ratio",
                               "Figure 7: shear-to-normal stress ratio in simple shear against solids fraction",
                               concat("(3.5) at φ = ", phis, "°; kinetic theory of nearly elastic disks (Jenkins "
                                      "1987a) at e_r = ", ers, ", G (2.46), ν∞ = ", s.material.nu_inf,
                                      "; du/dy = ", s.shear.shear_rate, " 1/s (the ratios do not depend on it)"),
                               out.string(), (base / "fig07-stress-ratio.png").string(), ""});
    }

    // Figures 9-12: the paper's chute scenes, at the default 201 points (extrapolated).
    for (std::size_t k = 0; k < std::size(chutes); ++k) {
        const auto& c = chutes[k];
        const Scene& s = chute_scenes[k];
        step(concat("Figure ", c.number, ": vertical chute, b = ", s.chute.half_width_d, " d"));
        const fs::path rd = base / "runs" / (std::string(c.name).substr(0, 5));
        const ChuteRun r = run_chute(s, rd.string(), {});
        const fs::path out = base / (std::string(c.name) + ".csv");
        write_text_atomically(out.string(), read_text(rd / "profile.csv"));
        const double d = s.material.d;
        run.figures.push_back(
            {c.number, c.name, "chute",
             concat("Figure ", c.number, ": vertical chute, b = ", s.chute.half_width_d, " d, ν_w = ", s.chute.nu_wall),
             concat(model_caption(s), "; δ = ", s.chute.wall_friction_deg, "°, ν_c = ", s.chute.nu_center,
                    ", g = ", s.chute.g, " m/s². Result: u_c − u_s = ", g4(r.solution.u_minus_us.front()),
                    " m/s, T_w = ", g4(r.solution.T_wall), " m²/s², a = ", g4(r.solution.a),
                    " Pa; layers δ_u = ", g4(r.layers.u / d), " d, δ_ν = ", g4(r.layers.nu / d), " d, δ_T = ",
                    g4(r.layers.T / d), " d; estimated relative error ", g4(r.error_estimate), " (", 
                    r.solution.y.size(), " points, extrapolated)"),
             out.string(), (base / (std::string(c.name) + ".png")).string(), ""});
    }

    nlohmann::ordered_json m;
    m["table"] = table;
    m["figures"] = nlohmann::ordered_json::array();
    for (const auto& x : run.figures)
        m["figures"].push_back({{"number", x.number}, {"name", x.name}, {"kind", x.kind}, {"title", x.title},
                                {"caption", x.caption}, {"csv", x.csv}, {"png", x.png}, {"quantity", x.quantity}});
    run.manifest = (base / "figures.json").string();
    write_text_atomically(run.manifest, m.dump(2) + "\n");
    if (progress) progress(done, total, "data written");
    return run;
}

}  // namespace granflow::solvers
