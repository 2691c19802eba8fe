// The library functions of RI 3.2 chapter 15 over batches. Each kernel reads its arguments as
// registers (Exec::arg) and writes its result for the active points.
#include "shading/rsl/builtins.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <mutex>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/util/random.h"
#include "shading/batch.h"
#include "shading/context.h"
#include "shading/illuminance.h"
#include "shading/rsl/lighting.h"
#include "shading/rsl/noise.h"
#include "shading/sampling.h"
#include "shading/shadowmap.h"
#include "shading/specular.h"
#include "shading/texture.h"

namespace penumbra::rsl {

namespace {

// ---- kernel shapes ----
template <typename F>
void map1(Exec &x, const Instr &in, F f) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    const int c = x.slots(in.dst);
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst), [&](int i) { d.at(k, i) = f(a(k, i)); });
}
template <typename F>
void map2(Exec &x, const Instr &in, F f) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    const int c = x.slots(in.dst);
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst), [&](int i) { d.at(k, i) = f(a(k, i), b(k, i)); });
}
template <typename F>
void map3(Exec &x, const Instr &in, F f) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]), e = x.arg(in.args[2]);
    const int c = x.slots(in.dst);
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst), [&](int i) { d.at(k, i) = f(a(k, i), b(k, i), e(k, i)); });
}

#define K1(NAME, EXPR)                             \
    void NAME(Exec &x, const Instr &in) {          \
        map1(x, in, [](float a) { return EXPR; }); \
    }
#define K2(NAME, EXPR)                                      \
    void NAME(Exec &x, const Instr &in) {                   \
        map2(x, in, [](float a, float b) { return EXPR; }); \
    }
#define K3(NAME, EXPR)                                               \
    void NAME(Exec &x, const Instr &in) {                            \
        map3(x, in, [](float a, float b, float c) { return EXPR; }); \
    }

K1(kAbs, std::fabs(a))
K1(kFloor, std::floor(a))
K1(kCeil, std::ceil(a))
K1(kRound, std::round(a))
K1(kSign, float(a > 0) - float(a < 0))
K1(kSqrt, a > 0 ? std::sqrt(a) : 0.0f)
K1(kInvSqrt, a > 0 ? 1 / std::sqrt(a) : 0.0f)
K1(kExp, std::exp(a))
K1(kLog, a > 0 ? std::log(a) : -1e30f)
K1(kSin, std::sin(a))
K1(kCos, std::cos(a))
K1(kTan, std::tan(a))
K1(kAsin, std::asin(std::clamp(a, -1.0f, 1.0f)))
K1(kAcos, std::acos(std::clamp(a, -1.0f, 1.0f)))
K1(kAtan, std::atan(a))
K1(kRadians, a *(float(M_PI) / 180.0f))
K1(kDegrees, a *(180.0f / float(M_PI)))
K2(kPow, (a < 0 && b != std::floor(b)) ? 0.0f : std::pow(a, b))
K2(kAtan2, std::atan2(a, b))
K2(kLogBase, (a > 0 && b > 0 && b != 1) ? std::log(a) / std::log(b) : 0.0f)
K2(kMod, b != 0 ? a - b * std::floor(a / b) : 0.0f)
K2(kStep, float(b >= a))
K3(kClamp, std::min(std::max(a, b), c))
K3(kMix, a *(1 - c) + b * c)

float smooth(float lo, float hi, float v) {
    if (v <= lo) return 0;
    if (v >= hi) return 1;
    float t = (v - lo) / (hi - lo);
    return t * t * (3 - 2 * t);
}
K3(kSmoothstep, smooth(a, b, c))

// min and max over any number of arguments of one type.
template <bool Max>
void minMax(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst);
    const int c = x.slots(in.dst);
    std::vector<Arg> a;
    for (int r : in.args) a.push_back(x.arg(r));
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst), [&](int i) {
            float m = a[0](k, i);
            for (size_t j = 1; j < a.size(); ++j)
                m = Max ? std::max(m, a[j](k, i)) : std::min(m, a[j](k, i));
            d.at(k, i) = m;
        });
}

// ---- grid derivatives ----
// The difference of register r's component k between point i and its neighbour along u (dir
// 0) or v (dir 1), forward where there is one, else backward; 0 where the batch is no grid.
inline float gridDelta(Exec &x, const Arg &a, int k, int i, int dir) {
    if (x.gridNu <= 0 || a.is == 0) return 0;
    const int row = x.gridNu + 1;
    const int iu = i % row, iv = (i / row) % (x.gridNv + 1);  // within its grid
    if (dir == 0) return iu < x.gridNu ? a(k, i + 1) - a(k, i) : a(k, i) - a(k, i - 1);
    if (x.gridNv == 0) return 0;
    return iv < x.gridNv ? a(k, i + row) - a(k, i) : a(k, i) - a(k, i - row);
}

inline float paramStep(Exec &x, int i, int dir) {
    if (!x.batch || x.gridNu <= 0) return 1;
    const float *p = dir == 0 ? x.batch->u : x.batch->v;
    if (!p) return 1;
    Arg a{const_cast<float *>(p), 0, 1};
    float d = gridDelta(x, a, 0, i, dir);
    return d != 0 ? d : 1;
}

template <int Dir>
void kD(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    const int c = x.slots(in.dst);
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst),
                 [&](int i) { d.at(k, i) = gridDelta(x, a, k, i, Dir) / paramStep(x, i, Dir); });
}

void kDeriv(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    const int c = x.slots(in.dst);
    for (int k = 0; k < c; ++k)
        forLanes(x, x.varying(in.dst), [&](int i) {
            float du = gridDelta(x, b, 0, i, 0), dv = gridDelta(x, b, 0, i, 1);
            float r = 0;
            if (du != 0) r += gridDelta(x, a, k, i, 0) / du;
            if (dv != 0) r += gridDelta(x, a, k, i, 1) / dv;
            d.at(k, i) = r;
        });
}

Vec3 deltaTriple(Exec &x, const Arg &a, int i, int dir) {
    return Vec3(gridDelta(x, a, 0, i, dir), gridDelta(x, a, 1, i, dir), gridDelta(x, a, 2, i, dir));
}

void kArea(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        d.at(0, i) = glm::length(glm::cross(deltaTriple(x, a, i, 0), deltaTriple(x, a, i, 1)));
    });
}

void kCalculateNormal(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    const ShadingBatch *b = x.batch;
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 n = glm::cross(deltaTriple(x, a, i, 0), deltaTriple(x, a, i, 1));
        // Keep the side the renderer's Ng faces (orientation and handedness are decided there).
        if (b && b->Ng && b->dPdu && b->dPdv) {
            float ref = glm::dot(glm::cross(b->dPdu[i], b->dPdv[i]), b->Ng[i]);
            if (ref < 0) n = -n;
        }
        if (x.gridNu <= 0 && b && b->Ng) n = b->Ng[i];
        setTriple(d, i, n);
    });
}

