#include "granflow/averaging/TableWriter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "granflow/io/AtomicFile.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/io/Hdf5File.hpp"
#include "granflow/Version.hpp"

namespace granflow::tablegen {

namespace {

using schema::Column;
using schema::Source;
namespace attr = schema::attr;

double coefficient(const Coefficients& c, Column col) {
    switch (col) {
        case Column::A: return c.A;
        case Column::ANormal: return c.A_normal;
        case Column::B: return c.B;
        default: return c.D;
    }
}

// A per-phi column's value and error in one estimate; the derived ratios carry their own errors.
std::pair<double, double> pick(const CoefficientEstimate& r, Column col) {
    switch (col) {
        case Column::ZetaOverMu: return {r.value.zeta_over_mu(), r.derived_error.zeta_over_mu};
        case Column::StressRatio: return {r.value.stress_ratio(), r.derived_error.stress_ratio};
        default: return {coefficient(r.value, col), coefficient(r.error, col)};
    }
}

std::string utc_now() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, schema::kCreatedUtcFormat, &tm);
    return buf;
}

// Writes every column of one source (values and errors, schema::kColumns in order).
void write_source(Hdf5File& f, const std::vector<TableRow>& rows, const CoefficientEstimate TableRow::*which,
                  Source source) {
    const std::size_t n = rows.size();
    for (const auto& c : schema::kColumns) {
        std::vector<double> v, e;
        for (const auto& row : rows) {
            const CoefficientEstimate& r = row.*which;
            if (c.shape == schema::Shape::PerPhi3x3) {
                v.insert(v.end(), r.jacobian.begin(), r.jacobian.end());
                e.insert(e.end(), r.jacobian_error.begin(), r.jacobian_error.end());
            } else {
                const auto [value, error] = pick(r, c.column);
                v.push_back(value);
                e.push_back(error);
            }
        }
        std::vector<std::size_t> dims = {n};
        if (c.shape == schema::Shape::PerPhi3x3) dims = {n, 3, 3};
        f.write(schema::value_dataset(source, c.column), v, dims);
        f.write(schema::error_dataset(source, c.column), e, dims);
    }
}

void write_datasets(Hdf5File& f, const std::vector<TableRow>& rows) {
    const std::size_t n = rows.size();
    std::vector<double> phi(n), excess(n), z(n);
    std::vector<std::int64_t> evals(n), conv(n), okc(n), okm(n);
    for (std::size_t i = 0; i < n; ++i) {
        phi[i] = rows[i].exact.phi_deg;
        const CrossCheck c = cross_check(rows[i]);
        excess[i] = c.cubature_excess;
        z[i] = c.montecarlo_z;
        okc[i] = c.cubature_ok();
        okm[i] = c.montecarlo_ok();
        evals[i] = static_cast<std::int64_t>(rows[i].cubature.evaluations);
        conv[i] = rows[i].cubature.converged;
    }
    f.write(schema::kPhiDeg, phi);
    write_source(f, rows, &TableRow::cubature, Source::Cubature);
    f.write(schema::kEvaluations, evals);
    f.write(schema::kConverged, conv);
    write_source(f, rows, &TableRow::montecarlo, Source::MonteCarlo);
    write_source(f, rows, &TableRow::exact, Source::Exact);
    f.write(schema::kCheckCubature, okc);
    f.write(schema::kCheckMonteCarlo, okm);
    f.write(schema::kCubatureExcess, excess);
    f.write(schema::kMonteCarloMaxZ, z);
}

