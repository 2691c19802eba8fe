// Counter-based hashing and a small PCG generator: samples depend on (frame, pixel, seed) only.
#pragma once

#include <cstdint>
#include <cstring>

namespace penumbra {

inline uint64_t mixBits(uint64_t v) {
    v ^= v >> 31;
    v *= 0x7fb5d329728ea185ULL;
    v ^= v >> 27;
    v *= 0x81dadef4bc2dd44dULL;
    v ^= v >> 33;
    return v;
}

inline uint64_t hashValues(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0) {
    uint64_t h = mixBits(a + 0x9e3779b97f4a7c15ULL);
    h = mixBits(h ^ (b + 0x9e3779b97f4a7c15ULL));
    h = mixBits(h ^ (c + 0x9e3779b97f4a7c15ULL));
    return mixBits(h ^ (d + 0x9e3779b97f4a7c15ULL));
}

// A hash of n floats by their bits (fingerprints of geometry: equal values, equal hashes).
inline uint64_t hashFloats(const float *v, size_t n, uint64_t seed = 0) {
    uint64_t h = mixBits(seed + n);
    for (size_t i = 0; i < n; ++i) {
        uint32_t bits;
        std::memcpy(&bits, &v[i], sizeof bits);
        h = mixBits(h ^ (bits + 0x9e3779b97f4a7c15ULL));
    }
    return h;
}

// PCG32 (O'Neill), deterministic and cheap to seed per pixel.
class Rng {
  public:
    explicit Rng(uint64_t seed, uint64_t stream = 1) {
        state_ = 0;
        inc_ = (stream << 1u) | 1u;
        next();
        state_ += seed;
        next();
    }
    uint32_t next() {
        uint64_t old = state_;
        state_ = old * Multiplier + inc_;
        uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    // Uniform in [0, 1).
    float uniform() { return float(next() >> 8) * 0x1p-24f; }
    uint32_t below(uint32_t n) { return uint32_t((uint64_t(next()) * n) >> 32); }
    // Past n draws without making them: the draws after come out as if they had been made.
    void skip(int n) {
        for (; n > 0; --n) state_ = state_ * Multiplier + inc_;
    }
    // n steps of this stream's generator as one multiply-add (the LCG's jump ahead): skip(jump)
    // leaves the state where skip(n) would, for any generator of the same stream.
    struct Jump {
        uint64_t mult = 1, plus = 0;
    };
    Jump jump(uint64_t n) const {
        Jump j;
        for (uint64_t m = Multiplier, c = inc_; n > 0; n >>= 1) {
            if (n & 1) j.mult *= m, j.plus = j.plus * m + c;
            c *= m + 1;
            m *= m;
        }
        return j;
    }
    void skip(const Jump &j) { state_ = state_ * j.mult + j.plus; }

  private:
    static constexpr uint64_t Multiplier = 6364136223846793005ULL;
    uint64_t state_, inc_;
};

}  // namespace penumbra
