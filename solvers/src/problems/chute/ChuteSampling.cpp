// The chute's solution between the nodes: on each interval, the two-point problem of the ODEs
// (4.6)-(4.7) between the two nodes' values, solved by shooting (GSL rk8pd). Its error is the
// nodes', not an interpolant's: a polynomial through the nodes, even one with the slopes and
// curvatures the equations give, misses by O(h^6) f^(6), which in the heated wall layer of the
// full average (T varying over 0.1-1 d, nodes 0.05-0.1 d apart at 101 points) is 1e-7.
// The shot carries ln s and p = s'/s, not s and s': where an interval spans many of the core's
// decay lengths (coarse meshes of wide channels: 80-200 d against 2.6 d), s grows by e^30 across
// it, and a shot in s overflows the range a(nu, T) = a can hold for any slope but the one sought.
// In (ln s, p) the growing mode is p -> 1/l, a stable state of p' = 1/l^2 - p^2, and the end value
// ln s(y_{i+1}) is a smooth, bounded-slope function of p at the start.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <memory>

#include "ChuteGrid.hpp"
#include "ChuteResidual.hpp"
#include "granflow/base/ErrorHandlers.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

namespace granflow::solvers {

namespace {

// What the right-hand side needs: the closures at the run's a and a0, the last nu and m as the
// next Newton guesses, and the first error it met (rethrown after GSL returns).
struct Local {
    const ChuteProblem& p;
    const Model& model;
    const ShearClosure& closure;
    double a, a0, nu, m;
    std::exception_ptr error;
};

// The state is z = (ln s, p = s'/s [1/m], S [Pa], u - u_s [m/s]) in y [m], or z = (s [m/s],
// q = w s' [m/s], S, u) in the interval that starts at the centre, where s = 0. With w =
// kappa/beta [-], (4.6) is (w s')' = beta s B/(2 A d^2), so
//     (ln s)' = p,   p' = beta B/(2 A d^2 w) - (w'/w) p - p^2,   or   s' = q/w,   q' = beta s B/(2 A d^2),
//     S' = g rho_s nu  (4.7),   u' = -2 beta s m/d,   w' = dw/dnu dnu/dT 2 s s',
// with nu from a(nu, s^2) = a (2.47) and m, B the closure's at h = S/a. An error (T beyond what a
// can hold, S/a beyond yield) is kept and reported as GSL_EBADFUNC: no exception crosses GSL.
template <bool Log>
int rhs(double, const double z[], double dz[], void* data) {
    Local& L = *static_cast<Local*>(data);
    try {
        const ChuteProblem& p = L.p;
        const double s = Log ? std::exp(z[0]) : z[0], T = s * s;
        const NuOfA n = L.model.nu_of_a(L.a, T, L.a0, p.chute.nu_center, L.nu);
        L.nu = n.nu;
        const ShearPoint c = L.closure.at_ratio(z[2] / L.a, L.m);
        L.m = c.m;
        const chute::Mode md = chute::mode(L.model, L.nu);
        const double d = p.material.d, f = md.beta * c.B / (2 * p.coefficients.A * d * d);
        if constexpr (Log) {
            const double dw = md.dw * n.dnu_dT * 2 * T * z[1];
            dz[0] = z[1];
            dz[1] = f / md.w - dw / md.w * z[1] - z[1] * z[1];
        } else {
            dz[0] = z[1] / md.w;
            dz[1] = f * s;
        }
        dz[2] = p.chute.g * p.material.rho_s * L.nu;
        dz[3] = -2 * md.beta * s * c.m / d;
        if (std::isfinite(dz[0] + dz[1] + dz[2] + dz[3])) return GSL_SUCCESS;
        L.error = std::make_exception_ptr(Error("non-finite derivative"));
    } catch (...) {
        L.error = std::current_exception();
    }
    return GSL_EBADFUNC;
}

using Driver = std::unique_ptr<gsl_odeiv2_driver, decltype(&gsl_odeiv2_driver_free)>;

// What every interval shares: the solution, its closures and the scales of the error control.
struct Shared {
    const ChuteProblem& p;
    const ChuteSolution& s;
    Model model;
    ShearClosure closure;
    double S_scale, u_scale, T_max;
};

// Where T at both nodes is below 1e-12 of its largest value (the estimates' floor is 1e-13),
// the nodes carry T only to their absolute accuracy: on coarse meshes of wide channels the
// extrapolated core zigzags between 1e-26 and 1e-14 of T_max, and no solution of the ODEs joins
// such values. There s is interpolated in ln s (exact for the core's exponential decay; linearly
// where a node is 0), and u - u_s takes the share of its nodes' difference that the integral of
// that s gives (u' is proportional to s): within the nodes' accuracy, with no shot.
std::array<double, 2> deep_core(const ChuteSolution& s, std::size_t i, double t) {
    const double s0 = s.s[i], s1 = s.s[i + 1];
    double sv, share;
    if (s0 > 0 && s1 > 0 && s0 != s1) {
        const double r = s1 / s0;
        sv = s0 * std::pow(r, t), share = std::expm1(t * std::log(r)) / (r - 1);
    } else if (s0 + s1 > 0) {
        sv = s0 + t * (s1 - s0), share = (s0 * t + 0.5 * (s1 - s0) * t * t) / (0.5 * (s0 + s1));
    } else {
        sv = 0, share = t;
    }
    return {sv, s.u_minus_us[i] + share * (s.u_minus_us[i + 1] - s.u_minus_us[i])};
}

// One interval [y_i, y_{i+1}]: the shot's start at node i, its unknown x (p_i, or q_i from the
// centre) and where it lands.
class Interval {
public:
    Interval(const Shared& sh, std::size_t i)
        : sh_(sh), L_{sh.p, sh.model, sh.closure, sh.s.a, sh.s.a0, sh.s.nu[i], m_at(i), nullptr}, i_(i),
          log_(sh.s.s[i] > 0) {
        const ChuteSolution& s = sh.s;
        const double h = s.y[i + 1] - s.y[i], w = chute::mode(sh.model, s.nu[i]).w;
        const std::size_t n = s.y.size(), k = std::min<std::size_t>(6, n);
        const double ds = chute::node_slope(s.y, s.s, i, chute::stencil_start(i, n, k), k);
        // Error control per component, 1e-13 of each scale (the nodes' floor): ln s absolutely
        // and p against 1/h and the interval's own log-slope, or s and q against the far node's;
        // S and u against the run's.
        if (log_) {
            const double dp = std::fabs(std::log(s.s[i + 1] / s.s[i])) / h;
            scale_ = {1.0, 1 / h + dp, sh.S_scale, sh.u_scale};
            aim(std::isfinite(ds / s.s[i]) ? ds / s.s[i] : dp);  // start: the six-node Lagrange slope
        } else {
            scale_ = {s.s[i + 1], w * s.s[i + 1] / h, sh.S_scale, sh.u_scale};
            aim(w * ds);
        }
    }

