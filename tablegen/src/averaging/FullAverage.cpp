#include "granflow/base/ErrorHandlers.hpp"
#include "granflow/averaging/FullAverage.hpp"

#include <cubature.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_sf_erf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/model/FrictionAngle.hpp"
#include "granflow/model/PlasticLaw.hpp"
#include "granflow/numerics/Roots.hpp"
#include "Parallel.hpp"
#include "Random.hpp"

namespace granflow::tablegen {

namespace {

constexpr double kPi = std::numbers::pi;
const double kSqrt2Pi = std::sqrt(2.0 * kPi);
const double kNormal3 = std::pow(2.0 * kPi, -1.5);  // the standard normal density at 0 in R^3
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr unsigned kNc = 6;  // H_xx, H_yy, H_xy, E_Delta, gamma/(a eps), sin(phi) - H_xy
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInf = std::numeric_limits<double>::infinity();

// exp(-x/2) for x >= 0, 0 where it underflows: glibc's exp takes a slow path (errno, the
// underflow handler) there, which was 7% of the cubature's time at large m.
inline double half_gauss(double x) { return x < 1400.0 ? std::exp(-0.5 * x) : 0.0; }

// ---------------------------------------------------------------- graded coordinates

// One piece [a, b] of a coordinate, mapped from v in [0, 1] and graded toward one end by sinh
// (toward = -1: a, +1: b, 0: uniform): near that end the spacing is alpha * width per unit v.
// `end` says what lies at the graded end: nothing, the mean's direction, or its antipode.
enum class End { None, Peak, Antipode };
struct Piece {
    double a = 0, b = 0, alpha = 0;
    int toward = 0;
    End end = End::None;
};

Piece graded(double a, double b, int toward, double width, End end) {
    const double L = b - a;
    if (toward == 0 || !(width < L)) return {a, b, 0, toward, end};
    return {a, b, std::asinh(L / width), toward, end};
}

// x(v), dx/dv, and x minus the graded end, exactly (not as a difference of rounded numbers).
struct Mapped {
    double x, dx, from_end;
};
Mapped map(const Piece& p, double v) {
    const double L = p.b - p.a;
    if (p.alpha == 0) {
        const double y = p.toward > 0 ? L * (1.0 - v) : L * v;
        return {p.toward > 0 ? p.b - y : p.a + y, L, p.toward > 0 ? -y : y};
    }
    const double s = std::sinh(p.alpha), w = p.toward < 0 ? v : 1.0 - v;
    const double y = L * std::sinh(p.alpha * w) / s, dx = L * p.alpha * std::cosh(p.alpha * w) / s;
    return p.toward < 0 ? Mapped{p.a + y, dx, y} : Mapped{p.b - y, dx, -y};
}

// The pieces of [lo, hi] for features at `knots` (position, width, what; width = inf: none).
// Each interval between neighbouring knots is graded toward the feature at each end; an
// interval with one at both ends is split at its middle.
struct Knot {
    double at, width;
    End what = End::None;
};
std::vector<Piece> pieces(std::vector<Knot> knots) {
    std::sort(knots.begin(), knots.end(), [](const Knot& x, const Knot& y) { return x.at < y.at; });
    std::vector<Piece> out;
    for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
        const Knot &l = knots[i], &r = knots[i + 1];
        if (!(r.at > l.at)) continue;
        const bool fl = std::isfinite(l.width), fr = std::isfinite(r.width);
        if (fl && fr) {
            const double mid = 0.5 * (l.at + r.at);
            out.push_back(graded(l.at, mid, -1, l.width, l.what));
            out.push_back(graded(mid, r.at, +1, r.width, r.what));
        } else if (fl || fr) {
            out.push_back(fl ? graded(l.at, r.at, -1, l.width, l.what) : graded(l.at, r.at, +1, r.width, r.what));
        } else {
            out.push_back(graded(l.at, r.at, -1, kInf, l.what));
        }
    }
    return out;
}

// ---------------------------------------------------------------- the sphere integral

// The hemisphere u.p >= 0 about the bulk axis p = +-(1, 1, 0)/sqrt2 (the side holding the mean):
// u = sin(beta) p + cos(beta)(cos(psi) q1 + sin(psi) q2), dOmega = cos(beta) dbeta dpsi. The
// mean's direction is at (beta_m, psi_m), its antipode at (-beta_m, psi_m + pi).
struct Sphere {
    double inv_e2 = 0, M = 0, beta_m = 0, psi_m = 0;
    double sign_p = 1;                            // p = sign_p (1, 1, 0)/sqrt2
    double cb_m = 1, sb_m = 0, cp_m = 1, sp_m = 0;  // cos, sin of beta_m and psi_m, from the mean itself
    // A mean along e_xy alone: H_xx = H_yy = 0 by symmetry (docs/full-average.md §1) and
    // E_Delta = gamma/(a eps) + 2 H_xy m, so only H_xy, the dissipation and the deficit are integrated.
    bool shear_only = false;
    double m[3] = {0, 0, 0};
    double scale[kNc] = {1, 1, 1, 1, 1, 1};  // each component is integrated divided by its scale
    Piece beta, psi;                    // the box being integrated
    std::size_t evaluations = 0;
};

// Knots of the latitude beta in [0, pi/2] and the azimuth psi: the ridge of g at the equator
// (width sin(phi)), and the mean's direction (angular width 1/M), and its antipode.
void box_pieces(Sphere& S, std::vector<Piece>& beta, std::vector<Piece>& psi) {
    const double s = std::sqrt(S.inv_e2), wp = S.M > 0 ? 1.0 / S.M : kInf;
    // The mean along p = (1, 1, 0)/sqrt2, q1 = (1, -1, 0)/sqrt2 and q2 = (0, 0, 1).
    const double mp = kInvSqrt2 * (S.m[0] + S.m[1]), m1 = kInvSqrt2 * (S.m[0] - S.m[1]), m2 = S.m[2];
    if (mp < 0) S.sign_p = -1;
    S.beta_m = S.M > 0 ? std::atan2(std::fabs(mp), std::hypot(m1, m2)) : 0.0;
    S.psi_m = S.M > 0 ? std::atan2(m2, m1) : 0.0;
    const double h12 = std::hypot(m1, m2), hm = std::hypot(h12, mp);
    if (hm > 0) S.cb_m = h12 / hm, S.sb_m = std::fabs(mp) / hm;
    if (h12 > 0) S.cp_m = m1 / h12, S.sp_m = m2 / h12;
    const double bm = S.beta_m;
    // Beyond kReach widths of the mean's direction the weight is below e^{-kReach^2/2}: a knot
    // there ends the graded piece, so that its sinh grading spans the peak and not the empty
    // rest of the quarter (at m = 1000 that took 257 x 257 points a box), and the tail beyond
    // converges on the first levels.
    constexpr double kReach = 12;
    std::vector<Knot> kb{{0, s}, {0.5 * kPi, kInf}};
    auto reach = [](std::vector<Knot>& k, double at, double lo, double hi) {
        if (at > lo && at < hi) k.push_back({at, kInf});
    };
    if (wp < 0.5 * kPi) {
        if (bm < 2 * wp) {
            kb[0].width = std::min(s, wp);
            reach(kb, bm + kReach * wp, 0, 0.5 * kPi);
        } else if (0.5 * kPi - bm < 2 * wp) {
            kb[1] = {0.5 * kPi, wp};
            reach(kb, bm - kReach * wp, 0, 0.5 * kPi);
        } else {
            kb.push_back({bm, wp, End::Peak});
            reach(kb, bm - kReach * wp, 0, bm), reach(kb, bm + kReach * wp, bm, 0.5 * kPi);
        }
    }
    beta = pieces(kb);
    // Quarters of the azimuth always: Clenshaw-Curtis on a whole period samples too few angles
    // on its first levels and can agree with itself falsely (it did, at m = 0).
    const double wpsi = wp / std::max(std::cos(bm), wp), pm = S.psi_m;
    const double w = wpsi < 0.5 * kPi ? wpsi : kInf;
    std::vector<Knot> kp{{pm, w, End::Peak},
                         {pm + 0.5 * kPi, kInf},
                         {pm + kPi, w, End::Antipode},
                         {pm + 1.5 * kPi, kInf},
                         {pm + 2 * kPi, w, End::Peak}};
    if (kReach * w < 0.5 * kPi)
        for (double at : {pm, pm + kPi, pm + 2 * kPi})
            reach(kp, at - kReach * w, pm, pm + 2 * kPi), reach(kp, at + kReach * w, pm, pm + 2 * kPi);
    psi = pieces(kp);
}

// t = u.m and M^2 - t^2 = |u x m|^2 from the haversines of the angles to the mean's direction
// (h) and to its antipode (h' = 1 - h), each from offsets that are exact where it is small: from
// u itself, M^2 - t^2 would carry an absolute error of ~M eps... M^2 eps in the exponent.
void shift_parts(const Sphere& S, const Mapped& b, const Mapped& ps, double& t, double& perp2) {
    const double db = S.beta.end == End::Peak ? b.from_end : b.x - S.beta_m;
    const double dp = S.psi.end == End::Peak ? ps.from_end : ps.x - S.psi_m;
    const double dpa = S.psi.end == End::Antipode ? ps.from_end : ps.x - S.psi_m - kPi;
    const double cc = std::cos(b.x) * std::cos(S.beta_m);
    const double s1 = std::sin(0.5 * db), s2 = std::sin(0.5 * dp), s3 = std::sin(0.5 * (b.x + S.beta_m)),
                 s4 = std::sin(0.5 * dpa);
    const double h = s1 * s1 + cc * s2 * s2, ha = s3 * s3 + cc * s4 * s4;
    t = S.M * (ha - h);
    perp2 = 4.0 * S.M * S.M * h * ha;
}

// The divergence of g, g_xx,xx + g_yy,yy + 2 g_xy,xy, at a unit u (homogeneous of degree -1):
// with k = e_xx + e_yy, g1 = e_xx - e_yy, g2 = 2 e_xy and Delta^2 = k^2 + s^2 (g1^2 + g2^2),
//   div g = s^2 [6 k^2 + (2 + 4 s^2) g1^2 + (2 + 2 s^2) g2^2] / Delta^3 >= 0,
// summed so that nothing cancels (docs/full-average.md §2). By Stein's lemma, the fluctuation
// dissipation E[g(m + z):z] = E[div g(m + z)].
// The modes of a strain rate: k = e_xx + e_yy, g1 = e_xx - e_yy, g2 = 2 e_xy.
struct Modes {
    double k, g1, g2;
};

double divergence(const Modes& e, double delta, double s2) {
    const double k = e.k, g1 = e.g1, g2 = e.g2;
    return s2 * (6.0 * k * k + (2.0 + 4.0 * s2) * g1 * g1 + (2.0 + 2.0 * s2) * g2 * g2) / (delta * delta * delta);
}

// The folded integrand of sin(phi) - H_xy = E[s - g_xy(x)], s = sin(phi): at u and -u,
// (s - g_xy(u)) K_2(t) + (s + g_xy(u)) K_2(-t), each term >= 0 since |g_xy| <= s. The smaller
// factor is s (k^2 + s^2 g1^2) / (Delta (Delta + s |g2|)) (Delta^2 - s^2 g2^2 = k^2 + s^2 g1^2),
// the other 2s minus it: no cancellation. K_2(|t|) = e^{-perp2/2} (1 + t^2) sqrt(2 pi) Phi(|t|)
// + |t| e^{-M^2/2}; K_2(-|t|) = e^{-M^2/2} [(1 + t^2)/h(|t|) - |t|] with GSL's hazard function h
// (the inverse Mills ratio), whose bracket cancels only where e^{-M^2/2} makes it negligible.
double shear_deficit(const Modes& e, double delta, double s2, double t, double perp2, double M) {
    const double s = std::sqrt(s2), k = e.k, g1 = e.g1, g2 = e.g2;
    const double small = s * (k * k + s2 * g1 * g1) / (delta * (delta + s * std::fabs(g2)));
    const double minus = g2 >= 0 ? small : 2.0 * s - small, plus = g2 >= 0 ? 2.0 * s - small : small;
    const double at = std::fabs(t), t2 = t * t, w0 = half_gauss(M * M);
    const double k_pos = half_gauss(std::max(0.0, perp2)) * (1.0 + t2) * kSqrt2Pi * 0.5 *
                             std::erfc(-at * kInvSqrt2) + at * w0;
    const double k_neg = w0 > 0 ? w0 * std::max(0.0, (1.0 + t2) / gsl_sf_hazard(at) - at) : 0.0;
    return t >= 0 ? minus * k_pos + plus * k_neg : minus * k_neg + plus * k_pos;
}

// cos and sin of a coordinate: by angle addition from the exact cos and sin of the knot a piece
// is graded toward (the mean's direction, its antipode, or 0) and the exact offset from it, so
// that the modes that vanish at the mean's direction keep their relative accuracy there.
void cos_sin(const Piece& p, const Mapped& x, double c0, double s0, double& c, double& s) {
    if (p.end == End::None) {
        c = std::cos(x.x), s = std::sin(x.x);
        return;
    }
    const double cy = std::cos(x.from_end), sy = std::sin(x.from_end), sign = p.end == End::Antipode ? -1.0 : 1.0;
    c = sign * (c0 * cy - s0 * sy), s = sign * (s0 * cy + c0 * sy);
}

int sphere_integrand(unsigned, std::size_t npt, const double* v, void* data, unsigned, double* f) {
    auto& S = *static_cast<Sphere*>(data);
    const double s2 = S.inv_e2;
    for (std::size_t i = 0; i < npt; ++i, f += kNc) {
        const Mapped b = map(S.beta, v[2 * i]), ps = map(S.psi, v[2 * i + 1]);
        double cb, sb, cp, sp;
        cos_sin(S.beta, b, S.cb_m, S.sb_m, cb, sb);
        cos_sin(S.psi, ps, S.cp_m, S.sp_m, cp, sp);
        // u = sin(beta) p + cos(beta)(cos(psi) q1 + sin(psi) q2), and p, q1, q2 are the directions
        // of k, g1 and g2 (of lengths sqrt2, sqrt2, 2).
        const Modes e{std::numbers::sqrt2 * S.sign_p * sb, std::numbers::sqrt2 * cb * cp, 2.0 * cb * sp};
        const double delta = std::sqrt(e.k * e.k + s2 * (e.g1 * e.g1 + e.g2 * e.g2)), r_delta = 1.0 / delta;
        const double mean = e.k * r_delta, diff = s2 * e.g1 * r_delta, shear = s2 * e.g2 * r_delta;
        double t, perp2;
        shift_parts(S, b, ps, t, perp2);
        const RadialParts r = radial_parts(t, perp2, S.M);
        const double w = kNormal3 * cb * b.dx * ps.dx;
        f[0] = S.shear_only ? 0.0 : w * r.odd2 * (mean + diff) / S.scale[0];
        f[1] = S.shear_only ? 0.0 : w * r.odd2 * (mean - diff) / S.scale[1];
        f[2] = w * r.odd2 * shear / S.scale[2];
        f[3] = S.scale[3] > 0 && !S.shear_only ? w * r.even3 * delta / S.scale[3] : 0.0;
        f[4] = w * r.even1 * divergence(e, delta, s2) / S.scale[4];
        f[5] = w * shear_deficit(e, delta, s2, t, perp2, S.M) / S.scale[5];
    }
    S.evaluations += npt;
    return 0;
}

// Sums pcubature over every box: val, err in the scaled components. Returns whether every
// box met its tolerance.
// l1: the sum over boxes of |value| (the size of the parts that cancel between boxes).
bool integrate_boxes(Sphere& S, const std::vector<Piece>& beta, const std::vector<Piece>& psi, double rel,
                     double abs_per_box, std::size_t budget_per_box, double* val, double* err, double* l1) {
    std::fill(val, val + kNc, 0.0), std::fill(err, err + kNc, 0.0), std::fill(l1, l1 + kNc, 0.0);
    bool met = true;
    const double lo[2] = {0, 0}, hi[2] = {1, 1};
    for (const Piece& pb : beta)
        for (const Piece& pp : psi) {
            S.beta = pb, S.psi = pp;
            double v[kNc], e[kNc];
            if (pcubature_v(kNc, sphere_integrand, &S, 2, lo, hi, budget_per_box, abs_per_box, rel, ERROR_INDIVIDUAL,
                            v, e) != 0)
                throw make_error("full average: pcubature failed (out of memory?)");
            for (unsigned c = 0; c < kNc; ++c) {
                val[c] += v[c], err[c] += e[c], l1[c] += std::fabs(v[c]);
                met = met && e[c] <= std::max(abs_per_box, rel * std::fabs(v[c]));
            }
        }
    return met;
}

FullAverage cubature_full(const FullAveragePoint& pt, const CubatureOptions& o) {
    Sphere S;
    S.inv_e2 = sin2_phi(pt.phi_deg);
    S.m[0] = pt.mean.xx, S.m[1] = pt.mean.yy, S.m[2] = pt.mean.xy;
    S.M = std::sqrt(S.m[0] * S.m[0] + S.m[1] * S.m[1] + S.m[2] * S.m[2]);
    S.shear_only = S.m[0] == 0 && S.m[1] == 0;
    std::vector<Piece> beta, psi;
    box_pieces(S, beta, psi);
    const std::size_t nbox = beta.size() * psi.size();
    // A first, coarse pass gives the size of each stress component: the sum over the boxes of
    // |its integral|, which is |H_ij| itself where the integrand has one sign (H_xy along e_xy)
    // and the size of the parts that cancel where it has not (H_xx, H_yy there vanish by
    // symmetry), but at least 1e-3 of the largest component's. The second pass integrates every component divided by its size, to an absolute
    // tolerance of rel_tol / boxes. E_Delta needs no first pass: Delta is a convex, even norm, so
    // max(D, Delta(m)) <= E_Delta <= D + Delta(m) (Jensen; the triangle inequality), D = E_Delta(0).
    double val[kNc], err[kNc], l1[kNc];
    S.scale[3] = 0;  // not integrated in the first pass
    integrate_boxes(S, beta, psi, 1e-3, 1e-8, 50000, val, err, l1);
    for (unsigned c : {4u, 5u}) S.scale[c] = val[c] > 0 ? val[c] : 1.0;  // positive: its own size
    const double l1max = std::max({l1[0], l1[1], l1[2]});
    for (unsigned c = 0; c < 3; ++c) S.scale[c] = l1max > 0 ? std::max(l1[c], 1e-3 * l1max) : 1.0;
    const StrainRate mean{S.m[0], S.m[1], S.m[2]};
    S.scale[3] = std::max(exact_coefficients(pt.phi_deg).value.D, plastic_delta(mean, S.inv_e2));
    const std::size_t used = S.evaluations;
    const std::size_t budget = o.max_evaluations > used ? (o.max_evaluations - used) / nbox : 0;
    const bool met = integrate_boxes(S, beta, psi, 0.0, o.rel_tol / static_cast<double>(nbox),
                                     std::max<std::size_t>(budget, 100), val, err, l1);
    FullAverage r;
    r.point = pt;
    r.method = Method::Cubature;
    // The rules estimate truncation only; rounding is modelled as eps sqrt(N) |value|.
    const double round = kEps * std::sqrt(static_cast<double>(S.evaluations));
    for (unsigned c = 0; c < 3; ++c) {
        r.H[c] = val[c] * S.scale[c];
        r.H_error[c] = err[c] * S.scale[c] + round * std::fabs(r.H[c]);
    }
    r.E_Delta = val[3] * S.scale[3];
    r.E_Delta_error = err[3] * S.scale[3] + round * r.E_Delta;
    r.dissipation = val[4] * S.scale[4];
    r.dissipation_error = err[4] * S.scale[4] + round * r.dissipation;
    r.H_xy_deficit = val[5] * S.scale[5];
    r.H_xy_deficit_error = err[5] * S.scale[5] + round * r.H_xy_deficit;
    if (S.shear_only) {
        r.H[0] = r.H[1] = r.H_error[0] = r.H_error[1] = 0;
        const double mxy = std::fabs(S.m[2]);
        r.E_Delta = r.dissipation + 2 * std::fabs(r.H[2]) * mxy;  // both terms >= 0
        r.E_Delta_error = r.dissipation_error + 2 * r.H_error[2] * mxy + 2 * kEps * r.E_Delta;
    }
    r.evaluations = S.evaluations;
    r.converged = met;
    return r;
}

// ---------------------------------------------------------------- Monte Carlo and Sobol

// The sampled quantities at one strain rate x = m + z (units of eps): g_xx, g_yy, g_xy, Delta,
// the dissipation Delta - g:m = g:z, and sin(phi) - g_xy.
constexpr unsigned kNs = 6;
void sample(double inv_e2, const double* m, const double* x, double* f) {
    const StrainRate e{x[0], x[1], x[2]};
    const double delta = plastic_delta(e, inv_e2);
    if (delta == 0.0) {  // x = 0: a null set
        std::fill(f, f + kNs, 0.0);
        f[5] = std::sqrt(inv_e2);
        return;
    }
    const PlasticStress g = plastic_stress(e, inv_e2);
    f[0] = g.mean + g.diff, f[1] = g.mean - g.diff, f[2] = g.shear, f[3] = delta;
    // Delta - g:m = g:(x - m) (g:x = Delta), from the fluctuation z = x - m itself: Delta and g:m
    // are both ~2 sin(phi) m, and their difference carried their rounding. (Its standard error
    // there is still of order sin(phi): Monte Carlo checks the dissipation only at moderate m.)
    const double z[3] = {x[0] - m[0], x[1] - m[1], x[2] - m[2]};
    f[4] = f[0] * z[0] + f[1] * z[1] + 2.0 * f[2] * z[2];
    // sin(phi) - g_xy without cancellation (as in shear_deficit): near yield the difference of
    // the two rounded numbers was noise, 6% off at m = 1.6e7.
    const double sn = std::sqrt(inv_e2), k = x[0] + x[1], g1 = x[0] - x[1], g2 = 2.0 * x[2];
    const double small = sn * (k * k + inv_e2 * g1 * g1) / (delta * (delta + sn * std::fabs(g2)));
    f[5] = g2 >= 0 ? small : 2.0 * sn - small;
}

using Sums = detail::Moments<kNs>;  // Welford: near yield g_xy varies by 1e-12 of itself (Random.hpp)

FullAverage from_estimates(const FullAveragePoint& pt, Method method, const double* val, const double* err,
                           std::size_t n) {
    FullAverage r;
    r.point = pt;
    r.method = method;
    for (unsigned c = 0; c < 3; ++c) r.H[c] = val[c], r.H_error[c] = err[c];
    r.E_Delta = val[3], r.E_Delta_error = err[3];
    r.dissipation = val[4], r.dissipation_error = err[4];
    r.H_xy_deficit = val[5], r.H_xy_deficit_error = err[5];
    r.evaluations = n;
    return r;
}

constexpr std::size_t kSampleBlock = 4096;

FullAverage montecarlo_full(const FullAveragePoint& pt, const MonteCarloOptions& o) {
    const double inv_e2 = sin2_phi(pt.phi_deg), m[3] = {pt.mean.xx, pt.mean.yy, pt.mean.xy};
    auto rng = detail::make_rng(stream_seed(o.seed, pt.phi_deg));
    Sums sums;
    std::vector<double> z(3 * kSampleBlock);
    detail::for_each_gaussian_block(rng.get(), o.samples, z, [&](const double* g, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            double x[3], f[kNs];
            for (int j = 0; j < 3; ++j) x[j] = m[j] + g[3 * i + j];
            sample(inv_e2, m, x, f);
            sums.add(f);
        }
    });
    double val[kNs], err[kNs];
    for (unsigned c = 0; c < kNs; ++c) val[c] = sums.mean(c), err[c] = sums.stderr_of_mean(c);
    return from_estimates(pt, Method::MonteCarlo, val, err, o.samples);
}

