#pragma once
// Angles from degrees, in one place: every friction angle phi and wall friction angle delta of a
// scene, a table or a message is given in degrees [deg] and turned into radians here.
//
// Three roundings of the same conversion were in use before they came here, and they differ in
// the last bit for about one angle in four (e.g. 26 deg): deg * pi / 180 (the product first),
// deg * (pi / 180) (through the rounded constant) and deg / (180 / pi). Each call site keeps the
// one it had, so that every number granflow prints stays bit for bit what it was: the yield
// ellipse's e(phi) (FrictionAngle.cpp), the full-average table and the figures' yield limit use
// the first constant; the chute's admissible range of delta (ChuteProblem::delta_range, printed in
// Figure 16's CSV) the second.
#include <cmath>
#include <numbers>

namespace granflow {

/// pi/180 [rad/deg], rounded once.
inline constexpr double kRadPerDeg = std::numbers::pi / 180;

/// deg -> rad as deg * pi / 180.
constexpr double radians(double deg) { return deg * std::numbers::pi / 180; }

/// deg -> rad as deg * kRadPerDeg.
constexpr double radians_by_constant(double deg) { return deg * kRadPerDeg; }

/// 180/pi [deg/rad], rounded once.
inline constexpr double kDegPerRad = 180 / std::numbers::pi;

/// deg -> rad as deg / kDegPerRad.
constexpr double radians_by_division(double deg) { return deg / kDegPerRad; }

/// rad -> deg as rad * 180 / pi, and as rad * kDegPerRad.
constexpr double degrees(double rad) { return rad * 180 / std::numbers::pi; }
constexpr double degrees_by_constant(double rad) { return rad * kDegPerRad; }

/// sin(phi) and tan(delta), phi and delta in degrees, through radians().
inline double sin_deg(double deg) { return std::sin(radians(deg)); }
inline double tan_deg(double deg) { return std::tan(radians(deg)); }

}  // namespace granflow
