#include "granflow/tablegen/TableVerify.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"
#include "granflow/TableSchema.hpp"
#include "granflow/tablegen/GaussianAverage.hpp"
#include "granflow/tablegen/TableWriter.hpp"

namespace granflow::tablegen {

namespace {

using schema::Column;
using schema::Source;
namespace attr = schema::attr;

// Coefficient q of c, q indexing schema::kCoefficientColumns (A, A_normal, B, D).
double get(const Coefficients& c, int q) { return q == 0 ? c.A : q == 1 ? c.A_normal : q == 2 ? c.B : c.D; }

struct Stored {
    std::vector<double> A, An, B, D;
    Coefficients at(std::size_t i) const { return {A[i], An[i], B[i], D[i]}; }
    std::vector<double>& operator[](int q) { return q == 0 ? A : q == 1 ? An : q == 2 ? B : D; }
    const std::vector<double>& operator[](int q) const { return q == 0 ? A : q == 1 ? An : q == 2 ? B : D; }
};

// What verify reads of a table.
struct StoredTable {
    std::vector<double> phi;
    Stored cub, cube, mc, mce, ex, exe;
    std::vector<std::int64_t> okc, okm, conv, evals;
    TableProvenance prov;
    schema::GridDescription grid;
    std::string scheme, algorithm;
    std::int64_t max_evaluations = 0;
};

// The sets of four columns and the datasets they are read from: values or errors of one source.
struct Set {
    Stored StoredTable::*member;
    Source source;
    bool errors;
};
constexpr Set kSets[] = {{&StoredTable::cub, Source::Cubature, false}, {&StoredTable::cube, Source::Cubature, true},
                         {&StoredTable::mc, Source::MonteCarlo, false}, {&StoredTable::mce, Source::MonteCarlo, true},
                         {&StoredTable::ex, Source::Exact, false},      {&StoredTable::exe, Source::Exact, true}};
struct IntColumn {
    std::vector<std::int64_t> StoredTable::*member;
    const char* name;
};
constexpr IntColumn kIntColumns[] = {{&StoredTable::okc, schema::kCheckCubature},
                                     {&StoredTable::okm, schema::kCheckMonteCarlo},
                                     {&StoredTable::conv, schema::kConverged},
                                     {&StoredTable::evals, schema::kEvaluations}};

std::string dataset_of(const Set& s, int q) {
    const Column c = schema::kCoefficientColumns[q];
    return s.errors ? schema::error_dataset(s.source, c) : schema::value_dataset(s.source, c);
}

// Runs in the reading child (read_in_child: libhdf5 can crash or loop on damaged metadata). The
// checksummed datasets first, then the attributes; a dataset that fails in a table of another
// schema version is reported as that version.
std::string read_stored(const std::string& path) {
    const Hdf5File f = Hdf5File::open_read(path);
    ByteWriter w;
    try {
        const std::vector<double> phi = schema::read_phi(f);
        w.put(phi);
        for (const Set& set : kSets)
            for (int q = 0; q < 4; ++q) w.put(schema::read_column(f, dataset_of(set, q), phi.size()));
        for (const IntColumn& c : kIntColumns) w.put(schema::read_int_column(f, c.name, phi.size()));
    } catch (const BadTable&) {
        schema::check_version(f);
        throw;
    }
    const TableProvenance p = schema::read_provenance(f);
    schema::require_attributes(f, schema::Need::Verify);
    for (const std::string* x : {&p.generator_version, &p.created_utc, &p.grid}) w.put(*x);
    w.put(p.rel_tol), w.put(p.mc_samples), w.put(p.mc_seed);
    w.put(f.attribute_string(attr::kCubatureScheme)), w.put(f.attribute_string(attr::kCubatureAlgorithm));
    w.put(f.attribute_int(attr::kMaxEvaluations));
    const schema::GridDescription g = schema::read_grid_description(f);
    w.put(g.kind), w.put(g.phi_min), w.put(g.phi_max), w.put(g.n_phi), w.put(g.per_octave), w.put(g.step);
    return w.bytes();
}

StoredTable unpack_stored(const std::string& bytes) {
    ByteReader r(bytes);
    StoredTable t;
    t.phi = r.get_doubles();
    for (const Set& set : kSets)
        for (int q = 0; q < 4; ++q) (t.*set.member)[q] = r.get_doubles();
    for (const IntColumn& c : kIntColumns) t.*c.member = r.get_ints();
    for (std::string* x : {&t.prov.generator_version, &t.prov.created_utc, &t.prov.grid}) *x = r.get_string();
    t.prov.rel_tol = r.get_double(), t.prov.mc_samples = r.get_int(), t.prov.mc_seed = r.get_int();
    t.scheme = r.get_string(), t.algorithm = r.get_string(), t.max_evaluations = r.get_int();
    schema::GridDescription& g = t.grid;
    g.kind = r.get_string(), g.phi_min = r.get_double(), g.phi_max = r.get_double(), g.n_phi = r.get_int();
    g.per_octave = r.get_int(), g.step = r.get_double();
    return t;
}

// Every value finite, every error bound and standard error finite and not negative: an infinite
// error would let any value pass the cross-checks.
void check_finite(const std::string& path, const StoredTable& t) {
    for (const Set& set : kSets)
        for (int q = 0; q < 4; ++q)
            for (std::size_t k = 0; k < t.phi.size(); ++k) {
                const double v = (t.*set.member)[q][k];
                if (!std::isfinite(v) || (set.errors && v < 0))
                    throw BadTable(path, concat("dataset '", dataset_of(set, q), "'[", k,
                                                "] = ", v, " at ", schema::kPhiDeg, " = ", t.phi[k], " is not ",
                                                set.errors ? "a finite error bound" : "a finite value"));
            }
}

// The stored exact columns against a fresh Carlson evaluation at each row's angle (~0.5 us per
// angle): the cross-checks trust them, so a changed exact value (or error bound), or a row moved to
// another angle, is refused here. They are the same computation: the allowance is the fresh
// bound and 4 ulp for another platform's libm and GSL, and the stored bound may be at most
// twice the fresh one.
void check_exact_columns(const std::string& path, const StoredTable& t) {
    const auto fresh = estimate(t.phi, Method::Exact);
    constexpr double kUlps = 4 * std::numeric_limits<double>::epsilon();
    for (std::size_t k = 0; k < t.phi.size(); ++k)
        for (int q = 0; q < 4; ++q) {
            const double want = get(fresh[k].value, q), bound = get(fresh[k].error, q) + kUlps * std::fabs(want);
            const double v = t.ex[q][k], e = t.exe[q][k];
            if (!(std::fabs(v - want) <= bound) || !(e <= 2 * bound))
                throw BadTable(path, concat("dataset '", schema::value_dataset(Source::Exact, schema::kCoefficientColumns[q]),
                                            "'[", k, "] = ", v, " (error ", e,
                                            ") at ", schema::kPhiDeg, " = ", t.phi[k], " is not the exact value there, ",
                                            want, " (error ", get(fresh[k].error, q),
                                            "): a changed value, or a row moved to another angle"));
        }
}

double worst(const Coefficients& a, const Coefficients& b, const Coefficients& scale) {
    return std::max({std::fabs(a.A - b.A) / scale.A, std::fabs(a.A_normal - b.A_normal) / scale.A_normal,
                     std::fabs(a.B - b.B) / scale.B, std::fabs(a.D - b.D) / scale.D});
}

// The verdicts are recomputed from the stored numbers; the stored flags must agree with them.
void check_verdicts(const std::string& path, const StoredTable& t, VerifyReport& rep) {
    const std::size_t n = t.phi.size();
    for (std::size_t i = 0; i < n; ++i) {
        const CrossCheck c = cross_check(t.cub.at(i), t.cube.at(i), t.conv[i] == 1 && t.evals[i] > 0, t.mc.at(i),
                                         t.mce.at(i), t.ex.at(i), t.exe.at(i));
        if (t.okc[i] != c.cubature_ok() || t.okm[i] != c.montecarlo_ok())
            throw BadTable(path, concat("stored verdicts at ", schema::kPhiDeg, " = ", t.phi[i], " (",
                                        schema::kCheckCubature, " = ", t.okc[i], ", ", schema::kCheckMonteCarlo, " = ",
                                        t.okm[i], ") disagree with its stored values"));
        rep.cubature_failures += !c.cubature_ok();
        rep.montecarlo_outliers += !c.montecarlo_ok();
        rep.max_montecarlo_z = std::max(rep.max_montecarlo_z, c.montecarlo_z);
        rep.max_rel_error_vs_exact = std::max(rep.max_rel_error_vs_exact, worst(t.cub.at(i), t.ex.at(i), t.ex.at(i)));
    }
    // Four coefficients per row, each beyond 4 sigma with probability 2 Q(4).
    rep.expected_outliers = static_cast<double>(n) * 4.0 * 2.0 * gsl_cdf_ugaussian_Q(kMonteCarloSigmas);
}

void summarise(const StoredTable& t, VerifyReport& rep) {
    const std::size_t n = t.phi.size();
    for (std::size_t i = 0; i < n; ++i)
        for (double a : kSummaryAngles)
            if (t.phi[i] == a) rep.summary.push_back({t.phi[i], t.cub.at(i), t.cube.at(i)});
    if (rep.summary.empty())
        for (std::size_t i : {std::size_t{0}, n - 1}) rep.summary.push_back({t.phi[i], t.cub.at(i), t.cube.at(i)});
}

// The settings the table records, as the library takes them; one the library refuses is a bad
// table (the settings are the table's, not the user's).
EstimateOptions recorded_settings(const std::string& path, const StoredTable& t, unsigned threads) {
    EstimateOptions o;
    o.threads = threads;
    try {
        o.cubature.rel_tol = t.prov.rel_tol;
        o.cubature.scheme = parse_scheme(t.scheme);
        o.cubature.algorithm = parse_algorithm(t.algorithm);
        o.cubature.max_evaluations = static_cast<std::size_t>(t.max_evaluations);
        o.montecarlo.samples = static_cast<std::size_t>(t.prov.mc_samples);
        o.montecarlo.seed = static_cast<std::uint64_t>(t.prov.mc_seed);
        validate(o.cubature);
        validate(o.montecarlo, Method::MonteCarlo);
    } catch (const BadInput& e) {
        throw BadTable(path, concat("its provenance gives settings that cannot regenerate rows: ", e.what()));
    }
    return o;
}

// Regenerates `nrows` rows spread over the grid by the recorded settings, each at its stored
// angle, and compares them with the stored row by value: the check that remains for a quantity
// with no closed form. A row moved to another angle differs from its regeneration there.
void regenerate(const StoredTable& t, std::size_t nrows, const EstimateOptions& o, VerifyReport& rep) {
    const std::size_t n = t.phi.size();
    std::vector<double> pick;
    std::vector<std::size_t> idx;
    // `count` rows at k (n - 1) / (count - 1): both ends and evenly between. One row (or a table
    // of one angle) is the first row alone; count - 1 = 0 is never a divisor.
    const std::size_t count = std::min(nrows, n);
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = count <= 1 ? 0 : (k * (n - 1)) / (count - 1);
        if (idx.empty() || idx.back() != i) idx.push_back(i), pick.push_back(t.phi[i]);
    }
    if (pick.empty()) return;
    const auto c = estimate(pick, Method::Cubature, o);
    const auto m = estimate(pick, Method::MonteCarlo, o);
    const auto e = estimate(pick, Method::Exact, o);
    for (std::size_t k = 0; k < pick.size(); ++k) {
        const std::size_t i = idx[k];
        RegeneratedRow r{pick[k], t.cub.at(i), c[k].value, e[k].value};
        r.cubature_mismatch = worst(c[k].value, t.cub.at(i), t.cube.at(i));
        r.montecarlo_mismatch = worst(m[k].value, t.mc.at(i), t.mce.at(i));
        rep.regenerated.push_back(r);
    }
}

}  // namespace