// Randomly shifted Sobol points: each shift is an unbiased estimate; their spread is the error.
FullAverage sobol_full(const FullAveragePoint& pt, const MonteCarloOptions& o) {
    const double inv_e2 = sin2_phi(pt.phi_deg), m[3] = {pt.mean.xx, pt.mean.yy, pt.mean.xy};
    auto rng = detail::make_rng(stream_seed(o.seed, pt.phi_deg));
    const detail::QrngPtr q = detail::make_sobol3();
    const std::size_t per = o.samples / o.shifts;
    constexpr std::size_t kBlock = 4096;
    Sums across;  // over the shifts' estimates
    std::vector<double> x(3 * kBlock);
    for (std::size_t k = 0; k < o.shifts; ++k) {
        double shift[3];
        for (double& s : shift) s = gsl_rng_uniform(rng.get());
        Sums within;
        detail::for_each_sobol_block(q.get(), shift, per, x, [&](const double* z, std::size_t n) {
            for (std::size_t i = 0; i < n; ++i) {
                double f[kNs], xi[3] = {z[3 * i] + m[0], z[3 * i + 1] + m[1], z[3 * i + 2] + m[2]};
                sample(inv_e2, m, xi, f);
                within.add(f);
            }
        });
        double est[kNs];
        for (unsigned c = 0; c < kNs; ++c) est[c] = within.mean(c);
        across.add(est);
    }
    double val[kNs], err[kNs];
    for (unsigned c = 0; c < kNs; ++c) val[c] = across.mean(c), err[c] = across.stderr_of_mean(c);
    return from_estimates(pt, Method::Sobol, val, err, per * o.shifts);
}

