// The chute solver's cost against its accuracy, for the paper's case (Fig. 9, b = 10d, and
// b = 40d): time against grid points for one second-order solve (the baseline) and for the
// extrapolated, error-estimated solve `granflow chute` makes; errors of the summary scalars
// against a fine-grid reference computed in the same run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "granflow/base/Angles.hpp"
#include "granflow/tables/CoefficientTable.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/tables/PhiInterpolant.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"
#include "granflow/app/Sweeps.hpp"
#include "grid.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

ChuteProblem paper(double b) {
    ChuteProblem p;
    p.coefficients = exact_coefficients(20.0).value;
    p.chute.half_width_d = b;
    return p;
}

// The reference: the extrapolation of 12 801 and 25 601 points (fourth order: its own error is
// below 1e-13 here), once per width.
const ChuteSolution& reference(double b) {
    static ChuteSolution ref[2];
    ChuteSolution& r = ref[b == 10 ? 0 : 1];
    if (r.y.empty()) r = solve_chute_extrapolated(paper(b), 12801).solution;
    return r;
}

// The largest relative error over what summary.json reports of the solution: u_c - u_s, a,
// T_w, the mean concentration and the wall shear rate.
double summary_error(const ChuteSolution& x, const ChuteSolution& ref) {
    double e = 0;
    for (auto [v, r] : {std::pair{x.u_minus_us.front(), ref.u_minus_us.front()}, {x.a, ref.a}, {x.T_wall, ref.T_wall},
                        {x.nu_mean, ref.nu_mean}, {x.dudy_wall, ref.dudy_wall}})
        e = std::max(e, std::fabs(v / r - 1));
    return e;
}

// One second-order solve on N points: the baseline.
void BM_ChuteSolve(benchmark::State& state) {
    const double b = static_cast<double>(state.range(1));
    const ChuteProblem p = paper(b);
    const ChuteSolution& r = reference(b);
    ChuteSolution s;
    for (auto _ : state) benchmark::DoNotOptimize(s = solve_chute(p, static_cast<int>(state.range(0))));
    state.counters["points"] = static_cast<double>(state.range(0));
    state.counters["b_over_d"] = b;
    state.counters["rel_error"] = summary_error(s, r);
    state.counters["newton_iterations"] = s.iterations;
    state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ChuteSolve)
    ->ArgsProduct({{51, 101, 201, 401, 801, 1601, 3201, 6401, 12801}, {10}})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_ChuteSolve)->ArgsProduct({{101, 401, 1601}, {40}})->Unit(benchmark::kMillisecond);

// What `granflow chute` computes: solves on ceil(N/2), N and 2N - 1 points, the Richardson
// extrapolation of the last two and its error estimate from the first.
void BM_ChuteRichardson(benchmark::State& state) {
    const double b = static_cast<double>(state.range(1));
    const ChuteProblem p = paper(b);
    const ChuteSolution& r = reference(b);
    const int n = static_cast<int>(state.range(0));
    ChuteRun run;
    for (auto _ : state) benchmark::DoNotOptimize(run = solve_chute_extrapolated(p, n));
    state.counters["points"] = static_cast<double>(n);
    state.counters["b_over_d"] = b;
    state.counters["rel_error"] = summary_error(run.solution, r);
    state.counters["error_estimate"] = run.error_estimate;
    state.counters["error_bound"] = run.error_bound;
    state.counters["newton_iterations"] = run.solution.iterations;
}
BENCHMARK(BM_ChuteRichardson)->ArgsProduct({{51, 71, 101, 151, 201}, {10, 40}})->Unit(benchmark::kMillisecond);

// The tolerance a user sets (chute.rel_tol): refinement from 101 points until the estimate meets
// it. Time, points used and the true error against the reference.
// args: -log10(rel_tol), b/d, starting points (101 is the default).
void BM_ChuteTolerance(benchmark::State& state) {
    const double b = static_cast<double>(state.range(1)), tol = std::pow(10.0, -static_cast<double>(state.range(0)));
    const ChuteProblem p = paper(b);
    const ChuteSolution& r = reference(b);
    const int start = static_cast<int>(state.range(2));
    ChuteRun run;
    for (auto _ : state) benchmark::DoNotOptimize(run = solve_chute_to_tolerance(p, tol, start));
    state.counters["start_points"] = start;
    state.counters["rel_tol"] = tol;
    state.counters["b_over_d"] = b;
    state.counters["points"] = static_cast<double>(run.solution.y.size());
    state.counters["rel_error"] = summary_error(run.solution, r);
    state.counters["error_estimate"] = run.error_estimate;
}
BENCHMARK(BM_ChuteTolerance)->ArgsProduct({{4, 6, 8, 10, 12}, {10, 40}, {33, 101}})->Unit(benchmark::kMillisecond);

