// Figures 17-19 of `granflow figures` (issue 15, docs/figures.md): the chute as an experiment runs
// it, at the material of the paper's Figure 9 with the a0 that Figure 9 implies (chute.closure =
// "a0"): 17 the mass flux against nu_w for b = 10d, 20d, 40d with two slip laws; 18 nu_w and u_s
// against a given flux; 19 the boundary layers against b with the material's a0 beside the
// paper's mode (nu_c held). The problems are built from the Figure 9 scene's problem, not from
// scenes: that scene sets nu_center, which the "a0" closure refuses.
#include "FiguresExperiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "granflow/base/Error.hpp"
#include "granflow/app/Writers.hpp"

namespace granflow::solvers {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWidths[] = {10, 20, 40};

std::string g4(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

// The two slip laws of Figures 17-18: Navier with l = 1d at the paper's wall, and the
// Johnson-Jackson wall at delta = 10 deg (the paper's 18.88 deg leaves it no room below yield).
struct Law {
    const char* key;    // column prefix
    const char* label;  // for captions
};
constexpr Law kLaws[] = {{"navier", "Navier, ℓ = 1d, δ = 18.88°"}, {"jj", "Johnson–Jackson, φ′ = 0.1, e_w = 0.9, δ = 10°"}};

ChuteProblem with_law(ChuteProblem p, int law, double b_over_d) {
    p.chute.half_width_d = b_over_d;
    if (law == 0) {
        p.slip.law = WallSlip::Law::Navier, p.slip.length_d = 1;
    } else {
        p.slip.law = WallSlip::Law::JohnsonJackson, p.slip.specularity = 0.1, p.slip.restitution = 0.9;
        p.chute.wall_friction_deg = 10;
    }
    return p;
}

// Figure 17's nu_w: 0.80 to 0.889 (nu_c = 0.89 at 10d with this a0; wider channels have nu_c
// closer to nu_inf), 30 values.
std::vector<double> wall_fractions() {
    std::vector<double> v;
    for (int i = 0; i < 30; ++i) v.push_back(0.80 + 0.089 * i / 29);
    return v;
}

void flux_figure(FiguresRun& run, OutputSet& out, const ChuteProblem& base, const std::string& caption,
                 const std::function<void(const std::string&)>& step) {
    step("Figure 17: mass flux against nu_w");
    ColumnTable t = {{"nu_wall", "-", wall_fractions()}};
    int failed = 0;
    for (int law = 0; law < 2; ++law)
        for (double b : kWidths) {
            Column Q{concat(kLaws[law].key, "_b", b, "_flux"), "kg/(m s)", {}}, us{concat(kLaws[law].key, "_b", b, "_us"), "m/s", {}};
            for (double nuw : t[0].values) {
                ChuteProblem p = with_law(base, law, b);
                p.chute.nu_wall = nuw;
                try {
                    const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
                    Q.values.push_back(r.solution.mass_flux), us.values.push_back(r.solution.slip_velocity);
                } catch (const NoConvergence&) {  // no steady solution there (the wall-layer limit, or nu_w >= nu_c)
                    Q.values.push_back(kNaN), us.values.push_back(kNaN), ++failed;
                } catch (const BadInput& e) {  // nu_w at or above every nu_c this width allows
                    if (e.key() != "chute.nu_wall") throw;
                    Q.values.push_back(kNaN), us.values.push_back(kNaN), ++failed;
                }
            }
            t.push_back(std::move(Q)), t.push_back(std::move(us));
        }
    out.write_text("fig17-flux-vs-nu-wall.csv", to_csv(t));
    run.figures.push_back({17, "fig17-flux-vs-nu-wall", "flux-vs-nu-wall",
                           "Figure 17: mass flux 2∫ρ_s ν u dy against the wall's solids fraction ν_w",
                           concat(caption, ". Left: ", kLaws[0].label, "; right: ", kLaws[1].label,
                                  ". rel_tol 1e-8; ", failed, " of ", 6 * t[0].values.size(),
                                  " (ν_w, b) have no steady solution (blank)"),
                           "fig17-flux-vs-nu-wall.csv", "fig17-flux-vs-nu-wall.png", ""});
}

void control_figure(FiguresRun& run, OutputSet& out, const ChuteProblem& base, const std::string& caption,
                    const std::function<void(const std::string&)>& step) {
    step("Figure 18: nu_w and u_s against a given flux");
    ColumnTable t = {{"law", "-", {}},  {"b_over_d", "-", {}}, {"mass_flux", "kg/(m s)", {}}, {"nu_wall", "-", {}},
                     {"slip_velocity", "m/s", {}}, {"solves", "-", {}}};
    int most = 0;
    for (int law = 0; law < 2; ++law)
        for (double b : kWidths) {
            // Twelve fluxes, log-spaced between those of nu_w = 0.885 and 0.82 at this width.
            ChuteProblem p = with_law(base, law, b);
            p.chute.nu_wall = 0.885;
            const double lo = solve_chute_to_tolerance(p, 1e-8).solution.mass_flux;
            p.chute.nu_wall = 0.82;
            const double hi = solve_chute_to_tolerance(p, 1e-8).solution.mass_flux;
            p.chute.nu_wall = 0.86;  // the first guess, as the scenes give it
            for (int k = 0; k < 12; ++k) {
                const double Q = lo * std::pow(hi / lo, k / 11.0);
                const FluxRun f = solve_chute_for_flux(p, Q, 1e-8);
                const double row[] = {static_cast<double>(law), b, Q, f.nu_wall, f.run.solution.slip_velocity,
                                      static_cast<double>(f.solves)};
                for (std::size_t c = 0; c < t.size(); ++c) t[c].values.push_back(row[c]);
                most = std::max(most, f.solves);
            }
        }
    out.write_text("fig18-flux-control.csv", to_csv(t));
    run.figures.push_back({18, "fig18-flux-control", "flux-control",
                           "Figure 18: the flow rate given (chute.control = \"mass_flux\"): ν_w and u_s that carry it",
                           concat(caption, ". Solid: ", kLaws[0].label, "; dashed: ", kLaws[1].label,
                                  ". Each point a root-find for ν_w from the first guess 0.86 (at most ", most,
                                  " solves at rel_tol 1e-8)"),
                           "fig18-flux-control.csv", "fig18-flux-control.png", ""});
}

// The layers and nu_inf - nu_c at one width in one closure; NaN where no solution (or, for "a0",
// where nu_c is no longer representable: the BadInput of the wide-channel limit).
void layers_row(const ChuteProblem& p, std::vector<double>& row) {
    try {
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
        const double d = p.material.d;
        for (double v : {r.layers.u / d, r.layers.nu / d, r.layers.T / d, p.material.nu_inf - r.solution.nu_center}) row.push_back(v);
    } catch (const NoConvergence&) {
        for (int k = 0; k < 4; ++k) row.push_back(kNaN);
    } catch (const BadInput& e) {  // beyond the width a given a0 allows (or below it)
        if (e.key() != "chute.half_width_d" && e.key() != "chute.nu_wall") throw;
        for (int k = 0; k < 4; ++k) row.push_back(kNaN);
    }
}

// Figure 19's widths: 5d to 200d, log-spaced (24), with the paper's 10d, 20d, 40d among them.
std::vector<double> layer_widths() {
    std::vector<double> v;
    for (int i = 0; i < 24; ++i) v.push_back(5 * std::pow(40.0, i / 23.0));
    for (double b : kWidths) v.push_back(b);
    std::sort(v.begin(), v.end());
    return v;
}

void layers_figure(FiguresRun& run, OutputSet& out, const ChuteProblem& paper, const ChuteProblem& given_a0,
                   const std::string& caption, const std::function<void(const std::string&)>& step) {
    step("Figure 19: boundary layers against b, the material's a0 beside nu_c held");
    ColumnTable t = {{"b_over_d", "-", layer_widths()}};
    for (const char* mode : {"paper", "a0"})
        for (const char* q : {"delta_u_d", "delta_nu_d", "delta_T_d", "nu_inf_minus_nu_c"})
            t.push_back({concat(mode, "_", q), "-", {}});
    double widest_a0 = 0;
    for (double b : t[0].values) {
        std::vector<double> row;
        for (const ChuteProblem* base : {&paper, &given_a0}) {
            ChuteProblem p = *base;
            p.chute.half_width_d = b;
            layers_row(p, row);
        }
        if (!std::isnan(row[4])) widest_a0 = b;
        for (std::size_t c = 0; c < row.size(); ++c) t[c + 1].values.push_back(row[c]);
    }
    out.write_text("fig19-layers-a0.csv", to_csv(t));
    run.figures.push_back({19, "fig19-layers-a0", "layers-a0",
                           "Figure 19: boundary layers against the half-width, the material's a0 (chute.closure = \"a0\") "
                           "beside the paper's ν_c held",
                           concat(caption, ". Solid: the paper's mode, ν_c = ", paper.chute.nu_center,
                                  " at every width (a0 = a/L_c grows with b); dashed: a0 = ", g4(given_a0.material.a0),
                                  " Pa at every width (ν_c follows); δ_u and δ_T of the two modes agree to within the line width, δ_ν does not. The a0 mode ends at b = ", g4(widest_a0),
                                  " d here, where ν∞ − ν_c nears the rounding of ν∞ (docs/chute.md)"),
                           "fig19-layers-a0.csv", "fig19-layers-a0.png", ""});
}

}  // namespace

void experiment_figures(FiguresRun& run, OutputSet& out, const ChuteResult& fig9,
                        const std::function<void(const std::string&)>& step) {
    ChuteProblem paper = fig9.problem;  // the paper's closure, slip "none"
    ChuteProblem given = paper;
    given.chute.closure = ChuteClosure::A0;
    given.material.a0 = fig9.run.solution.a0;
    const std::string caption =
        concat("φ = ", paper.material.phi_deg, "°, ρ_s = ", paper.material.rho_s, " kg/m³, d = ", paper.material.d,
               " m, ν₀ = ", paper.material.nu0, ", ν∞ = ", paper.material.nu_inf, " (Figure 9's scene); a0 = ",
               g4(given.material.a0), " Pa, the a0 of the paper's b = 10d case (chute.closure = \"a0\")");
    flux_figure(run, out, given, caption, step);
    control_figure(run, out, given, caption, step);
    layers_figure(run, out, paper, given, caption, step);
}

}  // namespace granflow::solvers
