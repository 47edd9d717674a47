#pragma once
// Grids of the friction angle phi [deg] for tables. A bad grid is a BadInput naming the parameter:
// phi_min, phi_max, step, per_octave, or the key of a list.
#include <string>
#include <vector>

namespace granflow::tablegen {

/// phi_min, phi_min + step, ..., up to phi_max (included when it falls on the grid).
std::vector<double> uniform_grid(double phi_min, double phi_max, double step);

/// phi_min, every 2^k (1 + j/M) (j = 0..M-1) strictly between, and phi_max: M points per octave,
/// the same relative spacing at every scale. A(phi) ~ phi^2 log(1/phi) near 0 needs that grading; the
/// runtime finds the interval of a phi from its binary exponent and mantissa alone.
std::vector<double> per_octave_grid(double phi_min, double phi_max, int per_octave);

/// Parses "0.5,1,2.5" (strictly increasing). A BadInput `key` names the bad entry.
std::vector<double> parse_phi_list(const std::string& list, const char* key = "phi_deg");

}  // namespace granflow::tablegen
