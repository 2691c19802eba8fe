// One frame's scene, as the RIB context hands it to the renderer.
#pragma once

#include <memory>
#include <vector>

#include "renderer/scene/options.h"
#include "renderer/scene/primitive.h"
#include "shading/light.h"

namespace penumbra {

struct LightInstance {
    std::shared_ptr<LightShader> shader;  // nullptr for a light we could not build
    std::string name;
    // Automatic shadows: the renderer renders the light's map and rebuilds its shader with it.
    bool autoShadows = false;
    ParamList params;
    Mat4 cameraFromLight{1.0};
    int mapSize = 512;
    SourceLocation where;
};

struct Scene {
    Options options;
    int frame = 0;
    double parseSeconds = 0;  // reading the RIB of this frame (since the previous WorldEnd)
    std::vector<LightInstance> lights;
    std::vector<Primitive> primitives;
};

}  // namespace penumbra
