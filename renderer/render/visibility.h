// The seam between a frame and the way it finds what each sample sees: a bucket's samples go in,
// batch by batch (adaptive sampling asks for more where pixels vary), sample results come out.
// REYES (split, dice, shade, hide) and the ray tracer are the two implementations; the film takes
// their results alike.
#pragma once

#include "renderer/render/stats.h"
#include "renderer/sampling/adaptive.h"

namespace penumbra {

struct Bucket {
    int index = 0;     // in the frame's bucket grid, row by row
    PixelRect pixels;  // the pixels it filters
};

class VisibilityMethod {
  public:
    virtual ~VisibilityMethod() = default;
    // What each of the bucket's samples sees, for every batch the sampler hands out (see
    // BucketSampler). Called from several threads at once, for different buckets.
    virtual void renderBucket(const Bucket &bucket, BucketSampler &sampler) = 0;
    // Adds this method's counts and stage times to the frame's statistics, after the last bucket.
    virtual void addStats(FrameStats &stats) const = 0;
};

}  // namespace penumbra
