// One frame's scene, as the RIB context hands it to the renderer.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/options.h"
#include "renderer/scene/primitive.h"
#include "shading/envmap.h"
#include "shading/light.h"

namespace penumbra {

struct LightInstance {
    std::shared_ptr<LightShader> shader;  // nullptr for a light we could not build
    std::string name;
    // Automatic shadows: the renderer renders the light's maps and rebuilds its shader with them.
    bool autoShadows = false;
    // An area light: its emitter is the primitives whose attributes name it (areaLight).
    bool area = false;
    ParamList params;
    Mat4 cameraFromLight{1.0};
    int mapSize = 512;
    int mapCount = 16;  // area lights: maps rendered from points spread over the emitter
    SourceLocation where;
};

struct Scene {
    Options options;
    int frame = 0;
    double parseSeconds = 0;  // reading the RIB of this frame (since the previous WorldEnd)
    std::vector<LightInstance> lights;
    std::vector<Primitive> primitives;
    // Environment maps the renderer made for this frame (Attribute "reflection"): name to file.
    std::map<std::string, MadeEnvironment> textureFiles;
    // False for the frames the renderer makes maps with, so that they make none of their own.
    bool makeReflectionMaps = true;
    // The faces of a reflection map do not see its reflector, though its lights' maps do.
    std::string hiddenReflector;
};

}  // namespace penumbra
