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

// A pseudo-random unit-ish gradient for a lattice point: components in [-1,1] from its hash.
inline float gradientDot(uint32_t h, const float *d, int dims) {
    float sum = 0;
    for (int k = 0; k < dims; ++k) {
        uint32_t bits = mixBits(uint64_t(h) + uint64_t(k) * 0x9e3779b97f4a7c15ULL) >> 40;
        float g = float(bits) * (2.0f / float(1u << 24)) - 1.0f;
        sum += g * d[k];
    }
    return sum;
}

inline float fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }

inline int wrap(int i, int period) {
    if (period <= 0) return i;
    int m = i % period;
    return m < 0 ? m + period : m;
}

}  // namespace

float gradientNoise(int dims, const float *p, const int *period, uint32_t seed) {
    int base[4];
    float frac[4], w[4];
    for (int d = 0; d < dims; ++d) {
        float f = std::floor(p[d]);
        base[d] = int(f);
        frac[d] = p[d] - f;
        w[d] = fade(frac[d]);
    }
    // Sum over the 2^dims corners of the cell, weighted by the quintic fade.
    float sum = 0;
    for (int corner = 0; corner < (1 << dims); ++corner) {
        int cell[4];
        float delta[4], weight = 1;
        for (int d = 0; d < dims; ++d) {
            int bit = (corner >> d) & 1;
            cell[d] = wrap(base[d] + bit, period ? period[d] : 0);
            delta[d] = frac[d] - float(bit);
            weight *= bit ? w[d] : 1 - w[d];
        }
        sum += weight * gradientDot(hashCell(cell, dims, seed), delta, dims);
    }
    // Gradient noise lies within about +-0.5 * sqrt(dims); scale to [0,1] about 0.5.
    float n = 0.5f + sum * (dims == 1 ? 0.95f : 0.75f);
    return n < 0 ? 0 : n > 1 ? 1 : n;
}

float cellNoise(int dims, const float *p, uint32_t seed) {
    int cell[4];
    for (int d = 0; d < dims; ++d) cell[d] = int(std::floor(p[d]));
    return float(hashCell(cell, dims, seed + 0x51ed27u) >> 8) * (1.0f / float(1u << 24));
}

}  // namespace penumbra::rsl