void kFilterstep(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), e = x.arg(in.args[0]), v = x.arg(in.args[1]);
    int lo2 = in.imm == 3 ? in.args[2] : -1;
    float width = 1;
    for (size_t k = size_t(in.imm); k + 1 < in.args.size(); k += 2)
        if (x.str(in.args[k]) == "width") width = x.ptr(in.args[k + 1])[0];
    forLanes(x, x.varying(in.dst), [&](int i) {
        float w =
            (std::fabs(gridDelta(x, v, 0, i, 0)) + std::fabs(gridDelta(x, v, 0, i, 1))) * width;
        float val = v(0, i);
        auto box = [&](float edge) {
            if (w <= 0) return float(val >= edge);
            return std::clamp((val - (edge - w / 2)) / w, 0.0f, 1.0f);
        };
        if (lo2 < 0) {
            d.at(0, i) = box(e(0, i));
        } else {
            d.at(0, i) = box(e(0, i)) - box(x.arg(lo2)(0, i));
        }
    });
}

// ---- geometry ----
template <int C>
void kComp(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) { d.at(0, i) = a(C, i); });
}
void kCompIndex(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), ix = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { d.at(0, i) = a(std::clamp(toInt(ix(0, i)), 0, 2), i); });
}
template <int C>
void kSetComp(Exec &x, const Instr &in) {
    Arg d = x.arg(in.args[0]), v = x.arg(in.args[1]);
    forLanes(x, x.varying(in.args[0]), [&](int i) { d.at(C, i) = v(0, i); });
}
void kSetCompIndex(Exec &x, const Instr &in) {
    Arg d = x.arg(in.args[0]), ix = x.arg(in.args[1]), v = x.arg(in.args[2]);
    forLanes(x, x.varying(in.args[0]),
             [&](int i) { d.at(std::clamp(toInt(ix(0, i)), 0, 2), i) = v(0, i); });
}
void kMatComp(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), m = x.arg(in.args[0]), r = x.arg(in.args[1]), c = x.arg(in.args[2]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        int k = std::clamp(toInt(r(0, i)), 0, 3) * 4 + std::clamp(toInt(c(0, i)), 0, 3);
        d.at(0, i) = m(k, i);
    });
}
void kMatSetComp(Exec &x, const Instr &in) {
    Arg m = x.arg(in.args[0]), r = x.arg(in.args[1]), c = x.arg(in.args[2]), v = x.arg(in.args[3]);
    forLanes(x, x.varying(in.args[0]), [&](int i) {
        int k = std::clamp(toInt(r(0, i)), 0, 3) * 4 + std::clamp(toInt(c(0, i)), 0, 3);
        m.at(k, i) = v(0, i);
    });
}

void kLength(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) { d.at(0, i) = glm::length(triple(a, i)); });
}
void kNormalize(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 v = triple(a, i);
        float l = glm::length(v);
        setTriple(d, i, l > 0 ? v / l : Vec3(0.0f));
    });
}
void kDistance(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { d.at(0, i) = glm::length(triple(a, i) - triple(b, i)); });
}
void kPtlined(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]), q = x.arg(in.args[2]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 p0 = triple(a, i), p1 = triple(b, i), p = triple(q, i), e = p1 - p0;
        float l2 = glm::dot(e, e);
        float t = l2 > 0 ? std::clamp(glm::dot(p - p0, e) / l2, 0.0f, 1.0f) : 0.0f;
        d.at(0, i) = glm::length(p - (p0 + t * e));
    });
}
void kFaceforward(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), n = x.arg(in.args[0]), I = x.arg(in.args[1]);
    int ref = in.args.size() > 2 ? in.args[2] : in.args[0];
    Arg r = x.arg(ref);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 N = triple(n, i);
        setTriple(d, i, glm::dot(triple(I, i), triple(r, i)) > 0 ? -N : N);
    });
}
void kReflect(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), I = x.arg(in.args[0]), n = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 v = triple(I, i), N = triple(n, i);
        setTriple(d, i, v - 2 * glm::dot(v, N) * N);
    });
}
Vec3 refractDir(Vec3 I, Vec3 N, float eta) {
    float ci = glm::dot(I, N);
    float k = 1 - eta * eta * (1 - ci * ci);
    return k < 0 ? Vec3(0.0f) : eta * I - (eta * ci + std::sqrt(k)) * N;
}
void kRefract(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), I = x.arg(in.args[0]), n = x.arg(in.args[1]), e = x.arg(in.args[2]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { setTriple(d, i, refractDir(triple(I, i), triple(n, i), e(0, i))); });
}
// fresnel(I, N, eta, Kr, Kt [, R, T]): the dielectric reflectance, unpolarised.
void kFresnel(Exec &x, const Instr &in) {
    Arg I = x.arg(in.args[0]), n = x.arg(in.args[1]), e = x.arg(in.args[2]);
    Arg kr = x.arg(in.args[3]), kt = x.arg(in.args[4]);
    bool dirs = in.args.size() >= 7;
    bool v = x.varying(in.args[3]);
    forLanes(x, v, [&](int i) {
        Vec3 Iv = glm::normalize(triple(I, i)), N = triple(n, i);
        float eta = e(0, i);
        float c = -glm::dot(Iv, N);
        float g2 = 1 / (eta * eta) - 1 + c * c;
        float Kr = 1;
        if (g2 >= 0) {
            float g = std::sqrt(g2);
            float a = (g - c) / (g + c), b = (c * (g + c) - 1) / (c * (g - c) + 1);
            Kr = 0.5f * a * a * (1 + b * b);
        }
        Kr = std::clamp(Kr, 0.0f, 1.0f);
        kr.at(0, i) = Kr;
        kt.at(0, i) = 1 - Kr;
        if (dirs) {
            setTriple(x.arg(in.args[5]), i, Iv - 2 * glm::dot(Iv, N) * N);
            setTriple(x.arg(in.args[6]), i, refractDir(Iv, N, eta));
        }
    });
}
void kRotatePoint(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), q = x.arg(in.args[0]), ang = x.arg(in.args[1]);
    Arg p0 = x.arg(in.args[2]), p1 = x.arg(in.args[3]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 a = triple(p0, i), axis = triple(p1, i) - a;
        float l = glm::length(axis);
        if (l == 0) return setTriple(d, i, triple(q, i));
        glm::mat4 r = glm::rotate(glm::mat4(1.0f), ang(0, i), axis / l);
        setTriple(d, i, a + Vec3(r * glm::vec4(triple(q, i) - a, 0.0f)));
    });
}
void kDepth(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), p = x.arg(in.args[0]);
    const ShadingSpaces *s = x.ctx ? x.ctx->spaces : nullptr;
    Mat4 cam = s ? glm::inverse(s->worldFromCamera) : Mat4(1.0);
    forLanes(x, x.varying(in.dst),
             [&](int i) { d.at(0, i) = transformPoint(cam, triple(p, i)).z; });
}

// ---- spaces ----
bool worldFromSpace(Exec &x, const std::string &name, Mat4 *out) {
    if (name == "current" || name == "world") return *out = Mat4(1.0), true;
    if (name == "object") return *out = x.worldFromObject ? *x.worldFromObject : Mat4(1.0), true;
    if (name == "shader") return *out = x.worldFromShader ? *x.worldFromShader : Mat4(1.0), true;
    const ShadingSpaces *s = x.ctx ? x.ctx->spaces : nullptr;
    if (!s)
        return *out = Mat4(1.0),
               name == "camera" || name == "screen" || name == "raster" || name == "NDC";
    if (name == "camera" || name == "eye") return *out = s->worldFromCamera, true;
    if (name == "screen") return *out = s->worldFromScreen, true;
    if (name == "raster") return *out = s->worldFromRaster, true;
    if (name == "NDC") return *out = s->worldFromNDC, true;
    auto it = s->worldFromNamed.find(name);
    if (it != s->worldFromNamed.end()) return *out = it->second, true;
    return false;
}

