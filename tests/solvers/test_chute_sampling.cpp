// sample(): the chute's profiles between the nodes at the accuracy of the solve. Against a much
// finer solve (16 times the intervals, extrapolated: its error is far below the coarse one's),
// samples at the fine nodes, 15 between each pair of coarse nodes, must be within a few times
// the run's error_estimate; linear interpolation of the same nodes is not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

ChuteProblem problem(double b_over_d, double phi = 20, double delta = 18.88) {
    ChuteProblem p;
    p.material.phi_deg = phi;
    p.coefficients = exact_coefficients(phi).value;
    p.chute.half_width_d = b_over_d;
    p.chute.wall_friction_deg = delta;
    return p;
}

double lerp(const ChuteSolution& s, const std::vector<double>& f, double y) {
    const auto it = std::upper_bound(s.y.begin(), s.y.end(), y);
    const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - s.y.begin() - 1, 0), s.y.size() - 2);
    return f[i] + (y - s.y[i]) / (s.y[i + 1] - s.y[i]) * (f[i + 1] - f[i]);
}

struct Errors {
    double u = 0, T = 0, nu = 0;  // over u_c - u_s, T_w and nu_c - nu_w
    double worst() const { return std::max({u, T, nu}); }
};

}  // namespace

TEST(ChuteSampling, BetweenNodesWithinTheErrorEstimate) {
    struct Case {
        const char* name;
        ChuteProblem p;
    };
    ChuteProblem fig12 = problem(40);
    fig12.chute.nu_wall = 0.87;
    ChuteProblem thin = problem(10);  // wall layers 0.3 d thick
    thin.model.kappa = 0.05;
    ChuteProblem full = problem(10);  // the full average: m = 156 at the wall
    full.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    for (const Case& c : {Case{"paper b = 10d", problem(10)}, Case{"Fig. 12, b = 40d", fig12},
                          Case{"k/mu = 0.05", thin}, Case{"full average, b = 10d", full}}) {
        const ChuteRun r = solve_chute_to_tolerance(c.p, 1e-8);
        const ChuteSolution& s = r.solution;
        const ChuteSolution ref = solve_chute_extrapolated(c.p, 16 * (static_cast<int>(s.y.size()) - 1) + 1).solution;
        std::vector<double> eta;
        for (double y : ref.y) eta.push_back(c.p.b() - y);
        const auto got = sample(c.p, s, eta);
        ASSERT_EQ(got.size(), eta.size());
        const double uc = s.u_minus_us.front(), Tw = s.T_wall, dnu = c.p.chute.nu_center - c.p.chute.nu_wall;
        Errors e, linear;
        for (std::size_t j = 0; j < ref.y.size(); ++j) {
            EXPECT_EQ(got[j].eta, eta[j]);
            e.u = std::max(e.u, std::fabs(got[j].u_minus_us - ref.u_minus_us[j]) / uc);
            e.T = std::max(e.T, std::fabs(got[j].T - ref.T[j]) / Tw);
            e.nu = std::max(e.nu, std::fabs(got[j].nu - ref.nu[j]) / dnu);
            linear.u = std::max(linear.u, std::fabs(lerp(s, s.u_minus_us, ref.y[j]) - ref.u_minus_us[j]) / uc);
            linear.T = std::max(linear.T, std::fabs(lerp(s, s.T, ref.y[j]) - ref.T[j]) / Tw);
            linear.nu = std::max(linear.nu, std::fabs(lerp(s, s.nu, ref.y[j]) - ref.nu[j]) / dnu);
        }
        // The nodes' own error (every 16th reference node is one of s's): the estimate is of the
        // scalars, and the full average's profiles at the nodes carry up to 3x it (its wall layer,
        // where m changes by its own size over 1e-3 d). Between the nodes the samples stay within
        // twice the larger of the two.
        Errors at_nodes;
        for (std::size_t k = 0; k < s.y.size(); ++k) {
            const std::size_t j = 16 * k;
            at_nodes.u = std::max(at_nodes.u, std::fabs(s.u_minus_us[k] - ref.u_minus_us[j]) / uc);
            at_nodes.T = std::max(at_nodes.T, std::fabs(s.T[k] - ref.T[j]) / Tw);
            at_nodes.nu = std::max(at_nodes.nu, std::fabs(s.nu[k] - ref.nu[j]) / dnu);
        }
        const double est = std::max(r.error_estimate, at_nodes.worst());
        if (!c.p.full_average) {
            EXPECT_LT(at_nodes.worst(), 2 * r.error_estimate) << c.name;
        }
        EXPECT_LT(at_nodes.worst(), 4 * r.error_estimate) << c.name;
        EXPECT_LT(e.u, 2 * est) << c.name << " estimate " << est;
        EXPECT_LT(e.T, 2 * est) << c.name << " estimate " << est;
        EXPECT_LT(e.nu, 2 * est) << c.name << " estimate " << est;
        EXPECT_GT(linear.worst(), 1e3 * est) << c.name << ": the samples are not where interpolation matters";
    }
}

