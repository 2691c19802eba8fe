// Shading a diced grid for the REYES hider: the shading inputs at its vertices (at its first
// key), the batch shaded, backface culling, then the raster positions the hider reads.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/dicing/grid.h"
#include "renderer/hider/hider.h"
#include "renderer/scene/camera.h"
#include "renderer/shade/shadebatch.h"
#include "renderer/util/bytes.h"

namespace penumbra {

struct ShadedGrid {
    int nu = 0, nv = 0;
    const ViewPrimitive *primitive = nullptr;
    std::vector<Color> Ci, Oi;
    std::vector<float> channels;             // per vertex, layout.aovFloats each
    std::vector<uint8_t> skip;               // per micropolygon
    std::vector<std::vector<Vec3>> raster;   // per key: raster x, y and camera z
    std::vector<std::vector<Vec3>> cameraP;  // per key, for moving grids
    MicroGrid micro() const;
    size_t bytes() const {
        return sizeof(*this) + heapBytes(Ci) + heapBytes(Oi) + heapBytes(channels) +
               heapBytes(skip) + heapBytes(raster) + heapBytes(cameraP);
    }
};

// `points`: the shading points' arrays, which a thread keeps from grid to grid, so that a grid
// allocates only what it keeps (their contents on return are of no use).
ShadedGrid shadeGrid(const Grid &grid, const Camera &camera, const ShadingSetup &setup,
                     ShadingPoints &points);

}  // namespace penumbra
