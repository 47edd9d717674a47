#pragma once
// The random and quasi-random normal streams of the Monte Carlo and Sobol estimators (GSL), and
// the running moments they accumulate.
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "granflow/base/Error.hpp"

namespace granflow::tablegen::detail {

using RngPtr = std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)>;
using QrngPtr = std::unique_ptr<gsl_qrng, decltype(&gsl_qrng_free)>;

/// A Mersenne Twister seeded from a per-case stream seed (stream_seed, GaussianAverage.hpp).
inline RngPtr make_rng(std::uint64_t seed) {
    RngPtr r(gsl_rng_alloc(gsl_rng_mt19937), &gsl_rng_free);
    if (!r) throw make_error("montecarlo: cannot allocate the GSL random number generator");
    gsl_rng_set(r.get(), static_cast<unsigned long>(seed & 0xffffffffu) | 1ul);
    return r;
}

/// A 3-D Sobol sequence.
inline QrngPtr make_sobol3() {
    QrngPtr q(gsl_qrng_alloc(gsl_qrng_sobol, 3), &gsl_qrng_free);
    if (!q) throw make_error("sobol: cannot allocate the GSL Sobol generator");
    return q;
}

/// The next n points of q, shifted by `shift` modulo 1 (Cranley-Patterson) and mapped to
/// standard normals: x holds 3 n values.
inline void shifted_sobol_normals(gsl_qrng* q, const double shift[3], double* x, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        double u[3];
        gsl_qrng_get(q, u);
        for (int j = 0; j < 3; ++j) {
            double v = u[j] + shift[j];
            v -= std::floor(v);
            v = std::clamp(v, 1e-300, 1.0 - 0x1p-53);
            x[3 * i + j] = gsl_cdf_ugaussian_Pinv(v);
        }
    }
}

/// The `per` points of one random shift, in blocks: block(x, n) gets n points (3 n normals).
/// `x` is the caller's buffer of 3 * block_size values.
template <class Block>
void for_each_sobol_block(gsl_qrng* q, const double shift[3], std::size_t per, std::vector<double>& x, Block&& block) {
    const std::size_t block_size = x.size() / 3;
    gsl_qrng_init(q);
    for (std::size_t done = 0; done < per;) {
        const std::size_t n = std::min(block_size, per - done);
        shifted_sobol_normals(q, shift, x.data(), n);
        block(x.data(), n);
        done += n;
    }
}

/// `samples` points of independent standard normals in R^3 from `rng`, in blocks: block(x, n)
/// gets n points (3 n normals, in the order drawn). `x` is the caller's buffer of 3 * block_size
/// values. The Monte Carlo twin of for_each_sobol_block.
template <class Block>
void for_each_gaussian_block(gsl_rng* rng, std::size_t samples, std::vector<double>& x, Block&& block) {
    const std::size_t block_size = x.size() / 3;
    for (std::size_t done = 0; done < samples;) {
        const std::size_t n = std::min(block_size, samples - done);
        for (std::size_t i = 0; i < 3 * n; ++i) x[i] = gsl_ran_gaussian_ziggurat(rng, 1.0);
        block(x.data(), n);
        done += n;
    }
}

/// The one running-moment accumulator of the Monte Carlo and Sobol estimators: Welford's update
/// of the means, the variances and, for the pairs asked for, the co-moments. Raw sums of squares
/// less the squared sum cancel: near yield a component varies by 1e-12 of itself, and that
/// difference of two rounded sums is noise (a zero or negative variance).
template <std::size_t N, std::size_t P = 0>
class Moments {
public:
    using Pairs = std::array<std::pair<unsigned, unsigned>, P>;
    Moments() = default;
    explicit Moments(const Pairs& pairs) : pairs_(pairs) {}
    /// One sample of the N components.
    void add(const double* f) {
        n_ += 1;
        double d[N];
        for (std::size_t c = 0; c < N; ++c) {
            d[c] = f[c] - mean_[c];
            mean_[c] += d[c] / n_;
            m2_[c] += d[c] * (f[c] - mean_[c]);
        }
        for (std::size_t k = 0; k < P; ++k) c2_[k] += d[pairs_[k].first] * (f[pairs_[k].second] - mean_[pairs_[k].second]);
    }
    /// n samples, one after the other, N values each.
    void add(const double* f, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) add(f + i * N);
    }
    double count() const { return n_; }
    double mean(std::size_t c) const { return mean_[c]; }
    /// The variance of the mean of component c, and its standard error.
    double var_mean(std::size_t c) const { return m2_[c] / (n_ - 1) / n_; }
    double stderr_of_mean(std::size_t c) const { return std::sqrt(std::max(0.0, var_mean(c))); }
    /// The covariance of the means of the k-th pair.
    double cov_mean(std::size_t k) const { return c2_[k] / (n_ - 1) / n_; }

private:
    double n_ = 0, mean_[N] = {}, m2_[N] = {}, c2_[P > 0 ? P : 1] = {};
    Pairs pairs_{};
};

}  // namespace granflow::tablegen::detail