TEST(ChuteSampling, AtTheNodesAndTheWall) {
    const ChuteProblem p = problem(40);
    const ChuteRun r = solve_chute_extrapolated(p, 101);
    const ChuteSolution& s = r.solution;
    std::vector<double> eta;
    for (double y : s.y) eta.push_back(p.b() - y);
    const auto got = sample(p, s, eta);
    for (std::size_t i = 0; i < s.y.size(); ++i) {
        EXPECT_NEAR(got[i].u_minus_us, s.u_minus_us[i], 1e-13 * s.u_minus_us.front()) << i;
        EXPECT_NEAR(got[i].T, s.T[i], 1e-13 * s.T_wall) << i;
        // nu from a(nu, T) = a, where the node's nu is extrapolated: equal to the solve's accuracy.
        EXPECT_NEAR(got[i].nu, s.nu[i], 2 * r.error_estimate) << i;
    }
    // Just off the nodes the shots start (or land) there: continuous to the shot's accuracy.
    for (std::size_t i = 1; i + 1 < s.y.size(); ++i) {
        const double eps = 1e-12 * (s.y[i + 1] - s.y[i - 1]), eta = p.b() - s.y[i];
        for (const ChuteSample& x : sample(p, s, {eta - eps, eta + eps})) {
            EXPECT_NEAR(x.u_minus_us, s.u_minus_us[i], 1e-10 * s.u_minus_us.front()) << i;
            EXPECT_NEAR(x.T, s.T[i], 1e-10 * s.T_wall) << i;
        }
    }
    const auto wall = sample(p, s, {0.0});
    EXPECT_EQ(wall[0].u_minus_us, 0.0);
    EXPECT_NEAR(wall[0].T, s.T_wall, 1e-14 * s.T_wall);
    EXPECT_NEAR(wall[0].nu, p.chute.nu_wall, 1e-12);
    const auto centre = sample(p, s, {p.b()});
    EXPECT_EQ(centre[0].u_minus_us, s.u_minus_us.front());
    EXPECT_NEAR(centre[0].nu, p.chute.nu_center, 1e-12);
}

TEST(ChuteSampling, CoarseMeshesOfWideChannelsSampleEverywhere) {
    // At 2000d from 33 points the core's intervals are 80-200 d against a decay length of 2.6 d:
    // s grows by e^30 across one. Shot in (ln s, s'/s) the samples stay within twice the run's
    // estimate of a 16x finer solve at every one of its nodes; a shot in s overflowed the range of
    // T that a(nu, T) = a can hold and threw at 10 of the 64 midpoints. One solve on 33 points
    // at 1000d (no extrapolation) samples at every midpoint too.
    const ChuteProblem p = problem(2000);
    const ChuteRun r = solve_chute_to_tolerance(p, 1e-6, 33);
    const ChuteSolution& s = r.solution;
    const ChuteSolution ref = solve_chute_extrapolated(p, 16 * (static_cast<int>(s.y.size()) - 1) + 1).solution;
    std::vector<double> eta;
    for (double y : ref.y) eta.push_back(p.b() - y);
    const auto got = sample(p, s, eta);
    const double uc = s.u_minus_us.front(), Tw = s.T_wall, dnu = p.chute.nu_center - p.chute.nu_wall;
    Errors e;
    for (std::size_t j = 0; j < ref.y.size(); ++j) {
        e.u = std::max(e.u, std::fabs(got[j].u_minus_us - ref.u_minus_us[j]) / uc);
        e.T = std::max(e.T, std::fabs(got[j].T - ref.T[j]) / Tw);
        e.nu = std::max(e.nu, std::fabs(got[j].nu - ref.nu[j]) / dnu);
    }
    EXPECT_LT(e.worst(), 2 * r.error_estimate) << e.u << " " << e.T << " " << e.nu;
    const ChuteSolution one = solve_chute(problem(1000), 33);
    std::vector<double> mid;
    for (std::size_t i = 0; i + 1 < one.y.size(); ++i) mid.push_back(problem(1000).b() - 0.5 * (one.y[i] + one.y[i + 1]));
    std::vector<ChuteSample> x;
    ASSERT_NO_THROW(x = sample(problem(1000), one, mid));
    for (std::size_t i = 0; i < x.size(); ++i) {
        EXPECT_TRUE(x[i].T >= std::min(one.T[i], one.T[i + 1]) && x[i].T <= std::max(one.T[i], one.T[i + 1])) << i;
    }
}

