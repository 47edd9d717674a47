// Task 2: the vertical chute (§4) for your material: a scene file, then key=value overrides
// (material.d=0.002 chute.half_width_d=20 ...), solved to its chute.rel_tol; prints summary.json.
#include <cstdio>
#include <string>
#include <vector>

#include "granflow/base/Error.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/app/Record.hpp"
#include "granflow/app/Writers.hpp"

int main(int argc, char** argv) {
    namespace gs = granflow::solvers;
    if (argc < 2) {
        std::fprintf(stderr, "usage: chute SCENE.toml [section.key=value ...]\n");
        return 2;
    }
    try {
        const gs::Scene s = gs::load_scene(argv[1], std::vector<std::string>(argv + 2, argv + argc));
        const gs::ChuteResult r = gs::run_chute(s);
        std::printf("%s\n", gs::chute_summary(r, gs::make_record(s, "examples/tasks/chute", "chute")).dump(2).c_str());
    } catch (const granflow::Error& e) {
        std::fprintf(stderr, "chute: %s\n", e.what());
        return 1;
    }
}
