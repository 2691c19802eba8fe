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

// inverseBilinear for a batch of samples in one micropolygon, lane by lane: both branches
// computed and selected, std::clamp's comparisons kept (so a -0 stays -0), hence the same bits.
struct InverseBilinear {
    Vec2 p00, e, f, g;
    float k2, ef;

    InverseBilinear(const Vec2 &q00, const Vec2 &p10, const Vec2 &p01, const Vec2 &p11)
        : p00(q00),
          e(p10 - q00),
          f(p01 - q00),
          g(q00 - p10 + p11 - p01),
          k2(g.x * f.y - g.y * f.x),
          ef(e.x * f.y - e.y * f.x) {}

    void operator()(const FloatBatch &x, const FloatBatch &y, FloatBatch *u, FloatBatch *v) const {
        using B = FloatBatch;
        auto clamp01 = [](B t) {
            t = xsimd::select(xsimd::isfinite(t), t, B(0.5f));
            return xsimd::select(t < B(0.0f), B(0.0f), xsimd::select(B(1.0f) < t, B(1.0f), t));
        };
        const B hx = x - B(p00.x), hy = y - B(p00.y);
        const B K2(k2);
        const B k1 = B(ef) + (hx * B(g.y) - hy * B(g.x)), k0 = hx * B(e.y) - hy * B(e.x);
        const auto linear = xsimd::abs(K2) < B(1e-6f) * (xsimd::abs(k1) + B(1e-30f));
        const B vLinear = xsimd::select(k1 != B(0.0f), -k0 / k1, B(0.5f));
        B w = k1 * k1 - B(4.0f) * k0 * K2;
        w = xsimd::select(w > B(0.0f), xsimd::sqrt(w), B(0.0f));
        const B v1 = (-k1 - w) / (B(2.0f) * K2), v2 = (-k1 + w) / (B(2.0f) * K2);
        const B vQuadratic = xsimd::select((v1 >= B(-1e-3f)) & (v1 <= B(1 + 1e-3f)), v1, v2);
        *v = clamp01(xsimd::select(linear, vLinear, vQuadratic));
        const B denX = B(e.x) + B(g.x) * *v, denY = B(e.y) + B(g.y) * *v;
        *u = clamp01(xsimd::select(xsimd::abs(denX) > xsimd::abs(denY), (hx - B(f.x) * *v) / denX,
                                   (hy - B(f.y) * *v) / denY));
    }
};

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
