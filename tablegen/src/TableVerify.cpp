#include "granflow/tablegen/TableVerify.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>

#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"
#include "granflow/tablegen/GaussianAverage.hpp"
#include "granflow/tablegen/TableWriter.hpp"

namespace granflow::tablegen {

namespace {

struct Stored {
    std::vector<double> A, An, B, D;
    Coefficients at(std::size_t i) const { return {A[i], An[i], B[i], D[i]}; }
};

Stored read_set(const Hdf5File& f, const std::string& prefix, const std::string& suffix, std::size_t n) {
    Stored s{f.read_double(prefix + "A" + suffix), f.read_double(prefix + "A_normal" + suffix),
             f.read_double(prefix + "B" + suffix), f.read_double(prefix + "D" + suffix)};
    for (const auto* v : {&s.A, &s.An, &s.B, &s.D})
        if (v->size() != n)
            throw make_error("table '", f.path(), "': dataset '", prefix, "...", suffix, "' has ", v->size(),
                             " values but phi_deg has ", n);
    return s;
}

double worst(const Coefficients& a, const Coefficients& b, const Coefficients& scale) {
    return std::max({std::fabs(a.A - b.A) / scale.A, std::fabs(a.A_normal - b.A_normal) / scale.A_normal,
                     std::fabs(a.B - b.B) / scale.B, std::fabs(a.D - b.D) / scale.D});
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
    Hdf5File f = Hdf5File::open_read(path);
    VerifyReport rep;
    rep.path = path;
    const auto version = f.attribute_int("schema_version");
    if (version != kSchemaVersion)
        throw make_error("table '", path, "': schema_version = ", version, " but ", kSchemaVersion, " is required");
    const auto phi = f.read_double("phi_deg");
    rep.n_phi = phi.size();
    if (phi.empty()) throw make_error("table '", path, "': dataset 'phi_deg' is empty");
    for (std::size_t i = 0; i < phi.size(); ++i)
        if (!std::isfinite(phi[i]) || (i > 0 && !(phi[i] > phi[i - 1])))
            throw make_error("table '", path, "': dataset 'phi_deg' must be finite and strictly increasing; entry ",
                             i, " = ", phi[i]);
    rep.phi_min = phi.front();
    rep.phi_max = phi.back();
    auto refuse = [&](const char* attr, auto stored, auto data) {
        if (stored != data)
            throw make_error("table '", path, "': attribute '", attr, "' = ", stored, " but the data give ", data);
    };
    refuse("n_phi", f.attribute_int("n_phi"), static_cast<std::int64_t>(phi.size()));
    refuse("phi_min", f.attribute_double("phi_min"), phi.front());
    refuse("phi_max", f.attribute_double("phi_max"), phi.back());
    rep.generator_version = f.attribute_string("generator_version");
    if (rep.generator_version.empty()) throw make_error("table '", path, "': attribute 'generator_version' is empty");
    rep.created_utc = f.attribute_string("created_utc");
    rep.scheme = f.attribute_string("cubature_scheme");
    rep.rel_tol = f.attribute_double("rel_tol");
    rep.mc_samples = static_cast<std::size_t>(f.attribute_int("mc_samples"));
    const auto seed = static_cast<std::uint64_t>(f.attribute_int("mc_seed"));
    const auto max_eval = static_cast<std::size_t>(f.attribute_int("max_evaluations"));

    const std::size_t n = phi.size();
    const Stored cub = read_set(f, "", "", n), cube = read_set(f, "", "_error", n);
    const Stored mc = read_set(f, "mc_", "", n), mce = read_set(f, "mc_", "_stderr", n);
    const Stored ex = read_set(f, "exact_", "", n), exe = read_set(f, "exact_", "_error", n);
    const auto okc = f.read_int("check_cubature"), okm = f.read_int("check_montecarlo");
    const auto conv = f.read_int("converged"), evals = f.read_int("evaluations");
    for (const auto* v : {&okc, &okm, &conv, &evals})
        if (v->size() != n)
            throw make_error("table '", path, "': the verdict datasets must have ", n, " values, one per phi");
    // The verdicts are recomputed from the stored numbers; the stored flags must agree with them.
    for (std::size_t i = 0; i < n; ++i) {
        const CrossCheck c = cross_check(cub.at(i), cube.at(i), conv[i] == 1 && evals[i] > 0, mc.at(i), mce.at(i),
                                         ex.at(i), exe.at(i));
        if (okc[i] != c.cubature_ok() || okm[i] != c.montecarlo_ok())
            throw make_error("table '", path, "': stored verdicts at phi_deg = ", phi[i], " (check_cubature = ", okc[i],
                             ", check_montecarlo = ", okm[i], ") disagree with its stored values");
        rep.cubature_failures += !c.cubature_ok();
        rep.montecarlo_outliers += !c.montecarlo_ok();
        rep.max_montecarlo_z = std::max(rep.max_montecarlo_z, c.montecarlo_z);
        rep.max_rel_error_vs_exact = std::max(rep.max_rel_error_vs_exact, worst(cub.at(i), ex.at(i), ex.at(i)));
    }
    // Four coefficients per row, each beyond 4 sigma with probability 2 Q(4).
    rep.expected_outliers = static_cast<double>(n) * 4.0 * 2.0 * gsl_cdf_ugaussian_Q(kMonteCarloSigmas);

    for (std::size_t i = 0; i < n; ++i)
        for (double a : kSummaryAngles)
            if (phi[i] == a) rep.summary.push_back({phi[i], cub.at(i), cube.at(i)});
    if (rep.summary.empty())
        for (std::size_t i : {std::size_t{0}, n - 1}) rep.summary.push_back({phi[i], cub.at(i), cube.at(i)});

    std::vector<double> pick;
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < std::min(nrows, n); ++k) {
        const std::size_t i = nrows <= 1 ? 0 : (k * (n - 1)) / (std::min(nrows, n) - 1);
        if (idx.empty() || idx.back() != i) idx.push_back(i), pick.push_back(phi[i]);
    }
    if (!pick.empty()) {
        EstimateOptions o;
        o.threads = threads;
        o.cubature.rel_tol = rep.rel_tol;
        o.cubature.scheme = parse_scheme(rep.scheme);
        o.cubature.algorithm = parse_algorithm(f.attribute_string("cubature_algorithm"));
        o.cubature.max_evaluations = max_eval;
        o.montecarlo.samples = rep.mc_samples;
        o.montecarlo.seed = seed;
        const auto c = estimate(pick, Method::Cubature, o);
        const auto m = estimate(pick, Method::MonteCarlo, o);
        const auto e = estimate(pick, Method::Exact, o);
        for (std::size_t k = 0; k < pick.size(); ++k) {
            const std::size_t i = idx[k];
            RegeneratedRow r{pick[k], cub.at(i), c[k].value, e[k].value};
            r.cubature_mismatch = worst(c[k].value, cub.at(i), cube.at(i));
            r.montecarlo_mismatch = worst(m[k].value, mc.at(i), mce.at(i));
            rep.regenerated.push_back(r);
        }
    }
    return rep;
}

}  // namespace granflow::tablegen
