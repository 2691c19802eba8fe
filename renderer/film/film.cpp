#include "renderer/film/film.h"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace penumbra {

namespace {

using FloatBatch = xsimd::batch<float>;

// FilterTable::weightX (or weightY) of a batch of offsets, lane by lane the same arithmetic.
FloatBatch factorsAt(const FilterTable::Factors &f, const FloatBatch &d) {
    const FloatBatch t = (d + f.radius) * f.scale;
    const auto inside = (t >= FloatBatch(0.0f)) & (t < FloatBatch(float(f.size)));
    const auto index = xsimd::batch_cast<int32_t>(xsimd::select(inside, t, FloatBatch(0.0f)));
    return xsimd::select(inside, FloatBatch::gather(f.table, index), FloatBatch(0.0f));
}

}  // namespace

Film::Film(int xres, int yres, const PixelFilterSpec &filter, const ChannelLayout &layout,
           const PixelRect &filled)
    : xres_(xres), yres_(yres), filter_(filter), layout_(layout) {
    const size_t F = size_t(floatsPerPixel()), row = size_t(xres) * F;
    // (Not value-initialised: the buckets' pages are first touched by the bucket threads, and
    // the frame's set-up, on one thread, does not clear what they will set.)
    data_.reset(new float[row * size_t(yres)]);
    auto clear = [&](int y, int x0, int x1) {
        float *p = data_.get() + size_t(y) * row;
        std::fill(p + size_t(x0) * F, p + size_t(x1) * F, 0.0f);
        for (int x = x0; x < x1; ++x) p[size_t(x) * F + 4] = Infinity;
    };
    const int fx0 = std::clamp(filled.x0, 0, xres), fx1 = std::clamp(filled.x1, fx0, xres);
    for (int y = 0; y < yres; ++y) {
        if (y < filled.y0 || y >= filled.y1 || fx0 >= fx1) {
            clear(y, 0, xres);
        } else {
            clear(y, 0, fx0);
            clear(y, fx1, xres);
        }
    }
}

PixelRect Film::sampleRect(const PixelRect &p) const {
    int mx = int(std::ceil(filter_.radiusX() - 0.5f)),
        my = int(std::ceil(filter_.radiusY() - 0.5f));
    mx = std::max(mx, 0), my = std::max(my, 0);
    return {p.x0 - mx, p.y0 - my, p.x1 + mx, p.y1 + my};
}

