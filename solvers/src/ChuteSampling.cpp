// The chute's solution between the nodes: on each interval, the two-point problem of the ODEs
// (4.6)-(4.7) between the two nodes' values, solved by shooting (GSL rk8pd). Its error is the
// nodes', not an interpolant's: a polynomial through the nodes, even one with the slopes and
// curvatures the equations give, misses by O(h^6) f^(6), which in the heated wall layer of the
// full average (T varying over 0.1-1 d, nodes 0.05-0.1 d apart at 101 points) is 1e-7.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "ChuteGrid.hpp"
#include "ChuteResidual.hpp"
#include "granflow/Error.hpp"
#include "granflow/solvers/ChuteSolver.hpp"

namespace granflow::solvers {

namespace {

// What the right-hand side needs: the closures at the run's a and a0, and the last nu and m as
// the next Newton guesses.
struct Local {
    const ChuteProblem& p;
    const Model& model;
    const ShearClosure& closure;
    double a, a0, nu, m;
};

// z = (s [m/s], q = w s' [m/s], S [Pa], u - u_s [m/s]) in y [m], w = kappa/beta [-]:
//     s' = q/w,   q' = beta s B/(2 A d^2)  (4.6),   S' = g rho_s nu  (4.7),   u' = -2 beta s m/d,
// with nu from a(nu, s^2) = a (2.47), and m, B the closure's at h = S/a. Errors (T beyond what a
// can hold, S/a beyond yield) come back as GSL_EBADFUNC, not as exceptions through GSL's frames.
int rhs(double, const double z[], double dz[], void* data) {
    Local& L = *static_cast<Local*>(data);
    try {
        const ChuteProblem& p = L.p;
        L.nu = L.model.nu_of_a(L.a, z[0] * z[0], L.a0, p.chute.nu_center, L.nu).nu;
        const ShearPoint c = L.closure.at_ratio(z[2] / L.a, L.m);
        L.m = c.m;
        const chute::Mode md = chute::mode(L.model, L.nu);
        const double d = p.material.d;
        dz[0] = z[1] / md.w;
        dz[1] = md.beta * z[0] * c.B / (2 * p.coefficients.A * d * d);
        dz[2] = p.chute.g * p.material.rho_s * L.nu;
        dz[3] = -2 * md.beta * z[0] * c.m / d;
        return std::isfinite(dz[0] + dz[1] + dz[3]) ? GSL_SUCCESS : GSL_EBADFUNC;
    } catch (const Error&) {
        return GSL_EBADFUNC;
    }
}

using Driver = std::unique_ptr<gsl_odeiv2_driver, decltype(&gsl_odeiv2_driver_free)>;

// One interval [y_i, y_{i+1}] of s: the shot's start at node i and where it lands.
class Interval {
public:
    Interval(const ChuteProblem& p, const Model& m, const ShearClosure& sc, const ChuteSolution& s, std::size_t i)
        : L_{p, m, sc, s.a, s.a / lc(p), s.nu[i], s.m.size() == s.y.size() ? s.m[i] : 0.0}, s_(s), i_(i) {
        const double Smax = std::max(std::fabs(s.S.back()), 1e-300);
        double smax = 0;
        for (double v : s.s) smax = std::max(smax, v);
        const double h = s.y[i + 1] - s.y[i], w = chute::mode(m, s.nu[i]).w;
        // Error control per component against these scales, 1e-13 of each (the nodes' floor).
        scale_ = {smax, w * smax / h, Smax, std::max(std::fabs(s.u_minus_us.front()), 1e-300)};
        const std::size_t n = s.y.size(), k = std::min<std::size_t>(6, n);
        const std::size_t j0 = std::min(i >= 2 ? i - 2 : 0, n - k);
        q_ = w * chute::node_slope(s.y, s.s, i, j0, k);  // the start: the quintic's slope, O(h^5)
        aim();
    }

