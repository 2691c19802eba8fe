#include "renderer/film/film.h"

#include <cmath>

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
        const float *c = &R.color[3 * s];
        const float a = R.alpha[s], z = R.depth[s];
        const float *aov = R.values.data() + s * size_t(A);
        const float scale = weights ? weights[s] : 1.0f;
        for (int py = py0; py <= py1; ++py)
            for (int px = px0; px <= px1; ++px) {
                float w = scale * filter_.weight(sx - (px + 0.5f), sy - (py + 0.5f));
                if (w == 0) continue;
                size_t p = size_t(py - pixels.y0) * W + (px - pixels.x0);
                float *out = &sum[p * F];
                out[0] += w * c[0], out[1] += w * c[1], out[2] += w * c[2], out[3] += w * a;
                for (int i = 0; i < A; ++i) out[5 + i] += w * aov[i];
                wsum[p] += w;
                if (!std::isinf(z)) {
                    zsum[p] += w * z;
                    zw[p] += w;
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