    // (s, u - u_s) at y in [y_i, y_{i+1}]; u carries the linear share of its defect at y_{i+1}
    // (the nodes' error, as the shot's s meets s_{i+1}), so that both ends are the nodes' values.
    std::array<double, 2> at(double y) {
        std::array<double, 4> z = start();
        if (y > sh_.s.y[i_] && shoot(z, y) != GSL_SUCCESS) fail("the integration to the sample failed");
        const double t = (y - sh_.s.y[i_]) / (sh_.s.y[i_ + 1] - sh_.s.y[i_]);
        return {log_ ? std::exp(z[0]) : z[0], z[3] + t * (sh_.s.u_minus_us[i_ + 1] - end_[3])};
    }
    double nu_guess() const { return L_.nu; }

private:
    double m_at(std::size_t i) const { return sh_.s.m.size() == sh_.s.y.size() ? sh_.s.m[i] : 0.0; }
    std::array<double, 4> start() const {
        const ChuteSolution& s = sh_.s;
        return {log_ ? std::log(s.s[i_]) : s.s[i_], x_, s.S[i_], s.u_minus_us[i_]};
    }

    int shoot(std::array<double, 4>& z, double y) {
        gsl_odeiv2_system sys{log_ ? rhs<true> : rhs<false>, nullptr, 4, &L_};
        const double h = sh_.s.y[i_ + 1] - sh_.s.y[i_];
        Driver d(gsl_odeiv2_driver_alloc_scaled_new(&sys, gsl_odeiv2_step_rk8pd, h / 8, 1e-13, 0, 0, 0, scale_.data()),
                 &gsl_odeiv2_driver_free);
        if (!d) throw std::bad_alloc();
        gsl_odeiv2_driver_set_nmax(d.get(), 100000);
        L_.nu = sh_.s.nu[i_];
        L_.m = m_at(i_);
        L_.error = nullptr;
        double x = sh_.s.y[i_];
        return gsl_odeiv2_driver_apply(d.get(), &x, y, z.data());
    }

    [[noreturn]] void fail(const std::string& what) const {
        std::string why;
        try {
            if (L_.error) std::rethrow_exception(L_.error);
        } catch (const std::exception& e) {
            why = concat(" (", e.what(), ")");
        }
        const ChuteSolution& s = sh_.s;
        throw NoConvergence(concat("chute: sampling between nodes ", i_, " and ", i_ + 1, " (eta = ",
                                   s.y.back() - s.y[i_ + 1], " to ", s.y.back() - s.y[i_], " m): ", what, why,
                                   "; no sample returned"),
                            0, 0.0);
    }

