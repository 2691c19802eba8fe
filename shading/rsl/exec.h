// The state of one run of a program over a batch: the register file (structure of arrays:
// component c of a varying register's point i at c * n + i), the running-state mask, and what
// the run can reach of the renderer. Kernels read it through the small helpers below.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"
#include "shading/rsl/program.h"

namespace penumbra {
struct ShadingBatch;
struct ShadingContext;
}  // namespace penumbra

namespace penumbra::rsl {

// The points a node runs on. `all`: every point of the batch (no mask work at all).
struct Mask {
    std::vector<uint8_t> on;
    int count = 0;
    bool all = false;
    void setAll(int n) {
        on.assign(size_t(n), 1);
        count = n;
        all = true;
    }
    void clear(int n) {
        on.assign(size_t(n), 0);
        count = 0;
        all = false;
    }
    void recount() {
        count = 0;
        for (uint8_t b : on) count += b;
        all = count == int(on.size());
    }
};

struct LightCache;

// An operand: component c of point i (uniform values repeat over points, floats over components).
struct Arg {
    float *p = nullptr;
    int cs = 0, is = 0;
    float operator()(int c, int i) const { return p[c * cs + i * is]; }
    float &at(int c, int i) const { return p[c * cs + i * is]; }
};

struct Exec {
    const Program *program = nullptr;
    int n = 0;
    Mask mask;
    std::vector<Mask> broken, continued;  // per loop level
    std::vector<float> arena;
    std::vector<size_t> offset;                     // per register, into arena
    std::vector<std::vector<std::string>> strings;  // per register (uniform)
    // The renderer, for the library functions (null in compile-time folding).
    const ShadingBatch *batch = nullptr;
    const ShadingContext *ctx = nullptr;
    LightCache *lights = nullptr;
    // Derivatives: the batch is a grid of (gridNu + 1) x (gridNv + 1) points, row by row.
    int gridNu = 0, gridNv = 0;
    // Object and shader space of this run (a light's own for a light; null: world space).
    const Mat4 *worldFromObject = nullptr, *worldFromShader = nullptr;
    long long loopLimit = 10000000;
    // Illuminance / illuminate state: the registers of L and Cl (-1 when not in the program).
    int regL = -1, regCl = -1;
    int lightSample = -1;  // inside illuminance: the light sample its body runs for
    // Counts for --stats and the one-time warnings.
    uint64_t *nanCount = nullptr;
    std::vector<std::string> *warnings = nullptr;

    bool varying(int r) const { return program->regs[size_t(r)].varying; }
    int slots(int r) const { return program->regs[size_t(r)].slots; }
    int comps(int r) const { return program->regs[size_t(r)].type.components(); }
    float *ptr(int r) { return arena.data() + offset[size_t(r)]; }
    int stride(int r) const { return varying(r) ? n : 1; }
    // Element e of register r as an operand (a float reads as the same value in every component).
    Arg arg(int r, int e = 0) {
        int st = stride(r), c = comps(r);
        return Arg{ptr(r) + size_t(e) * c * st, c == 1 ? 0 : st, varying(r) ? 1 : 0};
    }
    const std::string &str(int r, int e = 0) const { return strings[size_t(r)][size_t(e)]; }
    std::string &strRef(int r, int e = 0) { return strings[size_t(r)][size_t(e)]; }
};

// A shader's float as an int, defined for every value (converting one out of int's range is
// undefined behaviour): NaN is 0, the rest saturate.
inline int toInt(float v) {
    if (!(v == v)) return 0;
    if (v >= 2147483648.0f) return 2147483647;
    if (v <= -2147483648.0f) return -2147483647 - 1;
    return int(v);
}

// Runs f(i) for every active point when `varyingDst`, else once for point 0.
template <typename F>
inline void forLanes(const Exec &x, bool varyingDst, F &&f) {
    if (!varyingDst) {
        f(0);
        return;
    }
    if (x.mask.all) {
        for (int i = 0; i < x.n; ++i) f(i);
        return;
    }
    const uint8_t *on = x.mask.on.data();
    for (int i = 0; i < x.n; ++i)
        if (on[i]) f(i);
}

inline Vec3 triple(const Arg &a, int i) { return Vec3(a(0, i), a(1, i), a(2, i)); }
inline void setTriple(const Arg &a, int i, const Vec3 &v) {
    a.at(0, i) = v.x, a.at(1, i) = v.y, a.at(2, i) = v.z;
}
// Matrices in registers: 16 floats in glm's column-major order (RenderMan's row-major order).
using FMat4 = glm::mat4;
inline FMat4 matrixAt(const Arg &a, int i) {
    FMat4 m;
    float *f = &m[0][0];
    for (int k = 0; k < 16; ++k) f[k] = a(k, i);
    return m;
}
inline void setMatrix(const Arg &a, int i, const FMat4 &m) {
    const float *f = &m[0][0];
    for (int k = 0; k < 16; ++k) a.at(k, i) = f[k];
}

// Runs the program's nodes under the current mask (the interpreter).
void execute(Exec &x, const std::vector<Node> &nodes);
// Sizes the register file for n points and fills every register from its initial value.
void prepare(Exec &x, const Program &program, int n);

}  // namespace penumbra::rsl
