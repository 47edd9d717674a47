// A user's program: the coefficients at phi = 20 deg from the shipped table (found at run time),
// and the closures of Savage (1998) §2 at one state (nu, T), through granflow::runtime.
#include <cstdio>
#include <vector>

#include "granflow/closures/Closures.hpp"
#include "granflow/tables/CoefficientSource.hpp"
#include "granflow/io/DataFiles.hpp"
#include "granflow/base/Error.hpp"

int main() {
    try {
        const granflow::CoefficientSource table = granflow::CoefficientSource::table();  // the shipped one
        const granflow::Coefficients c = table.at(20.0);
        std::printf("table %s\n", granflow::find_table().c_str());
        std::printf("phi = 20 deg: A = %.12g  A_normal = %.12g  B = %.12g  D = %.12g  (AD)^1/2 = %.12g\n", c.A, c.A_normal,
                    c.B, c.D, c.stress_ratio());
        const granflow::Material m;  // the paper's: d = 5 mm, rho_s = 1000 kg/m^3, nu0 = 0.75, nu_inf = 0.9
        const granflow::Closures closures(m, granflow::ModelOptions{}, table);
        const std::vector<double> nu{0.85}, T{1e-3};  // batch-first: spans of states
        std::vector<double> a(1), mu(1), k(1), gamma(1);
        closures.evaluate(nu, T, a, mu, k, gamma);
        std::printf("nu = %g, T = %g m^2/s^2: a = %.12g Pa  mu = %.12g Pa s  k = %.12g Pa s  gamma = %.12g W/m^3\n",
                    nu[0], T[0], a[0], mu[0], k[0], gamma[0]);
    } catch (const granflow::Error& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return 1;
    }
    return 0;
}
