// Shading points in structure-of-arrays form, and the shading inputs of a primitive at
// parameter points (u,v): what a diced grid's vertices and a ray's hits both need before a
// shader runs. World space, like the batches shaders see.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/scene/primitive.h"
#include "shading/batch.h"

namespace penumbra {

// A user variable over the points (a primitive variable that is not a standard input).
struct PointVar {
    std::string name;
    int components = 1;
    std::vector<float> data;
};

struct ShadingPoints {
    int size = 0;
    std::vector<Vec3> P, N, Ng, dPdu, dPdv, I;
    std::vector<float> u, v, s, t;
    std::vector<float> dsdx, dtdx, dsdy, dtdy;  // texture footprints, filled by the caller
    std::vector<Color> Cs, Os, Ci, Oi;
    std::vector<PointVar> vars;
    std::vector<float> time;  // per point, or empty: all at shadingTime
    float shadingTime = 0;
    // Ray hits: the camera sample each serves and its footprint (see ShadingBatch).
    std::vector<uint32_t> sampleIndex, sampleSeed;
    int pixelSamples = 1;
    std::vector<float> coneWidth, coneSpread;
    // A REYES grid's shape (see ShadingBatch::gridNu), object space at the shading time, and
    // the output variables the shader wrote.
    int gridNu = 0, gridNv = 0;
    Mat4 worldFromObject{1.0};
    std::vector<BatchOutput> outputs;

    // The arrays as a batch for the shaders (valid while this is not resized).
    ShadingBatch batch();
};

// World-space shading inputs of `primitive` at n parameter points: P, N, Ng, dPdu, dPdv, u, v,
// s, t, Cs, Os and the user variables, each point at its own time (times[i]), or all at `time`
// when `times` is null. I and the footprints are left to the caller; Ci and Oi are sized.
void evaluateShadingInputs(const Primitive &primitive, int n, const Vec2 *uv, const float *times,
                           float time, ShadingPoints &out);

// Only the texture coordinates s and t at n parameter points (for ray footprints).
void textureCoordinates(const Primitive &primitive, int n, const Vec2 *uv, float *s, float *t);

}  // namespace penumbra
