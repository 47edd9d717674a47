// The chute solver's cost against its accuracy, for the paper's case (Fig. 9, b = 10d, and
// b = 40d): time against grid points for one second-order solve (the baseline) and for the
// extrapolated, error-estimated solve `granflow chute` makes; errors of the summary scalars
// against a fine-grid reference computed in the same run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "granflow/ExactCoefficients.hpp"
#include "granflow/solvers/Chute.hpp"
#include "granflow/solvers/ChuteSolver.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

ChuteProblem paper(double b) {
    ChuteProblem p;
    p.coefficients = exact_coefficients(20.0).value;
    p.half_width_d = b;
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
    state.counters["iterations"] = s.iterations;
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
    state.counters["iterations"] = run.solution.iterations;
}
BENCHMARK(BM_ChuteRichardson)->ArgsProduct({{51, 71, 101, 151, 201}, {10, 40}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
