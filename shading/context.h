// What a shader sees besides its batch: the lights that shine on it, the texture service, and
// (when the frame traces rays) the ray queries.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/util/perthread.h"
#include "shading/batch.h"
#include "shading/light.h"
#include "shading/rays.h"
#include "shading/specular.h"

namespace penumbra {

class TextureService;

// The named coordinate systems shaders may name, each as world from that space (shading
// happens in world space, which is also RSL's "current" space here).
struct ShadingSpaces {
    Mat4 worldFromCamera{1.0};
    Mat4 worldFromScreen{1.0}, worldFromRaster{1.0}, worldFromNDC{1.0};
    Vec3 eye{0.0f};                              // the camera's position in world space (E)
    std::map<std::string, Mat4> worldFromNamed;  // CoordinateSystem
};

// What shaders did that --stats reports, per thread: the points each shader (by name) left
// with a NaN or an infinity in Ci or Oi, which were dropped.
struct ShaderCounts {
    std::map<std::string, uint64_t> nanPoints;
    ShaderCounts &operator+=(const ShaderCounts &o) {
        for (const auto &[name, n] : o.nanPoints) nanPoints[name] += n;
        return *this;
    }
};

// What a shader's attribute() and option() may ask of the renderer: a named value of the
// batch's attributes or of the frame's options, as floats or as a string.
class RendererQueries {
  public:
    virtual ~RendererQueries() = default;
    virtual bool attribute(const std::string &name, std::vector<float> &floats,
                           std::string &text) const = 0;
    virtual bool option(const std::string &name, std::vector<float> &floats,
                        std::string &text) const = 0;
};

struct ShadingContext {
    const LightList &lights;
    const TextureService &textures;
    const RayQueries *rays = nullptr;  // null: no ray tracing in this frame
    // Reflections and refractions trace rays (the ray-traced mode, or a REYES reflector under
    // Attribute "reflection" "map" ["raytrace"]) instead of reading environment maps.
    bool traceReflections = false;
    int depth = 0;  // of the rays that found these points (0: camera rays or grid vertices)
    // The shutter: a grid vertex is shaded once for all of it, so the rays it sends (shadow and
    // reflection rays, in REYES frames) spread over it, as the maps they replace do.
    float shutterOpen = 0, shutterClose = 0;
    SpecularConvention specular = SpecularConvention::PRMan;  // Option "shading" "specular"
    const ShadingSpaces *spaces = nullptr;  // null: only world, object and shader space
    int shaderLoopLimit = 10000000;         // iterations a shader's loop may run per point
    const PerThread<ShaderCounts> *counts = nullptr;  // null: nothing counted
    const RendererQueries *queries = nullptr;         // null: attribute() and option() find none

    bool tracing() const { return rays && traceReflections; }
    // The time of ray k of `count` that point i sends: a ray-traced point's own time, or for a
    // grid vertex a time stratified over the shutter by k and jittered from its position.
    float rayTime(const ShadingBatch &b, int i, int k, int count) const;
};

}  // namespace penumbra