void write_attributes(Hdf5File& f, const std::vector<TableRow>& rows, const TableSettings& s) {
    using std::string;
    f.set_attribute(attr::kSchemaVersion, kTableSchemaVersion);
    f.set_attribute(attr::kGenerator, string(schema::kGeneratorName));
    f.set_attribute(attr::kGeneratorVersion, string(kGitDescribe));
    f.set_attribute(attr::kPaper, string("Savage 1998, J. Fluid Mech. 377, 1-26, eqs. (2.29)-(2.39)"));
    f.set_attribute(attr::kCreatedUtc, utc_now());
    f.set_attribute(attr::kMethod, string(schema::kMethodCubature));
    f.set_attribute(attr::kCubatureScheme, to_string(s.cubature.scheme));
    f.set_attribute(attr::kCubatureAlgorithm, to_string(s.cubature.algorithm));
    f.set_attribute(attr::kRelTol, s.cubature.rel_tol);
    f.set_attribute(attr::kAbsTol, s.cubature.abs_tol);
    f.set_attribute(attr::kMaxEvaluations, static_cast<std::int64_t>(s.cubature.max_evaluations));
    f.set_attribute(attr::kMcMethod, string("pseudo-random: GSL mt19937, ziggurat Gaussian"));
    f.set_attribute(attr::kMcSamples, static_cast<std::int64_t>(s.montecarlo.samples));
    f.set_attribute(attr::kMcSeed, static_cast<std::int64_t>(s.montecarlo.seed));
    f.set_attribute(attr::kMcSigmas, kMonteCarloSigmas);
    f.set_attribute(attr::kExactMethod, string("Carlson R_D (GSL), docs/carlson-reduction.md"));
    f.set_attribute(attr::kGrid, s.grid);
    f.set_attribute(attr::kGridStep, s.grid_step);
    f.set_attribute(attr::kGridPerOctave, s.grid_per_octave);
    f.set_attribute(attr::kPhiMin, rows.front().exact.phi_deg);
    f.set_attribute(attr::kPhiMax, rows.back().exact.phi_deg);
    f.set_attribute(attr::kNPhi, static_cast<std::int64_t>(rows.size()));
    f.set_attribute(attr::kJacobianLayout, string(schema::kJacobianLayoutText));
    f.set_attribute(attr::kThreads, static_cast<std::int64_t>(s.threads));
    f.set_attribute(attr::kElapsedSeconds, s.elapsed_seconds);
}

}  // namespace

CrossCheck cross_check(const Coefficients& cub, const Coefficients& cub_err, bool converged, const Coefficients& mc,
                       const Coefficients& mc_err, const Coefficients& ex, const Coefficients& ex_err) {
    CrossCheck c;
    for (Column col : schema::kCoefficientColumns) {
        auto get = [col](const Coefficients& x) { return coefficient(x, col); };
        const double dc = std::fabs(get(cub) - get(ex));
        c.cubature_excess = std::max(c.cubature_excess, dc == 0 ? 0.0 : dc / (get(cub_err) + get(ex_err)));
        c.montecarlo_z = std::max(c.montecarlo_z, std::fabs(get(mc) - get(ex)) / get(mc_err));
    }
    if (!converged) c.cubature_excess = HUGE_VAL;
    return c;
}

CrossCheck cross_check(const TableRow& r) {
    return cross_check(r.cubature.value, r.cubature.error, r.cubature.converged, r.montecarlo.value, r.montecarlo.error,
                       r.exact.value, r.exact.error);
}

void write_table(const std::string& path, const std::vector<TableRow>& rows, const TableSettings& s) {
    if (rows.empty()) throw make_error("write_table: no rows to write to '", path, "'");
    AtomicFile out(path);
    try {
        write_table_file(out.temp_path(), rows, s);
    } catch (OutputError& e) {
        e.set_path(path);  // the file asked for, not its temporary
        throw;
    }
    out.commit();
}

void write_table_file(const std::string& path, const std::vector<TableRow>& rows, const TableSettings& s) {
    if (rows.empty()) throw make_error("write_table: no rows to write to '", path, "'");
    Hdf5File f = Hdf5File::create(path, Hdf5File::Checksum::Block);  // TableFile.hpp: the checksum block
    write_datasets(f, rows);
    write_attributes(f, rows, s);
    f.close();
}

}  // namespace granflow::tablegen
