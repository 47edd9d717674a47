#pragma once
// The range a scene key allows on its own, declared once: the chute's in ChuteSolver.hpp
// (chute_range), the others in the scene's key table (app/Scene.cpp). The parser's type errors,
// the range checks, the problem's validation messages and docs/scenes.md all print the same
// text(), so one declaration gives one range everywhere (issue 25 §3).
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace granflow::solvers {

struct KeyRange {
    double lo, hi;
    bool lo_open, hi_open;
    const char* unit = "";  ///< printed after the interval ("m/s^2"); "" for a number without unit

    constexpr bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }

    /// "(0, 1e4] m/s^2": a power of ten beyond 1000 or below 0.01 as 1eN, infinity as inf, else %g.
    std::string text() const {
        std::string t = std::string(lo_open ? "(" : "[") + number(lo) + ", " + number(hi) + (hi_open ? ")" : "]");
        return *unit ? t + " " + unit : t;
    }

    static std::string number(double v) {
        if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
        char buf[32];
        const double k = v > 0 ? std::round(std::log10(v)) : 0;
        if (v > 0 && (k >= 4 || k <= -3) && v == std::pow(10.0, k)) std::snprintf(buf, sizeof buf, "1e%.0f", k);
        else std::snprintf(buf, sizeof buf, "%g", v);
        return buf;
    }
};

/// A number for a message: six significant digits (%.6g), as every error prints a computed value.
inline std::string g6(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace granflow::solvers