void check_points(std::span<const FullAveragePoint> points) {
    for (const auto& p : points) {
        check_phi(p.phi_deg);
        const double c[3] = {p.mean.xx, p.mean.yy, p.mean.xy};
        const char* key[3] = {"mean_xx", "mean_yy", "mean_xy"};
        for (int j = 0; j < 3; ++j)
            if (!(std::fabs(c[j]) <= 1e8))
                throw BadInput(key[j], c[j], "[-1e8, 1e8]", "in units of eps; the mean strain rate must be finite");
    }
}

}  // namespace

RadialParts radial_parts(double t, double perp2, double M) {
    const double w = half_gauss(std::max(0.0, perp2)), w0 = half_gauss(M * M), t2 = t * t;
    const double erf_term = kSqrt2Pi * std::erf(t * kInvSqrt2) * w;  // odd in t, same sign as t
    return {(1.0 + t2) * erf_term + 2.0 * t * w0, (t2 + 3.0) * t * erf_term + 2.0 * (t2 + 2.0) * w0,
            t * erf_term + 2.0 * w0};
}

std::vector<FullAverage> full_average(std::span<const FullAveragePoint> points, Method method,
                                      const EstimateOptions& options) {
    if (method == Method::Exact)
        throw BadInput("method", "'exact'", "cubature, montecarlo, sobol", "the full average has no closed form");
    check_points(points);
    if (method == Method::Cubature) validate(options.cubature);
    else validate(options.montecarlo, method);
    const GslErrorsOff gsl_errors_off;  // ErrorHandlers.hpp
    std::vector<FullAverage> out(points.size());
    detail::parallel_for(points.size(), options.threads, options.progress, [&](std::size_t i) {
        const FullAveragePoint& p = points[i];
        if (method == Method::Cubature) {
            out[i] = cubature_full(p, options.cubature);
        } else {
            out[i] = method == Method::MonteCarlo ? montecarlo_full(p, options.montecarlo)
                                                  : sobol_full(p, options.montecarlo);
        }
    });
    return out;
}

}  // namespace granflow::tablegen