Mat4 spaceOrWarn(Exec &x, const Instr &in, const std::string &name) {
    Mat4 m;
    if (worldFromSpace(x, name, &m)) return m;
    if (x.warnings)
        x.warnings->push_back(in.pos.file + ":" + std::to_string(in.pos.line) +
                              ": unknown coordinate system \"" + name + "\"; using world space");
    return Mat4(1.0);
}

enum class Xform { Point, Vector, Normal };
Vec3 apply(const Mat4 &m, const Vec3 &v, Xform k) {
    switch (k) {
        case Xform::Point:
            return transformPoint(m, v);
        case Xform::Vector:
            return transformVector(m, v);
        case Xform::Normal:
            return transformNormal(glm::transpose(glm::inverse(m)), v);
    }
    return v;
}

void transformBy(Exec &x, const Instr &in, const Mat4 &m, int src, Xform k) {
    Arg d = x.arg(in.dst), a = x.arg(src);
    Mat4 use = k == Xform::Normal ? glm::transpose(glm::inverse(m)) : m;
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 v = triple(a, i);
        setTriple(d, i, k == Xform::Point ? transformPoint(use, v) : transformVector(use, v));
    });
}

// transform("to", P), transform("from", "to", P), transform(m, P), transform("from", m, P).
template <Xform K>
void kTransform(Exec &x, const Instr &in) {
    const Program &p = *x.program;
    auto isString = [&](int r) { return p.regs[size_t(r)].type.base == Base::String; };
    auto isMatrix = [&](int r) { return p.regs[size_t(r)].type.base == Base::Matrix; };
    const int n = int(in.args.size());
    const int src = in.args[size_t(n - 1)];
    if (n == 2 && isString(in.args[0])) {
        Mat4 wf = spaceOrWarn(x, in, x.str(in.args[0]));
        return transformBy(x, in, glm::inverse(wf), src, K);
    }
    if (n == 3 && isString(in.args[0]) && isString(in.args[1])) {
        Mat4 from = spaceOrWarn(x, in, x.str(in.args[0])),
             to = spaceOrWarn(x, in, x.str(in.args[1]));
        return transformBy(x, in, glm::inverse(to) * from, src, K);
    }
    // A matrix operand, after the "from" space when one is named.
    int mreg = isMatrix(in.args[0]) ? in.args[0] : in.args[1];
    Mat4 from(1.0);
    if (n == 3) from = spaceOrWarn(x, in, x.str(in.args[0]));
    Arg ma = x.arg(mreg);
    if (!x.varying(mreg)) return transformBy(x, in, Mat4(matrixAt(ma, 0)) * from, src, K);
    Arg d = x.arg(in.dst), a = x.arg(src);
    forLanes(x, x.varying(in.dst),
             [&](int i) { setTriple(d, i, apply(Mat4(matrixAt(ma, i)) * from, triple(a, i), K)); });
}

// ---- colours ----
Vec3 hsvToRgb(Vec3 c) {
    float h = (c.x - std::floor(c.x)) * 6, s = c.y, v = c.z;
    int i = toInt(h) % 6;
    float f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    switch (i) {
        case 0:
            return {v, t, p};
        case 1:
            return {q, v, p};
        case 2:
            return {p, v, t};
        case 3:
            return {p, q, v};
        case 4:
            return {t, p, v};
        default:
            return {v, p, q};
    }
}
Vec3 rgbToHsv(Vec3 c) {
    float mx = std::max({c.x, c.y, c.z}), mn = std::min({c.x, c.y, c.z}), d = mx - mn;
    float h = 0;
    if (d > 0) {
        if (mx == c.x)
            h = (c.y - c.z) / d;
        else if (mx == c.y)
            h = 2 + (c.z - c.x) / d;
        else
            h = 4 + (c.x - c.y) / d;
        h /= 6;
        if (h < 0) h += 1;
    }
    return {h, mx > 0 ? d / mx : 0, mx};
}
float hueChannel(float p, float q, float t) {
    t -= std::floor(t);
    if (t < 1.0f / 6) return p + (q - p) * 6 * t;
    if (t < 0.5f) return q;
    if (t < 2.0f / 3) return p + (q - p) * (2.0f / 3 - t) * 6;
    return p;
}
Vec3 hslToRgb(Vec3 c) {
    float h = c.x, s = c.y, l = c.z;
    if (s == 0) return {l, l, l};
    float q = l < 0.5f ? l * (1 + s) : l + s - l * s, p = 2 * l - q;
    return {hueChannel(p, q, h + 1.0f / 3), hueChannel(p, q, h), hueChannel(p, q, h - 1.0f / 3)};
}
Vec3 rgbToHsl(Vec3 c) {
    float mx = std::max({c.x, c.y, c.z}), mn = std::min({c.x, c.y, c.z});
    float l = (mx + mn) / 2, d = mx - mn;
    if (d == 0) return {0, 0, l};
    float s = l > 0.5f ? d / (2 - mx - mn) : d / (mx + mn);
    return {rgbToHsv(c).x, s, l};
}
// Rec. 709 primaries, D65 white.
const glm::mat3 kXyzFromRgb = glm::transpose(
    glm::mat3(0.4124f, 0.3576f, 0.1805f, 0.2126f, 0.7152f, 0.0722f, 0.0193f, 0.1192f, 0.9505f));
const glm::mat3 kYiqFromRgb = glm::transpose(
    glm::mat3(0.299f, 0.587f, 0.114f, 0.596f, -0.274f, -0.322f, 0.211f, -0.523f, 0.312f));
Vec3 toRgb(const std::string &space, Vec3 c) {
    if (space == "hsv") return hsvToRgb(c);
    if (space == "hsl") return hslToRgb(c);
    if (space == "xyz" || space == "XYZ") return glm::inverse(kXyzFromRgb) * c;
    if (space == "YIQ") return glm::inverse(kYiqFromRgb) * c;
    if (space == "xyY") {
        float Y = c.z, X = c.y > 0 ? c.x * Y / c.y : 0, Z = c.y > 0 ? (1 - c.x - c.y) * Y / c.y : 0;
        return glm::inverse(kXyzFromRgb) * Vec3(X, Y, Z);
    }
    return c;
}
Vec3 fromRgb(const std::string &space, Vec3 c) {
    if (space == "hsv") return rgbToHsv(c);
    if (space == "hsl") return rgbToHsl(c);
    if (space == "xyz" || space == "XYZ") return kXyzFromRgb * c;
    if (space == "YIQ") return kYiqFromRgb * c;
    if (space == "xyY") {
        Vec3 X = kXyzFromRgb * c;
        float s = X.x + X.y + X.z;
        return s > 0 ? Vec3(X.x / s, X.y / s, X.y) : Vec3(0.0f);
    }
    return c;
}
void kCtransform(Exec &x, const Instr &in) {
    bool two = in.args.size() == 3;
    std::string from = two ? x.str(in.args[0]) : "rgb", to = x.str(in.args[two ? 1 : 0]);
    Arg d = x.arg(in.dst), a = x.arg(in.args.back());
    forLanes(x, x.varying(in.dst),
             [&](int i) { setTriple(d, i, fromRgb(to, toRgb(from, triple(a, i)))); });
}

