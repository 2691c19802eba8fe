// Shadow maps: a depth image with the camera and screen matrices of the view it was rendered
// from, looked up by percentage-closer filtering (Reeves, Salesin and Cook 1987).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/util/math.h"

namespace penumbra {

class Rng;

struct ShadowLookup {
    int samples = 16;     // stratified taps
    float blur = 0;       // extra filter width, as a fraction of the map
    float width = 1;      // filter width multiplier, in texels
    float bias = 0.225f;  // depth offset against self-shadowing (PRMan's default)
};

class ShadowMap {
  public:
    // Reads a depth map (zfile or MakeShadow output); empty `error` on success.
    static std::shared_ptr<ShadowMap> load(const std::string &path, std::string *error);
    ShadowMap(int w, int h, std::vector<float> depth, const Mat4 &cameraFromWorld,
              const Mat4 &screenFromWorld);

    // The fraction of the filter region that is nearer to the light than P (world space):
    // 0 lit, 1 in shadow. Taps are stratified and jittered from a hash of P, so the answer is
    // the same on every run and every thread.
    float occlusion(const Vec3 &Pworld, const ShadowLookup &lookup) const;
    // The fraction of a small rectangular light centred on this (perspective) map's eye that is
    // hidden from P; halfSize is the light's half extent along the map's x and y axes, in world
    // units. Percentage-closer soft shadows (Fernando 2005): the blocker search keeps only texels
    // that can lie between P and the light, and their mean inverse depth sets the PCF width, so
    // a straight edge casts a linear penumbra of exactly the geometric width.
    float areaOcclusion(const Vec3 &Pworld, Vec2 halfSize, const ShadowLookup &lookup) const;
    float depthAt(int x, int y) const { return depth_[size_t(y) * w_ + x]; }
    // A map of a moving scene holds one sample per texel, each at its own time (a 4 x 4 tile of
    // texels covers the shutter); lookups filter over 4 texels at least, to average the times.
    void setTimeSampled(bool t) { timeSampled_ = t; }
    int width() const { return w_; }
    size_t bytes() const { return sizeof(*this) + depth_.capacity() * sizeof(float); }
    int height() const { return h_; }

  private:
    int w_, h_;
    std::vector<float> depth_;
    Mat4 cameraFromWorld_, screenFromWorld_;
    double texelsPerTangentX_ = 0, texelsPerTangentY_ = 0;  // perspective maps
    float nearestDepth_ = 0;  // of anything in the map: bounds the blocker search
    bool timeSampled_ = false;
    // Minimum-depth pyramid (level 1 halves level 0, the map itself): bounds the blocker search
    // near a point without visiting its texels.
    std::vector<std::vector<float>> minLevels_;
    float minDepth(int x0, int y0, int x1, int y1) const;
    // The occluded fraction of a box (centre, half sizes in texels) integrated exactly over the
    // texels it covers: small filters have no tap noise, and a time-sampled map's 4 x 4 tile
    // of times is averaged whole.
    float boxOcclusion(double sx, double sy, double hx, double hy, double z) const;
    // The same for any box: exactly when small, else by n x n stratified taps from `rng`.
    float boxOcclusion(double sx, double sy, double hx, double hy, double z, int n, Rng &rng) const;
};

}  // namespace penumbra
