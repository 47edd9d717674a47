#pragma once
// A simple-shear scene (Savage 1998 §3) to its result: the scene's keys checked, the closures
// built from the scene's coefficient source, the state, the sweeps and Figure 7 solved and
// verified by solve_simple_shear (problems/shear). Nothing is written.
#include <optional>
#include <string>
#include <vector>

#include "granflow/app/Scene.hpp"
#include "granflow/problems/shear/SimpleShear.hpp"

namespace granflow::solvers {

/// The ranges of the [material], [model] and [shear] keys the shear problem uses.
void validate_shear(const Scene& s);

/// The closures for a shear scene, reading only A and D from a table.
Closures shear_closures(const Scene& s);

/// Everything `granflow shear` computed for a scene: the state, the sweeps, Figure 7.
struct ShearResult {
    Coefficients coefficients;               ///< at the material's phi (A and D)
    std::string average = "first-order";     ///< model.average: "first-order" or "full"
    std::optional<double> restitution;       ///< the kinetic-theory comparison's e_r, if asked
    ShearState state;                        ///< at shear.nu, shear.shear_rate
    std::vector<ShearState> by_nu, by_rate;  ///< shear.sweep_nu, shear.sweep_shear_rate (empty if not asked)
    /// Figure 7 over sweep_nu: (3.5) at each compare_phi_deg, kinetic theory at each compare_restitution.
    std::vector<double> fig7_nu;
    std::vector<double> fig7_phi_deg, fig7_restitution;
    std::vector<std::vector<double>> fig7_savage, fig7_kinetic;  ///< [phi][i], [e_r][i]
};

/// Solves the scene's state, sweeps and Figure 7; every state is verified. Nothing is written.
ShearResult run_shear(const Scene& s);

}  // namespace granflow::solvers
