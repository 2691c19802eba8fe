// A lazily split piece of a frame, binned to the buckets it reaches: split by the first bucket
// that needs it and freed after the last, so that pieces live only while buckets in flight
// need them.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "renderer/util/bytes.h"

namespace penumbra {

// The buckets [x0, x1] x [y0, y1] (inclusive) that a raster bound reaches; empty when x0 > x1.
struct BucketSpan {
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
    int count() const { return x0 > x1 || y0 > y1 ? 0 : (x1 - x0 + 1) * (y1 - y0 + 1); }
    BucketSpan within(const BucketSpan &o) const {
        return {std::max(x0, o.x0), std::min(x1, o.x1), std::max(y0, o.y0), std::min(y1, o.y1)};
    }
    size_t index(int i, int j) const { return size_t((j - y0) * (x1 - x0 + 1) + i - x0); }
};

// What one split yields, binned to the buckets of its span. A primitive splits into coarse
// pieces and each coarse piece into pieces to dice.
template <typename Child, typename ChildSlot>
struct SplitSlot {
    BucketSpan span;
    std::mutex mutex;
    bool split = false;
    std::vector<Child> children;
    std::unique_ptr<ChildSlot[]> slots;  // one per child
    // The children each bucket of the span needs, in order: bucket (i, j)'s are binned[start[k]]
    // to binned[start[k + 1]] for k = span.index(i, j).
    std::vector<int> start, binned;
    uint64_t bytes = 0;           // held since the split, for the gauge
    std::atomic<int> buckets{0};  // still to come

    template <typename F>
    void forEachIn(int i, int j, F f) const {
        const size_t k = span.index(i, j);
        for (int q = start[k]; q < start[k + 1]; ++q) f(binned[size_t(q)]);
    }
    // The heap bytes the split holds.
    uint64_t heldBytes() const {
        return heapBytes(children) + heapBytes(start) + heapBytes(binned) +
               (slots ? children.size() * sizeof(ChildSlot) : 0);
    }
    // A bucket is done with the slot; after the last, what it split into is freed. Returns the
    // bytes freed (0 before the last bucket).
    uint64_t release() {
        if (--buckets > 0) return 0;
        std::lock_guard lock(mutex);
        // (Swapped with empty vectors: assigning {} would clear them but keep their storage.)
        std::vector<Child>().swap(children);
        slots.reset();
        std::vector<int>().swap(start);
        std::vector<int>().swap(binned);
        return std::exchange(bytes, 0);
    }
};

}  // namespace penumbra
