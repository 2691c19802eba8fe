#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "renderer/sampling/samples.h"
#include "renderer/sampling/sobol.h"
#include "renderer/util/random.h"

using namespace penumbra;

namespace {

SampleSet make(SamplerKind kind, int n, bool motion, bool lens, uint64_t seed = 1) {
    SampleSettings s;
    s.sampler = kind;
    s.nx = s.ny = n;
    s.motion = motion;
    s.shutterClose = motion ? 1 : 0;
    s.lens = lens;
    s.seed = seed;
    SampleSet set;
    generateSamples(s, PixelRect{0, 0, 6, 5}, set);
    return set;
}

}  // namespace

TEST_CASE("every sampler puts one sample in each image, time and lens stratum of a pixel") {
    for (SamplerKind kind : {SamplerKind::Stratified, SamplerKind::Sobol}) {
        SampleSet S = make(kind, 4, true, true);
        const int N = 16;
        for (int p = 0; p < 30; ++p) {
            std::set<int> image, time, lens;
            for (int k = 0; k < N; ++k) {
                size_t s = size_t(p) * N + k;
                int px = p % 6, py = p / 6;
                image.insert(int((S.y[s] - py) * 4) * 4 + int((S.x[s] - px) * 4));
                time.insert(int(S.time[s] * N));
                CHECK(int(S.time[s] * N) == k);  // time-ordered within the pixel
                CHECK(S.lensU[s] * S.lensU[s] + S.lensV[s] * S.lensV[s] <= 1.0001f);
                lens.insert(S.lensStratum[s]);
                // The concentric image of the stratum's cell holds the sample's lens position
                // (the map takes a cell's boundary to its image's boundary).
                const int lx = S.lensStratum[s] % 4, ly = S.lensStratum[s] / 4;
                Bounds2f b;
                for (int e = 0; e <= 32; ++e)
                    for (Vec2 q : {Vec2(e, 0), Vec2(e, 32), Vec2(0, e), Vec2(32, e)})
                        b.extend(concentricDisk((lx + q.x / 32) / 4, (ly + q.y / 32) / 4));
                CHECK(S.lensU[s] >= b.lo.x - 0.01f);
                CHECK(S.lensU[s] <= b.hi.x + 0.01f);
                CHECK(S.lensV[s] >= b.lo.y - 0.01f);
                CHECK(S.lensV[s] <= b.hi.y + 0.01f);
            }
            CHECK(image.size() == N);
            CHECK(time.size() == N);
            CHECK(lens.size() == N);
        }
    }
}

TEST_CASE("times are not tied to sub-pixel rows or columns") {
    // Over many pixels, the time of the sample in a given image stratum is spread over the
    // whole shutter, for both samplers.
    for (SamplerKind kind : {SamplerKind::Stratified, SamplerKind::Sobol}) {
        SampleSettings s;
        s.sampler = kind;
        s.nx = s.ny = 4;
        s.motion = true;
        s.shutterClose = 1;
        SampleSet S;
        generateSamples(s, PixelRect{0, 0, 40, 40}, S);
        double sum = 0, sum2 = 0;
        int n = 0;
        for (size_t p = 0; p < 1600; ++p) {
            size_t s0 = p * 16 + S.imageOrder[p * 16 + 0];  // image stratum (0, 0)
            sum += S.time[s0];
            sum2 += S.time[s0] * S.time[s0];
            ++n;
        }
        double mean = sum / n, var = sum2 / n - mean * mean;
        CHECK(mean == Approx(0.5).margin(0.03));
        CHECK(var == Approx(1.0 / 12).margin(0.01));
    }
}

TEST_CASE("Sobol points: the first two dimensions form a (0,2)-sequence, scrambling keeps it") {
    for (uint32_t seed : {0u, 12345u}) {
        std::set<int> cells;
        for (uint32_t i = 0; i < 64; ++i) {
            float x = bitsToFloat(owenScramble(sobolBits(i, 0), seed));
            float y = bitsToFloat(owenScramble(sobolBits(i, 1), seed * 7 + 1));
            cells.insert(int(y * 8) * 8 + int(x * 8));
        }
        CHECK(cells.size() == 64);
        std::set<int> strata;
        for (uint32_t i = 0; i < 64; ++i)
            strata.insert(int(bitsToFloat(owenScramble(sobolBits(i, 2), seed)) * 64));
        CHECK(strata.size() == 64);
    }
    CHECK_FALSE(sobolSupports(3, 3));
    CHECK(sobolSupports(4, 2));
}

