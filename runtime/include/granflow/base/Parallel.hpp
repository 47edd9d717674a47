#pragma once
// One pool over independent items (angles, cases): tablegen's batch APIs and `granflow figures`'
// continuation searches run in parallel.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "granflow/base/Progress.hpp"

namespace granflow {

/// Calls one(i) for every i in [0, n) on `threads` threads (this one included), each i once.
/// progress({done, n}), if set, is called after each item, from one thread at a time. The first
/// exception stops the remaining items and is rethrown here.
template <class One>
void parallel_for(std::size_t n, unsigned threads, const ProgressCallback& progress,
                  One&& one) {
    std::atomic<std::size_t> next{0};
    std::size_t done = 0;
    std::mutex mtx;
    std::exception_ptr failure;
    auto worker = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < n;) {
            try {
                one(i);
            } catch (...) {
                std::lock_guard lock(mtx);
                if (!failure) failure = std::current_exception();
                next = n;
                return;
            }
            std::lock_guard lock(mtx);
            ++done;
            if (progress) progress({done, n, 0, 0, {}});
        }
    };
    const unsigned k = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::min<std::size_t>(n, 1u << 20))));
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < k; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace granflow
