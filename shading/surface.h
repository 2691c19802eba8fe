// Surface shaders over batches: read the inputs, the lights and the textures, fill Ci and Oi.
#pragma once

#include <memory>
#include <string>

#include "renderer/scene/declarations.h"
#include "shading/batch.h"
#include "shading/light.h"

namespace penumbra {

class TextureService;

class SurfaceShader {
  public:
    virtual ~SurfaceShader() = default;
    virtual void shade(ShadingBatch &batch, const LightList &lights,
                       const TextureService &textures) const = 0;
};

// Built-in surfaces by name; nullptr when the name is not built in (caller falls back).
std::shared_ptr<SurfaceShader> makeSurfaceShader(const std::string &name, const ParamList &params);
bool isBuiltinSurface(const std::string &name);

}  // namespace penumbra
