// One rendering of a scene from one view: the frame itself, or a pass before it (a light's depth
// map, a face of a reflection map). The frame context is built once per view: the camera, the
// primitives as it sees them, the sample settings, the output layout, the lights, the texture
// service and the film; a visibility method fills the film bucket by bucket.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/hider/hider.h"
#include "renderer/render/renderer.h"
#include "renderer/render/stats.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/view.h"
#include "renderer/shade/shadebatch.h"
#include "shading/envmap.h"
#include "shading/texture.h"

namespace penumbra {

class RayScene;

// What sets one view of the scene apart from another.
struct FramePass {
    Options options;              // camera, image, samples, displays of this view
    bool depthOnly = false;       // depth maps: no shading, only what is there
    int excludeAreaLight = -1;    // an area light's maps do not see its emitter
    std::string hiddenReflector;  // a reflection map's faces do not see its reflector
    std::map<std::string, MadeEnvironment> environments;  // maps made for this frame, by name
    bool writeDisplays = true;
    bool summary = true;
};

// The lights of a frame, built once (with their maps or rays) and shared by all its views.
struct FrameLights {
    std::vector<std::shared_ptr<const LightShader>> shaders;  // by scene light index
    std::vector<LightStats> stats;
};

struct FrameContext {
    FrameContext(const Scene &scene, const FramePass &pass, const FrameLights &lights,
                 const RayScene *rays, const RenderSettings &settings, Diagnostics &diagnostics);
    const Scene &scene;
    const FramePass &pass;
    const Options &options;
    const RenderSettings &settings;
    Diagnostics &diagnostics;
    HiderKind hider;
    Camera camera;
    std::vector<ViewPrimitive> primitives;  // the scene as this camera sees it
    SampleSettings sampling;
    HiderSettings hiding;
    ChannelLayout layout;
    const FrameLights &lights;
    TextureService textures;
    const RayScene *rays;  // the frame's ray-tracing scene, when it traces
    ShadingSpaces spaces;  // the coordinate systems shaders name
    ShadingSetup shading;
    PerThread<ShaderCounts> shaderCounts;
    Film film;
};

// Renders one view of the scene with the lights of its frame: the pass's displays are written,
// and the film returned.
FrameResult renderView(const Scene &scene, const FramePass &pass, const FrameLights &lights,
                       const RayScene *rays, const RenderSettings &settings,
                       Diagnostics &diagnostics);

// The hider a frame uses: the RIB's, unless the command line overrides it.
HiderKind frameHider(const Options &options, const RenderSettings &settings);

}  // namespace penumbra