bool VerifyReport::ok() const {
    if (cubature_failures > 0) return false;
    // Chance alone: a Poisson count with mean expected_outliers; refuse beyond its 99.9% point.
    if (montecarlo_outliers > 0 &&
        gsl_cdf_poisson_Q(static_cast<unsigned>(montecarlo_outliers - 1), std::max(expected_outliers, 1e-12)) < 1e-3)
        return false;
    for (const auto& r : regenerated)
        if (!(r.cubature_mismatch <= 1.0) || !(r.montecarlo_mismatch <= 1e-6)) return false;
    return true;
}

VerifyReport verify_table(const std::string& path, std::size_t nrows, unsigned threads) {
    const StoredTable t = unpack_stored(read_in_child(path, [&] { return read_stored(path); }));
    schema::check_grid(path, t.phi, t.grid);
    check_finite(path, t);
    check_exact_columns(path, t);
    VerifyReport rep;
    rep.path = path;
    rep.generator_version = t.prov.generator_version;
    rep.created_utc = t.prov.created_utc;
    rep.scheme = t.scheme;
    rep.rel_tol = t.prov.rel_tol;
    rep.mc_samples = static_cast<std::size_t>(t.prov.mc_samples);
    rep.n_phi = t.phi.size();
    rep.phi_min = t.phi.front();
    rep.phi_max = t.phi.back();
    check_verdicts(path, t, rep);
    summarise(t, rep);
    regenerate(t, nrows, recorded_settings(path, t, threads), rep);
    return rep;
}

}  // namespace granflow::tablegen
