// Sampling the specular lobe: half vectors distributed like the highlight's cos(N,H)^(1/roughness).
#pragma once

#include <cmath>

#include "renderer/util/math.h"

namespace penumbra {

// Exponent of the lobe for a RenderMan roughness (see specularLobe in illuminance.h).
inline float lobeExponent(float roughness) { return 1.0f / std::max(roughness, 1e-4f); }

// A half vector about +z with density proportional to cos^n (per solid angle), from (u, v) in
// [0,1)^2: cos(theta) = u^(1/(n+1)), phi = 2 pi v.
inline Vec3 sampleLobeHalfVector(float u, float v, float n) {
    float c = std::pow(std::max(u, 1e-12f), 1.0f / (n + 1));
    float s = std::sqrt(std::max(0.0f, 1 - c * c));
    float phi = 2 * Pi * v;
    return Vec3(s * std::cos(phi), s * std::sin(phi), c);
}

// An orthonormal frame whose third axis is n (Duff et al. 2017).
inline void frameAround(const Vec3 &n, Vec3 *t, Vec3 *b) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1 / (sign + n.z), c = n.x * n.y * a;
    *t = Vec3(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
    *b = Vec3(c, sign + n.y * n.y * a, -n.y);
}

// Half-angle of the lobe where it falls to half its peak: the width of a blurred reflection.
inline float lobeHalfWidth(float n) { return std::acos(std::pow(0.5f, 1.0f / n)); }

}  // namespace penumbra