    // z at y in [y_i, y_{i+1}]; u carries the linear share of its defect at y_{i+1} (the nodes'
    // error, as the shot's s meets s_{i+1}), so that both ends are the nodes' values.
    std::array<double, 4> at(double y) {
        std::array<double, 4> z = start();
        if (y > s_.y[i_]) integrate(z, y);
        const double t = (y - s_.y[i_]) / (s_.y[i_ + 1] - s_.y[i_]);
        z[3] += t * (s_.u_minus_us[i_ + 1] - end_[3]);
        return z;
    }
    double nu_guess() const { return L_.nu; }

private:
    static double lc(const ChuteProblem& p) {
        return std::log((p.material.nu_inf - p.material.nu0) / (p.material.nu_inf - p.chute.nu_center));
    }
    std::array<double, 4> start() const { return {s_.s[i_], q_, s_.S[i_], s_.u_minus_us[i_]}; }

    void integrate(std::array<double, 4>& z, double y) {
        gsl_odeiv2_system sys{rhs, nullptr, 4, &L_};
        const double h = s_.y[i_ + 1] - s_.y[i_];
        Driver d(gsl_odeiv2_driver_alloc_scaled_new(&sys, gsl_odeiv2_step_rk8pd, h / 8, 1e-13, 0, 0, 0, scale_.data()),
                 &gsl_odeiv2_driver_free);
        L_.nu = s_.nu[i_];
        L_.m = s_.m.size() == s_.y.size() ? s_.m[i_] : 0.0;
        double x = s_.y[i_];
        const int status = gsl_odeiv2_driver_apply(d.get(), &x, y, z.data());
        if (status != GSL_SUCCESS)
            throw NoConvergence(concat("chute: sampling between nodes ", i_, " and ", i_ + 1, " (eta = ",
                                       s_.y.back() - s_.y[i_ + 1], " to ", s_.y.back() - s_.y[i_],
                                       " m): the ODE integration failed (GSL status ", status, ", ",
                                       gsl_strerror(status), "); no sample returned"),
                                0, 0.0);
    }

    // The secant iteration on q_i for s(y_{i+1}) = s_{i+1}: nearly linear over one interval, it
    // takes 3-4 shots.
    void aim() {
        const double target = s_.s[i_ + 1], tol = 1e-14 * scale_[0];
        auto miss = [&](double q) {
            q_ = q;
            end_ = start();
            integrate(end_, s_.y[i_ + 1]);
            return end_[0] - target;
        };
        double q0 = q_, f0 = miss(q0), q1 = q0 + 1e-6 * scale_[1];
        for (int k = 0; k < 30 && std::fabs(f0) > tol; ++k) {
            const double f1 = miss(q1);
            if (std::fabs(f1) <= tol) return;
            if (f1 == f0) break;
            const double q2 = q1 - f1 * (q1 - q0) / (f1 - f0);
            q0 = q1, f0 = f1, q1 = q2;
        }
        if (std::fabs(end_[0] - target) > tol)
            throw NoConvergence(concat("chute: sampling between nodes ", i_, " and ", i_ + 1,
                                       ": the shot from one node misses the other's s by ", end_[0] - target,
                                       " m/s; no sample returned"),
                                30, std::fabs(end_[0] - target) / scale_[0]);
    }

    Local L_;
    const ChuteSolution& s_;
    std::size_t i_;
    std::array<double, 4> scale_{}, end_{};
    double q_ = 0;
};

}  // namespace

std::vector<ChuteSample> sample(const ChuteProblem& p, const ChuteSolution& s, const std::vector<double>& eta) {
    const Model m = p.closure_model();
    const ShearClosure sc = p.shear_closure();
    const double b = s.y.back();
    const std::size_t n = s.y.size();
    const double a0 = s.a / std::log((p.material.nu_inf - p.material.nu0) / (p.material.nu_inf - p.chute.nu_center));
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
            out.push_back({e, s.u_minus_us[j], s.T[j], m.nu_of_a(s.a, s.T[j], a0, p.chute.nu_center, s.nu[j]).nu});
            continue;
        }
        if (i != cur_i) cur = std::make_unique<Interval>(p, m, sc, s, i), cur_i = i;
        const auto z = cur->at(y);
        const double T = z[0] * z[0];
        out.push_back({e, z[3], T, m.nu_of_a(s.a, T, a0, p.chute.nu_center, cur->nu_guess()).nu});
    }
    return out;
}

}  // namespace granflow::solvers
