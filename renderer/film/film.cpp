#include "renderer/film/film.h"

#include <cmath>

namespace penumbra {

Film::Film(int xres, int yres, const PixelFilterSpec &filter, const ChannelLayout &layout)
    : xres_(xres), yres_(yres), filter_(filter), layout_(layout) {
    data_.assign(size_t(xres) * yres * floatsPerPixel(), 0.0f);
    for (size_t i = 0; i < size_t(xres) * yres; ++i) data_[i * floatsPerPixel() + 4] = Infinity;
}

PixelRect Film::sampleRect(const PixelRect &p) const {
    int mx = int(std::ceil(filter_.radiusX() - 0.5f)), my = int(std::ceil(filter_.radiusY() - 0.5f));
    mx = std::max(mx, 0), my = std::max(my, 0);
    return {p.x0 - mx, p.y0 - my, p.x1 + mx, p.y1 + my};
}

void Film::addBucket(const Hider &hider, const PixelRect &pixels) {
    const SampleSet &S = hider.samples();
    const int N = S.perPixel;
    const int F = floatsPerPixel();
    int mx = int(std::ceil(filter_.radiusX() - 0.5f)), my = int(std::ceil(filter_.radiusY() - 0.5f));
    mx = std::max(mx, 0), my = std::max(my, 0);
    std::vector<float> sum(F);
    for (int py = pixels.y0; py < pixels.y1; ++py)
        for (int px = pixels.x0; px < pixels.x1; ++px) {
            std::fill(sum.begin(), sum.end(), 0.0f);
            float wsum = 0, zw = 0, zsum = 0;
            float cx = px + 0.5f, cy = py + 0.5f;
            for (int qy = py - my; qy <= py + my; ++qy)
                for (int qx = px - mx; qx <= px + mx; ++qx) {
                    if (qx < S.rect.x0 || qx >= S.rect.x1 || qy < S.rect.y0 || qy >= S.rect.y1)
                        continue;
                    size_t base = S.pixelIndex(qx, qy) * N;
                    for (int k = 0; k < N; ++k) {
                        size_t s = base + k;
                        float w = filter_.weight(S.x[s] - cx, S.y[s] - cy);
                        if (w == 0) continue;
                        const float *c = hider.color(s);
                        sum[0] += w * c[0], sum[1] += w * c[1], sum[2] += w * c[2];
                        sum[3] += w * hider.alpha(s);
                        const float *a = hider.channels(s);
                        for (int i = 0; i < layout_.aovFloats; ++i) sum[5 + i] += w * a[i];
                        wsum += w;
                        float z = hider.depth(s);
                        if (!std::isinf(z)) {
                            zsum += w * z;
                            zw += w;
                        }
                    }
                }
            float *out = &data_[(size_t(py) * xres_ + px) * F];
            float inv = wsum != 0 ? 1 / wsum : 0;
            for (int i = 0; i < F; ++i) out[i] = sum[i] * inv;
            // Depth averages only the samples that saw something; empty pixels stay infinite.
            out[4] = zw != 0 ? zsum / zw : Infinity;
        }
}

}  // namespace penumbra