TEST_CASE("every half and quarter of a pixel holds times spread evenly over the shutter") {
    // A filter wider than a pixel takes halves and quarters of its neighbours: each must hold
    // one time of each run of N / (N / 2) strata (a half) or N / (N / 4) (a quarter), or a
    // wider filter averages unbalanced times.
    for (int n : {2, 4, 8}) {
        SampleSet S = make(SamplerKind::Stratified, n, true, true, 7);
        const int N = n * n;
        for (int p = 0; p < 30; ++p) {
            int px = p % 6, py = p / 6;
            auto strata = [&](auto inBlock, int runs) {
                std::set<int> seen;
                int count = 0;
                for (int k = 0; k < N; ++k) {
                    size_t s = size_t(p) * N + k;
                    int sx = int((S.x[s] - px) * n), sy = int((S.y[s] - py) * n);
                    if (!inBlock(sx, sy)) continue;
                    int stratum = int(S.time[s] * N);
                    seen.insert(stratum / (N / runs));
                    ++count;
                }
                return count == runs && int(seen.size()) == runs;
            };
            INFO(n << "x" << n << ", pixel " << p);
            int h = n / 2;
            CHECK(strata([&](int sx, int) { return sx < h; }, N / 2));
            CHECK(strata([&](int sx, int) { return sx >= h; }, N / 2));
            CHECK(strata([&](int, int sy) { return sy < h; }, N / 2));
            CHECK(strata([&](int, int sy) { return sy >= h; }, N / 2));
            for (int q = 0; q < 4; ++q)
                CHECK(strata(
                    [&](int sx, int sy) { return (sx >= h) == (q & 1) && (sy >= h) == (q >> 1); },
                    N / 4));
        }
    }
}

TEST_CASE("Sobol batches refine the strata: four batches of 4x4 hold one sample per 8x8 cell") {
    // Adaptive sampling's batches are successive blocks of one sequence: each block keeps the
    // hider's one-per-stratum layout, and together they stratify at the finer level.
    std::vector<SampleSet> batches(4);
    for (int b = 0; b < 4; ++b) {
        SampleSettings s;
        s.sampler = SamplerKind::Sobol;
        s.nx = s.ny = 4;
        s.motion = true;
        s.shutterClose = 1;
        s.lens = true;
        s.seed = 5;
        s.batch = b;
        generateSamples(s, PixelRect{0, 0, 3, 2}, batches[b]);
        CHECK(batches[b].batch == b);
    }
    for (int py = 0; py < 2; ++py)
        for (int px = 0; px < 3; ++px) {
            std::set<int> cells, times;
            for (const SampleSet &S : batches) {
                size_t base = S.pixelIndex(px, py) * 16;
                std::set<int> lens, strata;
                for (size_t k = base; k < base + 16; ++k) {
                    cells.insert(int((S.y[k] - py) * 8) * 8 + int((S.x[k] - px) * 8));
                    times.insert(int(S.time[k] * 64));
                    strata.insert(int(S.time[k] * 16));
                    lens.insert(S.lensStratum[k]);
                    // Time-ordered: sample k of the pixel lies in time stratum k.
                    CHECK(int(S.time[k] * 16) == int(k - base));
                }
                CHECK(lens.size() == 16);
                CHECK(strata.size() == 16);
            }
            CHECK(cells.size() == 64);
            CHECK(times.size() == 64);
        }
}

TEST_CASE("a frame without motion or lens draws no times or lens positions, and the same jitter") {
    // Skipping a draw leaves the generator where drawing it would have.
    Rng a(7), b(7);
    for (int i = 0; i < 5; ++i) a.next();
    b.skip(5);
    CHECK(a.next() == b.next());
    // A jump is the same steps as one multiply-add, for any generator of the stream.
    for (uint64_t n : {0, 1, 2, 3, 5, 30, 31, 1000, 65537}) {
        INFO(n);
        Rng c(11), d(11);
        c.skip(int(n));
        d.skip(Rng(0).jump(n));
        CHECK(c.next() == d.next());
        Rng e(3, 9), f(3, 9);  // another stream jumps by its own increment
        e.skip(int(n));
        f.skip(f.jump(n));
        CHECK(e.next() == f.next());
    }
    // Image positions match those of the frame with both effects, sample for sample (that
    // frame stores samples by time stratum: imageOrder finds each image stratum's).
    for (int n : {3, 4}) {
        INFO(n << "x" << n);
        SampleSet still = make(SamplerKind::Stratified, n, false, false),
                  both = make(SamplerKind::Stratified, n, true, true),
                  lensOnly = make(SamplerKind::Stratified, n, false, true);
        REQUIRE(still.size() == both.size());
        int differ = 0;
        for (size_t p = 0; p < still.size() / still.perPixel; ++p)
            for (int c = 0; c < still.perPixel; ++c) {
                size_t i = p * still.perPixel + c, m = p * still.perPixel + both.imageOrder[i];
                differ += still.x[i] != both.x[m] || still.y[i] != both.y[m];
                differ += still.x[i] != lensOnly.x[i] || lensOnly.lensU[i] != both.lensU[m];
                differ += still.time[i] != 0 || still.lensU[i] != 0 || still.lensV[i] != 0;
            }
        CHECK(differ == 0);
    }
}

