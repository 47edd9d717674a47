#include "granflow/tablegen/PhiGrid.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "granflow/Error.hpp"
#include "granflow/FrictionAngle.hpp"

namespace granflow::tablegen {

namespace {
constexpr std::size_t kMaxPoints = 100000;

void check_range(double lo, double hi) {
    check_phi(lo, "--phi-min");
    check_phi(hi, "--phi-max");
    if (!(lo < hi)) throw make_error("--phi-min = ", lo, " must be below --phi-max = ", hi);
}
}  // namespace

std::vector<double> uniform_grid(double lo, double hi, double step) {
    check_range(lo, hi);
    if (!(std::isfinite(step) && step > 0 && step <= hi - lo))
        throw make_error("--step = ", step, " is outside the allowed range (0, ", hi - lo, "] deg");
    const double steps = (hi - lo) / step, n = std::round(steps);
    if (std::fabs(steps - n) > 1e-9 * steps)
        throw make_error("--step = ", step, " does not divide [", lo, ", ", hi, "] into whole steps (", steps,
                         "); --phi-max would be missed. Choose a step that does, or give --phi LIST");
    if (n + 1 > kMaxPoints)
        throw make_error("--step = ", step, " gives ", n + 1, " points; at most ", kMaxPoints, " are allowed");
    std::vector<double> g;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) g.push_back(lo + static_cast<double>(i) * step);
    g.push_back(hi);
    return g;
}

std::vector<double> per_octave_grid(double lo, double hi, int m) {
    check_range(lo, hi);
    if (m < 1 || m > 1024) throw make_error("--per-octave = ", m, " is outside the allowed range [1, 1024]");
    std::vector<double> g{lo};
    for (int k = static_cast<int>(std::floor(std::log2(lo))); std::ldexp(1.0, k) <= hi; ++k)
        for (int j = 0; j < m; ++j) {
            const double v = std::ldexp(1.0 + static_cast<double>(j) / m, k);
            if (v > lo && v < hi) g.push_back(v);
        }
    g.push_back(hi);
    return g;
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
            throw make_error(key, " entry '", item, "' is not a number; a comma-separated list of angles in [",
                             kPhiMinDeg, ", ", kPhiMaxDeg, "] deg is required");
        check_phi(v, key);
        if (!g.empty() && !(v > g.back()))
            throw make_error(key, " entry ", v, " follows ", g.back(), ": the list must be strictly increasing");
        g.push_back(v);
    }
    if (g.empty()) throw make_error(key, " = '", list, "' holds no angle");
    if (g.size() > kMaxPoints) throw make_error(key, " holds ", g.size(), " angles; at most ", kMaxPoints);
    return g;
}

}  // namespace granflow::tablegen
