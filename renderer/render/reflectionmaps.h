// Reflection maps made by the pipeline (Attribute "reflection" "map"): before the frame, the
// scene without the reflector is rendered into six cube faces from the reflector's position,
// resampled to a lat-long environment and given the name the reflector's surface looks up.
#pragma once

#include <string>

#include "renderer/render/renderer.h"
#include "renderer/scene/scene.h"

namespace penumbra {

// The same scene seen by another camera: primitives and lights re-expressed in its space.
Scene sceneFromCamera(const Scene &scene, const TransformKeys &cameraFromWorld);

bool needsReflectionMaps(const Scene &scene);

// Renders every reflection map the scene asks for into files under `directory` and returns
// the scene with their names bound (Scene::textureFiles). `maps` counts what was rendered;
// `lights` gets the shadow maps the faces' lights rendered, per light.
Scene prepareReflections(const Scene &scene, const RenderSettings &settings,
                         Diagnostics &diagnostics, const std::string &directory, int *maps,
                         std::vector<LightStats> *lights);

}  // namespace penumbra