// The full average (issue 13) against first order, in the same run: what `granflow chute` does
// at chute.rel_tol = 1e-8 for the paper's b = 10d (args: 0 first order, 1 full; the table and its
// slice are loaded once, outside the loop, as a scene does once per run). Reported: time, points,
// Newton iterations, the estimate, and the wall's <e_xy>/eps.
void BM_ChuteClosure(benchmark::State& state) {
    ChuteProblem p = paper(10);
    if (state.range(0) == 1) p.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    ChuteRun run;
    for (auto _ : state) benchmark::DoNotOptimize(run = solve_chute_to_tolerance(p, 1e-8));
    state.counters["full"] = static_cast<double>(state.range(0));
    state.counters["points"] = static_cast<double>(run.solution.y.size());
    state.counters["newton_iterations"] = run.solution.iterations;
    state.counters["error_estimate"] = run.error_estimate;
    state.counters["m_wall"] = run.solution.m.back();
}
BENCHMARK(BM_ChuteClosure)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A given flow rate (issue 15, chute.control = "mass_flux"): nu_w found for the flux that
// nu_w = 0.865 gives, from the first guess 0.86 (the scenes' default), at rel_tol = 1e-8, b = 10d.
// Args: the slip law (0 Navier, l = 1d; 1 given, u_s = 0.1 m/s; 2 Johnson-Jackson, delta = 10 deg,
// phi' = 0.1, e_w = 0.9) and the closure (0 first order, 1 full). The goal: at most 20 first-order
// solves, against BM_ChuteClosure/0 of the same run.
void BM_ChuteFluxControl(benchmark::State& state) {
    ChuteProblem p = paper(10);
    if (state.range(1) == 1) p.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    switch (state.range(0)) {
        case 0: p.slip.law = WallSlip::Law::Navier, p.slip.length_d = 1; break;
        case 1: p.slip.law = WallSlip::Law::Given, p.slip.velocity = 0.1; break;
        default:
            p.slip.law = WallSlip::Law::JohnsonJackson, p.slip.specularity = 0.1, p.slip.restitution = 0.9;
            p.chute.wall_friction_deg = 10;
    }
    p.chute.nu_wall = 0.865;
    const double Q = solve_chute_to_tolerance(p, 1e-8).solution.mass_flux;
    p.chute.nu_wall = 0.86;
    FluxRun f;
    for (auto _ : state) benchmark::DoNotOptimize(f = solve_chute_for_flux(p, Q, 1e-8));
    state.counters["slip"] = static_cast<double>(state.range(0));
    state.counters["full"] = static_cast<double>(state.range(1));
    state.counters["solves"] = f.solves;
    state.counters["nu_wall_error"] = std::fabs(f.nu_wall - 0.865);
    state.counters["error_estimate"] = f.run.error_estimate;
}
BENCHMARK(BM_ChuteFluxControl)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

// Table against exact coefficients inside the solver: the same extrapolated solve (201 points)
// with A and D from the exact evaluation, from the shipped table, or from coarse interpolants
// (degree 3 and 1 on 8 points per octave, built here from exact values), at angles on and off
// the table's nodes. Reported: the coefficients' own relative error, and the largest relative
// difference it makes in the summary scalars and the profiles (u, T, nu at every node).
struct Source {
    const char* name;
    int degree, per_octave;  // 0: exact; -1: the shipped table
};
const Source kSources[] = {{"exact", 0, 0}, {"shipped table", -1, 0}, {"degree 3, 8/octave", 3, 8}, {"degree 1, 8/octave", 1, 8}};
// 20 is a node of every grid here; the others are not. First order admits a wall only above
// phi = 18.414 deg (docs/chute.md), so no small angle.
const double kSourcePhi[] = {20.0, 23.7, 37.3, 89.0};

