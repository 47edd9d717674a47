// Task 1: the coefficients at your phi [deg], from the shipped table (found at run time), with
// the table's error estimate beside each.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "granflow/tables/CoefficientSource.hpp"
#include "granflow/base/Error.hpp"

int main(int argc, char** argv) {
    try {
        std::vector<double> phi;
        for (int i = 1; i < argc; ++i) {
            char* end = nullptr;
            phi.push_back(std::strtod(argv[i], &end));
            if (end == argv[i] || *end != '\0') {
                std::fprintf(stderr, "coefficients: '%s' is not an angle [deg]\n", argv[i]);
                return 2;
            }
        }
        if (phi.empty()) phi = {20.0};
        const auto table = granflow::CoefficientSource::table();  // batch-first: every phi at once
        std::vector<granflow::Coefficients> c(phi.size()), e(phi.size());
        table.evaluate(phi, c, e);
        for (std::size_t i = 0; i < phi.size(); ++i)
            std::printf("phi = %g deg: A = %.12f, A_normal = %.12f, B = %.12f, D = %.12f (error <= %.1e)\n", phi[i], c[i].A,
                        c[i].A_normal, c[i].B, c[i].D, e[i].D);
    } catch (const granflow::Error& x) {
        std::fprintf(stderr, "coefficients: %s\n", x.what());
        return 1;
    }
}