TEST_CASE("the concentric map keeps its angles and radii to a few ulps, and the unit disk") {
    // Against Shirley and Chiu's map with libm's sine and cosine, in double precision.
    auto reference = [](double u, double v) {
        const double a = 2 * u - 1, b = 2 * v - 1, pi = 3.14159265358979323846;
        if (a == 0 && b == 0) return std::pair(0.0, 0.0);
        const bool nearX = std::abs(a) > std::abs(b);
        const double r = nearX ? a : b, phi = nearX ? pi / 4 * (b / a) : pi / 2 - pi / 4 * (a / b);
        return std::pair(r * std::cos(phi), r * std::sin(phi));
    };
    double worst = 0;
    for (int j = 0; j <= 256; ++j)
        for (int i = 0; i <= 256; ++i) {
            const float u = float(i) / 256, v = float(j) / 256;
            const Vec2 d = concentricDisk(u, v);
            const auto [x, y] = reference(u, v);
            worst = std::max({worst, std::abs(d.x - x), std::abs(d.y - y)});
            CHECK(double(d.x) * d.x + double(d.y) * d.y <= 1 + 1e-6);
        }
    INFO("largest difference " << worst);
    CHECK(worst < 3e-7);
    // Lanes at once, in place, any count: the same values, to the bit.
    std::vector<float> u, v;
    for (int i = 0; i < 11; ++i) u.push_back(float(i * 7 % 11) / 10), v.push_back(float(i) / 10);
    std::vector<float> x = u, y = v;
    concentricDisks(x.data(), y.data(), x.data(), y.data(), x.size());
    for (size_t i = 0; i < u.size(); ++i) CHECK(Vec2(x[i], y[i]) == concentricDisk(u[i], v[i]));
    // The centre and the axes' ends land exactly.
    CHECK(concentricDisk(0.5f, 0.5f) == Vec2(0, 0));
    CHECK(concentricDisk(1, 0.5f) == Vec2(1, 0));
    CHECK(concentricDisk(0.5f, 0) == Vec2(0, -1));
    CHECK(concentricDisk(0, 0.5f) == Vec2(-1, 0));
}

TEST_CASE("the samples of every sampler setting keep their bits: a hash over all settings") {
    // A change to how samples are made that changes no value keeps every image: this pins the
    // values, so such a change shows whether it kept them (update the hash only when the
    // samples are meant to change, and say so in the commit).
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const auto &v) {
        const auto *p = reinterpret_cast<const unsigned char *>(v.data());
        for (size_t i = 0; i < v.size() * sizeof(v[0]); ++i) h = (h ^ p[i]) * 1099511628211ull;
        h ^= v.size();
    };
    SampleSet S;
    for (SamplerKind kind : {SamplerKind::Stratified, SamplerKind::Sobol})
        for (int nx : {1, 2, 3, 4, 8})
            for (int ny : {1, 2, 4, 5})
                for (int flags = 0; flags < 32; ++flags) {
                    SampleSettings s;
                    s.sampler = kind;
                    s.nx = nx, s.ny = ny;
                    s.jitter = flags & 1, s.motion = flags & 2, s.lens = flags & 4;
                    s.tiledTime = flags & 8, s.batch = flags & 16 ? 1 : 0;
                    s.shutterOpen = 0.25f, s.shutterClose = s.motion ? 0.75f : 0.25f;
                    s.seed = 7, s.frame = 3;
                    // Twice into the same set: what a set held before must not show through.
                    for (int twice = 0; twice < 2; ++twice) {
                        generateSamples(s, PixelRect{-3, 5, 9, 12}, S);
                        mix(S.x), mix(S.y), mix(S.time), mix(S.lensU), mix(S.lensV);
                        mix(S.lensStratum), mix(S.imageOrder);
                    }
                }
    CHECK(h == 0xc3c2fee120d7debbu);
}
