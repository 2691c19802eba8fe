// The film: filtered pixels for every channel of the frame, filled bucket by bucket.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "renderer/film/channels.h"
#include "renderer/film/filter.h"
#include "renderer/sampling/samples.h"
#include "renderer/util/bytes.h"

namespace penumbra {

// One sample a pixel saw, for deep output: its depth, colour (premultiplied) and alpha.
struct DeepSample {
    float z, r, g, b, a;
};

class Film {
  public:
    // The pixels of `filled` are left unset: the frame's buckets cover them, and addSamples sets
    // every float of each pixel it is given. The others start empty (zero, depth infinite).
    Film(int xres, int yres, const PixelFilterSpec &filter, const ChannelLayout &layout,
         const PixelRect &filled = {});
    // Filters what the samples of one bucket saw into the pixels of `pixels`. With `weights`
    // (per sample), each sample's filter weight is scaled by it: adaptive sampling weighs a
    // sample by the inverse of its pixel's sample density, so the filter keeps its shape.
    void addSamples(const SampleSet &samples, const SampleResults &results, const PixelRect &pixels,
                    const float *weights = nullptr);
    // Sets one float of a pixel's output variables (values the sampler, not the shaders, knows).
    void setAov(int x, int y, int offset, float value) {
        data_[(size_t(y) * xres_ + x) * floatsPerPixel() + 5 + offset] = value;
    }
    // Samples a bucket needs: its pixels grown by the filter radius.
    PixelRect sampleRect(const PixelRect &pixels) const;
    int width() const { return xres_; }
    int height() const { return yres_; }
    int floatsPerPixel() const { return 5 + layout_.aovFloats; }
    // Pixel data: r g b a z aov...
    const float *pixel(int x, int y) const {
        return &data_[(size_t(y) * xres_ + x) * floatsPerPixel()];
    }
    const ChannelLayout &layout() const { return layout_; }
    // Deep output: keep every sample that saw something, by the pixel it lies in.
    void keepDeepSamples(int samplesPerPixel) {
        deep_.assign(size_t(xres_) * yres_, {});
        samplesPerPixel_ = std::max(samplesPerPixel, 1);
    }
    bool hasDeepSamples() const { return !deep_.empty(); }
    size_t bytes() const {
        return size_t(xres_) * yres_ * floatsPerPixel() * sizeof(float) + heapBytes(deep_);
    }
    const std::vector<DeepSample> &deepSamples(int x, int y) const {
        return deep_[size_t(y) * xres_ + x];
    }
    int samplesPerPixel() const { return samplesPerPixel_; }

  private:
    int xres_, yres_;
    FilterTable filter_;
    ChannelLayout layout_;
    std::unique_ptr<float[]> data_;              // filled in parallel, so not a vector
    std::vector<std::vector<DeepSample>> deep_;  // per pixel, in sample order
    int samplesPerPixel_ = 1;
};

}  // namespace penumbra