// ---- matrices ----
void kDeterminant(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), m = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) { d.at(0, i) = glm::determinant(matrixAt(m, i)); });
}
void kTranslate(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), m = x.arg(in.args[0]), v = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        setMatrix(d, i, matrixAt(m, i) * glm::translate(FMat4(1.0f), triple(v, i)));
    });
}
void kRotateMatrix(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), m = x.arg(in.args[0]), a = x.arg(in.args[1]), v = x.arg(in.args[2]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 axis = triple(v, i);
        if (glm::length(axis) == 0) return setMatrix(d, i, matrixAt(m, i));
        setMatrix(d, i, matrixAt(m, i) * glm::rotate(FMat4(1.0f), a(0, i), glm::normalize(axis)));
    });
}
void kScale(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), m = x.arg(in.args[0]), v = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        setMatrix(d, i, matrixAt(m, i) * glm::scale(FMat4(1.0f), triple(v, i)));
    });
}

// ---- noise ----
// noise(x), noise(x, y), noise(P), noise(P, t): float, colour, point or vector by the result.
template <int Kind>  // 0 noise, 1 pnoise, 2 cellnoise
void kNoise(Exec &x, const Instr &in) {
    const Program &p = *x.program;
    const int outComps = x.comps(in.dst);
    // The domain: the arguments before the periods (pnoise takes as many periods again); at
    // most two arguments of at most four floats in all.
    const int count = Kind == 1 ? int(in.args.size()) / 2 : int(in.args.size());
    Arg args[2], periods[2];
    int comps[2] = {0, 0}, dims = 0;
    for (int a = 0; a < count; ++a) {
        args[a] = x.arg(in.args[size_t(a)]);
        if (Kind == 1) periods[a] = x.arg(in.args[size_t(a + count)]);
        comps[a] = p.regs[size_t(in.args[size_t(a)])].type.components();
        dims += comps[a];
    }
    Arg d = x.arg(in.dst);
    forLanes(x, x.varying(in.dst), [&](int i) {
        float pt[4] = {0, 0, 0, 0};
        int per[4] = {0, 0, 0, 0};
        int k = 0;
        for (int a = 0; a < count; ++a)
            for (int j = 0; j < comps[a] && k < 4; ++j, ++k) {
                pt[k] = args[a](j, i);
                if (Kind == 1) per[k] = std::max(0, toInt(std::round(periods[a](j, i))));
            }
        for (int c = 0; c < outComps; ++c) {
            uint32_t seed = uint32_t(c) * 7919u;
            d.at(c, i) = Kind == 2 ? cellNoise(dims, pt, seed)
                                   : gradientNoise(dims, pt, Kind == 1 ? per : nullptr, seed);
        }
    });
}

// random(): a per-point value, deterministic for the point (its position and parameters) so
// that renders repeat and do not depend on threads.
void kRandom(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst);
    uint64_t call = uint64_t(in.pos.line) * 1315423911ULL + uint64_t(in.pos.column);
    forLanes(x, x.varying(in.dst), [&](int i) {
        uint64_t h = call;
        if (x.batch && x.batch->P) h = hashFloats(&x.batch->P[i].x, 3, call);
        if (x.batch && x.batch->u) h = hashFloats(&x.batch->u[i], 1, h);
        if (x.batch && x.batch->v) h = hashFloats(&x.batch->v[i], 1, h);
        for (int c = 0; c < comps; ++c)
            d.at(c, i) = float(mixBits(h + uint64_t(c)) >> 40) * (1.0f / float(1u << 24));
    });
}

// ---- lighting ----
void kAmbient(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst);
    if (!x.lights) return;
    ensureLights(x);
    forLanes(x, true, [&](int i) { setTriple(d, i, x.lights->ambient[size_t(i)]); });
}

// Sums f over the lights at each active point; `prepare(i)` gives what f needs of the point
// alone (its normal, its lobe), once for all its lights.
// Lights whose __nondiffuse (diffuse()) or __nonspecular (the rest) is set at a point are
// left out there.
enum class Lobe { Diffuse, Specular };

template <typename P, typename F>
void sumLights(Exec &x, const Instr &in, Lobe lobe, P prepare, F f) {
    Arg d = x.arg(in.dst);
    if (!x.lights) return;
    ensureLights(x);
    const LightCache &c = *x.lights;
    const auto &skip = lobe == Lobe::Diffuse ? c.nonDiffuse : c.nonSpecular;
    const bool anySkip = std::any_of(skip.begin(), skip.end(), [](auto &s) { return !s.empty(); });
    const size_t n = size_t(x.n);
    forLanes(x, true, [&](int i) {
        auto point = prepare(i);
        Color sum(0.0f);
        for (int k = 0; k < c.samples; ++k) {
            if (anySkip) {
                const auto &s = skip[size_t(c.lightOf[size_t(k)])];
                if (!s.empty() && s[size_t(i)]) continue;
            }
            size_t at = size_t(k) * n + size_t(i);
            sum += f(point, c.Ln[at], c.Cl[at]);
        }
        setTriple(d, i, sum);
    });
}

void kDiffuse(Exec &x, const Instr &in) {
    Arg N = x.arg(in.args[0]);
    sumLights(
        x, in, Lobe::Diffuse, [&](int i) { return triple(N, i); },
        [](const Vec3 &Nf, const Vec3 &Ln, const Color &Cl) {
            float c = glm::dot(Ln, Nf);
            return c > 0 ? Cl * c : Color(0.0f);
        });
}
void kSpecular(Exec &x, const Instr &in) {
    Arg N = x.arg(in.args[0]), V = x.arg(in.args[1]), r = x.arg(in.args[2]);
    SpecularConvention conv = x.ctx ? x.ctx->specular : SpecularConvention::PRMan;
    struct Point {
        Vec3 Nf, V;
        float exponent;
    };
    sumLights(
        x, in, Lobe::Specular,
        [&](int i) {
            return Point{triple(N, i), triple(V, i), lobeExponent(r(0, i), conv)};
        },
        [](const Point &p, const Vec3 &Ln, const Color &Cl) {
            if (glm::dot(Ln, p.Nf) <= 0) return Color(0.0f);
            return Cl * specularLobe(Ln, p.Nf, p.V, p.exponent);
        });
}
void kPhong(Exec &x, const Instr &in) {
    Arg N = x.arg(in.args[0]), V = x.arg(in.args[1]), s = x.arg(in.args[2]);
    struct Point {
        Vec3 R;
        float exponent;
    };
    sumLights(
        x, in, Lobe::Specular,
        [&](int i) {
            Vec3 Nf = triple(N, i), Vv = triple(V, i);
            return Point{-Vv + 2 * glm::dot(Vv, Nf) * Nf, s(0, i)};  // reflect(-V, N)
        },
        [](const Point &p, const Vec3 &Ln, const Color &Cl) {
            float c = glm::dot(p.R, Ln);
            return c > 0 ? Cl * std::pow(c, p.exponent) : Color(0.0f);
        });
}
void kSpecularBrdf(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), L = x.arg(in.args[0]), N = x.arg(in.args[1]), V = x.arg(in.args[2]),
        r = x.arg(in.args[3]);
    SpecularConvention conv = x.ctx ? x.ctx->specular : SpecularConvention::PRMan;
    forLanes(x, x.varying(in.dst), [&](int i) {
        float v = specularLobe(safeNormalize(triple(L, i)), triple(N, i), triple(V, i),
                               lobeExponent(r(0, i), conv));
        setTriple(d, i, Vec3(v));
    });
}

