// libFuzzer target: the scene parser, granflow::solvers::parse_scene(text, "fuzz", {}), on any
// bytes as TOML text. A granflow::Error (and its kinds) is the expected answer to a bad scene;
// anything else escaping, a crash, a hang (-timeout), a leak or a sanitizer report is a finding.
// Built by scripts/fuzz (clang++-14, ASan + UBSan, GRANFLOW_BUILD_FUZZ=ON).
#include <cstddef>
#include <cstdint>
#include <string>

#include "granflow/base/Error.hpp"
#include "granflow/app/Scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const granflow::solvers::Scene s = granflow::solvers::parse_scene(text, "fuzz", {});
        // A scene that parses: where() of every key answers (the origins it recorded).
        for (const auto& key : granflow::solvers::scene_keys()) (void)s.where(key);
    } catch (const granflow::Error&) {
    }
    return 0;
}
