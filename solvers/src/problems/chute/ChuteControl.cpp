// solve_chute_for_flux: the chute with its flow rate given and nu_w free, the "control at the
// outlet" of Savage (1998) §4.3. Each evaluation is a whole solve_chute_to_tolerance at one nu_w;
// the root is found in L_w = ln((nu_inf - nu0)/(nu_inf - nu_w)) on (0, L_c), where the flux falls
// from its largest value (a loose wall, nu_w near nu0, or where the solution branch ends) to its
// smallest (nu_w -> nu_c: T_w -> 0, the wall layer vanishes and only the slip carries the flow).

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <optional>
#include <string>

#include "granflow/base/Error.hpp"
#include "granflow/numerics/Roots.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

namespace granflow::solvers {

namespace {

// The flux as a function of L_w, with every solve kept (the root's run is one of them).
class FluxOf {
public:
    FluxOf(const ChuteProblem& p, double target, double rel_tol, int start, int max_points)
        : p_(p), target_(target), tol_(rel_tol), start_(start), max_(max_points) {}

    double nu_wall(double x) const { return p_.nu_of_yield_log(x); }
    /// ln(Q(x)/target), or nullopt where no steady solution exists (the solver's reason kept).
    std::optional<double> at(double x) {
        if (auto it = runs_.find(x); it != runs_.end()) return std::log(it->second.solution.mass_flux / target_);
        ChuteProblem q = p_;
        q.chute.nu_wall = nu_wall(x);
        ++solves;
        try {
            ChuteRun r = solve_chute_to_tolerance(q, tol_, start_, max_);
            const double Q = r.solution.mass_flux;
            runs_.emplace(x, std::move(r));
            return std::log(Q / target_);
        } catch (const RefinementLimit&) {
            throw;  // a solution exists there; the budget is the user's to raise
        } catch (const NoConvergence& e) {
            last_failure = e.what();
        } catch (const BadInput& e) {
            if (e.key() != "chute.nu_wall") throw;  // nu_w beyond every nu_c the width allows
            last_failure = e.what();
        }
        return std::nullopt;
    }
    /// The smallest and largest flux solved, with their L_w: the range the search has seen.
    struct Ends {
        double x_min, Q_min, x_max, Q_max;
    };
    Ends ends() const {
        Ends e{0, INFINITY, 0, -INFINITY};
        for (const auto& [x, r] : runs_) {
            const double Q = r.solution.mass_flux;
            if (Q < e.Q_min) e.Q_min = Q, e.x_min = x;
            if (Q > e.Q_max) e.Q_max = Q, e.x_max = x;
        }
        return e;
    }
    const ChuteRun& run(double x) const { return runs_.at(x); }
    /// The evaluated point closest to the root (smallest |ln Q/target|).
    double best() const {
        double bx = runs_.begin()->first, bf = INFINITY;
        for (const auto& [x, r] : runs_)
            if (const double f = std::fabs(std::log(r.solution.mass_flux / target_)); f < bf) bf = f, bx = x;
        return bx;
    }
    int solves = 0;
    std::string last_failure;

private:
    const ChuteProblem& p_;
    double target_, tol_;
    int start_, max_;
    std::map<double, ChuteRun> runs_;
};

// The upper end of L_w: L_c (given nu_c), or with a given a0 the L_c of the largest a the width
// allows, rho_s g nu_inf b/tan(delta).
double lw_max(const ChuteProblem& p) {
    return p.a0_given() ? p.a_max() / p.material.a0 : p.yield_log(p.chute.nu_center);
}

struct Bracket {
    double lo, hi;  // f(lo) > 0 > f(hi): more flux at the looser wall
    bool found = false;
    double loosest, densest;  // the extreme L_w where solutions were found
    std::string loose_failure = {}, dense_failure = {};  // why the walk stopped there, if it failed
};

// From the solved point b.loosest (looser) or b.densest (denser) outward: toward 0 (nu0) by
// halving x, toward xmax by halving the gap, to the first sign change or, where no solution
// exists, by bisection between the last solution and the first failure (the flux's end there).
// With `seek` false it only extends the range found (for the error, when no crossing exists).
void walk(FluxOf& F, double xmax, bool looser, Bracket& b, bool seek = true) {
    double good = looser ? b.loosest : b.densest, bad = NAN;
    for (int k = 1; k <= 40; ++k) {
        const double x = std::isnan(bad) ? (looser ? good / 2 : xmax - (xmax - good) / 2) : 0.5 * (good + bad);
        if (std::fabs(x - good) <= 1e-9 * xmax) return;
        const auto f = F.at(x);
        if (!f) {
            bad = x;
            (looser ? b.loose_failure : b.dense_failure) = F.last_failure;
            continue;
        }
        if (seek && (looser ? *f > 0 : *f < 0)) {
            (looser ? b.lo : b.hi) = x;
            b.found = true;
            return;
        }
        good = x;
        (looser ? b.loosest : b.densest) = x;
        if (!looser && xmax - x <= 1e-7 * xmax) return;  // nu_w within ~1e-8 of nu_c: the flux's floor
    }
}

[[noreturn]] void out_of_range(const ChuteProblem& p, FluxOf& F, double target, Bracket b, double xmax, bool looser) {
    walk(F, xmax, !looser, b, false);  // the other end too, for the range
    const auto e = F.ends();
    throw BadInput(
        "chute.mass_flux", target, concat("[", e.Q_min, ", ", e.Q_max, "] kg/(m s) at b/d = ", p.chute.half_width_d),
        concat("the search found fluxes from ", e.Q_min, " kg/(m s) (nu_w = ", F.nu_wall(e.x_min), ") to ", e.Q_max,
               " kg/(m s) (nu_w = ", F.nu_wall(e.x_max), "); a looser wall ",
               b.loose_failure.empty() ? "gives no more" : "has no steady solution (" + b.loose_failure + ")",
               ", and as nu_w -> nu_c the wall layer vanishes (T_w -> 0) and only the slip carries the flow",
               b.dense_failure.empty() ? "" : " (nearer nu_c: " + b.dense_failure + ")",
               " (docs/chute.md, 'A given flow rate')"));
}

// Brent on ln(Q/target) in L_w inside the bracket, to |ln Q/target| <= ftol. Failures of the
// function (no solution inside a bracket whose ends have one) are rethrown after GSL returns.
void brent(FluxOf& F, const Bracket& b, double ftol) {
    auto f = [&F](double x) {
        const auto v = F.at(x);
        return v ? *v : std::nan("");
    };
    auto close_enough = [&F, ftol](double x) {
        const auto v = F.at(x);
        return v && std::fabs(*v) <= ftol;
    };
    numerics::brent(f, b.lo, b.hi, {1e-14, 60}, close_enough, "ln(Q/target)");
}

}  // namespace

FluxRun solve_chute_for_flux(const ChuteProblem& p, double mass_flux, double rel_tol, int start_points, int max_points) {
    if (p.slip.law == WallSlip::Law::None)
        throw BadInput("chute.slip", "\"none\"", "\"given\", \"navier\" or \"johnson-jackson\" with chute.control = \"mass_flux\"",
                       "without a slip law only u - u_s is known, not u, so no nu_w gives a flow rate");
    if (!(mass_flux > 0 && mass_flux <= 1e9)) throw BadInput("chute.mass_flux", mass_flux, "(0, 1e9] kg/(m s)");
    p.validate();
    FluxOf F(p, mass_flux, rel_tol, start_points, max_points);
    const double xmax = lw_max(p);
    const double x0 = std::clamp(p.yield_log(p.chute.nu_wall), 1e-3 * xmax, 0.999 * xmax);
    const auto f0 = F.at(x0);
    if (!f0)
        throw NoConvergence(concat("chute: no steady solution at the first guess chute.nu_wall = ", F.nu_wall(x0),
                                   " of chute.control = \"mass_flux\": ", F.last_failure, " Give a first guess nearer the "
                                   "flux's nu_w."),
                            0, 0);
    Bracket b{x0, x0, false, x0, x0};
    const bool looser = *f0 < 0;  // too little flux: loosen the wall
    walk(F, xmax, looser, b);
    if (!b.found) out_of_range(p, F, mass_flux, b, xmax, looser);
    const double ftol = 0.01 * rel_tol;  // the flux to a hundredth of the solves' own tolerance
    brent(F, b, ftol);
    const double x = F.best();
    const ChuteRun& r = F.run(x);
    const double miss = std::fabs(std::log(r.solution.mass_flux / mass_flux));  // Brent's own measure
    if (!(miss <= 10 * ftol))
        throw NoConvergence(concat("chute: the root-find for nu_w stopped with the flux ", r.solution.mass_flux,
                                   " kg/(m s) against chute.mass_flux = ", mass_flux, " (relative miss ", miss, ", after ",
                                   F.solves, " solves); no profile returned",
                                   F.last_failure.empty() ? "" : ". Last solver failure: " + F.last_failure),
                            F.solves, miss);
    return {r, F.nu_wall(x), F.solves};
}

}  // namespace granflow::solvers
