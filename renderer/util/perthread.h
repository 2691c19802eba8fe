// Statistics each worker thread adds to on its own and a reader sums afterwards (pbrt-v4 keeps
// its statistics per thread too): no atomic read-modify-write shared between threads, no cache
// line that bounces between cores, in loops that run per grid or per batch of points.
#pragma once

#include <chrono>
#include <cstdint>

#include <tbb/enumerable_thread_specific.h>

namespace penumbra {

// One T per thread that touched it; T must be default-constructible and have operator+=.
template <typename T>
class PerThread {
  public:
    // This thread's T. Const: counting is not a change to what the owner computes.
    T &local() const { return values_.local(); }
    // The sum over threads (integers: the same in any order).
    T sum() const {
        T total{};
        for (const T &v : values_) total += v;
        return total;
    }

  private:
    mutable tbb::enumerable_thread_specific<T> values_;
};

// Nanoseconds spent in a stage, summed over threads.
struct StageNanos {
    int64_t nanos = 0;
    StageNanos &operator+=(const StageNanos &o) {
        nanos += o.nanos;
        return *this;
    }
    template <typename TimePoint>
    void add(TimePoint a, TimePoint b) {
        nanos += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
    double seconds() const { return double(nanos) * 1e-9; }
};

// Things done (lookups, rays, samples) and the time they took.
struct TimedCount {
    uint64_t count = 0;
    StageNanos time;
    TimedCount &operator+=(const TimedCount &o) {
        count += o.count, time += o.time;
        return *this;
    }
};

}  // namespace penumbra
