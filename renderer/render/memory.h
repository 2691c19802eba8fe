// What a frame will hold at its largest, estimated before it renders, against the memory limit
// (Option "limits" "memory"): settings it cannot hold are a FILE:LINE error at the request that
// asked for them, not an allocation failure after minutes.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "renderer/scene/scene.h"

namespace penumbra {

// Bytes a diced piece may cost while a frame holds it: the piece and a share of its grid.
constexpr size_t PieceBytes = 4096;

// Throws RibError when the film, one bucket's samples per thread, or a light's maps would need
// more than the limit.
void checkFrameMemory(const Scene &scene, int threads);

// The most pieces the dicer may keep for one frame within the limit.
size_t pieceBudget(const Options &options);

// Bytes that threads hold at once (grids, buckets) and the most they ever held together. Shared
// and atomic, but touched once per grid or bucket, not per sample.
class MemoryGauge {
  public:
    void add(uint64_t bytes) {
        uint64_t now = now_.fetch_add(bytes, std::memory_order_relaxed) + bytes;
        uint64_t peak = peak_.load(std::memory_order_relaxed);
        while (now > peak && !peak_.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
        }
    }
    void remove(uint64_t bytes) { now_.fetch_sub(bytes, std::memory_order_relaxed); }
    uint64_t peak() const { return peak_.load(std::memory_order_relaxed); }

  private:
    std::atomic<uint64_t> now_{0}, peak_{0};
};

}  // namespace penumbra
