// Task 3: the boundary-layer thicknesses against the half-width b, 5d to 200d (log-spaced), as
// CSV on stdout: a sweep of the scene's chute on every core, each case to its chute.rel_tol.
#include <cstdio>

#include "granflow/base/Error.hpp"
#include "granflow/app/SweepFiles.hpp"
#include "granflow/app/Sweeps.hpp"

int main(int argc, char** argv) {
    namespace gs = granflow::solvers;
    if (argc != 2) {
        std::fprintf(stderr, "usage: layers SCENE.toml > layers.csv\n");
        return 2;
    }
    try {
        const gs::SweepPlan plan = gs::make_sweep_plan("chute", gs::read_scene_file(argv[1]), argv[1], {},
                                                       {gs::parse_vary("chute.half_width_d=5:200:30:log")});
        const gs::SweepOutcome r = gs::run_sweep(plan, {});
        std::fputs(gs::sweep_csv(gs::sweep_columns(plan.axes, r.rows)).c_str(), stdout);
    } catch (const granflow::Error& e) {
        std::fprintf(stderr, "layers: %s\n", e.what());
        return 1;
    }
}
