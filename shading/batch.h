// A batch of shading points in structure-of-arrays form: grid vertices or ray hits, in world
// space (the shading space: lights, maps and rays all live there).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/util/math.h"

namespace penumbra {

// A named user variable over the batch (primitive variables, shader parameter overrides, AOVs).
struct BatchVar {
    std::string name;
    int components = 1;
    const float *data = nullptr;  // components floats per point
};

// An output variable a shader wrote (RSL `output varying` parameters), for the AOVs.
struct BatchOutput {
    std::string name;
    int components = 1;
    std::vector<float> data;  // components floats per point
};

struct ShadingBatch {
    int size = 0;
    // Inputs, in world space; I runs from the eye (or the ray's origin) to P.
    const Vec3 *P = nullptr, *N = nullptr, *Ng = nullptr, *I = nullptr;
    const Vec3 *dPdu = nullptr, *dPdv = nullptr;
    const float *u = nullptr, *v = nullptr, *s = nullptr, *t = nullptr;
    // Screen-footprint derivatives of s and t along the two batch directions (texture filtering).
    const float *dsdx = nullptr, *dtdx = nullptr, *dsdy = nullptr, *dtdy = nullptr;
    const Color *Cs = nullptr, *Os = nullptr;
    std::vector<BatchVar> vars;
    // Per point: the time it is shaded at (shadow and reflection rays leave then), or null for
    // all at `shadingTime`.
    const float *time = nullptr;
    float shadingTime = 0;
    // Ray-traced points stand for one sample of their pixel each, so a shader or light spreads its
    // own samples over the pixel's samples (the paper's distribution: no extra rays): the point's
    // index among its pixel's `pixelSamples`, and a seed its pixel shares. Null for grid
    // vertices, which take all of their samples each.
    const uint32_t *sampleIndex = nullptr, *sampleSeed = nullptr;
    int pixelSamples = 1;
    // Ray footprint at each point (ray-traced points): the width of the cone, and its spread per
    // unit of distance, for the secondary rays a shader sends on.
    const float *coneWidth = nullptr, *coneSpread = nullptr;
    // Outputs.
    Color *Ci = nullptr, *Oi = nullptr;
    // The points as grids of (gridNu + 1) x (gridNv + 1), row by row, one after another, so that
    // shaders take derivatives from neighbours: a REYES grid is one; ray hits whose shader takes
    // derivatives come as 2 x 2 stencils (gridNu = gridNv = 1), the hit first; 0: no neighbours.
    int gridNu = 0, gridNv = 0;
    // Object space at the shading time (null: world space).
    const Mat4 *worldFromObject = nullptr;
    // Where shaders leave their output variables (null: nobody reads them).
    std::vector<BatchOutput> *outputs = nullptr;

    float timeAt(int i) const { return time ? time[i] : shadingTime; }
    const BatchVar *findVar(const std::string &name) const {
        for (const BatchVar &v : vars)
            if (v.name == name) return &v;
        return nullptr;
    }
};

// A float shader parameter: the shader's value, or a primitive variable of the same name.
struct FloatInput {
    float value = 0;
    const float *data = nullptr;
    float operator[](int i) const { return data ? data[i] : value; }
};
struct ColorInput {
    Color value{0.0f};
    const float *data = nullptr;
    Color operator[](int i) const {
        return data ? Color(data[3 * i], data[3 * i + 1], data[3 * i + 2]) : value;
    }
};
inline FloatInput bindFloat(const ShadingBatch &b, const std::string &name, float value) {
    const BatchVar *v = b.findVar(name);
    return {value, v && v->components == 1 ? v->data : nullptr};
}
inline ColorInput bindColor(const ShadingBatch &b, const std::string &name, Color value) {
    const BatchVar *v = b.findVar(name);
    return {value, v && v->components == 3 ? v->data : nullptr};
}

}  // namespace penumbra
