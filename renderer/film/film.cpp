#include "renderer/film/film.h"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace penumbra {

Film::Film(int xres, int yres, const PixelFilterSpec &filter, const ChannelLayout &layout)
    : xres_(xres), yres_(yres), filter_(filter), layout_(layout) {
    data_.assign(size_t(xres) * yres * floatsPerPixel(), 0.0f);
    for (size_t i = 0; i < size_t(xres) * yres; ++i) data_[i * floatsPerPixel() + 4] = Infinity;
}

PixelRect Film::sampleRect(const PixelRect &p) const {
    int mx = int(std::ceil(filter_.radiusX() - 0.5f)),
        my = int(std::ceil(filter_.radiusY() - 0.5f));
    mx = std::max(mx, 0), my = std::max(my, 0);
    return {p.x0 - mx, p.y0 - my, p.x1 + mx, p.y1 + my};
}

void Film::addSamples(const SampleSet &S, const SampleResults &R, const PixelRect &pixels,
                      const float *weights) {
    const int F = floatsPerPixel();
    const int W = pixels.width(), H = pixels.height();
    // Splat every sample into the bucket's pixels whose filter reaches it; each pixel sums its
    // samples in the same order whatever the thread, so images do not depend on threads.
    std::vector<float> sum(size_t(W) * H * F, 0.0f), wsum(size_t(W) * H, 0.0f),
        zsum(size_t(W) * H, 0.0f), zw(size_t(W) * H, 0.0f);
    const float rx = filter_.radiusX(), ry = filter_.radiusY();
    const int A = layout_.aovFloats;
    for (size_t s = 0; s < S.size(); ++s) {
        float sx = S.x[s], sy = S.y[s];
        int px0 = std::max(pixels.x0, int(std::ceil(sx - rx - 0.5f)));
        int px1 = std::min(pixels.x1 - 1, int(std::floor(sx + rx - 0.5f)));
        int py0 = std::max(pixels.y0, int(std::ceil(sy - ry - 0.5f)));
        int py1 = std::min(pixels.y1 - 1, int(std::floor(sy + ry - 0.5f)));
        if (px0 > px1 || py0 > py1) continue;
        const int nx = px1 - px0 + 1, ny = py1 - py0 + 1;
        const float ca[4] = {R.color[3 * s], R.color[3 * s + 1], R.color[3 * s + 2], R.alpha[s]};
#if defined(__SSE2__)
        const __m128 cv = _mm_loadu_ps(ca);
#endif
        const float z = R.depth[s];
        const float *aov = R.values.data() + s * size_t(A);
        const float scale = weights ? weights[s] : 1.0f;
        const bool hasDepth = !std::isinf(z);
        // A separable filter's factors once per column and row: weight(x, y) = wx * wy.
        float wx[FilterTable::MaxTaps], wy[FilterTable::MaxTaps];
        const bool separable =
            filter_.separable() && nx <= FilterTable::MaxTaps && ny <= FilterTable::MaxTaps;
        if (separable) {
            for (int i = 0; i < nx; ++i) wx[i] = filter_.weightX(sx - (px0 + i + 0.5f));
            for (int j = 0; j < ny; ++j) wy[j] = filter_.weightY(sy - (py0 + j + 0.5f));
        }
        const size_t first = size_t(py0 - pixels.y0) * W + size_t(px0 - pixels.x0);
        float *row = &sum[first * F], *ws = &wsum[first], *zs = &zsum[first], *zn = &zw[first];
        for (int j = 0; j < ny; ++j, row += size_t(W) * F, ws += W, zs += W, zn += W) {
            float *out = row;
            for (int i = 0; i < nx; ++i, out += F) {
                float w = scale * (separable ? wx[i] * wy[j]
                                             : filter_.weight(sx - (px0 + i + 0.5f),
                                                              sy - (py0 + j + 0.5f)));
                if (w == 0) continue;
#if defined(__SSE2__)
                // (The same products and sums as the scalar loop, four lanes at once.)
                _mm_storeu_ps(out, _mm_add_ps(_mm_loadu_ps(out), _mm_mul_ps(_mm_set1_ps(w), cv)));
#else
                for (int k = 0; k < 4; ++k) out[k] += w * ca[k];
#endif
                for (int k = 0; k < A; ++k) out[5 + k] += w * aov[k];
                ws[i] += w;
                if (hasDepth) {
                    zs[i] += w * z;
                    zn[i] += w;
                }
            }
        }
    }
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
            size_t p = size_t(py - pixels.y0) * W + (px - pixels.x0);
            float *out = &data_[(size_t(py) * xres_ + px) * F];
            float inv = wsum[p] != 0 ? 1 / wsum[p] : 0;
            for (int i = 0; i < F; ++i) out[i] = sum[p * F + i] * inv;
            // Depth averages only the samples that saw something; empty pixels stay infinite.
            out[4] = zw[p] != 0 ? zsum[p] / zw[p] : Infinity;
        }
}

}  // namespace penumbra
