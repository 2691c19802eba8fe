// The point-in-micropolygon test of coverage.h for a batch of samples at once (xsimd: as many
// floats as the build's SIMD registers hold, 4 with SSE2). Each lane does the scalar test's
// operations in the same order, with no fused multiply-add, so the answers agree to the bit:
// the half-open edge rule still gives a sample on a shared edge to exactly one micropolygon.
#pragma once

#include <xsimd/xsimd.hpp>

#include "renderer/hider/coverage.h"

namespace penumbra {

using FloatBatch = xsimd::batch<float>;
constexpr size_t SampleLanes = FloatBatch::size;

// A micropolygon's boundary (p00 p10 p11 p01) as crossesEdge sees it: horizontal edges
// dropped, the others oriented upward (a below b).
struct QuadEdges {
    int count = 0;
    float ax[4], ay[4], by[4], dx[4], dy[4];  // dx = b.x - a.x, dy = b.y - a.y

    QuadEdges(const Vec2 &p00, const Vec2 &p10, const Vec2 &p01, const Vec2 &p11) {
        add(p00, p10);
        add(p10, p11);
        add(p11, p01);
        add(p01, p00);
    }

    // Lanes whose sample (x, y) lies inside: insideQuad's even-odd rule.
    FloatBatch::batch_bool_type inside(const FloatBatch &x, const FloatBatch &y) const {
        FloatBatch::batch_bool_type in(false);
        for (int k = 0; k < count; ++k) {
            FloatBatch ayk(ay[k]);
            auto span = (y >= ayk) & (y < FloatBatch(by[k]));
            FloatBatch e =
                FloatBatch(dx[k]) * (y - ayk) - FloatBatch(dy[k]) * (x - FloatBatch(ax[k]));
            in = in ^ (span & (e > FloatBatch(0.0f)));
        }
        return in;
    }

  private:
    void add(Vec2 a, Vec2 b) {
        if (a.y == b.y) return;
        if (a.y > b.y) std::swap(a, b);
        ax[count] = a.x, ay[count] = a.y, by[count] = b.y;
        dx[count] = b.x - a.x, dy[count] = b.y - a.y;
        ++count;
    }
};

// Lanes whose sample (x, y) lies inside that lane's own micropolygon, its corners in grid order
// (p00, p10, p01, p11) as x[4], y[4]: insideQuad, lane by lane, for corners that move with
// each sample (the lens shift).
inline FloatBatch::batch_bool_type insideQuad(const FloatBatch px[4], const FloatBatch py[4],
                                              const FloatBatch &x, const FloatBatch &y) {
    constexpr int edges[4][2] = {{0, 1}, {1, 3}, {3, 2}, {2, 0}};
    FloatBatch::batch_bool_type in(false);
    for (const auto &[a, b] : edges) {
        // Oriented upward; a horizontal edge crosses nothing.
        auto swap = py[a] > py[b];
        FloatBatch ax = xsimd::select(swap, px[b], px[a]), ay = xsimd::select(swap, py[b], py[a]);
        FloatBatch bx = xsimd::select(swap, px[a], px[b]), by = xsimd::select(swap, py[a], py[b]);
        auto span = (py[a] != py[b]) & (y >= ay) & (y < by);
        FloatBatch e = (bx - ax) * (y - ay) - (by - ay) * (x - ax);
        in = in ^ (span & (e > FloatBatch(0.0f)));
    }
    return in;
}

// Bit l of the result: lane l of `b` is true.
inline unsigned laneMask(const FloatBatch::batch_bool_type &b) {
#if XSIMD_WITH_AVX
    if constexpr (SampleLanes == 8) return unsigned(_mm256_movemask_ps(b));
#endif
#if XSIMD_WITH_SSE2
    if constexpr (SampleLanes == 4) return unsigned(_mm_movemask_ps(b));
#endif
    alignas(xsimd::default_arch::alignment()) float v[SampleLanes];
    xsimd::select(b, FloatBatch(1.0f), FloatBatch(0.0f)).store_aligned(v);
    unsigned m = 0;
    for (size_t l = 0; l < SampleLanes; ++l) m |= unsigned(v[l] != 0) << l;
    return m;
}

}  // namespace penumbra