Coefficients coefficients_from(const Source& src, double phi) {
    if (src.degree == 0) return exact_coefficients(phi).value;
    if (src.degree < 0) {
        static const CoefficientTable t = CoefficientTable::load(GRANFLOW_DEFAULT_TABLE, kA | kD);
        Coefficients c;
        t.evaluate(std::span<const double>(&phi, 1), std::span<Coefficients>(&c, 1));
        return c;
    }
    const auto g = bench::per_octave_grid(src.per_octave, 0.4);
    std::vector<std::vector<double>> v(2);
    for (double x : g) {
        const auto e = exact_coefficients(x).value;
        v[0].push_back(e.A), v[1].push_back(e.D);
    }
    const PhiInterpolant f(g, v, src.degree);
    double out[2];
    f.evaluate_in_range(phi, out);
    Coefficients c = exact_coefficients(phi).value;  // B, A_normal unused by the chute
    c.A = out[0], c.D = out[1];
    return c;
}

void BM_ChuteCoefficientSource(benchmark::State& state) {
    const Source& src = kSources[state.range(1)];
    const double phi = kSourcePhi[state.range(0)];
    ChuteProblem p = paper(10);
    p.material.phi_deg = phi;
    p.chute.wall_friction_deg = 0.999 * degrees(std::atan(sin_deg(phi)));
    ChuteProblem q = p;
    q.coefficients = exact_coefficients(phi).value;
    const ChuteSolution ref = solve_chute_extrapolated(q, 201).solution;
    p.coefficients = coefficients_from(src, phi);  // lookup costs: docs/performance.md, lookup section
    ChuteRun run;
    for (auto _ : state) benchmark::DoNotOptimize(run = solve_chute_extrapolated(p, 201));
    const Coefficients e = q.coefficients;
    state.counters["phi_deg"] = phi;
    state.counters["coef_rel_error"] = std::max(std::fabs(p.coefficients.A / e.A - 1), std::fabs(p.coefficients.D / e.D - 1));
    // Profiles: the largest difference over the nodes relative to the profile's largest value
    // (T decays exponentially into the core, so a pointwise relative difference there measures
    // only how far out one looks).
    const auto& x = run.solution;
    double prof = 0;
    for (auto [f, g] : {std::pair{&x.u_minus_us, &ref.u_minus_us}, {&x.T, &ref.T}, {&x.nu, &ref.nu}}) {
        double diff = 0, top = 0;
        for (std::size_t i = 0; i < f->size(); ++i)
            diff = std::max(diff, std::fabs((*f)[i] - (*g)[i])), top = std::max(top, std::fabs((*g)[i]));
        prof = std::max(prof, diff / top);
    }
    state.counters["summary_rel_diff"] = summary_error(run.solution, ref);
    state.counters["profile_rel_diff"] = prof;
    state.counters["error_estimate"] = run.error_estimate;
    state.SetLabel(src.name);
}
BENCHMARK(BM_ChuteCoefficientSource)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

}  // namespace

// A sweep (issue 14) of 1000 chute cases at the default 1e-8, b = 5d..50d (40 values) by
// nu_w = 0.85..0.87 (25), the paper's Fig. 9 otherwise, in one process on 1 and 2 threads (arg):
// what `granflow sweep` runs, without its files. Wall time per case, against one solve of the
// paper's case in the same run (BM_ChuteClosure/0) and, in bench/run, one process per case.
void BM_Sweep(benchmark::State& state) {
    static const SweepPlan plan = make_sweep_plan(
        "chute", "[material]\nphi_deg = 20.0\n[chute]\nhalf_width_d = 10.0\n", "<bench>", {},
        {parse_vary("chute.half_width_d=5:50:40"), parse_vary("chute.nu_wall=0.85:0.87:25")});
    SweepOptions o;
    o.threads = static_cast<int>(state.range(0));
    SweepOutcome r;
    for (auto _ : state) benchmark::DoNotOptimize(r = run_sweep(plan, o));
    std::size_t failed = 0;
    for (const auto& row : r.rows) failed += row.status != "ok";
    state.counters["threads"] = o.threads;
    state.counters["cases"] = static_cast<double>(r.rows.size());
    state.counters["failed"] = static_cast<double>(failed);
}
BENCHMARK(BM_Sweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
