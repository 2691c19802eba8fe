// Automatic shadow maps: depth frames rendered from a light by the same pipeline, before the
// frame that uses them (Attribute "light" "shadows" "on").
#pragma once

#include <memory>

#include "renderer/render/renderer.h"
#include "renderer/scene/scene.h"
#include "shading/shadowmap.h"

namespace penumbra {

// Camera-from-world of a camera at `from` looking at `to` (RenderMan: +z ahead, +y up).
Mat4 lookAt(const Vec3 &from, const Vec3 &to);

// The depth map of a spotlight: a square perspective view from "from" toward "to", wide enough
// for the cone, at the light's shadowmapsize; what it sees is the scene without its lights.
std::shared_ptr<ShadowMap> renderSpotShadowMap(const Scene &scene, const LightInstance &light,
                                               const RenderSettings &settings,
                                               Diagnostics &diagnostics);

}  // namespace penumbra
