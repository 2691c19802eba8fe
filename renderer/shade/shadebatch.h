// Shading a batch of points, grid vertices or ray hits alike: the surface shader with the
// lights its attributes turn on, then the output variables in the film's layout.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/film/channels.h"
#include "renderer/scene/attributes.h"
#include "renderer/scene/options.h"
#include "renderer/shade/inputs.h"
#include "shading/context.h"

namespace penumbra {

// What shading needs from its frame.
struct ShadingSetup {
    const std::vector<std::shared_ptr<const LightShader>> *lights = nullptr;  // by light index
    const TextureService *textures = nullptr;
    const ChannelLayout *layout = nullptr;
    Mat4 cameraFromWorld{1.0};  // geometric output variables are written in camera space
    const RayQueries *rays = nullptr;
    bool traceReflections = false;  // every reflector traces (the ray-traced mode)
    bool depthOnly = false;         // depth passes: surfaces give their opacity only
    float shutterOpen = 0, shutterClose = 0;
    SpecularConvention specular = SpecularConvention::PRMan;
    const ShadingSpaces *spaces = nullptr;  // the frame's named coordinate systems
    int shaderLoopLimit = 10000000;         // Option "limits" "shaderloop"
    const PerThread<ShaderCounts> *counts = nullptr;
    const Options *options = nullptr;  // what a shader's option() reads
};

// Shades the points with the attributes' surface (Ci, Oi) and fills `channels` with the
// output variables, layout->aovFloats per point. `depth`: of the rays that found the points.
void shadeBatch(ShadingPoints &points, const Attributes &attributes, const ShadingSetup &setup,
                int depth, std::vector<float> &channels);

// Components of a standard output variable, or 0 when the name is not one.
int standardOutputComponents(const std::string &name);

}  // namespace penumbra
