// Vector and matrix types, bounds, and the small math helpers the pipeline shares.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

namespace penumbra {

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using Color = glm::vec3;
using DVec3 = glm::dvec3;
using DVec4 = glm::dvec4;
// Column-vector matrices. RenderMan's row-vector matrices load element for element, so a RIB
// matrix [m0 .. m15] is glm's column-major storage unchanged, and "applies first" is rightmost.
using Mat4 = glm::dmat4;

constexpr float Pi = 3.14159265358979323846f;
constexpr float Infinity = std::numeric_limits<float>::infinity();

inline float radians(float deg) { return deg * (Pi / 180.0f); }
inline float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }
inline float lerp(float a, float b, float t) { return a + (b - a) * t; }
inline Vec3 lerp(const Vec3 &a, const Vec3 &b, float t) { return a + (b - a) * t; }

inline Vec3 transformPoint(const Mat4 &m, const Vec3 &p) {
    DVec4 r = m * DVec4(p.x, p.y, p.z, 1.0);
    if (r.w != 1.0 && r.w != 0.0) return Vec3(r.x / r.w, r.y / r.w, r.z / r.w);
    return Vec3(r.x, r.y, r.z);
}
inline Vec3 transformVector(const Mat4 &m, const Vec3 &v) {
    DVec4 r = m * DVec4(v.x, v.y, v.z, 0.0);
    return Vec3(r.x, r.y, r.z);
}
// Normals transform by the inverse transpose; pass that matrix in.
inline Vec3 transformNormal(const Mat4 &inverseTranspose, const Vec3 &n) {
    return transformVector(inverseTranspose, n);
}

struct Bounds3f {
    Vec3 lo{Infinity}, hi{-Infinity};
    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void extend(const Vec3 &p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void extend(const Bounds3f &b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    Vec3 diagonal() const { return hi - lo; }
};

struct Bounds2f {
    Vec2 lo{Infinity}, hi{-Infinity};
    bool empty() const { return lo.x > hi.x || lo.y > hi.y; }
    void extend(const Vec2 &p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void extend(const Bounds2f &b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    bool overlaps(const Bounds2f &b) const {
        return lo.x <= b.hi.x && hi.x >= b.lo.x && lo.y <= b.hi.y && hi.y >= b.lo.y;
    }
};

// Integer pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

inline bool isFinite(const Vec3 &v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace penumbra
