// Per-pixel sample sets: stratified, jittered image positions; times and lens positions in
// their own strata. Times follow a scrambled ordered-dither pattern over the image strata, so
// that every half and quarter of a pixel (what a wider filter takes of a neighbour) holds times
// spread evenly, and no time is tied to a sub-pixel row; lens strata shuffle independently.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/util/bytes.h"
#include "renderer/util/math.h"

namespace penumbra {

enum class SamplerKind {
    Stratified,  // jittered strata; dyadic times per pixel (see above), the default
    Sobol,       // Owen-scrambled Sobol: (x, y, t) jointly, the lens from a shuffled 2D set
};

struct SampleSettings {
    SamplerKind sampler = SamplerKind::Stratified;
    int nx = 2, ny = 2;
    bool jitter = true;
    bool motion = false;  // sample times in [shutterOpen, shutterClose]
    float shutterOpen = 0, shutterClose = 0;
    bool lens = false;  // sample lens positions on the unit disk
    // With one sample per pixel, take each pixel's time stratum from a 4 x 4 ordered-dither
    // tile, so any 4 x 4 block of pixels covers the shutter evenly (time-sampled depth maps).
    bool tiledTime = false;
    uint64_t seed = 0;
    int frame = 0;
    // Adaptive sampling's batch: batch b holds the pixel's samples b*N .. (b+1)*N-1. Sobol
    // batches are successive blocks of one sequence, so every prefix stays stratified.
    int batch = 0;
    int perPixel() const { return nx * ny; }
};

// Samples for a rectangle of pixels. Within each pixel, samples are ordered by time stratum
// when the shutter is open (a time interval of the shutter is then a run of indices), else by
// image stratum, row by row (a bound then maps to a block of strata).
struct SampleSet {
    PixelRect rect;
    int perPixel = 0;
    int nx = 1, ny = 1;
    bool timeOrdered = false;
    float shutterOpen = 0, shutterClose = 0;
    int batch = 0;  // its samples are numbers batch*perPixel .. of each pixel (SampleSettings)
    // Per pixel, 0 where the batch leaves the pixel out (adaptive sampling); empty: all pixels.
    std::vector<uint8_t> active;
    std::vector<float> x, y, time, lensU, lensV;
    // Per sample, which lens stratum it holds (the hider bounds each sample by its own lens
    // position; this says the positions are stratified).
    std::vector<uint16_t> lensStratum;
    // With time order: per pixel, the sample in each image stratum (row by row), and its x and
    // y in that order (a static micropolygon's hider tests a row of strata lanes at once).
    std::vector<uint16_t> imageOrder;
    std::vector<float> imageX, imageY;
    size_t pixelIndex(int px, int py) const {
        return size_t(py - rect.y0) * rect.width() + size_t(px - rect.x0);
    }
    size_t size() const { return x.size(); }
    bool isActive(size_t pixel) const { return active.empty() || active[pixel]; }
    size_t bytes() const {
        return heapBytes(active) + heapBytes(x) + heapBytes(y) + heapBytes(time) +
               heapBytes(lensU) + heapBytes(lensV) + heapBytes(lensStratum) +
               heapBytes(imageOrder) + heapBytes(imageX) + heapBytes(imageY);
    }
};

// What each sample of a set saw, as a visibility method leaves it for the film: composited
// colour (3), alpha, depth (camera z of the nearest surface; infinity where nothing was seen)
// and the output variables (`channels` per sample).
struct SampleResults {
    int channels = 0;
    std::vector<float> color, alpha, depth, values;
    void reset(size_t samples, int channelCount) {
        channels = channelCount;
        color.assign(3 * samples, 0.0f);
        alpha.assign(samples, 0.0f);
        depth.assign(samples, Infinity);
        values.assign(samples * size_t(channelCount), 0.0f);
    }
    size_t size() const { return alpha.size(); }
    size_t bytes() const {
        return heapBytes(color) + heapBytes(alpha) + heapBytes(depth) + heapBytes(values);
    }
};

void generateSamples(const SampleSettings &settings, const PixelRect &rect, SampleSet &out);
// Sobol keeps one sample per image, time and lens stratum only for powers of two.
bool sobolSupports(int nx, int ny);

// Shirley and Chiu's concentric map of the unit square to the unit disk (area-preserving).
Vec2 concentricDisk(float u, float v);
// The map of n points (u, v) to (x, y), lanes at once; the values are concentricDisk's, and x, y
// may be u, v.
void concentricDisks(const float *u, const float *v, float *x, float *y, size_t n);

}  // namespace penumbra