TEST(ChuteSampling, IsSmoothAcrossTheNodes) {
    // The interpolant's slope at a node, by central differences of samples, is the equations'
    // u' = -S beta s/(a A d) there (sigma_xy = mu du/dy).
    const ChuteProblem p = problem(10);
    const ChuteSolution s = solve_chute_extrapolated(p, 101).solution;
    const double A = p.coefficients.A, d = p.material.d, beta = p.model.beta;
    for (std::size_t i : {10u, 50u, 90u, 99u}) {
        const double eta = p.b() - s.y[i], h = 1e-4 * d;
        const auto x = sample(p, s, {eta - h, eta + h});
        const double dudy = (x[0].u_minus_us - x[1].u_minus_us) / (2 * h);  // y = b - eta
        const double want = -s.S[i] * beta * s.s[i] / (s.a * A * d);
        EXPECT_NEAR(dudy, want, 1e-6 * std::fabs(s.dudy_wall)) << i;
    }
}

TEST(ChuteSampling, RefusesDistancesOutsideTheChannel) {
    const ChuteProblem p = problem(10);
    const ChuteSolution s = solve_chute(p, 51);
    for (double e : {-1e-9, 1.0001 * p.b()}) {
        try {
            sample(p, s, {e});
            FAIL() << e;
        } catch (const BadInput& x) {
            EXPECT_EQ(x.key(), "eta");
            EXPECT_NE(std::string(x.what()).find("the channel from the wall (0) to the centre"), std::string::npos);
        }
    }
}

TEST(ChuteSampling, BoundaryLayersAreWhereTheSamplesCrossTheirLevels) {
    // The layer thicknesses, from the polynomial through six nodes in the node index, against
    // bisection on eta of the samples (each interval's ODE, shot: a second method) to 1e-12 d.
    // Within 1e-3 of the local node spacing everywhere (measured: 1e-10 d at the paper's 10d,
    // 1.4e-4 d at 1000d, where the nodes are metres apart in the core); a straight line between
    // the nodes missed by up to 0.1 d at 1000d.
    ChuteProblem fig12 = problem(40), full = problem(10);
    fig12.chute.nu_wall = 0.87;
    full.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    for (const ChuteProblem& p : {problem(10), problem(1000), fig12, full}) {
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
        const ChuteSolution& s = r.solution;
        const double d = p.material.d, got[3] = {r.layers.u, r.layers.nu, r.layers.T};
        const double level[3] = {0.99 * s.u_minus_us.front(), s.nu.back() + 0.99 * (s.nu.front() - s.nu.back()),
                                 0.01 * s.T_wall};
        for (int w = 0; w < 3; ++w) {
            auto f = [&](double eta) {
                const ChuteSample x = sample(p, s, {eta})[0];
                return (w == 0 ? x.u_minus_us : w == 1 ? x.nu : x.T) - level[w];
            };
            // The local spacing: the node interval that holds the layer's edge.
            const auto it = std::upper_bound(s.y.begin(), s.y.end(), p.b() - got[w]);
            const double h = *it - *(it - 1);
            double lo = std::max(0.0, got[w] - h), hi = std::min(p.b(), got[w] + h), flo = f(lo);
            ASSERT_LT(flo * f(hi), 0) << p.chute.half_width_d << " layer " << w;
            while (hi - lo > 1e-12 * d) {
                const double m = 0.5 * (lo + hi), fm = f(m);
                ((fm < 0) == (flo < 0) ? lo : hi) = m;
                if ((fm < 0) == (flo < 0)) flo = fm;
            }
            EXPECT_NEAR(got[w], 0.5 * (lo + hi), 1e-3 * h) << p.chute.half_width_d << " layer " << w << ", h = " << h / d
                                                            << " d";
        }
    }
}