    // How far the shot from x lands from node i+1: ln s(y_{i+1}) - ln s_{i+1}, or relative in s
    // from the centre. A shot that fails (T beyond a's range, or s -> 0 as p -> -inf) counts as
    // +inf or -inf by the sign of its last slope (of its last s from the centre).
    double miss(double x) {
        x_ = x;
        end_ = start();
        const ChuteSolution& s = sh_.s;
        if (shoot(end_, s.y[i_ + 1]) != GSL_SUCCESS) return end_[log_ ? 1 : 0] > 0 ? HUGE_VAL : -HUGE_VAL;
        return log_ ? end_[0] - std::log(s.s[i_ + 1]) : (end_[0] - s.s[i_ + 1]) / s.s[i_ + 1];
    }

    // The start x with a miss of 0: secant steps, at most doubling, until the misses bracket it,
    // then regula falsi (Illinois). The miss increases with x (a steeper start lands higher).
    void aim(double x0) {
        const double tol = 1e-12;
        double a = x0, fa = miss(a);
        if (std::fabs(fa) <= tol) return;
        double b = a - std::copysign(1e-3 * scale_[1], fa), fb = miss(b);
        for (int k = 0; k < 80 && !(fa * fb < 0); ++k) {
            if (std::fabs(fb) <= tol) return;
            const double far = b + 2 * (b - a);
            const double sec = std::isfinite(fa) && std::isfinite(fb) && fa != fb ? b - fb * (b - a) / (fb - fa) : far;
            a = b, fa = fb;
            b = std::clamp(sec, std::min(a, far), std::max(a, far));
            if (b == a) b = far;
            fb = miss(b);
        }
        if (!(fa * fb < 0)) fail("no start slope brackets the far node's s");
        for (int k = 0, side = 0; k < 200; ++k) {
            const double c = std::isfinite(fa) && std::isfinite(fb) ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
            const double fc = miss(c);
            if (std::fabs(fc) <= tol) return;
            if ((fc < 0) == (fa < 0)) {
                a = c, fa = fc;
                if (side == -1) fb /= 2;
                side = -1;
            } else {
                b = c, fb = fc;
                if (side == 1) fa /= 2;
                side = 1;
            }
            if (std::fabs(b - a) <= 1e-15 * std::max(std::fabs(a), std::fabs(b))) break;
        }
        if (!(std::fabs(miss(x_)) <= 1e3 * tol)) fail("the shot from one node does not meet the other's s");
    }

    const Shared& sh_;
    Local L_;
    std::size_t i_;
    bool log_;
    std::array<double, 4> scale_{}, end_{};
    double x_ = 0;
};

}  // namespace

std::vector<ChuteSample> sample(const ChuteProblem& problem, const ChuteSolution& s, const std::vector<double>& eta) {
    const GslErrorsOff gsl_errors_off;  // ErrorHandlers.hpp
    // With a given a0 the solve found nu_c: between the nodes the problem is the paper's at that
    // nu_c (a0 = a/L_c to rounding), and nu(a, T) takes the solution's a0 either way.
    ChuteProblem q;
    if (problem.a0_given()) {
        q = problem;
        q.chute.closure = ChuteClosure::NuCenter;
        q.chute.nu_center = s.nu_center;
    }
    const ChuteProblem& p = problem.a0_given() ? q : problem;
    const Shared sh{p, s, p.closure_model(), p.shear_closure(), std::max(std::fabs(s.S.back()), 1e-300),
                    std::max(std::fabs(s.u_minus_us.front()), 1e-300), *std::max_element(s.T.begin(), s.T.end())};
    const double b = s.y.back();
    const std::size_t n = s.y.size();
    std::vector<ChuteSample> out;
    std::unique_ptr<Interval> cur;  // the last interval shot, reused while the samples stay in it
    std::size_t cur_i = n;
    for (double e : eta) {
        if (!(e >= 0 && e <= b))
            throw BadInput("eta", concat(e, " m"), concat("[0, ", b, "] m, the channel from the wall (0) to the centre"));
        const double y = b - e;
        const auto it = std::upper_bound(s.y.begin(), s.y.end(), y);
        const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - s.y.begin() - 1, 0), n - 2);
        if (y == s.y[i] || y == s.y[i + 1]) {  // at a node: its values
            const std::size_t j = y == s.y[i] ? i : i + 1;
            out.push_back({e, s.u_minus_us[j], s.T[j], sh.model.nu_of_a(s.a, s.T[j], s.a0, p.chute.nu_center, s.nu[j]).nu});
            continue;
        }
        if (std::max(s.T[i], s.T[i + 1]) <= 1e-12 * sh.T_max) {
            const auto [sv, u] = deep_core(s, i, (y - s.y[i]) / (s.y[i + 1] - s.y[i]));
            out.push_back({e, u, sv * sv, sh.model.nu_of_a(s.a, sv * sv, s.a0, p.chute.nu_center, s.nu[i]).nu});
            continue;
        }
        if (i != cur_i) cur = std::make_unique<Interval>(sh, i), cur_i = i;
        const auto [sv, u] = cur->at(y);
        const double T = sv * sv;
        out.push_back({e, u, T, sh.model.nu_of_a(s.a, T, s.a0, p.chute.nu_center, cur->nu_guess()).nu});
    }
    return out;
}

}  // namespace granflow::solvers
