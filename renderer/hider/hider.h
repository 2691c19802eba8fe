// The stochastic hider, usable without a scene: feed micropolygon grids (motion keys, depth,
// values) and a sample set; read coverage, depth and composited values per sample.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/hider/depthfilter.h"
#include "renderer/hider/lensbins.h"
#include "renderer/sampling/samples.h"
#include "renderer/util/math.h"

namespace penumbra {

// A grid of (nu x nv) micropolygons over (nu+1) x (nv+1) vertices, u fastest.
struct MicroGrid {
    int nu = 0, nv = 0;
    std::vector<float> keyTimes{0.0f};  // one key: static
    // Per key: raster x, raster y and camera-space depth of every vertex.
    std::vector<const Vec3 *> positions;
    const Color *Ci = nullptr;  // per vertex, premultiplied by opacity
    const Color *Oi = nullptr;
    int channelCount = 0;  // extra values per vertex (output variables)
    const float *channels = nullptr;
    const uint8_t *skip = nullptr;  // per micropolygon: 1 to ignore (backfacing, clipped)
    // Optional camera-space positions per key (with HiderSettings::projection): moving
    // micropolygons are then interpolated in camera space and projected per sample, exact for
    // motion in depth and for vertices that pass behind the eye during the shutter.
    std::vector<const Vec3 *> cameraPositions;
    bool matte = false;
    bool smooth = false;  // Gouraud across the micropolygon, else the colour of its first vertex
};

// Camera space to raster space, for micropolygons projected per sample (see MicroGrid).
struct RasterProjection {
    bool perspective = true;
    float eyeEpsilon = 1e-7f;  // nearer than this a vertex cannot be projected
    float screenScale = 1, left = -1, top = 1, rasterPerScreenX = 1, rasterPerScreenY = 1;
    // x and y of camera-space (x, y, z) to raster space, in place; F is float or a batch of
    // floats (the hider projects samples lanes at once with the same operations).
    template <typename F>
    void project(F &x, F &y, const F &z) const {
        F sx = x * F(screenScale), sy = y * F(screenScale);
        if (perspective) sx = sx / z, sy = sy / z;
        x = (sx - F(left)) * F(rasterPerScreenX);
        y = (F(top) - sy) * F(rasterPerScreenY);
    }
    Vec3 operator()(Vec3 p) const {
        project(p.x, p.y, p.z);
        return p;
    }
};

struct HiderSettings {
    DepthFilter depthFilter = DepthFilter::Min;
    int channelCount = 0;
    float nearClip = 0, farClip = 1e30f;
    // Lens: raster shift per unit lens offset is lensScale * (1/focaldistance - 1/z).
    bool depthOfField = false;
    float lensScaleX = 0, lensScaleY = 0, invFocalDistance = 0;
    RasterProjection projection;
};

struct HiderCounters {
    uint64_t micropolygons = 0, sampleTests = 0, sampleHits = 0;
    uint64_t lensBinnedGrids = 0;    // static grids seen through the lens by binned samples
    uint64_t movingBinnedGrids = 0;  // moving grids tested by binned samples
};

class Hider {
  public:
    Hider(const HiderSettings &settings, const SampleSet &samples);
    void insert(const MicroGrid &grid);
    // The farthest depth at which every sample inside `raster` already sees an opaque surface
    // (infinity while one sees none; minus infinity if the bound holds no sample): a surface
    // within that bound and wholly behind that depth is hidden from all of the set's samples.
    float occlusionDepth(const Bounds2f &raster);
    // Composites transparent layers in depth order; call once, after the last insert.
    void resolve();

    // After resolve(): what each sample saw.
    SampleResults &results() { return results_; }
    const float *color(size_t sample) const { return &results_.color[3 * sample]; }
    float alpha(size_t sample) const { return results_.alpha[sample]; }
    float depth(size_t sample) const { return results_.depth[sample]; }
    const SampleSet &samples() const { return samples_; }
    const HiderCounters &counters() const { return counters_; }
    // What it holds now: per-sample depths and values, the transparent fragments.
    size_t bytes() const;

  private:
    struct Fragment {
        float z;
        int next;  // index of the next fragment of the same sample, -1 at the end
        bool matte;
        size_t values;  // offset into fragmentValues_: Ci (3), Oi (3), channels
    };
    void store(size_t sample, float z, const float *values, bool opaque, bool matte);
    // Binned: the grid's samples are binned (lensBins_ or strataBins_) instead of searched.
    // ImageCopies: a static micropolygon among time-ordered samples reads rows of image strata
    // from the set's copies in image order.
    template <bool Moving, bool Lens, bool Binned, bool ImageCopies = false>
    void insertMicropolygon(const MicroGrid &g, int i, int j);
    // Bins the samples for a static grid seen through the lens, when that costs less than
    // searching each micropolygon's circle of confusion: true when it did.
    bool binThroughLens(const MicroGrid &g);
    // Bins the samples for a moving grid per pair of time strata (and lens), with each vertex's
    // bound over each pair, when that costs less than searching each micropolygon's intervals.
    template <bool Lens>
    bool binMoving(const MicroGrid &g);
    // A sample hit at bilinear (u, v) and depth z: interpolate the values and store them.
    void hit(const MicroGrid &g, const int idx[4], Vec2 uv, float z, size_t s, bool opaque);

    HiderSettings settings_;
    const SampleSet &samples_;
    int channels_;
    int stride_;  // values per sample: Ci, Oi, channels
    std::vector<float> opaqueZ_, secondZ_;
    // Per sample, the values of its nearest opaque hit: written with its depth and read only
    // where a depth was, so never cleared (a bucket's are about half a megabyte).
    std::unique_ptr<float[]> opaqueValues_;
    std::vector<float> pixelMax_;  // per pixel: the farthest opaque depth of its samples
    std::vector<uint8_t> pixelDirty_;
    std::vector<uint8_t> opaqueMatte_;
    std::vector<int> firstFragment_;
    std::vector<Fragment> fragments_;
    std::vector<float> fragmentValues_;
    SampleResults results_;
    HiderCounters counters_;
    std::vector<float> scratch_;
    // A micropolygon's samples for the batched test: appended lanes at a time without
    // initialising what is then written (std::vector::resize would, per batch).
    class SampleList {
      public:
        void clear() { size_ = 0; }
        size_t size() const { return size_; }
        bool empty() const { return size_ == 0; }
        uint32_t operator[](size_t i) const { return storage_[i]; }
        void push_back(uint32_t s) { *room(1) = s, ++size_; }
        // Where n more go; end(p) then keeps those before p.
        uint32_t *room(size_t n) {
            if (size_ + n > storage_.size())
                storage_.resize(std::max(size_ + n, 2 * storage_.size()));
            return storage_.data() + size_;
        }
        void end(const uint32_t *p) { size_ = size_t(p - storage_.data()); }
        const std::vector<uint32_t> &storage() const { return storage_; }

      private:
        std::vector<uint32_t> storage_;
        size_t size_ = 0;
    };
    SampleList candidates_;
    LensBins lensBins_;
    static constexpr float MaxLensCells = 1 << 20;  // bins of more cells search instead
    // A moving grid's: per pair of time strata, its samples binned and each vertex's bound.
    std::vector<LensBins> strataBins_;
    std::vector<Bounds2f> strataVertexBounds_;
    std::vector<Vec2> strataPositions_;  // scratch: vertices at the strata's ends
    int strata_ = 0;                     // how many of strataBins_ the grid uses
};

}  // namespace penumbra