// ---- textures ----
struct TextureOptions {
    float blur = 0, swidth = 1, twidth = 1, fill = 0, samples = 16, bias = 0.225f;
    int channel = 0;
};
TextureOptions textureOptions(Exec &x, const Instr &in) {
    TextureOptions o;
    for (size_t k = size_t(in.imm); k + 1 < in.args.size(); k += 2) {
        const std::string &name = x.str(in.args[k]);
        float v = x.ptr(in.args[k + 1])[0];
        if (name == "blur")
            o.blur = v;
        else if (name == "width")
            o.swidth = o.twidth = v;
        else if (name == "swidth")
            o.swidth = v;
        else if (name == "twidth")
            o.twidth = v;
        else if (name == "fill")
            o.fill = v;
        else if (name == "samples")
            o.samples = v;
        else if (name == "bias")
            o.bias = v;
        else if (name == "__channel")
            o.channel = toInt(v);
    }
    // The texture service reads from a map's first channel.
    if (o.channel != 0 && x.warnings)
        x.warnings->push_back(in.pos.file + ":" + std::to_string(in.pos.line) +
                              ": texture channels from " + std::to_string(o.channel) +
                              " are not supported; reading from channel 0");
    return o;
}

void kTexture(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst);
    if (!x.ctx) return;
    const std::string &name = x.str(in.args[0]);
    TextureOptions o = textureOptions(x, in);
    const ShadingBatch &b = *x.batch;
    const int coords = in.imm - 1;  // 0 (the point's s, t), 2 or 8
    forLanes(x, x.varying(in.dst), [&](int i) {
        float s, t, dsdx, dtdx, dsdy, dtdy;
        if (coords == 0) {
            s = b.s ? b.s[i] : 0, t = b.t ? b.t[i] : 0;
            dsdx = b.dsdx ? b.dsdx[i] : 0, dtdx = b.dtdx ? b.dtdx[i] : 0;
            dsdy = b.dsdy ? b.dsdy[i] : 0, dtdy = b.dtdy ? b.dtdy[i] : 0;
        } else if (coords == 2) {
            Arg sa = x.arg(in.args[1]), ta = x.arg(in.args[2]);
            s = sa(0, i), t = ta(0, i);
            dsdx = gridDelta(x, sa, 0, i, 0), dtdx = gridDelta(x, ta, 0, i, 0);
            dsdy = gridDelta(x, sa, 0, i, 1), dtdy = gridDelta(x, ta, 0, i, 1);
        } else {
            // Four corners: the footprint is the quadrilateral's edges.
            float c[8];
            for (int k = 0; k < 8; ++k) c[k] = x.arg(in.args[size_t(1 + k)])(0, i);
            s = (c[0] + c[2] + c[4] + c[6]) / 4, t = (c[1] + c[3] + c[5] + c[7]) / 4;
            dsdx = c[2] - c[0], dtdx = c[3] - c[1], dsdy = c[4] - c[0], dtdy = c[5] - c[1];
        }
        dsdx *= o.swidth, dsdy *= o.swidth, dtdx *= o.twidth, dtdy *= o.twidth;
        if (o.blur > 0) {
            dsdx = std::copysign(std::max(std::fabs(dsdx), o.blur), dsdx == 0 ? 1.0f : dsdx);
            dtdy = std::copysign(std::max(std::fabs(dtdy), o.blur), dtdy == 0 ? 1.0f : dtdy);
        }
        float out[4] = {o.fill, o.fill, o.fill, o.fill};
        x.ctx->textures.texture(name, s, t, dsdx, dtdx, dsdy, dtdy, comps, out);
        for (int c = 0; c < comps; ++c) d.at(c, i) = out[c];
    });
}

void kEnvironment(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst), R = x.arg(in.args[1]);
    if (!x.ctx) return;
    const std::string &name = x.str(in.args[0]);
    TextureOptions o = textureOptions(x, in);
    forLanes(x, x.varying(in.dst), [&](int i) {
        Vec3 r = safeNormalize(triple(R, i));
        Vec3 dx = deltaTriple(x, R, i, 0) * o.swidth, dy = deltaTriple(x, R, i, 1) * o.twidth;
        if (o.blur > 0) {
            Vec3 u, v;
            frameAround(r, &u, &v);
            dx += u * o.blur, dy += v * o.blur;
        }
        float out[4] = {o.fill, o.fill, o.fill, o.fill};
        x.ctx->textures.environment(name, r, dx, dy, comps, out);
        for (int c = 0; c < comps; ++c) d.at(c, i) = out[c];
    });
}

void kShadow(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst), P = x.arg(in.args[1]);
    if (!x.ctx) return;
    TextureOptions o = textureOptions(x, in);
    SourceLocation where{in.pos.file, in.pos.line};
    auto map = x.ctx->textures.shadowMap(x.str(in.args[0]), where);
    ShadowLookup lookup;
    lookup.samples = std::clamp(toInt(o.samples), 1, 4096);
    lookup.blur = o.blur;
    lookup.width = o.swidth;
    lookup.bias = o.bias;
    forLanes(x, x.varying(in.dst), [&](int i) {
        float occl = map ? map->occlusion(triple(P, i), lookup) : 0.0f;
        for (int c = 0; c < comps; ++c) d.at(c, i) = occl;
    });
}

// ---- strings ----
std::string formatValues(Exec &x, const Instr &in, size_t first, int lane) {
    const std::string &f = x.str(in.args[first]);
    std::string out;
    size_t arg = first + 1;
    char buf[64];
    for (size_t k = 0; k < f.size(); ++k) {
        if (f[k] != '%' || k + 1 >= f.size()) {
            out += f[k];
            continue;
        }
        // Skip flags and width (%5.2f) to the conversion letter.
        size_t j = k + 1;
        while (j < f.size() && std::string("0123456789.-+ #").find(f[j]) != std::string::npos) ++j;
        char conv = j < f.size() ? f[j] : '%';
        std::string spec = f.substr(k, j - k);
        k = j;
        if (conv == '%') {
            out += '%';
            continue;
        }
        if (arg >= in.args.size()) continue;
        int r = in.args[arg++];
        const Register &reg = x.program->regs[size_t(r)];
        if (reg.type.base == Base::String) {
            out += x.str(r);
            continue;
        }
        Arg a = x.arg(r);
        int li = reg.varying ? lane : 0;
        int comps = reg.type.components();
        std::string fmt = spec + "f";
        if (conv == 'd' || conv == 'i') fmt = spec + "d";
        for (int c = 0; c < comps; ++c) {
            if (c) out += ' ';
            if (conv == 'd' || conv == 'i')
                std::snprintf(buf, sizeof buf, fmt.c_str(), toInt(a(c, li)));
            else
                std::snprintf(buf, sizeof buf, (spec.size() > 1 ? fmt : std::string("%g")).c_str(),
                              a(c, li));
            out += buf;
        }
    }
    return out;
}

