// Light shaders: fill L (surface to light, unnormalised) and Cl for a batch of points.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/declarations.h"
#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"

namespace penumbra {

class TextureService;

// Shadow lookups a light made and the time they took, for --stats.
struct LightCounters {
    uint64_t lookups = 0;
    double seconds = 0;
};

// Thread-safe accumulation of LightCounters inside a light.
class LookupCounter {
  public:
    using Clock = std::chrono::steady_clock;
    void add(uint64_t lookups, Clock::time_point a, Clock::time_point b) const {
        lookups_ += lookups;
        nanos_ += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
    LightCounters value() const { return {lookups_.load(), double(nanos_.load()) * 1e-9}; }

  private:
    mutable std::atomic<uint64_t> lookups_{0};
    mutable std::atomic<int64_t> nanos_{0};
};

class LightShader {
  public:
    virtual ~LightShader() = default;
    // Ambient lights have no direction; diffuse() and specular() skip them.
    virtual bool isAmbient() const { return false; }
    // Area lights are integrated by several samples per shading point.
    virtual int sampleCount() const { return 1; }
    // For each sample k and point i, L[k * n + i] points from P[i] toward the light and
    // Cl[k * n + i] is the light arriving there (the samples' Cl sum to the light's total).
    virtual void illuminate(int n, const Vec3 *P, Vec3 *L, Color *Cl,
                            const TextureService &textures) const = 0;
    virtual LightCounters counters() const { return {}; }
};

// Builds a built-in light in the light's coordinate system (cameraFromLight), or nullptr.
// Shadowed lights (shadowspot, shadowdistant, shadowpoint) look their maps up in world space,
// hence worldFromCamera; `where` is the LightSource request, for errors about its maps.
std::shared_ptr<LightShader> makeLightShader(const std::string &name, const ParamList &params,
                                             const Mat4 &cameraFromLight,
                                             const Mat4 &worldFromCamera = Mat4(1.0),
                                             const SourceLocation &where = {});

class ShadowMap;
struct ShadowLookup;
// A spotlight, distantlight or pointlight seen through maps the renderer made for it (automatic
// shadows): one map, or six cube faces (px nx py ny pz nz) for a point light.
std::shared_ptr<LightShader> makeMappedLight(const std::string &name, const ParamList &params,
                                             const Mat4 &cameraFromLight,
                                             const Mat4 &worldFromCamera,
                                             std::vector<std::shared_ptr<const ShadowMap>> maps);

struct LightList {
    std::vector<const LightShader *> lights;
};

}  // namespace penumbra
