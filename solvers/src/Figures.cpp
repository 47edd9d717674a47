#include "granflow/solvers/Figures.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "granflow/CoefficientTable.hpp"
#include "granflow/Error.hpp"
#include "granflow/TableSchema.hpp"
#include "granflow/solvers/Chute.hpp"
#include "granflow/solvers/SimpleShear.hpp"
#include "granflow/solvers/Writers.hpp"

namespace granflow::solvers {

namespace fs = std::filesystem;

namespace {

// Four significant digits, for captions.
std::string g4(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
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

using Step = std::function<void(const std::string&)>;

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

// Figures 4-6: the table's stored values at its own angles, beside its cross-checks.
void coefficient_figures(FiguresRun& run, OutputSet& out, const std::string& table, const Step& step) {
    const auto pv = CoefficientTable::load(table, kA | kB | kD).provenance();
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
        const schema::StoredColumns col = schema::read_stored_columns(table, q);  // sizes checked
        const ColumnTable cols = {{"phi_deg", "deg", col.phi_deg},   {q, "-", col.value},
                                  {q + "_error", "-", col.error},    {q + "_exact", "-", col.exact},
                                  {q + "_mc", "-", col.montecarlo}, {q + "_mc_stderr", "-", col.montecarlo_stderr}};
        out.write_text(std::string(c.name) + ".csv", to_csv(cols));
        run.figures.push_back({c.number, c.name, "coefficient", c.title, table_caption, std::string(c.name) + ".csv",
                               std::string(c.name) + ".png", q});
    }
}

// Figure 7: the paper's shear scene; its full outputs under runs/fig07/.
void figure7(FiguresRun& run, OutputSet& out, const Scene& s, const Step& step) {
    step("Figure 7: stress ratio in simple shear");
    const ShearResult r = run_shear(s);
    const RunRecord rec = make_record(s, "granflow figures", "shear");
    out.write_text("fig07-stress-ratio.csv", to_csv(figure7_table(r)));
    write_shear(out, r, rec, "runs/fig07/");
    std::string phis, ers;
    for (double p : s.shear.compare_phi_deg) phis += (phis.empty() ? "" : ", ") + concat(p);
    for (double e : s.shear.compare_restitution) ers += (ers.empty() ? "" : ", ") + concat(e);
    run.figures.push_back({7, "fig07-stress-ratio", "stress-ratio",
                           "Figure 7: shear-to-normal stress ratio in simple shear against solids fraction",
                           concat("(3.5) at φ = ", phis, "°; kinetic theory of nearly elastic disks (Jenkins "
                                  "1987a) at e_r = ", ers, ", G (2.46), ν∞ = ", s.material.nu_inf,
                                  "; du/dy = ", s.shear.shear_rate, " 1/s (the ratios do not depend on it)"),
                           "fig07-stress-ratio.csv", "fig07-stress-ratio.png", ""});
}

// Figures 9-12: a paper chute scene at the default 101 starting points (extrapolated).
void chute_figure(FiguresRun& run, OutputSet& out, int number, const std::string& name, const Scene& s,
                  const Step& step) {
    step(concat("Figure ", number, ": vertical chute, b = ", s.chute.half_width_d, " d"));
    const ChuteResult r = run_chute(s);
    const RunRecord rec = make_record(s, "granflow figures", "chute");
    out.write_text(name + ".csv", to_csv(profile_table(r)));
    write_chute(out, r, rec, "runs/" + name.substr(0, 5) + "/");
    const auto& sol = r.run.solution;
    const auto& L = r.run.layers;
    const double d = s.material.d;
    run.figures.push_back(
        {number, name, "chute",
         concat("Figure ", number, ": vertical chute, b = ", s.chute.half_width_d, " d, ν_w = ", s.chute.nu_wall),
         concat(model_caption(s), "; δ = ", s.chute.wall_friction_deg, "°, ν_c = ", s.chute.nu_center, ", g = ",
                s.chute.g, " m/s². Result: u_c − u_s = ", g4(sol.u_minus_us.front()), " m/s, T_w = ", g4(sol.T_wall),
                " m²/s², a = ", g4(sol.a), " Pa; layers δ_u = ", g4(L.u / d), " d, δ_ν = ", g4(L.nu / d),
                " d, δ_T = ", g4(L.T / d), " d; estimated relative error ", g4(r.run.error_estimate), " (",
                sol.y.size(), " points, extrapolated)"),
         name + ".csv", name + ".png", ""});
}

}  // namespace

FiguresRun make_figures(OutputSet& out, const std::string& table, const std::string& scenes_dir, bool plots,
                        const std::function<void(int, int, const std::string&)>& progress) {
    const std::pair<int, const char*> chutes[] = {{9, "fig09-chute-b10"},
                                                  {10, "fig10-chute-b20"},
                                                  {11, "fig11-chute-b40"},
                                                  {12, "fig12-chute-b40-nuw0.87"}};
    const int total = 3 + 1 + 4;
    int done = 0;
    const Step step = [&](const std::string& what) {
        if (progress) progress(done, total, what);
        ++done;
    };
    // The table and the scenes are checked before anything is computed.
    CoefficientTable::load(table, kA | kB | kD);
    const Scene fig7 = paper_scene(scenes_dir, "paper-fig7.toml", table);
    std::vector<Scene> chute_scenes;
    for (const auto& [n, name] : chutes) chute_scenes.push_back(paper_scene(scenes_dir, concat("paper-fig", n, ".toml"), table));

    FiguresRun run;
    coefficient_figures(run, out, table, step);
    figure7(run, out, fig7, step);
    for (std::size_t k = 0; k < std::size(chutes); ++k)
        chute_figure(run, out, chutes[k].first, chutes[k].second, chute_scenes[k], step);

    nlohmann::ordered_json m;
    m["table"] = fs::absolute(table).lexically_normal().string();
    m["figures"] = nlohmann::ordered_json::array();
    for (const auto& x : run.figures)
        m["figures"].push_back({{"number", x.number}, {"name", x.name}, {"kind", x.kind}, {"title", x.title},
                                {"caption", x.caption}, {"csv", x.csv},
                                {"png", plots ? nlohmann::ordered_json(x.png) : nlohmann::ordered_json(nullptr)},
                                {"quantity", x.quantity}});
    out.write_text("figures.json", m.dump(2) + "\n");
    run.manifest = "figures.json";
    if (progress) progress(done, total, "data computed");
    return run;
}

}  // namespace granflow::solvers
