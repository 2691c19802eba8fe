// Adaptive sampling (RI's PixelVariance): a bucket's samples come in batches of PixelSamples
// each, and a pixel takes another batch while the estimated variance of its value exceeds the
// target, up to its maximum. Without a target there is one batch: the uniform sampling of old.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/sampling/samples.h"

namespace penumbra {

struct AdaptiveSettings {
    float variance = 0;            // PixelVariance: the target; 0 leaves sampling uniform
    int maxSamples = 0;            // per pixel (Hider "maxsamples"); 0: 16 times PixelSamples
    bool estimateUniform = false;  // estimate each pixel's variance without a target too
    bool enabled() const { return variance > 0; }
    // Batches a pixel may take, at `perPixel` samples each (at least one).
    int maxBatches(int perPixel) const;
};

// The samples of one bucket, batch by batch. A visibility method asks for batches until there
// are none, finding what each one's samples see:
//     while (const SampleSet *set = sampler.next()) { ...; sampler.add(std::move(results)); }
// A batch covers the whole sample rectangle but marks the pixels it leaves out (SampleSet::
// active). Every decision depends on the pixel's samples and its neighbours' only, so images
// do not depend on the thread count.
class BucketSampler {
  public:
    BucketSampler(const SampleSettings &sampling, const AdaptiveSettings &adaptive,
                  const PixelRect &rect);
    // The next batch, or null when every pixel is done.
    const SampleSet *next();
    // What the samples of the batch next() returned saw.
    void add(SampleResults &&results);
    bool adaptive() const { return adaptive_.enabled(); }

    // After the last batch: every batch's samples of the pixels that took them, for the film,
    // with a weight per sample (null when all weigh the same).
    const SampleSet &samples() const { return merged_; }
    const SampleResults &results() const { return mergedResults_; }
    const float *weights() const { return weights_.empty() ? nullptr : weights_.data(); }
    // Per pixel of the rectangle (SampleSet::pixelIndex order): samples taken, and the
    // estimated variance of the pixel's value (the larger of its channels r g b a).
    int sampleCount(size_t pixel) const { return batches_[pixel] * perPixel_; }
    float variance(size_t pixel) const { return estimate_[pixel]; }
    // What it holds now: its batches' samples and results, and the merged ones.
    size_t bytes() const;

  private:
    void estimate(const SampleSet &set, const SampleResults &results);
    void merge();

    SampleSettings sampling_;
    AdaptiveSettings adaptive_;
    PixelRect rect_;
    int perPixel_, maxBatches_;
    int batch_ = 0;  // batches handed out so far
    SampleSet current_;
    std::vector<SampleSet> sets_;
    std::vector<SampleResults> results_;
    // Per pixel: batches taken; sums of r g b a and their squares over its samples; each
    // batch's mean r g b a; the variance of its mean from its halves; whether it is done.
    std::vector<int> batches_;
    std::vector<double> sampleSum_, sampleSquares_;
    std::vector<float> batchMeans_, meanVariance_, estimate_;
    std::vector<uint8_t> varying_, done_;
    SampleSet merged_;
    SampleResults mergedResults_;
    std::vector<float> weights_;
};

}  // namespace penumbra
