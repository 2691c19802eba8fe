#include "renderer/sampling/samples.h"

#include <algorithm>
#include <bit>
#include <numeric>

#include <xsimd/xsimd.hpp>

#include "renderer/sampling/sobol.h"
#include "renderer/util/random.h"

namespace penumbra {

using LensBatch = xsimd::batch<float>;

bool sobolSupports(int nx, int ny) {
    auto pow2 = [](int n) { return n > 0 && (n & (n - 1)) == 0; };
    return pow2(nx) && pow2(ny) && nx * ny <= 4096;
}

namespace {

// sin t and cos t for |t| <= pi/4 by their Taylor polynomials (the terms left out are below
// 2e-9): a few ulps from libm's, branch-free, and a fraction of sincosf's time. T is a float or
// a batch of them (the same operations, so the same values).
template <typename T>
__attribute__((always_inline)) inline void sinCosQuarter(const T &t, T *s, T *c) {
    const T t2 = t * t;
    *s =
        t * (1 + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
    *c = 1 + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 +
                                                   t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800)))));
}

// concentricDisk for a batch of points: the angle is pi/4 q from the nearer axis (q in
// [-1, 1]), and the centre maps to itself.
__attribute__((always_inline)) inline void diskPoints(const LensBatch &u, const LensBatch &v,
                                                      LensBatch *x, LensBatch *y) {
    const LensBatch a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f;
    const auto nearX = xsimd::abs(a) > xsimd::abs(b);
    const LensBatch r = xsimd::select(nearX, a, b),
                    q = xsimd::select(r == LensBatch(0.0f), LensBatch(0.0f),
                                      xsimd::select(nearX, b, a) / r);
    LensBatch s, c;
    sinCosQuarter(LensBatch(Pi / 4) * q, &s, &c);
    // Near the y axis the angle is pi/2 - pi/4 q: its cosine is sin(pi/4 q), its sine cos.
    *x = r * xsimd::select(nearX, c, s), *y = r * xsimd::select(nearX, s, c);
}

}  // namespace

void concentricDisks(const float *u, const float *v, float *x, float *y, size_t n) {
    constexpr size_t L = LensBatch::size;
    size_t i = 0;
    for (; i + L <= n; i += L) {
        LensBatch bx, by;
        diskPoints(LensBatch::load_unaligned(u + i), LensBatch::load_unaligned(v + i), &bx, &by);
        bx.store_unaligned(x + i), by.store_unaligned(y + i);
    }
    if (i == n) return;
    // The last points through a padded batch.
    alignas(xsimd::default_arch::alignment()) float pu[L] = {}, pv[L] = {}, px[L], py[L];
    std::copy(u + i, u + n, pu), std::copy(v + i, v + n, pv);
    LensBatch bx, by;
    diskPoints(LensBatch::load_aligned(pu), LensBatch::load_aligned(pv), &bx, &by);
    bx.store_aligned(px), by.store_aligned(py);
    std::copy(px, px + (n - i), x + i), std::copy(py, py + (n - i), y + i);
}

Vec2 concentricDisk(float u, float v) {
    float x, y;
    concentricDisks(&u, &v, &x, &y, 1);
    return Vec2(x, y);
}

