// A diced grid: (nu+1) x (nv+1) vertices in structure-of-arrays form, u fastest.
#pragma once

#include <string>
#include <vector>

#include "renderer/util/math.h"

namespace penumbra {

struct Primitive;

struct GridVar {
    std::string name;
    int components = 1;
    std::vector<float> data;
};

struct Grid {
    int nu = 0, nv = 0;  // micropolygons along u and v
    int vertexCount() const { return (nu + 1) * (nv + 1); }
    const Primitive *primitive = nullptr;

    // Camera-space positions per motion key (key times are the primitive's).
    std::vector<std::vector<Vec3>> P;
    // Shading inputs at key 0 (shutter open).
    std::vector<Vec3> N, Ng, dPdu, dPdv;
    std::vector<float> u, v, s, t;
    std::vector<Color> Cs, Os;
    std::vector<GridVar> vars;
    // Shading outputs.
    std::vector<Color> Ci, Oi;
    // Raster positions (x, y, camera z) per key, filled after shading.
    std::vector<std::vector<Vec3>> raster;
    Bounds2f rasterBound;
};

}  // namespace penumbra
