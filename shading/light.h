// Light shaders: fill L (surface to light, unnormalised) and Cl for a batch of points.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/declarations.h"
#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"

namespace penumbra {

class TextureService;

class LightShader {
  public:
    virtual ~LightShader() = default;
    // Ambient lights have no direction; diffuse() and specular() skip them.
    virtual bool isAmbient() const { return false; }
    // L[i] points from P[i] toward the light; Cl[i] is the light arriving there.
    virtual void illuminate(int n, const Vec3 *P, Vec3 *L, Color *Cl,
                            const TextureService &textures) const = 0;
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
// A spotlight seen through a map the renderer made for it (automatic shadows).
std::shared_ptr<LightShader> makeMappedSpotLight(const ParamList &params, const Mat4 &cameraFromLight,
                                                 const Mat4 &worldFromCamera,
                                                 std::shared_ptr<const ShadowMap> map);

struct LightList {
    std::vector<const LightShader *> lights;
};

}  // namespace penumbra
