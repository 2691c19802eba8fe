#include "shading/rsl/noise.h"

#include <cmath>

#include "renderer/util/random.h"

namespace penumbra::rsl {

namespace {

inline uint32_t hashCell(const int *cell, int dims, uint32_t seed) {
    uint64_t h = mixBits(uint64_t(seed) * 0x9e3779b97f4a7c15ULL + uint64_t(dims));
    for (int d = 0; d < dims; ++d)
        h = mixBits(h ^ (uint64_t(uint32_t(cell[d])) + 0x632be59bd9b4e019ULL));
    return uint32_t(h >> 32);
}

// The lattice cell of coordinate x and x's place in it. Past 2^24 a float has no fraction
// left: such coordinates fold onto cells within int's range (and NaN or infinity is cell 0),
// so that the conversion is defined.
inline int cellOf(float x, float *frac) {
    if (!(std::fabs(x) < 16777216.0f)) {
        *frac = 0;
        return std::isfinite(x) ? int(std::fmod(x, 16777216.0f)) : 0;
    }
    float f = std::floor(x);
    *frac = x - f;
    return int(f);
}

inline float fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }

inline int wrap(int i, int period) {
    if (period <= 0) return i;
    int m = i % period;
    return m < 0 ? m + period : m;
}

// Gradient noise in D dimensions. The corners' hashes are built a coordinate at a time, each
// level doubling the last (2^(D+1) - 1 mixes for the 2^D corners, not D + 1 per corner), and
// each corner's gradient is read from its hash's bits: 16 per component, in [-1, 1).
template <int D>
float gradientNoiseOf(const float *p, const int *period, uint32_t seed) {
    int base[D];
    float frac[D], w[D];
    for (int d = 0; d < D; ++d) {
        base[d] = cellOf(p[d], &frac[d]);
        w[d] = fade(frac[d]);
    }
    uint64_t h[1 << D];
    h[0] = mixBits(uint64_t(seed) * 0x9e3779b97f4a7c15ULL + uint64_t(D));
    for (int d = 0; d < D; ++d) {
        const int per = period ? period[d] : 0;
        const uint64_t lo = uint64_t(uint32_t(wrap(base[d], per))) + 0x632be59bd9b4e019ULL;
        const uint64_t hi = uint64_t(uint32_t(wrap(base[d] + 1, per))) + 0x632be59bd9b4e019ULL;
        // Corner c's bit d is its coordinate d's step: expand from the top so no prefix is lost.
        for (int c = (1 << d) - 1; c >= 0; --c) {
            h[c | (1 << d)] = mixBits(h[c] ^ hi);
            h[c] = mixBits(h[c] ^ lo);
        }
    }
    // Sum over the 2^D corners of the cell, weighted by the quintic fade.
    float sum = 0;
    for (int c = 0; c < (1 << D); ++c) {
        float weight = 1, dot = 0;
        for (int d = 0; d < D; ++d) {
            const int bit = (c >> d) & 1;
            weight *= bit ? w[d] : 1 - w[d];
            const uint32_t bits = uint32_t(h[c] >> (48 - 16 * d)) & 0xffffu;
            dot += (float(bits) * (2.0f / 65536.0f) - 1.0f) * (frac[d] - float(bit));
        }
        sum += weight * dot;
    }
    // Gradient noise lies within about +-0.5 * sqrt(D); scale to [0,1] about 0.5.
    float n = 0.5f + sum * (D == 1 ? 0.95f : 0.75f);
    return n < 0 ? 0 : n > 1 ? 1 : n;
}

}  // namespace

float gradientNoise(int dims, const float *p, const int *period, uint32_t seed) {
    switch (dims) {
        case 1:
            return gradientNoiseOf<1>(p, period, seed);
        case 2:
            return gradientNoiseOf<2>(p, period, seed);
        case 3:
            return gradientNoiseOf<3>(p, period, seed);
        default:
            return gradientNoiseOf<4>(p, period, seed);
    }
}

float cellNoise(int dims, const float *p, uint32_t seed) {
    int cell[4];
    float frac;
    for (int d = 0; d < dims; ++d) cell[d] = cellOf(p[d], &frac);
    return float(hashCell(cell, dims, seed + 0x51ed27u) >> 8) * (1.0f / float(1u << 24));
}

}  // namespace penumbra::rsl
