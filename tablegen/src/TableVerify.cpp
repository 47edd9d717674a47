#include "granflow/tablegen/TableVerify.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>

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

struct Stored {
    std::vector<double> A, An, B, D;
    Coefficients at(std::size_t i) const { return {A[i], An[i], B[i], D[i]}; }
};

// A, A_normal, B, D of one source: their values, or their errors.
Stored read_set(const Hdf5File& f, Source s, bool errors, std::size_t n) {
    auto column = [&](Column c) {
        return schema::read_column(f, errors ? schema::error_dataset(s, c) : schema::value_dataset(s, c), n);
    };
    return {column(Column::A), column(Column::ANormal), column(Column::B), column(Column::D)};
}

// What verify reads of a table besides its provenance.
struct StoredTable {
    std::vector<double> phi;
    Stored cub, cube, mc, mce, ex, exe;
    std::vector<std::int64_t> okc, okm, conv, evals;
};

StoredTable read_stored(const Hdf5File& f) {
    StoredTable t;
    t.phi = schema::read_grid(f);
    const std::size_t n = t.phi.size();
    t.cub = read_set(f, Source::Cubature, false, n);
    t.cube = read_set(f, Source::Cubature, true, n);
    t.mc = read_set(f, Source::MonteCarlo, false, n);
    t.mce = read_set(f, Source::MonteCarlo, true, n);
    t.ex = read_set(f, Source::Exact, false, n);
    t.exe = read_set(f, Source::Exact, true, n);
    t.okc = schema::read_int_column(f, schema::kCheckCubature, n);
    t.okm = schema::read_int_column(f, schema::kCheckMonteCarlo, n);
    t.conv = schema::read_int_column(f, schema::kConverged, n);
    t.evals = schema::read_int_column(f, schema::kEvaluations, n);
    return t;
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
EstimateOptions recorded_settings(const Hdf5File& f, const VerifyReport& rep, unsigned threads) {
    EstimateOptions o;
    o.threads = threads;
    try {
        o.cubature.rel_tol = rep.rel_tol;
        o.cubature.scheme = parse_scheme(rep.scheme);
        o.cubature.algorithm = parse_algorithm(f.attribute_string(attr::kCubatureAlgorithm));
        o.cubature.max_evaluations = static_cast<std::size_t>(f.attribute_int(attr::kMaxEvaluations));
        o.montecarlo.samples = rep.mc_samples;
        o.montecarlo.seed = static_cast<std::uint64_t>(f.attribute_int(attr::kMcSeed));
        validate(o.cubature);
        validate(o.montecarlo, Method::MonteCarlo);
    } catch (const BadInput& e) {
        throw BadTable(f.path(), concat("its provenance gives settings that cannot regenerate rows: ", e.what()));
    }
    return o;
}

// Regenerates `nrows` rows spread over the grid by the recorded settings.
void regenerate(const StoredTable& t, std::size_t nrows, const EstimateOptions& o, VerifyReport& rep) {
    const std::size_t n = t.phi.size();
    std::vector<double> pick;
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < std::min(nrows, n); ++k) {
        const std::size_t i = nrows <= 1 ? 0 : (k * (n - 1)) / (std::min(nrows, n) - 1);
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
    const Hdf5File f = Hdf5File::open_read(path);
    const TableProvenance prov = schema::read_provenance(f);
    schema::require_attributes(f, schema::Need::Verify);
    VerifyReport rep;
    rep.path = path;
    rep.generator_version = prov.generator_version;
    rep.created_utc = prov.created_utc;
    rep.scheme = f.attribute_string(attr::kCubatureScheme);
    rep.rel_tol = prov.rel_tol;
    rep.mc_samples = static_cast<std::size_t>(prov.mc_samples);
    const StoredTable t = read_stored(f);
    rep.n_phi = t.phi.size();
    rep.phi_min = t.phi.front();
    rep.phi_max = t.phi.back();
    check_verdicts(path, t, rep);
    summarise(t, rep);
    regenerate(t, nrows, recorded_settings(f, rep, threads), rep);
    return rep;
}

}  // namespace granflow::tablegen
