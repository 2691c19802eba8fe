// Point-in-micropolygon for bilinear quads (convex, concave, bow-tie or degenerate): the
// even-odd rule over the four edges, each edge oriented upward so its crossing test gives the
// same answer from the micropolygons on both sides, with half-open spans in y so that a sample
// exactly on a shared edge or vertex belongs to exactly one of them.
#pragma once

#include "renderer/util/math.h"

namespace penumbra {

// Does the rightward ray from s cross edge a-b? Half-open in y; on the edge counts as right.
inline bool crossesEdge(Vec2 a, Vec2 b, Vec2 s) {
    if (a.y == b.y) return false;
    if (a.y > b.y) std::swap(a, b);
    if (s.y < a.y || s.y >= b.y) return false;
    float e = (b.x - a.x) * (s.y - a.y) - (b.y - a.y) * (s.x - a.x);
    return e > 0;
}

// Corners in grid order: p00, p10, p01, p11 (the boundary runs p00 p10 p11 p01).
inline bool insideQuad(const Vec2 &p00, const Vec2 &p10, const Vec2 &p01, const Vec2 &p11,
                       const Vec2 &s) {
    bool inside = crossesEdge(p00, p10, s);
    inside ^= crossesEdge(p10, p11, s);
    inside ^= crossesEdge(p11, p01, s);
    inside ^= crossesEdge(p01, p00, s);
    return inside;
}

// Bilinear parameters (u, v) of s inside the quad, clamped to [0, 1]^2 (after Quilez).
inline Vec2 inverseBilinear(const Vec2 &p00, const Vec2 &p10, const Vec2 &p01, const Vec2 &p11,
                            const Vec2 &s) {
    auto cross = [](Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; };
    Vec2 e = p10 - p00, f = p01 - p00, g = p00 - p10 + p11 - p01, h = s - p00;
    float k2 = cross(g, f), k1 = cross(e, f) + cross(h, g), k0 = cross(h, e);
    float v;
    if (std::abs(k2) < 1e-6f * (std::abs(k1) + 1e-30f)) {
        v = k1 != 0 ? -k0 / k1 : 0.5f;
    } else {
        float w = k1 * k1 - 4 * k0 * k2;
        w = w > 0 ? std::sqrt(w) : 0;
        float v1 = (-k1 - w) / (2 * k2), v2 = (-k1 + w) / (2 * k2);
        v = (v1 >= -1e-3f && v1 <= 1 + 1e-3f) ? v1 : v2;
    }
    v = clamp01(std::isfinite(v) ? v : 0.5f);
    Vec2 den = e + g * v;
    float u = std::abs(den.x) > std::abs(den.y) ? (h.x - f.x * v) / den.x : (h.y - f.y * v) / den.y;
    u = clamp01(std::isfinite(u) ? u : 0.5f);
    return Vec2(u, v);
}

}  // namespace penumbra
