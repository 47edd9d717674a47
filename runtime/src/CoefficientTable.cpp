#include "granflow/CoefficientTable.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"

namespace granflow {

namespace {

using schema::Column;
using schema::Source;

// Quantity i is schema::kCoefficientColumns[i] and field i of Coefficients.
const Quantity kOrder[4] = {kA, kANormal, kB, kD};

int position(Quantity q) {
    for (int i = 0; i < 4; ++i)
        if (kOrder[i] == q) return i;
    return -1;
}

double& field(Coefficients& c, int i) {
    switch (i) {
        case 0: return c.A;
        case 1: return c.A_normal;
        case 2: return c.B;
        default: return c.D;
    }
}

std::string names(unsigned quantities) {
    std::string t;
    for (int i = 0; i < 4; ++i)
        if (quantities & kOrder[i]) t += (t.empty() ? "" : ", ") + std::string(quantity_name(kOrder[i]));
    return t.empty() ? "none" : t;
}

void check_request(unsigned quantities, int degree) {
    if (quantities == 0 || (quantities & ~unsigned{kAllQuantities}) != 0)
        throw BadInput("quantities", concat(quantities), "a non-empty set of A, A_normal, B, D (bits 1, 2, 4, 8)");
    if (degree < 1 || degree > 9) throw BadInput("degree", concat(degree), "[1, 9]");
}

// Finite and positive; an error bound may be 0.
void check_positive(const std::string& path, const std::string& name, const std::vector<double>& v,
                    const std::vector<double>& phi, bool zero_allowed) {
    for (std::size_t k = 0; k < v.size(); ++k)
        if (!std::isfinite(v[k]) || v[k] < 0 || (!zero_allowed && v[k] == 0))
            throw BadTable(path, concat("dataset '", name, "'[", k, "] = ", v[k], " at ", schema::kPhiDeg, " = ", phi[k],
                                        " is not a finite positive value"));
}

struct Bounded {
    std::vector<double> value, error;
};

// One coefficient with its error bounds. The table's own cross-check is repeated at load: a value
// that disagrees with the stored exact one beyond both error bounds is refused (a checksum
// catches damage; this catches the rest).
Bounded read_coefficient(const Hdf5File& f, const std::vector<double>& phi, Column c) {
    const std::size_t n = phi.size();
    const std::string vn = schema::value_dataset(Source::Cubature, c), xn = schema::value_dataset(Source::Exact, c);
    Bounded b{schema::read_column(f, vn, n), {}};
    check_positive(f.path(), vn, b.value, phi, false);
    b.error = schema::read_column(f, schema::error_dataset(Source::Cubature, c), n);
    check_positive(f.path(), schema::error_dataset(Source::Cubature, c), b.error, phi, true);
    const auto ex = schema::read_column(f, xn, n), exe = schema::read_column(f, schema::error_dataset(Source::Exact, c), n);
    for (std::size_t k = 0; k < n; ++k)
        if (!(std::fabs(b.value[k] - ex[k]) <= b.error[k] + exe[k]))
            throw BadTable(f.path(), concat("dataset '", vn, "'[", k, "] = ", b.value[k], " at ", schema::kPhiDeg, " = ",
                                            phi[k], " differs from '", xn, "' = ", ex[k],
                                            " by more than the error bounds (", b.error[k] + exe[k], ")"));
    return b;
}

}  // namespace

Quantity parse_quantity(const std::string& name) {
    for (int i = 0; i < 4; ++i)
        if (name == quantity_name(kOrder[i])) return kOrder[i];
    throw BadInput("quantity", "'" + name + "'", names(kAllQuantities), "", "is not a coefficient");
}

const char* quantity_name(Quantity q) {
    const int i = position(q);
    return i < 0 ? "?" : schema::column_name(schema::kCoefficientColumns[i]);
}

CoefficientTable CoefficientTable::load(const std::string& path, unsigned quantities, int degree) {
    check_request(quantities, degree);
    CoefficientTable t;
    t.path_ = path;
    const Hdf5File f = Hdf5File::open_read(path);
    t.prov_ = schema::read_provenance(f);
    const std::vector<double> phi = schema::read_grid(f);
    if (phi.size() < static_cast<std::size_t>(degree) + 1)
        throw BadTable(path, concat("dataset '", schema::kPhiDeg, "' has ", phi.size(), " values; degree ", degree,
                                    " needs at least ", degree + 1));
    // The requested quantities only, with their error bounds.
    std::vector<std::vector<double>> values, errors;
    for (int i = 0; i < 4; ++i) {
        if (!(quantities & kOrder[i])) continue;
        Bounded b = read_coefficient(f, phi, schema::kCoefficientColumns[i]);
        values.push_back(std::move(b.value));
        errors.push_back(std::move(b.error));
        t.slot_[i] = static_cast<int>(values.size()) - 1;
    }
    t.loaded_ = quantities;
    t.interp_.emplace(phi, values, degree);
    if (degree >= 3) t.lower_.emplace(phi, values, degree - 2);
    t.err_.emplace(phi, errors, 1);
    return t;
}

void CoefficientTable::evaluate(std::span<const double> phi, std::span<Coefficients> out) const {
    if (out.size() != phi.size())
        throw make_error("CoefficientTable::evaluate: out.size() = ", out.size(), " but phi_deg.size() = ",
                         phi.size(), " is required");
    const double lo = interp_->phi_min(), hi = interp_->phi_max();
    for (std::size_t i = 0; i < phi.size(); ++i)
        if (!(phi[i] >= lo && phi[i] <= hi))
            throw BadInput(concat("phi_deg[", i, "]"), phi[i], concat("[", lo, ", ", hi, "] deg"),
                           concat("the grid of table '", path_, "': tables are never extrapolated (use the exact source)"));
    const PhiInterpolant& f = *interp_;
    if (loaded_ == kAllQuantities) {  // the lanes are A, A_normal, B, D in order
        for (std::size_t i = 0; i < phi.size(); ++i) {
            double r[PhiInterpolant::kLanes];
            f.evaluate_in_range(phi[i], r);
            out[i] = {r[0], r[1], r[2], r[3]};
        }
        return;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < phi.size(); ++i) {
        double r[PhiInterpolant::kLanes];
        f.evaluate_in_range(phi[i], r);
        for (int q = 0; q < 4; ++q) field(out[i], q) = slot_[q] < 0 ? nan : r[slot_[q]];
    }
}

void CoefficientTable::evaluate(std::span<const double> phi, Quantity q, std::span<double> out) const {
    const int p = position(q);
    if (p < 0 || slot_[p] < 0)
        throw BadInput("quantity", concat("'", quantity_name(q), "'"), names(loaded_),
                       concat("load table '", path_, "' with the quantities it needs"), "was not loaded");
    if (out.size() != phi.size())
        throw make_error("CoefficientTable::evaluate: out.size() = ", out.size(), " but phi_deg.size() = ",
                         phi.size(), " is required");
    std::vector<Coefficients> all(phi.size());
    evaluate(phi, all);
    for (std::size_t i = 0; i < phi.size(); ++i) out[i] = field(all[i], p);
}

Coefficients CoefficientTable::error_estimate(double phi) const {
    const std::size_t nq = interp_->quantities();
    std::vector<double> hi(nq), lo(nq), e(nq);
    interp_->evaluate(std::span<const double>(&phi, 1), hi);
    err_->evaluate(std::span<const double>(&phi, 1), e);
    if (lower_) lower_->evaluate(std::span<const double>(&phi, 1), lo);
    Coefficients c;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int q = 0; q < 4; ++q)
        field(c, q) = slot_[q] < 0 ? nan : e[slot_[q]] + (lower_ ? std::fabs(hi[slot_[q]] - lo[slot_[q]]) : 0.0);
    return c;
}

}  // namespace granflow
