#include "granflow/CoefficientTable.hpp"

#include <cctype>
#include <cmath>
#include <vector>

#include "granflow/Error.hpp"
#include "granflow/FrictionAngle.hpp"
#include "granflow/Hdf5File.hpp"

namespace granflow {

namespace {

const Quantity kOrder[4] = {kA, kANormal, kB, kD};
const char* const kNames[4] = {"A", "A_normal", "B", "D"};

int position(Quantity q) {
    for (int i = 0; i < 4; ++i)
        if (kOrder[i] == q) return i;
    return -1;
}

template <class... P>
[[noreturn]] void bad(const std::string& path, const P&... parts) {
    throw make_error("coefficient table '", path, "': ", parts...);
}

double& field(Coefficients& c, int i) {
    switch (i) {
        case 0: return c.A;
        case 1: return c.A_normal;
        case 2: return c.B;
        default: return c.D;
    }
}

}  // namespace

Quantity parse_quantity(const std::string& name) {
    for (int i = 0; i < 4; ++i)
        if (name == kNames[i]) return kOrder[i];
    throw make_error("quantity = '", name, "' is not one of: A, A_normal, B, D");
}

const char* quantity_name(Quantity q) {
    const int i = position(q);
    return i < 0 ? "?" : kNames[i];
}

CoefficientTable CoefficientTable::load(const std::string& path, unsigned quantities, int degree) {
    if (quantities == 0 || (quantities & ~unsigned{kAllQuantities}) != 0)
        throw make_error("CoefficientTable::load: quantities = ", quantities,
                         " must be a non-empty set of A, A_normal, B, D");
    CoefficientTable t;
    t.path_ = path;
    const Hdf5File f = Hdf5File::open_read(path);

    // Provenance: every attribute present, of its type; the schema version first.
    if (!f.has_attribute("schema_version")) bad(path, "attribute 'schema_version' is missing; is this a granflow table?");
    t.prov_.schema_version = f.attribute_int("schema_version");
    if (t.prov_.schema_version != kTableSchemaVersion)
        bad(path, "attribute 'schema_version' = ", t.prov_.schema_version, " but ", kTableSchemaVersion,
            " is required (regenerate the table with this version's tablegen)");
    t.prov_.generator_version = f.attribute_string("generator_version");
    t.prov_.created_utc = f.attribute_string("created_utc");
    t.prov_.method = f.attribute_string("method");
    t.prov_.grid = f.attribute_string("grid");
    t.prov_.rel_tol = f.attribute_double("rel_tol");
    t.prov_.mc_samples = f.attribute_int("mc_samples");
    t.prov_.mc_seed = f.attribute_int("mc_seed");
    t.prov_.n_phi = f.attribute_int("n_phi");
    if (!(t.prov_.rel_tol >= 1e-12 && t.prov_.rel_tol <= 0.1))
        bad(path, "attribute 'rel_tol' = ", t.prov_.rel_tol, " is outside [1e-12, 0.1]");
    if (t.prov_.method != "cubature") bad(path, "attribute 'method' = '", t.prov_.method, "' but 'cubature' is required");
    if (t.prov_.grid != "per-octave" && t.prov_.grid != "uniform" && t.prov_.grid != "list")
        bad(path, "attribute 'grid' = '", t.prov_.grid, "' is not one of: per-octave, uniform, list");
    if (t.prov_.mc_samples < 100) bad(path, "attribute 'mc_samples' = ", t.prov_.mc_samples, " is below 100");
    if (t.prov_.mc_seed < 0) bad(path, "attribute 'mc_seed' = ", t.prov_.mc_seed, " is negative");
    {
        // ISO 8601 UTC, as tablegen writes it: YYYY-MM-DDTHH:MM:SSZ.
        const auto& c = t.prov_.created_utc;
        bool iso = c.size() == 20 && c[4] == '-' && c[7] == '-' && c[10] == 'T' && c[13] == ':' && c[16] == ':' && c[19] == 'Z';
        for (int k : {0, 1, 2, 3, 5, 6, 8, 9, 11, 12, 14, 15, 17, 18}) iso = iso && std::isdigit(static_cast<unsigned char>(c[k]));
        if (!iso) bad(path, "attribute 'created_utc' = '", c, "' is not an ISO 8601 UTC time (YYYY-MM-DDTHH:MM:SSZ)");
    }

    // The grid.
    const auto shape = f.shape("phi_deg");
    if (shape.size() != 1) bad(path, "dataset 'phi_deg' has rank ", shape.size(), "; a 1-D array is required");
    const std::vector<double> phi = f.read_double("phi_deg");
    const std::size_t n = phi.size();
    if (static_cast<std::int64_t>(n) != t.prov_.n_phi)
        bad(path, "dataset 'phi_deg' has ", n, " values but attribute 'n_phi' = ", t.prov_.n_phi);
    if (n < static_cast<std::size_t>(degree) + 1)
        bad(path, "dataset 'phi_deg' has ", n, " values; degree ", degree, " needs at least ", degree + 1);
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(phi[i]) || phi[i] < kPhiMinDeg || phi[i] > kPhiMaxDeg)
            bad(path, "dataset 'phi_deg'[", i, "] = ", phi[i], " is outside [", kPhiMinDeg, ", ", kPhiMaxDeg, "] deg");
        if (i > 0 && !(phi[i] > phi[i - 1]))
            bad(path, "dataset 'phi_deg' must be strictly increasing, but [", i, "] = ", phi[i], " follows ", phi[i - 1]);
    }
    const std::pair<const char*, double> ends[] = {{"phi_min", phi.front()}, {"phi_max", phi.back()}};
    for (const auto& [name, want] : ends) {
        const double v = f.attribute_double(name);
        if (v != want) bad(path, "attribute '", name, "' = ", v, " but dataset 'phi_deg' gives ", want);
    }

    // The requested quantities only, with their error bounds.
    std::vector<std::vector<double>> values, errors;
    for (int i = 0; i < 4; ++i) {
        if (!(quantities & kOrder[i])) continue;
        for (const std::string& name : {std::string(kNames[i]), std::string(kNames[i]) + "_error"}) {
            const auto s = f.shape(name);
            if (s.size() != 1 || s[0] != n)
                bad(path, "dataset '", name, "' has shape [", s.empty() ? 0 : s[0], s.size() > 1 ? ", ..." : "",
                    "] but [", n, "] (one value per phi) is required");
            auto v = f.read_double(name);
            for (std::size_t k = 0; k < n; ++k)
                if (!std::isfinite(v[k]) || v[k] < 0 || (name == kNames[i] && v[k] == 0))
                    bad(path, "dataset '", name, "'[", k, "] = ", v[k], " at phi_deg = ", phi[k],
                        " is not a finite positive value");
            (name == kNames[i] ? values : errors).push_back(std::move(v));
        }
        // The table's own cross-check, repeated at load: a value that disagrees with the stored exact
        // one beyond both error bounds is refused (a checksum catches damage; this catches the rest).
        const std::string xn = std::string("exact_") + kNames[i];
        const auto xs = f.shape(xn);
        if (xs.size() != 1 || xs[0] != n) bad(path, "dataset '", xn, "' must have shape [", n, "]");
        const auto ex = f.read_double(xn), exe = f.read_double(xn + "_error");
        if (exe.size() != n) bad(path, "dataset '", xn, "_error' must have shape [", n, "]");
        const auto& v = values.back();
        const auto& e = errors.back();
        for (std::size_t k = 0; k < n; ++k)
            if (!(std::fabs(v[k] - ex[k]) <= e[k] + exe[k]))
                bad(path, "dataset '", kNames[i], "'[", k, "] = ", v[k], " at phi_deg = ", phi[k], " differs from '", xn,
                    "' = ", ex[k], " by more than the error bounds (", e[k] + exe[k], ")");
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
            throw make_error("phi_deg[", i, "] = ", phi[i], " is outside the grid [", lo, ", ", hi, "] deg of table '",
                             path_, "'; tables are never extrapolated (use the exact source)");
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
        throw make_error("coefficient table '", path_, "': quantity '", quantity_name(q),
                         "' was not loaded; load it with the quantities it needs");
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
