// The chute solver's cost against its accuracy: time per solve of the paper's case (Fig. 9,
// b = 10d) against the number of grid points, with the relative error of u_c - u_s against a
// solution on 25 601 points measured in the same run; and the same for b = 40d.
#include <benchmark/benchmark.h>

#include <cmath>

#include "granflow/ExactCoefficients.hpp"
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

void BM_ChuteSolve(benchmark::State& state) {
    const ChuteProblem p = paper(static_cast<double>(state.range(1)));
    static double ref[2] = {0, 0};
    double& r = ref[state.range(1) == 10 ? 0 : 1];
    if (r == 0) r = solve_chute(p, 25601).u_minus_us.front();
    ChuteSolution s;
    for (auto _ : state) benchmark::DoNotOptimize(s = solve_chute(p, static_cast<int>(state.range(0))));
    state.counters["points"] = static_cast<double>(state.range(0));
    state.counters["b_over_d"] = static_cast<double>(state.range(1));
    state.counters["rel_error"] = std::fabs(s.u_minus_us.front() / r - 1);
    state.counters["iterations"] = s.iterations;
    state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_ChuteSolve)
    ->ArgsProduct({{51, 101, 201, 401, 801, 1601, 3201, 6401}, {10}})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_ChuteSolve)->ArgsProduct({{101, 401, 1601}, {40}})->Unit(benchmark::kMillisecond);

// What `granflow chute` computes: solves on N and 2N - 1 points and their Richardson extrapolation.
void BM_ChuteRichardson(benchmark::State& state) {
    const ChuteProblem p = paper(static_cast<double>(state.range(1)));
    static double ref[2] = {0, 0};
    double& r = ref[state.range(1) == 10 ? 0 : 1];
    if (r == 0) r = solve_chute(p, 25601).u_minus_us.front();
    const int n = static_cast<int>(state.range(0));
    double u = 0;
    for (auto _ : state) {
        const double c = solve_chute(p, n).u_minus_us.front(), f = solve_chute(p, 2 * n - 1).u_minus_us.front();
        benchmark::DoNotOptimize(u = (4 * f - c) / 3);
    }
    state.counters["points"] = static_cast<double>(n);
    state.counters["b_over_d"] = static_cast<double>(state.range(1));
    state.counters["rel_error"] = std::fabs(u / r - 1);
    state.counters["iterations"] = 0;
}
BENCHMARK(BM_ChuteRichardson)->ArgsProduct({{51, 101, 201}, {10, 40}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
