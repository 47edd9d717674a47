#include "ChuteContinuation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "granflow/base/Error.hpp"
#include "granflow/problems/KeyRange.hpp"

namespace granflow::solvers::chute {

// S(b) = a tan(delta) = rho_bar g b, so a and S scale with b and S keeps its shape in y/b; T keeps
// its shape in the distance from the wall, b - y (the layers), scaled as T_w ~ a, and is zero
// beyond b0.
ChuteSolution widen(const ChuteSolution& x, double b) {
    const double b0 = x.y.back(), r = b / b0;
    const std::size_t n = x.y.size();
    auto at = [&](const std::vector<double>& f, double y) {
        const auto it = std::upper_bound(x.y.begin(), x.y.end(), y);
        const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - x.y.begin() - 1, 0), n - 2);
        const double t = std::clamp((y - x.y[i]) / (x.y[i + 1] - x.y[i]), 0.0, 1.0);
        return f[i] + t * (f[i + 1] - f[i]);
    };
    ChuteSolution w;
    w.a = x.a * r;
    w.y.push_back(0);
    w.s.push_back(0);
    w.S.push_back(0);
    w.nu.push_back(x.nu.front());
    for (std::size_t i = 1; i < n; ++i) {
        const double y = b - (b0 - x.y[i]);  // the same distance from the wall
        w.y.push_back(y);
        w.s.push_back(std::sqrt(r) * x.s[i]);
        w.S.push_back(r * at(x.S, y / r));
        w.nu.push_back(x.nu[i]);
    }
    return w;
}

namespace {

// The branch of solutions ends near b/d = `b_end`; x is the last solution on it. One line, six
// digits; the last solver message (the failed step's own reason) is left out: its
// mechanism is the one named here (docs/extremes.md, "The wide-channel limit").
NoConvergence branch_end(const ChuteProblem& p, double b_end, const ChuteSolution& x) {
    double Tmax = 0, numin = 1;
    for (std::size_t i = 0; i < x.T.size(); ++i) Tmax = std::max(Tmax, x.T[i]), numin = std::min(numin, x.nu[i]);
    return NoConvergence(
        concat("chute: no steady solution at b/d = ", g6(p.chute.half_width_d), " (phi = ", g6(p.material.phi_deg),
               " deg, delta = ", g6(p.chute.wall_friction_deg), " deg, nu_wall = ", g6(p.chute.nu_wall),
               p.a0_given() ? concat(", a0 = ", g6(p.material.a0), " Pa") : concat(", nu_center = ", g6(p.chute.nu_center)),
               "): continuation in the width finds the solution branch ending near b/d = ", g6(b_end),
               ", where nu falls to ", g6(numin), " (nu0 = ", g6(p.material.nu0), ") as shear heating near the wall (tan(delta) = ",
               g6(p.tan_delta()), " against ", heating_threshold(p), ") lifts T to ", g6(Tmax / x.T_wall),
               " T_w inside the layer; wider channels have no steady state with nu >= nu0 (docs/extremes.md)"),
        x.iterations, x.residual);
}

}  // namespace

// Steps in log b, grown after a success (up to 4x), halved after a failure. A step below 0.1%
// means the solution branch ends there: the error says where, and what the last solution looked like.
ChuteSolution continue_in_width(const ChuteProblem& p, int points, double b_start) {
    ChuteProblem q = p;
    double b = b_start;
    q.chute.half_width_d = b;
    ChuteSolution x = solve_chute_step(q, points);
    const double max_step = std::log(4.0);
    double step = max_step;
    while (b < p.chute.half_width_d) {
        const double next = std::min(p.chute.half_width_d, b * std::exp(step));
        q.chute.half_width_d = next;
        try {
            const ChuteSolution w = widen(x, next * p.material.d);
            x = solve_chute_step(q, points, &w);
            b = next;
            step = std::min(2 * step, max_step);
        } catch (const Error&) {
            step *= 0.5;
            if (step < 1e-3) throw branch_end(p, b, x);
        }
    }
    return x;
}

double full_start_width(const ChuteProblem& p, int points, double below_d) {
    for (double b0 : {kFullStartWidth, 1.0, 0.5, 0.25}) {
        if (b0 >= below_d) continue;
        ChuteProblem q = p;
        q.chute.half_width_d = b0;
        try {
            solve_chute_step(q, points);
            return b0;
        } catch (const NoConvergence&) {
        }
    }
    return 0;
}

ChuteSolution coarse_start(const ChuteProblem& p, int points) {
    // From the crude start, Newton on a fine mesh is damped for many iterations (the max-norm of
    // the scaled residual rises under full steps); continuation from 201 points avoids that, so
    // the cost stays linear in the point count.
    if (p.chute.half_width_d > 64) {
        // Wide channels: from the crude start Newton can stall (b = 2000d at phi = 90 deg did).
        // Continuation in b instead, which also finds where the solution branch ends when the
        // model has no solution.
        // With a given a0 no channel narrower than a0 L_w allows has a solution: start above it.
        const double b0 = p.a0_given() ? std::max(16.0, 2 * p.narrowest_a0_width_d()) : 16.0;
        if (b0 < p.chute.half_width_d) return continue_in_width(p, std::min(points, 201), b0);
        return {};
    }
    if (points > 401) return solve_chute_step(p, 201);
    return {};
}

}  // namespace granflow::solvers::chute

namespace granflow::solvers {

double widest_channel(const ChuteProblem& p, double b_cap_d, int points) {
    ChuteProblem q = p;
    double b = std::min(16.0, b_cap_d);
    if (p.full_average && !(b = chute::full_start_width(p, points, std::min(b_cap_d, chute::kFullStartWidth) * 1.0001)))
        return 0;  // not even a narrow channel: no steady solution at all
    q.chute.half_width_d = b;
    ChuteSolution x;
    try {
        x = solve_chute(q, points);
    } catch (const NoConvergence&) {
        return 0;
    }
    double step = std::log(4.0);
    while (b < b_cap_d && step >= 1e-3) {
        const double next = std::min(b_cap_d, b * std::exp(step));
        q.chute.half_width_d = next;
        try {
            const ChuteSolution w = chute::widen(x, next * p.material.d);
            x = solve_chute(q, points, &w);
            b = next;
            step = std::min(2 * step, std::log(4.0));
        } catch (const NoConvergence&) {
            step *= 0.5;
        }
    }
    return b;
}

}  // namespace granflow::solvers
