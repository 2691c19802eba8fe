// Depth maps rendered by the pipeline for automatic shadows (Attribute "light" "shadows" "on"):
// a depth pass from a light's view, with the map cache that keeps them between frames and passes.
#pragma once

#include <memory>

#include "renderer/render/mapcache.h"
#include "renderer/render/renderer.h"
#include "renderer/scene/scene.h"
#include "shading/shadowmap.h"

namespace penumbra {

// Camera-from-world of a camera at `from` looking at `to` (RenderMan: +z ahead, +y up).
Mat4 lookAt(const Vec3 &from, const Vec3 &to);

// World-space points spread over a primitive (5 x 5 per key the shutter sees: shutterKeys).
std::vector<Vec3> worldSamples(const Primitive &p, float shutterOpen, float shutterClose);
// worldSamples of every primitive of a scene, computed once for all the maps of a frame.
using WorldPoints = std::vector<std::vector<Vec3>>;
WorldPoints sceneWorldPoints(const Scene &scene);

// Whether a primitive is the emitter of area light `areaLight` (-1: of none).
inline bool isEmitterOf(const Primitive &p, int areaLight) {
    return areaLight >= 0 && p.attributes->areaLight == areaLight;
}

// What a depth map is rendered from.
struct DepthView {
    Mat4 lightFromWorld{1.0};
    bool perspective = true;
    float fov = 90;       // perspective: degrees, square
    float halfWidth = 1;  // orthographic: half the side of the square, in world units
    int size = 512;
    int excludeAreaLight = -1;  // the area light whose emitter this map must not see
    // Midpoint depth spares lit surfaces the bias; area lights need the true blocker depth.
    DepthFilter depthFilter = DepthFilter::Midpoint;
    // Jittered texel samples: edges fall anywhere within a texel, not on texel boundaries, so
    // filtering over texels averages their position instead of rounding it.
    bool jitter = false;
};

// Where a depth map came from: rendered now, reused from an earlier frame, or shared with an
// earlier pass of this frame (a reflection map's faces and the frame use the same lights).
enum class MapSource { Rendered, Reused, Shared };

// Renders the depth map of a view by the same pipeline (`points`: the scene's
// sceneWorldPoints): one sample per pixel, the view's depth filter. With the shutter open, each
// texel's sample has its own time, so a moving blocker leaves a time-averaged shadow instead of one
// position of it.
std::shared_ptr<const ShadowMap> renderDepthMap(const Scene &scene, const DepthView &view,
                                                const RenderSettings &settings,
                                                Diagnostics &diagnostics, const WorldPoints &points,
                                                MapSource *source = nullptr);

}  // namespace penumbra