namespace {

// An n x n ordered-dither (Bayer) matrix, n a power of two: every aligned 2^k x 2^j block of it
// holds values spread evenly over 0..n^2-1 (one in each run of n^2 / (2^k 2^j)).
std::vector<int> bayerMatrix(int n) {
    std::vector<int> m{0};
    for (int size = 1; size < n; size *= 2) {
        static constexpr int two[4] = {0, 2, 3, 1};
        std::vector<int> next(size_t(4) * size * size);
        for (int y = 0; y < 2 * size; ++y)
            for (int x = 0; x < 2 * size; ++x)
                next[size_t(y) * 2 * size + x] =
                    4 * m[size_t(y % size) * size + x % size] + two[(y / size) * 2 + x / size];
        m = std::move(next);
    }
    return m;
}

// Time strata for the n x n image strata of one pixel, so that every
// aligned block of image strata (a half, a quarter of the pixel) holds strata spread evenly:
// the Bayer matrix in one of its eight symmetries, its values XOR-scrambled (which keeps every
// block's spread). Independent strata per pixel are not enough: a filter wider than a pixel
// takes part of its neighbours' samples (half of each, for a box 2 wide), and those parts then
// held unbalanced times, so a wider filter was noisier under motion.
struct DyadicStrata {
    // The n x n Bayer matrix in each of its eight symmetries (bit 0 flips x, bit 1 y, bit 2
    // swaps them), made once per sample set rather than per pixel.
    explicit DyadicStrata(int n) : n(n), symmetric(size_t(8) * n * n) {
        const std::vector<int> bayer = bayerMatrix(n);
        for (int symmetry = 0; symmetry < 8; ++symmetry)
            for (int sy = 0; sy < n; ++sy)
                for (int sx = 0; sx < n; ++sx) {
                    int x = symmetry & 1 ? n - 1 - sx : sx, y = symmetry & 2 ? n - 1 - sy : sy;
                    if (symmetry & 4) std::swap(x, y);
                    symmetric[(size_t(symmetry) * n + sy) * n + sx] = bayer[size_t(y) * n + x];
                }
    }
    void draw(Rng &rng, std::vector<int> &strata) const {
        const uint32_t symmetry = rng.below(8), mask = rng.below(uint32_t(n * n));
        const int *m = &symmetric[size_t(symmetry) * n * n];
        for (int i = 0; i < n * n; ++i) strata[i] = int(uint32_t(m[i]) ^ mask);
    }
    int n;
    std::vector<int> symmetric;
};

// With one sample per pixel, the pixel's time in its 4 x 4 ordered-dither tile
// (SampleSettings::tiledTime), from its jitter j.
float tiledTime(int px, int py, float j) {
    static constexpr int bayer[16] = {0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5};
    return (float(bayer[(py & 3) * 4 + (px & 3)]) + j) / 16;
}

}  // namespace

