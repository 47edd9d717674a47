// solve_chute: the parts, each in its own file and tested on its own (as Cantera's oneD is split):
//   ChuteGrid          the wall-graded mesh and its alpha from the decay length;
//   ChuteResidual      the discrete equations and their bordered block-tridiagonal Jacobian;
//   ChuteNewton        the block solve (solve_blocks) and the damped Newton iteration;
//   ChuteContinuation  the coarse start: continuation in the half-width, or a 201-point solve.
// ChuteRefinement builds on solve_chute: Richardson extrapolation, refinement to a tolerance, the
// boundary layers and sample().
#include "granflow/solvers/ChuteSolver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ChuteContinuation.hpp"
#include "ChuteGrid.hpp"
#include "ChuteNewton.hpp"
#include "ChuteResidual.hpp"
#include "granflow/Error.hpp"

namespace granflow::solvers {

namespace {

// Why Newton stopped short. When some damped step needed nu below nu0, that is most likely the
// model's limit (shear heating in the wall layer), not the grid's.
NoConvergence newton_failure(const ChuteProblem& p, const chute::ChuteEquations& eq, const std::vector<double>& X,
                             const chute::NewtonResult& r) {
    const int N = eq.intervals();
    if (!r.left_domain)
        return NoConvergence(concat("chute: Newton did not converge in ", r.iterations, " iterations (scaled residual ",
                                    r.residual, ") at b/d = ", p.chute.half_width_d, ", nu_wall = ", p.chute.nu_wall,
                                    "; no profile returned"),
                             r.iterations, r.residual);
    double Tmax = 0, numin = 1;
    for (int i = 0; i <= N; ++i) Tmax = std::max(Tmax, X[i] * X[i]), numin = std::min(numin, eq.nu()[i].nu);
    const double tand = std::tan(p.chute.wall_friction_deg * std::numbers::pi / 180);
    return NoConvergence(
        concat("chute: no solution with nu >= nu0 found at b/d = ", p.chute.half_width_d, ", nu_wall = ", p.chute.nu_wall,
               ", phi = ", p.material.phi_deg, " deg, delta = ", p.chute.wall_friction_deg,
               " deg: Newton stalled at scaled residual ", r.residual, " after ", r.iterations, " iterations, with T up to ",
               Tmax, " m^2/s^2 against T_w = ", X[N] * X[N], " and nu down to ", numin,
               ", and its steps needed nu below nu0 = ", p.material.nu0,
               ", where the collisional pressure alone exceeds a. This is most likely the model's limit, not the grid's: "
               "shear heating near the wall (tan(delta) = ", tand, " against (AD)^1/2 = ",
               std::sqrt(p.coefficients.A * p.coefficients.D),
               ") raises T above its wall value inside the layer, more so the wider the channel, and nu must fall "
               "below nu_wall there (docs/extremes.md). No profile returned."),
        r.iterations, r.residual);
}

}  // namespace

ChuteSolution solve_chute(const ChuteProblem& p, int points, const ChuteSolution* start) {
    if (points < 8) throw BadInput("points", points, "[8, inf)");
    const Model model = p.closure_model();  // validates the problem
    ChuteSolution coarse;
    if (!start) {
        coarse = chute::coarse_start(p, points);
        if (!coarse.y.empty()) start = &coarse;
    }
    chute::ChuteEquations eq(p, model, chute::chute_grid(p, model, points));
    std::vector<double> X = eq.initial_guess(start);
    chute::NewtonWork work;  // live until `out` is built (ChuteNewton.hpp says why)
    const chute::NewtonResult r = chute::damped_newton(eq, X, work);
    if (!r.converged) throw newton_failure(p, eq, X, r);
    ChuteSolution out = eq.solution(X);
    out.iterations = r.iterations + coarse.iterations;  // with the continuation's, if one was made
    out.residual = r.residual;
    return out;
}

void ChuteProblem::validate() const {
    granflow::validate(material);
    granflow::validate(model);
    const auto& c = chute;
    const auto& m = material;
    if (!(c.half_width_d > 0 && c.half_width_d <= 1e5)) throw BadInput("chute.half_width_d", c.half_width_d, "(0, 1e5]");
    const double dmax = std::atan(std::sin(m.phi_deg * std::numbers::pi / 180)) * 180 / std::numbers::pi;
    if (!(c.wall_friction_deg > 0 && c.wall_friction_deg <= dmax + 1e-12))
        throw BadInput("chute.wall_friction_deg", c.wall_friction_deg, concat("(0, arctan(sin phi)] = (0, ", dmax, "] deg"),
                       "the wall shear stress a tan(delta) cannot exceed the largest the yield ellipse allows, a sin(phi)");
    if (!(c.nu_wall > m.nu0 && c.nu_wall < c.nu_center))
        throw BadInput("chute.nu_wall", c.nu_wall, concat("(nu0, nu_center) = (", m.nu0, ", ", c.nu_center, ")"));
    if (!(c.nu_center < m.nu_inf))
        throw BadInput("chute.nu_center", c.nu_center, concat("(nu_wall, nu_inf) = (", c.nu_wall, ", ", m.nu_inf, ")"));
    if (!(c.g > 0 && c.g <= 1e4)) throw BadInput("chute.g", c.g, "(0, 1e4] m/s^2");
    for (auto [v, key] : {std::pair{coefficients.A, "coefficients.A"}, {coefficients.D, "coefficients.D"}})
        if (!(v > 0 && std::isfinite(v)))
            throw BadInput(key, v, "(0, inf)", "the chute needs A and D at the material's phi (NaN: not loaded)");
}

Model ChuteProblem::closure_model() const {
    validate();
    return Model(material, model, coefficients);
}

}  // namespace granflow::solvers
