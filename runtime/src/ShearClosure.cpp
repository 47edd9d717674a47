#include "granflow/ShearClosure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "granflow/Error.hpp"
#include "granflow/ExactCoefficients.hpp"

namespace granflow {

ShearClosure::ShearClosure(double A, double D, std::optional<FullAverageTable::Slice> s)
    : A_(A), D_(D), full_(std::move(s)) {
    if (!(A > 0 && D > 0 && std::isfinite(A) && std::isfinite(D)))
        throw make_error("ShearClosure: A = ", A, " and D = ", D, " must be positive and finite");
    if (full_) sin_phi_ = std::sin(full_->phi_deg() * std::numbers::pi / 180);
}

ShearClosure ShearClosure::first_order(double A, double D) { return ShearClosure(A, D, std::nullopt); }

ShearClosure ShearClosure::full(FullAverageTable::Slice slice, double A, double D) {
    return ShearClosure(A, D, std::move(slice));
}

double ShearClosure::yield_ratio() const { return full_ ? sin_phi_ : std::numeric_limits<double>::infinity(); }

namespace {

// dH_xy/dm at m >= 0 by a central difference on the slice (H odd in m): of H_xy below m = 1, of
// the yield deficit above (where H_xy's digits sit in the deficit). Relative error ~1e-8 (the
// step's square), enough for Newton's Jacobian and for the inverse's steps, which a bracket
// safeguards.
double slope(const FullAverageTable::Slice& sl, double m) {
    const double dm = 1e-4 * std::max(m, 1.0);
    if (m < 1) {
        const double lo = m - dm, Hlo = lo >= 0 ? sl.at(lo).H_xy : -sl.at(-lo).H_xy;
        return (sl.at(m + dm).H_xy - Hlo) / (2 * dm);
    }
    return (sl.at(m - dm).yield_deficit - sl.at(m + dm).yield_deficit) / (2 * dm);
}

}  // namespace

ShearPoint ShearClosure::full_at_m(double m, const FullAverageValues& v) const {
    return full_point(m, v, slope(*full_, std::fabs(m)));
}

ShearPoint ShearClosure::full_point(double m, const FullAverageValues& v, double dH_dm) const {
    const double am = std::fabs(m), sg = m < 0 ? -1.0 : 1.0;
    ShearPoint p;
    p.m = m;
    p.h = sg * v.H_xy;
    p.B = v.E_Delta - 4 * v.H_xy * am;  // even in m
    // dB/dm = dE_Delta/dm - 4 H - 4 m H' with dE_Delta/dm = 2 H (g_xy = dDelta/de_xy, Euler), so
    // dB/dh = -2 H/H' - 4 m (odd in h).
    p.dm_dh = 1 / dH_dm;
    p.dB_dh = sg * (-2 * v.H_xy * p.dm_dh - 4 * am);
    return p;
}

ShearPoint ShearClosure::at_m(double m) const {
    if (!full_) return {2 * A_ * m, m, D_ - 4 * A_ * m * m, -4 * m, 1 / (2 * A_)};
    return full_at_m(m, full_->at(std::fabs(m)));
}

// The inverse of deficit(m) = sin(phi) - |h| by Newton in y = asinh(m) on ln(deficit), which is
// nearly linear in y both at small m and near yield; bracketed, so a poor guess cannot escape.
// A step below 1e-13 relative in y (m to ~1e-13, the deficit to 2e-13: below the table's 1e-10)
// ends it, with the point built from that iterate's own values and slope: a warm start that is
// already the root costs one lookup and one slope.
ShearPoint ShearClosure::full_at_ratio(double h, double m_guess) const {
    const double ah = std::fabs(h), t = sin_phi_ - ah, s = sin_phi_;
    if (ah == 0) return full_at_m(0.0, full_->at(0.0));
    const double target = std::log(t);
    double y = std::asinh(std::fabs(m_guess));
    if (!(m_guess != 0 && std::isfinite(y))) {
        const double mu2 = 0.25 * s * (1 + s * s) / t - 1;  // the rigid-plastic limit
        y = std::asinh(std::max(ah / (2 * A_), std::sqrt(std::max(mu2, 0.0)) / s));
    }
    double lo = 0, hi = std::numeric_limits<double>::infinity();
    ShearPoint p;
    for (int it = 0; it < 100; ++it) {
        const double m = std::sinh(y);
        const FullAverageValues v = full_->at(m);
        const double f = std::log(v.yield_deficit) - target, dH = slope(*full_, m);  // f decreasing in y
        p = full_point(m, v, dH);
        if (f == 0) break;
        (f > 0 ? lo : hi) = y;
        double next = y + f * v.yield_deficit / (dH * std::cosh(y));
        if (!(next > lo && next < hi)) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2 * y + 1;
        const bool done = std::fabs(next - y) <= 1e-13 * std::max(1.0, y) || (std::isfinite(hi) && hi - lo <= 1e-15 * hi);
        if (done) break;
        y = next;
    }
    if (h < 0) p.h = -p.h, p.m = -p.m, p.dB_dh = -p.dB_dh;  // dm/dh is even
    return p;
}

ShearPoint ShearClosure::at_ratio(double h, double m_guess) const {
    if (!full_) return {h, h / (2 * A_), D_ - h * h / A_, -2 * h / A_, 1 / (2 * A_)};
    if (!(std::fabs(h) < sin_phi_))
        throw BadInput("h", h, concat("(-sin(phi), sin(phi)) = (", -sin_phi_, ", ", sin_phi_, ")"),
                       "the stress ratio |sigma_xy|/a of the full average stays below the yield value sin(phi)");
    return full_at_ratio(h, m_guess);
}

void ShearClosure::at_ratio(std::span<const double> h, std::span<ShearPoint> out) const {
    if (h.size() != out.size()) throw make_error("ShearClosure::at_ratio: ", h.size(), " ratios but ", out.size(), " outputs");
    for (std::size_t i = 0; i < h.size(); ++i) out[i] = at_ratio(h[i], out[i].m);
}

double ShearClosure::simple_shear_m() const {
    if (!full_) return 0.5 * std::sqrt(D_ / A_);
    detail::ensure_gsl_errors_off();
    // B(0) = D > 0 and B ~ -2 m sin(phi) for large m: bracket, then Brent.
    double hi = 1;
    while (at_m(hi).B > 0) hi *= 2;
    auto B = [](double m, void* self) { return static_cast<const ShearClosure*>(self)->at_m(m).B; };
    gsl_function F{B, const_cast<ShearClosure*>(this)};
    gsl_root_fsolver* r = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver_set(r, &F, hi == 1 ? 0.0 : 0.5 * hi, hi);
    double m = 0;
    for (int it = 0; it < 200; ++it) {
        gsl_root_fsolver_iterate(r);
        m = gsl_root_fsolver_root(r);
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(r), gsl_root_fsolver_x_upper(r), 0, 1e-14) != GSL_CONTINUE)
            break;
    }
    gsl_root_fsolver_free(r);
    return m;
}

}  // namespace granflow
