// Lights: an emission (L and Cl for a batch of points) and a visibility strategy (what blocks
// it: nothing, shadow maps, or shadow rays). Lights live in world space.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/declarations.h"
#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"
#include "renderer/util/perthread.h"

namespace penumbra {

struct ShadingBatch;
struct ShadingContext;
class ShadowMap;
class TextureService;

// Shadow lookups (or shadow rays) a light made and the time they took, for --stats.
struct LightCounters {
    uint64_t lookups = 0;
    double seconds = 0;
};

// LightCounters inside a light, counted per thread (see PerThread).
class LookupCounter {
  public:
    using Clock = std::chrono::steady_clock;
    void add(uint64_t lookups, Clock::time_point a, Clock::time_point b) const {
        TimedCount &c = counts_.local();
        c.count += lookups;
        c.time.add(a, b);
    }
    LightCounters value() const {
        TimedCount c = counts_.sum();
        return {c.count, c.time.seconds()};
    }

  private:
    PerThread<TimedCount> counts_;
};

// The light samples of a batch, count per point: sample k of point i arrives along
// L[k * n + i], from the point at that offset (or, for a distant light, from that direction).
struct LightSamples {
    int count = 1;
    const Vec3 *L = nullptr;
    bool distant = false;
    const Vec2 *emitterUV = nullptr;  // area lights: where on the emitter's [0,1)^2 each lies
};

// What blocks a light on its way to the points.
class LightVisibility {
  public:
    virtual ~LightVisibility() = default;
    // Scales each Cl by the fraction of it that reaches its point (skipping Cl that are black).
    virtual void attenuate(const ShadingBatch &b, const ShadingContext &ctx,
                           const LightSamples &samples, Color *Cl) const = 0;
    LightCounters counters() const { return counter_.value(); }
    // Reads the maps it names before the frame renders, so that a bad one fails the frame
    // before any pixel (RibError) instead of at its first lookup.
    virtual void loadMaps(const TextureService &) const {}

  protected:
    LookupCounter counter_;
};

// A shadow-map lookup as a light's parameters set it ("samples", "blur", "bias", "width").
struct ShadowLookup;
ShadowLookup shadowLookupParams(const ParamList &params);

// Shadow rays to the light (its sample points, or toward a distant light): exact visibility.
std::shared_ptr<const LightVisibility> makeRayVisibility();
// Shadow maps: one map, or six cube faces (px nx py ny pz nz) around a point light at `from`;
// named files are read through the texture service at the first lookup (`where`: the light).
struct ShadowLookup;
std::shared_ptr<const LightVisibility> makeMapVisibility(
    std::vector<std::shared_ptr<const ShadowMap>> maps, std::vector<std::string> names,
    const ShadowLookup &lookup, Vec3 from, SourceLocation where);

// One of a light shader's parameters at every point it last lit on this thread, for message
// passing (a surface's lightsource("name", v)): component c of point i at [c * n + i].
struct LightMessage {
    std::string name;
    int components = 1;
    std::vector<float> values;
};

class LightShader {
  public:
    virtual ~LightShader() = default;
    // Ambient lights have no direction; diffuse() and specular() skip them.
    virtual bool isAmbient() const { return false; }
    // The light's categories (a shader's __category: comma-separated), for illuminance filters.
    virtual const std::string &category() const {
        static const std::string none;
        return none;
    }
    // Light samples per point of this batch (area lights take several).
    virtual int sampleCount(const ShadingBatch &) const { return 1; }
    // For each sample k and point i, L[k * n + i] points from P[i] toward the light and
    // Cl[k * n + i] is the light arriving there (the samples' Cl sum to the light's total).
    virtual void illuminate(const ShadingBatch &b, const ShadingContext &ctx, Vec3 *L,
                            Color *Cl) const = 0;
    virtual LightCounters counters() const { return {}; }
    // Its parameters' values over the n points of its last illuminate() on this thread (a
    // shading-language light's; the built-ins send none): all of them, or only the flags
    // diffuse() and specular() read (__nondiffuse, __nonspecular).
    virtual void messages(int /*n*/, bool /*all*/, std::vector<LightMessage> & /*out*/) const {}
    // See LightVisibility::loadMaps.
    virtual void loadMaps(const TextureService &) const {}
};

// Whether a light shader name is built in (ambientlight, distantlight, pointlight, spotlight,
// and shadowdistant, shadowpoint, shadowspot).
bool isBuiltinLight(const std::string &name);

// Builds a built-in light in world space (worldFromLight: the light's coordinate system), or
// nullptr. `visibility` (may be null) decides what blocks it; the shadow- lights without one
// read the maps their parameters name (`where`: the LightSource, for errors about them).
std::shared_ptr<LightShader> makeLightShader(
    const std::string &name, const ParamList &params, const Mat4 &worldFromLight,
    const SourceLocation &where = {}, std::shared_ptr<const LightVisibility> visibility = nullptr);

// The light's "from" in world space (or its origin when it has none).
Vec3 lightFrom(const ParamList &params, const Mat4 &worldFromLight);

struct LightList {
    std::vector<const LightShader *> lights;
};

}  // namespace penumbra
