// Gradient noise (Perlin's, with a hashed gradient table), its periodic form, and cell noise,
// in one to four dimensions. noise and pnoise lie in [0,1] about 0.5; cellnoise is constant on
// each unit cell. `seed` separates the components of colour- and point-valued noise.
#pragma once

#include <cstdint>

namespace penumbra::rsl {

float gradientNoise(int dims, const float *p, const int *period, uint32_t seed);
float cellNoise(int dims, const float *p, uint32_t seed);

}  // namespace penumbra::rsl