void generateSamples(const SampleSettings &s, const PixelRect &rect, SampleSet &out) {
    int N = s.perPixel();
    size_t total = size_t(rect.width()) * rect.height() * N;
    out.rect = rect;
    out.perPixel = N;
    out.nx = s.nx;
    out.ny = s.ny;
    out.timeOrdered = s.motion;
    out.shutterOpen = s.shutterOpen;
    out.shutterClose = s.shutterClose;
    out.batch = s.batch;
    out.active.clear();
    bool sobol = s.sampler == SamplerKind::Sobol && sobolSupports(s.nx, s.ny);
    out.x.resize(total), out.y.resize(total), out.time.resize(total);
    out.lensU.resize(total), out.lensV.resize(total);
    // (Stratified sets write every entry of these; Sobol points name their image strata by
    // where they fall, so those start cleared.)
    if (sobol) {
        out.lensStratum.assign(s.lens ? total : 0, 0);
        out.imageOrder.assign(s.motion ? total : 0, 0);
    } else {
        out.lensStratum.resize(s.lens ? total : 0);
        out.imageOrder.resize(s.motion ? total : 0);
    }
    // (Through a lens the hider tests static micropolygons by lens position instead.)
    const bool imageCopies = s.motion && !s.lens;
    out.imageX.resize(imageCopies ? total : 0), out.imageY.resize(imageCopies ? total : 0);
    std::vector<int> timeStratum(N), lensStratum(N);
    float duration = s.shutterClose - s.shutterOpen;
    int bits = 0;
    while ((1 << bits) < N) ++bits;
    // Per sample of a Sobol pixel, in generation order: unit-square values and their strata.
    std::vector<Vec2> image(sobol ? N : 0), lens(sobol ? N : 0);
    std::vector<float> times(sobol ? N : 0);
    std::vector<int> imageCell(sobol ? N : 0);
    // Square powers of two take dyadic strata (see DyadicStrata); others shuffle independently.
    bool dyadic = s.nx == s.ny && s.nx > 1 && (s.nx & (s.nx - 1)) == 0;
    const DyadicStrata dyadicStrata(dyadic && s.motion && !sobol ? s.nx : 0);  // n 0: none
    // A still pinhole frame skips all of a pixel's shuffle draws in one jump, and each sample's
    // time and lens draws in another (the per-pixel generators share one stream).
    const bool still = !s.motion && !s.lens;
    const Rng::Jump stillShuffle = Rng(0).jump(2 * uint64_t(N - 1) + (dyadic ? 2 : 0)),
                    stillSample = Rng(0).jump(s.jitter ? 3 : 0);
    // A lens stratum's column and row (a shift and a mask for a power of two).
    const bool pow2X = (s.nx & (s.nx - 1)) == 0;
    const int shiftX = std::countr_zero(unsigned(s.nx));
    const float nx = float(s.nx), ny = float(s.ny), n = float(N);
    for (int py = rect.y0; py < rect.y1; ++py)
        for (int px = rect.x0; px < rect.x1; ++px) {
            uint64_t pixelSeed = hashValues(uint64_t(s.frame), uint64_t(uint32_t(px)),
                                            uint64_t(uint32_t(py)), s.seed);
            // Sobol batches share the pixel's scrambles (one sequence); strata draw afresh.
            Rng rng(s.batch == 0 || sobol ? pixelSeed : hashValues(pixelSeed, uint64_t(s.batch)));
            auto jitter = [&]() { return s.jitter ? rng.uniform() : 0.5f; };
            const size_t base = out.pixelIndex(px, py) * N;
            float *const x = &out.x[base], *const y = &out.y[base], *const time = &out.time[base],
                         *const lensU = &out.lensU[base], *const lensV = &out.lensV[base];
            // Stored at the index of its time stratum when times matter, else of its image
            // stratum.
            if (sobol) {
                uint32_t h[6];
                for (int d = 0; d < 6; ++d) h[d] = uint32_t(hashValues(pixelSeed, uint64_t(d + 1)));
                uint32_t first = uint32_t(s.batch) * uint32_t(N);
                for (int i = 0; i < N; ++i) {
                    uint32_t k = first + uint32_t(i);
                    image[i] = Vec2(bitsToFloat(owenScramble(sobolBits(k, 0), h[0])),
                                    bitsToFloat(owenScramble(sobolBits(k, 1), h[1])));
                    times[i] = bitsToFloat(owenScramble(sobolBits(k, 2), h[2]));
                    // The lens pairs with a shuffled index of the same block: its own (0,2)
                    // set, decorrelated.
                    uint32_t j =
                        bits ? owenScramble(uint32_t(i) << (32 - bits), h[3] ^ uint32_t(s.batch)) >>
                                   (32 - bits)
                             : 0;
                    lens[i] = Vec2(bitsToFloat(owenScramble(sobolBits(first + j, 0), h[4])),
                                   bitsToFloat(owenScramble(sobolBits(first + j, 1), h[5])));
                }
                for (int i = 0; i < N; ++i) {
                    imageCell[i] = std::min(int(image[i].y * s.ny), s.ny - 1) * s.nx +
                                   std::min(int(image[i].x * s.nx), s.nx - 1);
                    timeStratum[i] = std::min(int(times[i] * N), N - 1);
                    lensStratum[i] = std::min(int(lens[i].y * s.ny), s.ny - 1) * s.nx +
                                     std::min(int(lens[i].x * s.nx), s.nx - 1);
                }
                if (s.tiledTime && N == 1 && s.motion) times[0] = tiledTime(px, py, jitter());
                for (int i = 0; i < N; ++i) {
                    const size_t k = size_t(s.motion ? timeStratum[i] : imageCell[i]);
                    if (s.motion) out.imageOrder[base + imageCell[i]] = uint16_t(timeStratum[i]);
                    x[k] = px + image[i].x;
                    y[k] = py + image[i].y;
                    time[k] = s.motion ? s.shutterOpen + duration * times[i] : s.shutterOpen;
                    if (s.lens) {
                        lensU[k] = lens[i].x, lensV[k] = lens[i].y;
                        out.lensStratum[base + k] = uint16_t(lensStratum[i]);
                    } else {
                        lensU[k] = lensV[k] = 0;
                    }
                }
            } else {
                // Time and lens strata of image stratum i, from permutations of their own.
                // A frame without motion (or without a lens) skips the draws for times (lens
                // positions) instead of making them: it pays for neither, and the image jitter
                // is the same draws as in a frame that has them.
                const int skipped = s.jitter ? 1 : 0;
                std::iota(timeStratum.begin(), timeStratum.end(), 0);
                std::iota(lensStratum.begin(), lensStratum.end(), 0);
                if (still) {
                    rng.skip(stillShuffle);
                } else {
                    for (int i = N - 1; i > 0; --i) {
                        if (s.motion)
                            std::swap(timeStratum[i], timeStratum[rng.below(uint32_t(i + 1))]);
                        else
                            rng.skip(1);
                        if (s.lens)
                            std::swap(lensStratum[i], lensStratum[rng.below(uint32_t(i + 1))]);
                        else
                            rng.skip(1);
                    }
                    // (Lens strata stay shuffled: a dyadic pattern there would tie them to the
                    // time strata, and defocus alone was measured noisier with it.)
                    if (dyadicStrata.n > 0)
                        dyadicStrata.draw(rng, timeStratum);
                    else if (dyadic)
                        rng.skip(2);
                }
                for (int sy = 0, i = 0; sy < s.ny; ++sy)
                    for (int sx = 0; sx < s.nx; ++sx, ++i) {
                        const size_t k = size_t(s.motion ? timeStratum[i] : i);
                        if (s.motion) out.imageOrder[base + size_t(i)] = uint16_t(timeStratum[i]);
                        // (y's draw first: the order GCC gave the constructor's arguments,
                        // which have none of their own, so the images stay what they were.)
                        const float jy = jitter(), jx = jitter();
                        x[k] = float(px) + (float(sx) + jx) / nx;
                        y[k] = float(py) + (float(sy) + jy) / ny;
                        if (still) {
                            rng.skip(stillSample);
                            time[k] = s.shutterOpen, lensU[k] = lensV[k] = 0;
                            continue;
                        }
                        if (s.motion) {
                            time[k] =
                                s.shutterOpen + duration * ((float(timeStratum[i]) + jitter()) / n);
                        } else {
                            rng.skip(skipped);
                            time[k] = s.shutterOpen;
                        }
                        if (s.lens) {
                            const int l = lensStratum[i];
                            const int lx = pow2X ? l & (s.nx - 1) : l % s.nx,
                                      ly = pow2X ? l >> shiftX : l / s.nx;
                            const float jy = jitter(), jx = jitter();
                            lensU[k] = (float(lx) + jx) / nx, lensV[k] = (float(ly) + jy) / ny;
                            out.lensStratum[base + k] = uint16_t(l);
                        } else {
                            rng.skip(2 * skipped);
                            lensU[k] = lensV[k] = 0;
                        }
                    }
                // (After every other draw of the pixel, as it always came.)
                if (s.tiledTime && N == 1 && s.motion)
                    time[0] = s.shutterOpen + duration * tiledTime(px, py, jitter());
            }
            // The pixel's lens positions onto the disk, in place (point by point: the order
            // they are stored in changes no value).
            if (s.lens) concentricDisks(lensU, lensV, lensU, lensV, size_t(N));
            if (imageCopies)
                for (size_t i = 0; i < size_t(N); ++i) {
                    const size_t k = out.imageOrder[base + i];
                    out.imageX[base + i] = x[k], out.imageY[base + i] = y[k];
                }
        }
}

}  // namespace penumbra
