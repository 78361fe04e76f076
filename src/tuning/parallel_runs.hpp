#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "ballplate/tuning/gain_tuner.hpp"

namespace ballplate::tuning {

/// Runs `work(i)` for i in [0, count) on `threadsWanted` threads (0: one per core), reporting
/// progress between `from` and `to` from the calling thread only, so the caller's callback
/// need not lock. Rethrows the first exception; throws TuneCancelled if `progress` says stop.
template <typename Work>
void forEachInParallel(unsigned threadsWanted, int count, const Work& work,
                       const TuneProgress& progress, double from, double to) {
    const unsigned workers =
        threadsWanted > 0 ? threadsWanted : std::max(1u, std::thread::hardware_concurrency());
    std::atomic<int> next{0};
    std::atomic<int> done{0};
    std::atomic<bool> stop{false};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto runOne = [&](int i) {
        try {
            work(i);
        } catch (...) {
            std::lock_guard lock(failureMutex);
            if (!failure)
                failure = std::current_exception();
            stop = true;
        }
        ++done;
    };
    std::vector<std::thread> helpers;
    for (unsigned w = 1; w < workers; ++w) {
        helpers.emplace_back([&] {
            for (int i = next++; i < count && !stop; i = next++)
                runOne(i);
        });
    }
    bool cancelled = false;
    for (int i = next++; i < count && !stop; i = next++) {
        runOne(i);
        if (progress && !progress(from + (to - from) * done / count)) {
            cancelled = true;
            stop = true;
        }
    }
    for (auto& t : helpers)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
    if (cancelled)
        throw TuneCancelled();
}

}  // namespace ballplate::tuning
