// Surface shaders over batches: read the inputs, the lights, the textures and (when the frame
// traces) the scene along rays; fill Ci and Oi.
#pragma once

#include <memory>
#include <string>

#include "renderer/scene/declarations.h"
#include "shading/batch.h"
#include "shading/context.h"

namespace penumbra {

class SurfaceShader {
  public:
    virtual ~SurfaceShader() = default;
    virtual void shade(ShadingBatch &batch, const ShadingContext &ctx) const = 0;
    // Whether it reads textures by s and t, so its points need their footprints (dsdx ...).
    virtual bool readsTextures() const { return false; }
    // Whether it takes derivatives (Du, Dv, area, calculatenormal, filter widths), so that ray
    // hits are shaded with a stencil of neighbours (see ShadingBatch::gridNu).
    virtual bool takesDerivatives() const { return false; }
};

// Built-in surfaces by name; nullptr when the name is not built in (caller falls back).
std::shared_ptr<SurfaceShader> makeSurfaceShader(const std::string &name, const ParamList &params);

}  // namespace penumbra
