#include "granflow/averaging/PhiGrid.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "granflow/base/Error.hpp"
#include "granflow/model/FrictionAngle.hpp"
#include "granflow/tables/TableSchema.hpp"

namespace granflow::tablegen {

namespace {
constexpr std::size_t kMaxPoints = schema::kMaxAngles;

void check_range(double lo, double hi) {
    check_phi(lo, "phi_min");
    check_phi(hi, "phi_max");
    if (!(lo < hi))
        throw BadInput("phi_max", hi, concat("(", lo, ", ", kPhiMaxDeg, "] deg"), "a grid ends above its start");
}

std::string list_allowed() {
    return concat("comma-separated angles in [", kPhiMinDeg, ", ", kPhiMaxDeg, "] deg, strictly increasing, at most ",
                  kMaxPoints);
}
}  // namespace

std::vector<double> uniform_grid(double lo, double hi, double step) {
    check_range(lo, hi);
    if (!(std::isfinite(step) && step > 0 && step <= hi - lo))
        throw BadInput("step", step, concat("(0, ", hi - lo, "] deg"));
    // The criterion and the nodes are the schema's, which the readers check a table's grid by.
    const double n = schema::uniform_step_count(lo, hi, step);
    if (std::isnan(n))
        throw BadInput("step", step, concat("(0, ", hi - lo, "] deg, dividing ", hi - lo, " deg into whole steps"),
                       "the grid would miss its end: choose a step that divides the range, or list the angles",
                       concat("does not divide [", lo, ", ", hi, "] into whole steps (", (hi - lo) / step, ")"));
    if (n + 1 > kMaxPoints)
        throw BadInput("step", step, concat("[", (hi - lo) / (kMaxPoints - 1), ", ", hi - lo, "] deg"),
                       concat("at most ", kMaxPoints, " points"), concat("gives ", n + 1, " points"));
    return schema::uniform_nodes(lo, step, static_cast<std::size_t>(n), hi);
}

std::vector<double> per_octave_grid(double lo, double hi, int m) {
    check_range(lo, hi);
    if (m < 1 || m > schema::kMaxPerOctave) throw BadInput("per_octave", concat(m), concat("[1, ", schema::kMaxPerOctave, "]"));
    return schema::per_octave_nodes(lo, hi, m);
}

std::vector<double> parse_phi_list(const std::string& list, const char* key) {
    std::vector<double> g;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const char* b = item.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(b, &end);
        while (end && *end == ' ') ++end;
        if (end == b || *end != '\0' || errno == ERANGE)
            throw BadInput(key, "'" + list + "'", list_allowed(), "", "has an entry '" + item + "' that is not a number");
        check_phi(v, key);
        if (!g.empty() && !(v > g.back()))
            throw BadInput(key, "'" + list + "'", list_allowed(), "",
                           concat("has an entry ", v, " that follows ", g.back()));
        g.push_back(v);
    }
    if (g.empty()) throw BadInput(key, "'" + list + "'", list_allowed(), "", "holds no angle");
    if (g.size() > kMaxPoints)
        throw BadInput(key, concat("a list of ", g.size(), " angles"), list_allowed(), "", "holds too many");
    return g;
}

}  // namespace granflow::tablegen
