#include "granflow/tablegen/TableWriter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <tuple>

#include "granflow/AtomicFile.hpp"
#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"
#include "granflow/Version.hpp"

namespace granflow::tablegen {

namespace {

using Getter = std::function<double(const Coefficients&)>;
const std::pair<const char*, Getter> kCoefficients[] = {
    {"A", [](const Coefficients& c) { return c.A; }},
    {"A_normal", [](const Coefficients& c) { return c.A_normal; }},
    {"B", [](const Coefficients& c) { return c.B; }},
    {"D", [](const Coefficients& c) { return c.D; }},
};

std::string utc_now() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

// Writes <prefix>A, ..., <prefix>stress_ratio and their errors (<suffix>), and the Jacobian.
void write_method(Hdf5File& f, const std::vector<TableRow>& rows, const CoefficientEstimate TableRow::*which,
                  const std::string& prefix, const std::string& suffix) {
    const std::size_t n = rows.size();
    using Pick = std::function<std::pair<double, double>(const CoefficientEstimate&)>;
    std::vector<std::pair<std::string, Pick>> columns;
    for (const auto& [name, get] : kCoefficients)
        columns.emplace_back(name, [get](const CoefficientEstimate& r) { return std::pair{get(r.value), get(r.error)}; });
    columns.emplace_back("zeta_over_mu", [](const CoefficientEstimate& r) {
        return std::pair{r.value.zeta_over_mu(), r.derived_error.zeta_over_mu};
    });
    columns.emplace_back("stress_ratio", [](const CoefficientEstimate& r) {
        return std::pair{r.value.stress_ratio(), r.derived_error.stress_ratio};
    });
    std::vector<double> v(n), e(n);
    for (const auto& [name, pick] : columns) {
        for (std::size_t i = 0; i < n; ++i) std::tie(v[i], e[i]) = pick(rows[i].*which);
        f.write(prefix + name, v);
        f.write(prefix + name + suffix, e);
    }
    std::vector<double> J(9 * n), Je(9 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& r = rows[i].*which;
        std::copy(r.jacobian.begin(), r.jacobian.end(), J.begin() + 9 * i);
        std::copy(r.jacobian_error.begin(), r.jacobian_error.end(), Je.begin() + 9 * i);
    }
    f.write(prefix + "jacobian", J, {n, 3, 3});
    f.write(prefix + "jacobian" + suffix, Je, {n, 3, 3});
}

}  // namespace

CrossCheck cross_check(const Coefficients& cub, const Coefficients& cub_err, bool converged, const Coefficients& mc,
                       const Coefficients& mc_err, const Coefficients& ex, const Coefficients& ex_err) {
    CrossCheck c;
    for (const auto& [name, get] : kCoefficients) {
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
    write_table_file(out.temp_path(), rows, s);
    out.commit();
}

void write_table_file(const std::string& path, const std::vector<TableRow>& rows, const TableSettings& s) {
    if (rows.empty()) throw make_error("write_table: no rows to write to '", path, "'");
    {
        Hdf5File f = Hdf5File::create(path);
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
        f.write("phi_deg", phi);
        write_method(f, rows, &TableRow::cubature, "", "_error");
        f.write("evaluations", evals);
        f.write("converged", conv);
        write_method(f, rows, &TableRow::montecarlo, "mc_", "_stderr");
        write_method(f, rows, &TableRow::exact, "exact_", "_error");
        f.write("check_cubature", okc);
        f.write("check_montecarlo", okm);
        f.write("cubature_excess", excess);
        f.write("montecarlo_max_z", z);

        f.set_attribute("schema_version", kSchemaVersion);
        f.set_attribute("generator", std::string("granflow tablegen"));
        f.set_attribute("generator_version", std::string(kGitDescribe));
        f.set_attribute("paper", std::string("Savage 1998, J. Fluid Mech. 377, 1-26, eqs. (2.29)-(2.39)"));
        f.set_attribute("created_utc", utc_now());
        f.set_attribute("method", std::string("cubature"));
        f.set_attribute("cubature_scheme", to_string(s.cubature.scheme));
        f.set_attribute("cubature_algorithm", to_string(s.cubature.algorithm));
        f.set_attribute("rel_tol", s.cubature.rel_tol);
        f.set_attribute("abs_tol", s.cubature.abs_tol);
        f.set_attribute("max_evaluations", static_cast<std::int64_t>(s.cubature.max_evaluations));
        f.set_attribute("mc_method", std::string("pseudo-random: GSL mt19937, ziggurat Gaussian"));
        f.set_attribute("mc_samples", static_cast<std::int64_t>(s.montecarlo.samples));
        f.set_attribute("mc_seed", static_cast<std::int64_t>(s.montecarlo.seed));
        f.set_attribute("mc_sigmas", kMonteCarloSigmas);
        f.set_attribute("exact_method", std::string("Carlson R_D (GSL), docs/carlson-reduction.md"));
        f.set_attribute("grid", s.grid);
        f.set_attribute("grid_step", s.grid_step);
        f.set_attribute("grid_per_octave", s.grid_per_octave);
        f.set_attribute("phi_min", phi.front());
        f.set_attribute("phi_max", phi.back());
        f.set_attribute("n_phi", static_cast<std::int64_t>(n));
        f.set_attribute("jacobian_layout", std::string("[phi][i][k] = d<sigma_i>/d<e_k>, i,k in (xx, yy, xy), units a/eps"));
        f.set_attribute("threads", static_cast<std::int64_t>(s.threads));
        f.set_attribute("elapsed_seconds", s.elapsed_seconds);
        f.close();
    }
}

}  // namespace granflow::tablegen
