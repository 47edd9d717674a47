#pragma once
// The random and quasi-random normal streams of the Monte Carlo and Sobol estimators (GSL).
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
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

}  // namespace granflow::tablegen::detail