void kPrintf(Exec &x, const Instr &in) {
    static std::mutex printMutex;  // lines from two threads' grids do not interleave
    bool varying = false;
    for (int r : in.args) varying = varying || x.varying(r);
    std::string all;
    forLanes(x, varying, [&](int i) { all += formatValues(x, in, 0, i); });
    std::lock_guard lock(printMutex);
    std::cout << all << std::flush;
}
void kFormat(Exec &x, const Instr &in) { x.strRef(in.dst) = formatValues(x, in, 0, 0); }
void kConcat(Exec &x, const Instr &in) {
    std::string s;
    for (int r : in.args) s += x.str(r);
    x.strRef(in.dst) = s;
}
void kMatch(Exec &x, const Instr &in) {
    // A substring match (the specification's regular expressions reduce to this in practice).
    x.ptr(in.dst)[0] = float(x.str(in.args[1]).find(x.str(in.args[0])) != std::string::npos);
}

// ---- queries and message passing (what the renderer can answer) ----
// attribute("name", v) and option("name", v): the renderer's value, when it fits v (a string,
// or as many floats as v holds: a float, a triple, a matrix, or an array's elements).
bool rendererQuery(Exec &x, const Instr &in) {
    std::vector<float> floats;
    std::string text;
    const std::string &name = x.str(in.args[0]);
    bool have = in.text == "attribute" ? x.ctx->queries->attribute(name, floats, text)
                                       : x.ctx->queries->option(name, floats, text);
    const int out = in.args[1];
    const Register &reg = x.program->regs[size_t(out)];
    if (!have) return false;
    if (reg.type.base == Base::String) {
        if (!floats.empty()) return false;
        x.strRef(out) = text;
        return true;
    }
    if (int(floats.size()) != reg.slots) return false;
    float *p = x.ptr(out);
    const size_t stride = size_t(x.stride(out));
    for (int s = 0; s < reg.slots; ++s)
        std::fill(p + size_t(s) * stride, p + size_t(s + 1) * stride, floats[size_t(s)]);
    return true;
}

// lightsource("name", v) in an illuminance body: the parameter of the light being summed, when
// it has one of v's type; v is unchanged where it has none.
bool lightsourceMessage(Exec &x, const Instr &in) {
    const LightMessage *m = lightMessage(*x.lights, x.lightSample, x.str(in.args[0]));
    const int out = in.args[1];
    const Register &reg = x.program->regs[size_t(out)];
    if (!m || reg.type.base == Base::String || m->components != reg.slots) return false;
    Arg d = x.arg(out);
    if (reg.slots == 1) d.cs = 0;
    const size_t n = size_t(x.n);
    forLanes(x, reg.varying, [&](int i) {
        for (int c = 0; c < reg.slots; ++c) d.at(c, i) = m->values[size_t(c) * n + size_t(i)];
    });
    return true;
}

// rendererinfo answers "renderer" and "version"; attribute() and option() what the renderer
// knows; lightsource() the light being summed; the other messages find nothing.
void kQuery(Exec &x, const Instr &in) {
    bool found = false;
    if (in.text == "rendererinfo") {
        const std::string &name = x.str(in.args[0]);
        const int out = in.args[1];
        const Base base = x.program->regs[size_t(out)].type.base;
        if (name == "renderer" && base == Base::String) x.strRef(out) = "Penumbra", found = true;
        if (name == "version" && base == Base::Float) x.ptr(out)[0] = 0.1f, found = true;
    } else if (in.text == "lightsource" && x.lights) {
        found = lightsourceMessage(x, in);
    } else if ((in.text == "attribute" || in.text == "option") && x.ctx && x.ctx->queries) {
        found = rendererQuery(x, in);
    }
    forLanes(x, x.varying(in.dst), [&](int i) { x.arg(in.dst).at(0, i) = float(found); });
}

// ---- rays ----
void kTrace(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), P = x.arg(in.args[0]), R = x.arg(in.args[1]);
    if (!x.ctx || !x.ctx->rays) {
        forLanes(x, x.varying(in.dst), [&](int i) { setTriple(d, i, Vec3(0.0f)); });
        if (x.warnings)
            x.warnings->push_back(in.pos.file + ":" + std::to_string(in.pos.line) +
                                  ": trace() in a frame that traces no rays gives black");
        return;
    }
    std::vector<TraceRay> rays;
    std::vector<int> lane;
    forLanes(x, true, [&](int i) {
        TraceRay r;
        r.origin = triple(P, i);
        r.dir = safeNormalize(triple(R, i));
        r.time = x.batch ? x.batch->timeAt(i) : 0;
        if (x.batch && x.batch->Ng) r.from = {x.batch->Ng[i], !x.batch->sampleIndex};
        rays.push_back(r);
        lane.push_back(i);
    });
    std::vector<Color> radiance(rays.size());
    std::vector<uint8_t> hit(rays.size());
    x.ctx->rays->trace(int(rays.size()), rays.data(), RayKind::Reflection, x.ctx->depth + 1,
                       radiance.data(), hit.data());
    for (size_t k = 0; k < rays.size(); ++k) setTriple(d, lane[k], radiance[k]);
}

void kTransmission(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), P0 = x.arg(in.args[0]), P1 = x.arg(in.args[1]);
    if (!x.ctx || !x.ctx->rays) {
        forLanes(x, x.varying(in.dst), [&](int i) { setTriple(d, i, Vec3(1.0f)); });
        return;
    }
    std::vector<ShadowRay> rays;
    std::vector<int> lane;
    forLanes(x, true, [&](int i) {
        Vec3 a = triple(P0, i), b = triple(P1, i);
        ShadowRay r;
        r.origin = a;
        float len = glm::length(b - a);
        r.dir = len > 0 ? (b - a) / len : Vec3(0, 0, 1);
        r.tfar = len;
        r.time = x.batch ? x.batch->timeAt(i) : 0;
        if (x.batch && x.batch->Ng) r.from = {x.batch->Ng[i], !x.batch->sampleIndex};
        rays.push_back(r);
        lane.push_back(i);
    });
    std::vector<uint8_t> blocked(rays.size());
    x.ctx->rays->occluded(int(rays.size()), rays.data(), blocked.data());
    for (size_t k = 0; k < rays.size(); ++k) setTriple(d, lane[k], Vec3(blocked[k] ? 0.0f : 1.0f));
}

