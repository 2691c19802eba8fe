// A batch of shading points in structure-of-arrays form: grid vertices today, ray hits later.
#pragma once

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

struct ShadingBatch {
    int size = 0;
    // Inputs, all in camera ("current") space.
    const Vec3 *P = nullptr, *N = nullptr, *Ng = nullptr, *I = nullptr;
    const Vec3 *dPdu = nullptr, *dPdv = nullptr;
    const float *u = nullptr, *v = nullptr, *s = nullptr, *t = nullptr;
    // Screen-footprint derivatives of s and t along the two batch directions (texture filtering).
    const float *dsdx = nullptr, *dtdx = nullptr, *dsdy = nullptr, *dtdy = nullptr;
    const Color *Cs = nullptr, *Os = nullptr;
    std::vector<BatchVar> vars;
    Mat4 worldFromCamera{1.0};  // for lookups in world space (environment maps)
    // Outputs.
    Color *Ci = nullptr, *Oi = nullptr;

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
