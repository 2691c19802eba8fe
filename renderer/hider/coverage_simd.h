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

// inverseBilinear for a batch of samples, lane by lane: both branches computed and selected,
// std::clamp's comparisons kept (so a -0 stays -0), hence the same bits. The corners are one
// micropolygon's, or each lane's own (a micropolygon as each sample's time or lens saw it).
struct InverseBilinear {
    using B = FloatBatch;
    B p00x, p00y, ex, ey, fx, fy, gx, gy, k2, ef;

    InverseBilinear(const Vec2 &q00, const Vec2 &p10, const Vec2 &p01, const Vec2 &p11) {
        const Vec2 e = p10 - q00, f = p01 - q00, g = q00 - p10 + p11 - p01;
        p00x = B(q00.x), p00y = B(q00.y), ex = B(e.x), ey = B(e.y), fx = B(f.x), fy = B(f.y);
        gx = B(g.x), gy = B(g.y);
        k2 = B(g.x * f.y - g.y * f.x), ef = B(e.x * f.y - e.y * f.x);
    }
    // Corners 00, 10, 01, 11 per lane: the same operations as above, lane by lane.
    InverseBilinear(const B px[4], const B py[4])
        : p00x(px[0]),
          p00y(py[0]),
          ex(px[1] - px[0]),
          ey(py[1] - py[0]),
          fx(px[2] - px[0]),
          fy(py[2] - py[0]),
          gx(px[0] - px[1] + px[3] - px[2]),
          gy(py[0] - py[1] + py[3] - py[2]),
          k2(gx * fy - gy * fx),
          ef(ex * fy - ey * fx) {}

    void operator()(const B &x, const B &y, B *u, B *v) const {
        auto clamp01 = [](B t) {
            t = xsimd::select(xsimd::isfinite(t), t, B(0.5f));
            return xsimd::select(t < B(0.0f), B(0.0f), xsimd::select(B(1.0f) < t, B(1.0f), t));
        };
        const B hx = x - p00x, hy = y - p00y;
        const B k1 = ef + (hx * gy - hy * gx), k0 = hx * ey - hy * ex;
        const auto linear = xsimd::abs(k2) < B(1e-6f) * (xsimd::abs(k1) + B(1e-30f));
        const B vLinear = xsimd::select(k1 != B(0.0f), -k0 / k1, B(0.5f));
        B w = k1 * k1 - B(4.0f) * k0 * k2;
        w = xsimd::select(w > B(0.0f), xsimd::sqrt(w), B(0.0f));
        const B v1 = (-k1 - w) / (B(2.0f) * k2), v2 = (-k1 + w) / (B(2.0f) * k2);
        const B vQuadratic = xsimd::select((v1 >= B(-1e-3f)) & (v1 <= B(1 + 1e-3f)), v1, v2);
        *v = clamp01(xsimd::select(linear, vLinear, vQuadratic));
        const B denX = ex + gx * *v, denY = ey + gy * *v;
        *u = clamp01(xsimd::select(xsimd::abs(denX) > xsimd::abs(denY), (hx - fx * *v) / denX,
                                   (hy - fy * *v) / denY));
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

// Integer lanes, as many as SampleLanes (indices and packed pixels held with the samples).
using IntBatch = xsimd::batch<int32_t>;
static_assert(IntBatch::size == SampleLanes);

inline unsigned laneMask(const IntBatch::batch_bool_type &b) {
#if XSIMD_WITH_AVX
    if constexpr (SampleLanes == 8) return unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(b)));
#endif
#if XSIMD_WITH_SSE2
    if constexpr (SampleLanes == 4) return unsigned(_mm_movemask_ps(_mm_castsi128_ps(b)));
#endif
    alignas(xsimd::default_arch::alignment()) int32_t v[SampleLanes];
    xsimd::select(b, IntBatch(1), IntBatch(0)).store_aligned(v);
    unsigned m = 0;
    for (size_t l = 0; l < SampleLanes; ++l) m |= unsigned(v[l] != 0) << l;
    return m;
}

}  // namespace penumbra