void Film::addSamples(const SampleSet &S, const SampleResults &R, const PixelRect &pixels,
                      const float *weights) {
    const int F = floatsPerPixel(), A = layout_.aovFloats;
    const int W = pixels.width(), H = pixels.height();
    // Each pixel sums r g b a, then its weight, weighted depth and depth weight (and a spare),
    // then its output variables: the first eight floats take two four-lane adds per splat.
    constexpr int Sums = 8;
    const int P = Sums + A;
    // Splat every sample into the bucket's pixels whose filter reaches it; each pixel sums its
    // samples in the same order whatever the thread, so images do not depend on threads.
    std::vector<float> acc(size_t(W) * H * P, 0.0f);
    const float rx = filter_.radiusX(), ry = filter_.radiusY();
    // Sample s into `cols` x `rows` pixels from (px0, py0), pixel (i, j) weighted by
    // weightAt(i, j). It captures the sizes as copies: the compiler need not reload what a
    // reference might let the stores through `out` change.
    auto splat = [&R, weights, A, P, W, x0 = pixels.x0, y0 = pixels.y0, base = acc.data()](
                     size_t s, int px0, int py0, int cols, int rows, auto weightAt) {
        const float z = R.depth[s];
        const bool hasDepth = !std::isinf(z);
        // Times w, these add w, w z and w (the depth sums only for samples that saw something).
        const float r = R.color[3 * s], g = R.color[3 * s + 1], b = R.color[3 * s + 2];
        const float zw = hasDepth ? z : 0.0f, nw = hasDepth ? 1.0f : 0.0f;
#if defined(__SSE2__)
        // (Set from registers: four scalar stores loaded as one vector stall the load.)
        const __m128 c0 = _mm_setr_ps(r, g, b, R.alpha[s]), c1 = _mm_setr_ps(1.0f, zw, nw, 0.0f);
#else
        const float c[Sums] = {r, g, b, R.alpha[s], 1.0f, zw, nw, 0.0f};
#endif
        const float *aov = R.values.data() + s * size_t(A);
        auto add = [&](float *out, float w) {
            if (w == 0) return;
#if defined(__SSE2__)
            // (The same products and sums as the scalar loop, four lanes at once.)
            const __m128 wv = _mm_set1_ps(w);
            _mm_storeu_ps(out, _mm_add_ps(_mm_loadu_ps(out), _mm_mul_ps(wv, c0)));
            _mm_storeu_ps(out + 4, _mm_add_ps(_mm_loadu_ps(out + 4), _mm_mul_ps(wv, c1)));
#else
            for (int k = 0; k < Sums; ++k) out[k] += w * c[k];
#endif
            for (int k = 0; k < A; ++k) out[Sums + k] += w * aov[k];
        };
        const float scale = weights ? weights[s] : 1.0f;
        float *row = base + (size_t(py0 - y0) * W + size_t(px0 - x0)) * P;
        const size_t down = size_t(W) * P;
        if (cols == 2 && rows == 2) {
            // Most samples of a filter two pixels wide: the loops below, unrolled.
            add(row, scale * weightAt(0, 0));
            add(row + P, scale * weightAt(1, 0));
            add(row + down, scale * weightAt(0, 1));
            add(row + down + P, scale * weightAt(1, 1));
            return;
        }
        for (int j = 0; j < rows; ++j, row += down)
            for (int i = 0; i < cols; ++i) add(row + size_t(i) * P, scale * weightAt(i, j));
    };
    // Any sample, any filter: the pixels its filter reaches, within the bucket.
    auto splatAny = [&](size_t s) {
        const float sx = S.x[s], sy = S.y[s];
        const int px0 = std::max(pixels.x0, int(std::ceil(sx - rx - 0.5f)));
        const int px1 = std::min(pixels.x1 - 1, int(std::floor(sx + rx - 0.5f)));
        const int py0 = std::max(pixels.y0, int(std::ceil(sy - ry - 0.5f)));
        const int py1 = std::min(pixels.y1 - 1, int(std::floor(sy + ry - 0.5f)));
        if (px0 > px1 || py0 > py1) return;
        const int nx = px1 - px0 + 1, ny = py1 - py0 + 1;
        if (filter_.separable() && nx <= FilterTable::MaxTaps && ny <= FilterTable::MaxTaps) {
            // A separable filter's factors once per column and row: weight(x, y) = wx * wy.
            float wx[FilterTable::MaxTaps], wy[FilterTable::MaxTaps];
            for (int i = 0; i < nx; ++i) wx[i] = filter_.weightX(sx - (px0 + i + 0.5f));
            for (int j = 0; j < ny; ++j) wy[j] = filter_.weightY(sy - (py0 + j + 0.5f));
            splat(s, px0, py0, nx, ny, [&](int i, int j) { return wx[i] * wy[j]; });
        } else {
            splat(s, px0, py0, nx, ny, [&](int i, int j) {
                return filter_.weight(sx - (px0 + i + 0.5f), sy - (py0 + j + 0.5f));
            });
        }
    };
    size_t s = 0;
    if (filter_.separable() && rx <= 1 && ry <= 1) {
        // A filter at most two pixels wide (the default 2x2 Gaussian) reaches 2x2 pixels from
        // almost every sample: their columns, rows and factors are found a batch at a time,
        // with splatAny's arithmetic lane by lane, and the batch's samples splatted in order.
        using IntBatch = xsimd::batch<int32_t>;
        constexpr size_t L = FloatBatch::size;
        alignas(64) int32_t cx[L], cy[L], nx[L], ny[L];
        alignas(64) float wx[2][L], wy[2][L];
        const FilterTable::Factors fx = filter_.factorsX(), fy = filter_.factorsY();
        const FloatBatch half(0.5f);
        for (; s + L <= S.size(); s += L) {
            const FloatBatch x = FloatBatch::load_unaligned(&S.x[s]),
                             y = FloatBatch::load_unaligned(&S.y[s]);
            const IntBatch px0 = xsimd::max(IntBatch(pixels.x0),
                                            xsimd::batch_cast<int32_t>(xsimd::ceil(x - rx - half)));
            const IntBatch px1 = xsimd::min(
                IntBatch(pixels.x1 - 1), xsimd::batch_cast<int32_t>(xsimd::floor(x + rx - half)));
            const IntBatch py0 = xsimd::max(IntBatch(pixels.y0),
                                            xsimd::batch_cast<int32_t>(xsimd::ceil(y - ry - half)));
            const IntBatch py1 = xsimd::min(
                IntBatch(pixels.y1 - 1), xsimd::batch_cast<int32_t>(xsimd::floor(y + ry - half)));
            px0.store_aligned(cx);
            py0.store_aligned(cy);
            (px1 - px0 + 1).store_aligned(nx);
            (py1 - py0 + 1).store_aligned(ny);
            for (int i = 0; i < 2; ++i) {
                factorsAt(fx, x - (xsimd::batch_cast<float>(px0 + i) + half)).store_aligned(wx[i]);
                factorsAt(fy, y - (xsimd::batch_cast<float>(py0 + i) + half)).store_aligned(wy[i]);
            }
            for (size_t k = 0; k < L; ++k) {
                auto weightAt = [&](int i, int j) { return wx[i][k] * wy[j][k]; };
                const size_t sk = s + k;
                if (nx[k] <= 0 || ny[k] <= 0) continue;  // beyond the bucket's pixels
                if (nx[k] > 2 || ny[k] > 2)
                    splatAny(sk);  // a sample exactly a radius from a third pixel
                else
                    splat(sk, cx[k], cy[k], nx[k], ny[k], weightAt);
            }
        }
    }
    for (; s < S.size(); ++s) splatAny(s);
    if (!deep_.empty()) {
        // Each sample once, by the bucket that owns its pixel (margins belong to neighbours).
        for (size_t s = 0; s < S.size(); ++s) {
            int px = int(std::floor(S.x[s])), py = int(std::floor(S.y[s]));
            if (px < pixels.x0 || px >= pixels.x1 || py < pixels.y0 || py >= pixels.y1) continue;
            if (!(R.alpha[s] > 0) || std::isinf(R.depth[s])) continue;
            const float *c = &R.color[3 * s];
            deep_[size_t(py) * xres_ + px].push_back({R.depth[s], c[0], c[1], c[2], R.alpha[s]});
        }
    }
    for (int py = pixels.y0; py < pixels.y1; ++py)
        for (int px = pixels.x0; px < pixels.x1; ++px) {
            const float *a = &acc[(size_t(py - pixels.y0) * W + (px - pixels.x0)) * P];
            float *out = &data_[(size_t(py) * xres_ + px) * F];
            float inv = a[4] != 0 ? 1 / a[4] : 0;
            for (int k = 0; k < 4; ++k) out[k] = a[k] * inv;
            // Depth averages only the samples that saw something; empty pixels stay infinite.
            out[4] = a[6] != 0 ? a[5] / a[6] : Infinity;
            for (int k = 0; k < A; ++k) out[5 + k] = a[Sums + k] * inv;
        }
}

}  // namespace penumbra
