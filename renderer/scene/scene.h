// One frame's scene, as the RIB context hands it to the renderer: options, and the lights and
// primitives in world space (every view of the frame shares them).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/declarations.h"
#include "renderer/scene/options.h"
#include "renderer/scene/primitive.h"
#include "renderer/scene/procedural.h"

namespace penumbra {

class LightShader;

// A light as the RI context declared it, in world space; its shader is built at frame set-up
// (renderer/render/lightsetup), once the frame knows how it will be shadowed.
struct LightInstance {
    std::string name;
    ParamList params;
    Mat4 worldFromLight{1.0};
    LightShadows shadows = LightShadows::None;
    // An area light: its emitter is the primitives whose attributes name it (areaLight).
    bool area = false;
    bool builtin = true;  // false for a light shader we cannot build: it gives no light
    // A shading-language light: builds the shader once its world transform is final.
    std::function<std::shared_ptr<LightShader>(const Mat4 &worldFromLight)> makeShader;
    int mapSize = 512;
    int mapCount = 16;  // area lights: maps rendered from points spread over the emitter
    SourceLocation where;
};

struct Scene {
    Options options;
    int frame = 0;
    double parseSeconds = 0;  // reading the RIB of this frame (since the previous WorldEnd)
    // A fingerprint of the RIB the frame was made from: its own requests and those outside any
    // frame before it (archives included). --resume compares it with a finished image's.
    uint64_t contentHash = 0;
    uint64_t shapesReused = 0;  // geometry requests that took the previous frame's shapes
    std::vector<LightInstance> lights;
    std::vector<Primitive> primitives;
    // Procedurals whose geometry is read only if a view of the frame can see them.
    std::vector<Procedural> procedurals;
    // CoordinateSystem names given in the world block, as world from that system (shaders
    // name them).
    std::map<std::string, Mat4> coordinateSystems;
};

}  // namespace penumbra
