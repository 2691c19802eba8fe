// Ray-tracing geometry kept across the frames of a sequence: a static primitive whose surface,
// transform and tessellation rates are an earlier frame's (by fingerprint) is not built again.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include <embree3/rtcore.h>

#include "renderer/raytrace/tessellate.h"

namespace penumbra {

// The Embree device, shared by a sequence's scenes (they must not outlive it).
struct EmbreeDevice {
    EmbreeDevice();
    ~EmbreeDevice();
    EmbreeDevice(const EmbreeDevice &) = delete;
    EmbreeDevice &operator=(const EmbreeDevice &) = delete;
    RTCDevice device = nullptr;
};

// One primitive's ray-tracing geometry: an exact surface (a quadric, user geometry) or a
// tessellation, with what a hit needs to find its parameters.
struct RayGeometry {
    std::shared_ptr<const Shape> shape;  // exact: the surface intersected in object space
    bool exact = false;
    // Exact geometry: its transform at each key (one: static, then objectFromWorld holds).
    std::vector<float> times;
    std::vector<Mat4> worldFromObject;
    Mat4 objectFromWorld{1.0};
    float shutterOpen = 0, shutterDuration = 0;
    int timeSegments = 0;       // Embree's time steps less one (0: static)
    Tessellation tessellation;  // the rest: vertex parameters
    uint64_t triangles = 0;
    Mat4 worldFromObjectAt(float time) const;
};

// Committed static geometries kept by fingerprint (their surfaces, transforms and tessellation
// rates): a frame attaches the ones an earlier frame made instead of building them again. Only
// what the last frame used is kept, so a long sequence does not accumulate them.
class GeometryCache {
  public:
    GeometryCache() = default;
    ~GeometryCache();
    GeometryCache(const GeometryCache &) = delete;
    GeometryCache &operator=(const GeometryCache &) = delete;
    // Started by the first frame that traces rays: a sequence that never does pays nothing.
    std::shared_ptr<EmbreeDevice> device();
    bool deviceStarted() {
        std::lock_guard lock(mutex_);
        return device_ != nullptr;
    }
    // The geometry kept under this fingerprint (retained for the caller), or false.
    bool find(uint64_t key, RTCGeometry *geometry, std::shared_ptr<const RayGeometry> *record);
    void insert(uint64_t key, RTCGeometry geometry, std::shared_ptr<const RayGeometry> record);
    // Call between frames: geometries the finished frame did not use are released.
    void nextFrame();

  private:
    struct Entry {
        RTCGeometry geometry;
        std::shared_ptr<const RayGeometry> record;
        bool used;
    };
    std::shared_ptr<EmbreeDevice> device_;
    std::mutex mutex_;
    std::map<uint64_t, Entry> entries_;
};

}  // namespace penumbra