void kOcclusion(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), P = x.arg(in.args[0]), N = x.arg(in.args[1]), S = x.arg(in.args[2]);
    if (!x.ctx || !x.ctx->rays) {
        forLanes(x, x.varying(in.dst), [&](int i) { d.at(0, i) = 0; });
        return;
    }
    // Cosine-weighted directions about N, stratified and hashed from the point.
    const int samples = std::clamp(toInt(S(0, 0)), 1, 1024);  // (the first point's count)
    std::vector<ShadowRay> rays;
    std::vector<int> lane;
    forLanes(x, true, [&](int i) {
        Vec3 n = safeNormalize(triple(N, i)), u, v;
        frameAround(n, &u, &v);
        Rng rng(hashFloats(&x.batch->P[i].x, 3, 77));
        for (int k = 0; k < samples; ++k) {
            float r1 = (float(k) + rng.uniform()) / float(samples), r2 = rng.uniform();
            float r = std::sqrt(r1), phi = 2 * float(M_PI) * r2;
            ShadowRay ray;
            ray.origin = triple(P, i);
            ray.dir = glm::normalize(u * (r * std::cos(phi)) + v * (r * std::sin(phi)) +
                                     n * std::sqrt(std::max(0.0f, 1 - r1)));
            ray.time = x.batch->timeAt(i);
            if (x.batch->Ng) ray.from = {x.batch->Ng[i], !x.batch->sampleIndex};
            rays.push_back(ray);
        }
        lane.push_back(i);
    });
    std::vector<uint8_t> blocked(rays.size());
    x.ctx->rays->occluded(int(rays.size()), rays.data(), blocked.data());
    for (size_t k = 0; k < lane.size(); ++k) {
        int hits = 0;
        for (int s = 0; s < samples; ++s) hits += blocked[k * size_t(samples) + size_t(s)];
        d.at(0, lane[k]) = float(hits) / float(samples);
    }
}

// ---- splines ----
struct SplineBasis {
    float m[16];
    int step;
};
SplineBasis basisByName(const std::string &name) {
    const float cr[16] = {-0.5f, 1.5f, -1.5f, 0.5f, 1, -2.5f, 2, -0.5f,
                          -0.5f, 0,    0.5f,  0,    0, 1,     0, 0};
    const float bz[16] = {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
    const float bs[16] = {-1 / 6.f, 3 / 6.f, -3 / 6.f, 1 / 6.f, 3 / 6.f, -6 / 6.f, 3 / 6.f, 0,
                          -3 / 6.f, 0,       3 / 6.f,  0,       1 / 6.f, 4 / 6.f,  1 / 6.f, 0};
    const float he[16] = {2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0};
    const float li[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, -1, 1, 0, 0, 1, 0, 0};
    SplineBasis b{};
    const float *src = cr;
    b.step = 1;
    if (name == "bezier")
        src = bz, b.step = 3;
    else if (name == "bspline" || name == "b-spline")
        src = bs;
    else if (name == "hermite")
        src = he, b.step = 2;
    else if (name == "linear")
        src = li;
    std::copy(src, src + 16, b.m);
    return b;
}

float evalSpline(const SplineBasis &b, float u, const std::vector<float> &cv) {
    const int n = int(cv.size());
    if (b.step == 1 && b.m[0] == 0 && b.m[9] == -1) {  // linear: interior knots
        int segs = n - 3;
        if (segs < 1) return n > 1 ? cv[1] : cv.empty() ? 0 : cv[0];
        float t = std::clamp(u == u ? u : 0.0f, 0.0f, 1.0f) * float(segs);
        int s = std::clamp(toInt(t), 0, segs - 1);
        t -= float(s);
        return cv[size_t(s + 1)] * (1 - t) + cv[size_t(s + 2)] * t;
    }
    int segs = (n - 4) / b.step + 1;
    if (n < 4 || segs < 1) return cv.empty() ? 0 : cv[0];
    float t = std::clamp(u == u ? u : 0.0f, 0.0f, 1.0f) * float(segs);
    int s = std::clamp(toInt(t), 0, segs - 1);
    t -= float(s);
    const float T[4] = {t * t * t, t * t, t, 1};
    float r = 0;
    for (int k = 0; k < 4; ++k) {
        float w = 0;
        for (int j = 0; j < 4; ++j) w += T[j] * b.m[j * 4 + k];
        r += w * cv[size_t(s * b.step + k)];
    }
    return r;
}

void kSpline(Exec &x, const Instr &in) {
    const Program &p = *x.program;
    size_t first = 0;
    std::string basis = "catmull-rom";
    if (p.regs[size_t(in.args[0])].type.base == Base::String) basis = x.str(in.args[0]), first = 1;
    SplineBasis b = basisByName(basis);
    Arg u = x.arg(in.args[first]);
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst);
    // The control values: the arguments after u, or the elements of one array (spline(u, a)).
    std::vector<Arg> cvs;
    const int arrayLength =
        in.args.size() == first + 2 ? p.regs[size_t(in.args[first + 1])].type.arraySize : 0;
    if (arrayLength > 0)
        for (int e = 0; e < arrayLength; ++e) cvs.push_back(x.arg(in.args[first + 1], e));
    else
        for (size_t k = first + 1; k < in.args.size(); ++k) cvs.push_back(x.arg(in.args[k]));
    std::vector<float> cv(cvs.size());  // one point's values of one component
    forLanes(x, x.varying(in.dst), [&](int i) {
        for (int c = 0; c < comps; ++c) {
            for (size_t k = 0; k < cvs.size(); ++k) cv[k] = cvs[k](c, i);
            d.at(c, i) = evalSpline(b, u(0, i), cv);
        }
    });
}

void kVoid(Exec &, const Instr &) {}

}  // namespace

bool isStandardSpace(const std::string &n) {
    return n == "current" || n == "world" || n == "object" || n == "shader" || n == "camera" ||
           n == "screen" || n == "raster" || n == "NDC" || n == "eye";
}

bool isColorSpace(const std::string &n) {
    return n == "rgb" || n == "hsv" || n == "hsl" || n == "xyz" || n == "XYZ" || n == "xyY" ||
           n == "YIQ";
}

void castPoint(Exec &x, const Instr &in) {
    Mat4 m = spaceOrWarn(x, in, in.text);
    transformBy(x, in, m, in.args[0],
                in.imm == 0   ? Xform::Point
                : in.imm == 1 ? Xform::Vector
                              : Xform::Normal);
}

void castMatrix(Exec &x, const Instr &in) {
    Mat4 m = spaceOrWarn(x, in, in.text);
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    FMat4 fm(m);
    forLanes(x, x.varying(in.dst), [&](int i) { setMatrix(d, i, fm * matrixAt(a, i)); });
}

void castColor(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    forLanes(x, x.varying(in.dst), [&](int i) { setTriple(d, i, toRgb(in.text, triple(a, i))); });
}