namespace granflow::tablegen {

namespace {

struct BalanceWork {
    double phi;
    CubatureOptions o;
    std::size_t evaluations = 0;
    FullAverage last;
};

double balance_residual(double m, void* data) {
    auto& w = *static_cast<BalanceWork*>(data);
    w.last = cubature_full({w.phi, {0, 0, m}}, w.o);
    w.evaluations += w.last.evaluations;
    return 2.0 * w.last.H[2] * m - w.last.dissipation;  // production - fluctuation dissipation
}

ShearBalance balance_one(double phi, const CubatureOptions& o) {
    BalanceWork w{phi, o, 0, {}};
    double lo = 1e-3, hi = 1e3;
    numerics::BrentRoot root;
    try {
        root = numerics::brent([&w](double m) { return balance_residual(m, &w); }, lo, hi, {1e-14, 200}, {},
                               "shear_balance: 2 H_xy m - gamma/(a eps)");
    } catch (const Error& e) {
        throw make_error(e.what(), " at phi_deg = ", phi);
    }
    const double m = root.root;
    lo = root.lower, hi = root.upper;
    // At the root: the residual's error bound over its slope bounds the root's error, and H's
    // slope carries that into the stress ratio.
    const FullAverage at = cubature_full({phi, {0, 0, m}}, o);
    const double h = 1e-5 * m;
    const double f_hi = balance_residual(m + h, &w), h_hi = w.last.H[2];
    const double f_lo = balance_residual(m - h, &w), h_lo = w.last.H[2];
    const double slope = (f_hi - f_lo) / (2 * h), dH = (h_hi - h_lo) / (2 * h);
    ShearBalance r;
    r.phi_deg = phi;
    r.m = m;
    r.m_error = (2.0 * at.H_error[2] * m + at.dissipation_error) / std::fabs(slope) + (hi - lo);
    r.stress_ratio = at.H[2];
    r.stress_ratio_error = at.H_error[2] + std::fabs(dH) * r.m_error;
    r.E_Delta = at.E_Delta;
    r.evaluations = w.evaluations + at.evaluations;
    return r;
}

}  // namespace

std::vector<ShearBalance> shear_balance(std::span<const double> phi_deg, const EstimateOptions& options) {
    check_phi(phi_deg);
    validate(options.cubature);
    const GslErrorsOff gsl_errors_off;  // ErrorHandlers.hpp
    std::vector<ShearBalance> out(phi_deg.size());
    detail::parallel_for(phi_deg.size(), options.threads, options.progress,
                         [&](std::size_t i) { out[i] = balance_one(phi_deg[i], options.cubature); });
    return out;
}

}  // namespace granflow::tablegen
