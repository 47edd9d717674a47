#pragma once
// The critical-state friction angle phi and the ellipticity e of the yield ellipse.
#include <span>

namespace granflow {

/// Smallest and largest friction angle every method accepts [deg].
inline constexpr double kPhiMinDeg = 0.01;
inline constexpr double kPhiMaxDeg = 90.0;

/// Refuses phi outside [0.01, 90] deg, NaN and infinities. `key` names the input in the message.
void check_phi(double phi_deg, const char* key = "phi_deg");
void check_phi(std::span<const double> phi_deg, const char* key = "phi_deg");

/// sin^2(phi) = 1/e^2, (2.24) Savage 1998; exactly 1 at phi = 90 deg (e = 1). phi in [deg].
double sin2_phi(double phi_deg);

}  // namespace granflow
