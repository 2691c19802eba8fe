// Shading a diced grid: a batch over its vertices, the surface shader, output variables,
// backface culling, then the raster positions the hider reads.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/dicing/grid.h"
#include "renderer/film/film.h"
#include "renderer/hider/hider.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/scene.h"
#include "shading/texture.h"

namespace penumbra {

struct ShadedGrid {
    Grid grid;
    std::vector<float> channels;             // per vertex, layout.aovFloats each
    std::vector<uint8_t> skip;               // per micropolygon
    std::vector<std::vector<Vec3>> cameraP;  // per key, for moving grids
    MicroGrid micro() const;
};

void shadeGrid(ShadedGrid &out, const Scene &scene, const Camera &camera,
               const ChannelLayout &layout, const TextureService &textures);

// Components of a standard output variable, or 0 when the name is not one.
int standardOutputComponents(const std::string &name);

}  // namespace penumbra