const std::vector<Builtin> &builtinTable() {
    static const std::vector<Builtin> table = {
        // math
        {"abs", "g", "g", kAbs, Pure},
        {"floor", "g", "g", kFloor, Pure},
        {"ceil", "g", "g", kCeil, Pure},
        {"round", "g", "g", kRound, Pure},
        {"sign", "g", "g", kSign, Pure},
        {"sqrt", "g", "g", kSqrt, Pure},
        {"inversesqrt", "g", "g", kInvSqrt, Pure},
        {"exp", "g", "g", kExp, Pure},
        {"log", "g", "g", kLog, Pure},
        {"log", "f", "ff", kLogBase, Pure},
        {"sin", "g", "g", kSin, Pure},
        {"cos", "g", "g", kCos, Pure},
        {"tan", "g", "g", kTan, Pure},
        {"asin", "g", "g", kAsin, Pure},
        {"acos", "g", "g", kAcos, Pure},
        {"atan", "g", "g", kAtan, Pure},
        {"atan", "f", "ff", kAtan2, Pure},
        {"radians", "g", "g", kRadians, Pure},
        {"degrees", "g", "g", kDegrees, Pure},
        {"pow", "g", "gg", kPow, Pure},
        {"mod", "g", "gg", kMod, Pure},
        {"step", "g", "gg", kStep, Pure},
        {"min", "g", "gg.", minMax<false>, Pure},
        {"max", "g", "gg.", minMax<true>, Pure},
        {"clamp", "g", "ggg", kClamp, Pure},
        {"mix", "g", "ggf", kMix, Pure},
        {"mix", "g", "ggg", kMix, Pure},
        {"smoothstep", "g", "ggg", kSmoothstep, Pure},
        {"filterstep", "f", "ff", kFilterstep, NeedsDerivs | OptionalPairs},
        {"filterstep", "f", "fff", kFilterstep, NeedsDerivs | OptionalPairs},
        {"spline", "g", "fg.", kSpline, Pure},
        {"spline", "g", "sfg.", kSpline, Pure},
        {"spline", "g", "fA", kSpline, Pure},
        {"spline", "g", "sfA", kSpline, Pure},
        // geometry
        {"xcomp", "f", "T", kComp<0>, Pure},
        {"ycomp", "f", "T", kComp<1>, Pure},
        {"zcomp", "f", "T", kComp<2>, Pure},
        {"comp", "f", "Tf", kCompIndex, Pure},
        {"comp", "f", "mff", kMatComp, Pure},
        {"setxcomp", "x", "&tf", kSetComp<0>, 0},
        {"setycomp", "x", "&tf", kSetComp<1>, 0},
        {"setzcomp", "x", "&tf", kSetComp<2>, 0},
        {"setcomp", "x", "&Tff", kSetCompIndex, 0},
        {"setcomp", "x", "&mfff", kMatSetComp, 0},
        {"length", "f", "t", kLength, Pure},
        {"normalize", "t", "t", kNormalize, Pure},
        {"distance", "f", "pp", kDistance, Pure},
        {"ptlined", "f", "ppp", kPtlined, Pure},
        {"faceforward", "t", "tt", kFaceforward, Pure},
        {"faceforward", "t", "ttt", kFaceforward, Pure},
        {"reflect", "v", "vv", kReflect, Pure},
        {"refract", "v", "vvf", kRefract, Pure},
        {"fresnel", "x", "vvf&f&f", kFresnel, 0},
        {"fresnel", "x", "vvf&f&f&v&v", kFresnel, 0},
        {"rotate", "p", "pfpp", kRotatePoint, Pure},
        {"area", "f", "p", kArea, NeedsDerivs},
        {"depth", "f", "p", kDepth, SpaceName},
        {"calculatenormal", "n", "p", kCalculateNormal, NeedsDerivs},
        {"Du", "g", "g", kD<0>, NeedsDerivs},
        {"Dv", "g", "g", kD<1>, NeedsDerivs},
        {"Deriv", "g", "gf", kDeriv, NeedsDerivs},
        {"transform", "p", "sp", kTransform<Xform::Point>, SpaceName},
        {"transform", "p", "ssp", kTransform<Xform::Point>, SpaceName},
        {"transform", "p", "mp", kTransform<Xform::Point>, 0},
        {"transform", "p", "smp", kTransform<Xform::Point>, SpaceName},
        {"vtransform", "v", "sv", kTransform<Xform::Vector>, SpaceName},
        {"vtransform", "v", "ssv", kTransform<Xform::Vector>, SpaceName},
        {"vtransform", "v", "mv", kTransform<Xform::Vector>, 0},
        {"vtransform", "v", "smv", kTransform<Xform::Vector>, SpaceName},
        {"ntransform", "n", "sn", kTransform<Xform::Normal>, SpaceName},
        {"ntransform", "n", "ssn", kTransform<Xform::Normal>, SpaceName},
        {"ntransform", "n", "mn", kTransform<Xform::Normal>, 0},
        {"ntransform", "n", "smn", kTransform<Xform::Normal>, SpaceName},
        {"ctransform", "c", "sc", kCtransform, Pure | ColorSpaceName},
        {"ctransform", "c", "ssc", kCtransform, Pure | ColorSpaceName},
        // matrices
        {"determinant", "f", "m", kDeterminant, Pure},
        {"translate", "m", "mv", kTranslate, Pure},
        {"rotate", "m", "mfv", kRotateMatrix, Pure},
        {"scale", "m", "mp", kScale, Pure},
        // noise
        {"noise", "r", "f", kNoise<0>, Pure},
        {"noise", "r", "ff", kNoise<0>, Pure},
        {"noise", "r", "t", kNoise<0>, Pure},
        {"noise", "r", "tf", kNoise<0>, Pure},
        {"pnoise", "r", "ff", kNoise<1>, Pure},
        {"pnoise", "r", "ffff", kNoise<1>, Pure},
        {"pnoise", "r", "tt", kNoise<1>, Pure},
        {"pnoise", "r", "tftf", kNoise<1>, Pure},
        {"cellnoise", "r", "f", kNoise<2>, Pure},
        {"cellnoise", "r", "ff", kNoise<2>, Pure},
        {"cellnoise", "r", "t", kNoise<2>, Pure},
        {"cellnoise", "r", "tf", kNoise<2>, Pure},
        {"random", "r", "", kRandom, AlwaysVarying},
        // lighting
        {"ambient", "c", "", kAmbient, NeedsLights | AlwaysVarying},
        {"diffuse", "c", "n", kDiffuse, NeedsLights | AlwaysVarying},
        {"specular", "c", "nvf", kSpecular, NeedsLights | AlwaysVarying},
        {"phong", "c", "nvf", kPhong, NeedsLights | AlwaysVarying},
        {"specularbrdf", "c", "vnvf", kSpecularBrdf, Pure},
        // textures
        {"texture", "R", "s", kTexture, ReadsTextures | AlwaysVarying | OptionalPairs},
        {"texture", "R", "sff", kTexture, ReadsTextures | OptionalPairs | NeedsDerivs},
        {"texture", "R", "sffffffff", kTexture, ReadsTextures | OptionalPairs},
        {"environment", "R", "sv", kEnvironment, ReadsTextures | OptionalPairs | NeedsDerivs},
        {"shadow", "r", "sp", kShadow, OptionalPairs | AlwaysVarying},
        // strings
        {"printf", "x", "s.", kPrintf, SideEffect},
        {"format", "s", "s.", kFormat, Pure},
        {"concat", "s", "ss.", kConcat, Pure},
        {"match", "f", "ss", kMatch, Pure},
        // queries and messages
        {"attribute", "f", "s&a", kQuery, 0},
        {"option", "f", "s&a", kQuery, 0},
        {"rendererinfo", "f", "s&a", kQuery, 0},
        {"textureinfo", "f", "ss&a", kQuery, 0},
        {"surface", "f", "s&a", kQuery, 0},
        {"displacement", "f", "s&a", kQuery, 0},
        {"lightsource", "f", "s&a", kQuery, 0},
        {"atmosphere", "f", "s&a", kQuery, 0},
        {"incident", "f", "s&a", kQuery, 0},
        {"opposite", "f", "s&a", kQuery, 0},
        // rays
        {"trace", "c", "pv", kTrace, AlwaysVarying},
        {"transmission", "c", "pp", kTransmission, AlwaysVarying},
        {"occlusion", "f", "pnf", kOcclusion, AlwaysVarying},
        {"__void", "x", "", kVoid, 0},
    };
    return table;
}

}  // namespace penumbra::rsl
