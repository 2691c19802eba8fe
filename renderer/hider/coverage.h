// Point-in-micropolygon: each micropolygon is two triangles split along v00-v11, tested with
// edge functions evaluated in a canonical edge direction, so an edge gives bit-identical values
// from both sides, and a sample exactly on it goes to exactly one side (a top-left style rule).
#pragma once

#include "renderer/util/math.h"

namespace penumbra {

// Edge function of (p -> q) at s, computed from the lexicographically smaller end.
inline float edgeFunction(Vec2 p, Vec2 q, Vec2 s, bool *flipped) {
    *flipped = q.x < p.x || (q.x == p.x && q.y < p.y);
    if (*flipped) std::swap(p, q);
    float e = (q.x - p.x) * (s.y - p.y) - (q.y - p.y) * (s.x - p.x);
    return *flipped ? -e : e;
}

// Inside test for triangle abc; on success the barycentric weights of a, b, c.
inline bool insideTriangle(Vec2 a, Vec2 b, Vec2 c, Vec2 s, float *wa, float *wb, float *wc) {
    bool fab, fbc, fca;
    float eab = edgeFunction(a, b, s, &fab);
    float ebc = edgeFunction(b, c, s, &fbc);
    float eca = edgeFunction(c, a, s, &fca);
    float area = eab + ebc + eca;
    if (!(area != 0)) return false;  // zero-area (or NaN) triangles cover nothing
    float sign = area > 0 ? 1.0f : -1.0f;
    // On an edge (value exactly 0): the triangle on the positive side of the canonical edge wins.
    auto accept = [sign](float e, bool flipped) {
        float v = e * sign;
        if (v > 0) return true;
        if (v < 0) return false;
        return (flipped ? -sign : sign) > 0;
    };
    if (!accept(eab, fab) || !accept(ebc, fbc) || !accept(eca, fca)) return false;
    float inv = 1 / area;
    *wa = ebc * inv;
    *wb = eca * inv;
    *wc = eab * inv;
    return true;
}

}  // namespace penumbra
