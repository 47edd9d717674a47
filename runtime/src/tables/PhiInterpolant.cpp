#include "granflow/tables/PhiInterpolant.hpp"

#include <cmath>
#include <optional>

#include "granflow/base/Error.hpp"
#include "granflow/numerics/Lagrange.hpp"

namespace granflow {

namespace {

// The lattice code e M + j of a node 2^e (1 + j/M); none when x is not on the lattice.
std::optional<long> lattice_code(double x, int M) {
    int e;
    const double m = 2.0 * std::frexp(x, &e);  // x = m 2^(e-1), m in [1, 2)
    const double j = (m - 1.0) * M;
    if (j != std::floor(j) || std::ldexp(1.0 + j / M, e - 1) != x) return std::nullopt;
    return static_cast<long>(e - 1) * M + static_cast<long>(j);
}

// Detects a per-octave grid: interior nodes on consecutive lattice points 2^k (1 + j/M); the
// first and last nodes on the lattice too, or inside the lattice interval next to them (a grid
// that starts or ends at a round angle). Returns M and the code of the second node, or 0.
int detect_per_octave(std::span<const double> x, long& second) {
    const std::size_t n = x.size();
    if (n < 3) return 0;
    for (int M : {1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 3, 5, 6, 10, 12, 20, 24, 48, 96}) {
        bool ok = true;
        for (std::size_t i = 1; i + 1 < n && ok; ++i) {
            const auto c = lattice_code(x[i], M);
            ok = c && (i == 1 || *c == *lattice_code(x[i - 1], M) + 1);
        }
        if (!ok) continue;
        const long c1 = *lattice_code(x[1], M), cl = *lattice_code(x[n - 2], M);
        // The neighbours of the end nodes on the lattice: 2^e (1 + j/M) for codes c1 - 1 and cl + 1.
        auto node = [M](long code) {
            const long e = code >= 0 ? code / M : -((-code + M - 1) / M);
            return std::ldexp(1.0 + static_cast<double>(code - e * M) / M, static_cast<int>(e));
        };
        if (!(x[0] >= node(c1 - 1) && x[0] < x[1])) continue;
        if (!(x[n - 1] > x[n - 2] && x[n - 1] <= node(cl + 1))) continue;
        second = c1;
        return M;
    }
    return 0;
}

// The nodes and values a PhiInterpolant is built from: finite, strictly increasing nodes, enough
// of them for the degree, and one value per node for each quantity.
void check_nodes(std::span<const double> phi, const std::vector<std::vector<double>>& values, int degree,
                 std::size_t lanes) {
    const std::size_t n = phi.size(), nq = values.size();
    if (nq == 0 || nq > lanes) throw BadInput("quantities", concat(nq), concat("[1, ", lanes, "]"));
    if (degree < 1 || degree > 9) throw BadInput("degree", concat(degree), "[1, 9]");
    if (n < static_cast<std::size_t>(degree) + 1)
        throw BadInput("degree", concat(degree), concat("[1, ", n > 0 ? n - 1 : 0, "]"),
                       concat(n, " nodes carry at most degree ", n > 0 ? n - 1 : 0));
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(phi[i]) || (i > 0 && !(phi[i] > phi[i - 1])))
            throw BadInput(concat("phi[", i, "]"), phi[i], i > 0 ? concat("(", phi[i - 1], ", inf)") : "(-inf, inf)",
                           "the nodes must be finite and strictly increasing");
    for (std::size_t q = 0; q < nq; ++q)
        if (values[q].size() != n)
            throw make_error("PhiInterpolant: quantity ", q, " has ", values[q].size(), " values for ", n, " nodes");
}

}  // namespace

PhiInterpolant::PhiInterpolant(std::span<const double> phi, const std::vector<std::vector<double>>& values,
                               int degree)
    : nq_(values.size()), degree_(degree) {
    const std::size_t n = phi.size();
    check_nodes(phi, values, degree, kLanes);
    lo_ = phi.front();
    hi_ = phi.back();
    n_ = n - 1;

    // Nodes, continued beyond 90 deg by the mirror image f(90 + x) = f(90 - x).
    std::vector<double> X(phi.begin(), phi.end());
    std::vector<std::vector<double>> Y = values;
    const bool mirror = hi_ == 90.0;
    if (mirror)
        for (std::size_t i = n - 1; i-- > 0 && X.size() < n + static_cast<std::size_t>(degree);) {
            X.push_back(180.0 - phi[i]);
            for (std::size_t q = 0; q < nq_; ++q) Y[q].push_back(values[q][i]);
        }
    const long N = static_cast<long>(X.size());

    stride_ = kLanes * static_cast<std::size_t>(degree + 1);
    x_.resize(n_);
    inv_h_.resize(n_);
    coef_.assign(n_ * stride_, 0.0);
    std::vector<long double> poly(static_cast<std::size_t>(degree) + 1), basis(poly.size());
    for (std::size_t i = 0; i < n_; ++i) {
        x_[i] = phi[i];
        const long double h = static_cast<long double>(phi[i + 1]) - phi[i];
        inv_h_[i] = static_cast<double>(1.0L / h);
        // Centred stencil of degree+1 nodes around [x_i, x_{i+1}], shifted inside the node set.
        long s = static_cast<long>(i) - (degree - 1) / 2;
        s = std::clamp(s, 0L, N - degree - 1);
        std::vector<long double> t(static_cast<std::size_t>(degree) + 1);
        for (int a = 0; a <= degree; ++a) t[a] = (static_cast<long double>(X[s + a]) - phi[i]) / h;
        for (std::size_t q = 0; q < nq_; ++q) {
            numerics::lagrange_monomials(std::span<const long double>(t), [&](int a) { return Y[q][s + a]; }, poly, basis);
            for (int k = 0; k <= degree; ++k)
                coef_[i * stride_ + static_cast<std::size_t>(degree - k) * kLanes + q] = static_cast<double>(poly[k]);
        }
    }
    long second = 0;
    octave_m_ = detect_per_octave(phi, second);
    octave_first_ = second - 1;  // phi in the lattice interval before node 1 belongs to interval 0
}

std::size_t PhiInterpolant::search(double phi) const {
    const auto it = std::upper_bound(x_.begin(), x_.end(), phi);
    const std::size_t i = it == x_.begin() ? 0 : static_cast<std::size_t>(it - x_.begin()) - 1;
    return std::min(i, n_ - 1);
}

std::size_t PhiInterpolant::bytes() const {
    return sizeof(double) * (coef_.size() + x_.size() + inv_h_.size());
}

void PhiInterpolant::evaluate(std::span<const double> phi, std::span<double> out) const {
    if (out.size() != phi.size() * nq_)
        throw make_error("PhiInterpolant::evaluate: out.size() = ", out.size(), " but ", phi.size() * nq_,
                         " (phi.size() x quantities) is required");
    for (std::size_t i = 0; i < phi.size(); ++i)
        if (!(phi[i] >= lo_ && phi[i] <= hi_))
            throw BadInput(concat("phi_deg[", i, "]"), phi[i], concat("[", lo_, ", ", hi_, "] deg"),
                           "the table's grid: tables are never extrapolated (use the exact source)");
    for (std::size_t i = 0; i < phi.size(); ++i) evaluate_in_range(phi[i], &out[i * nq_]);
}

}  // namespace granflow
