// The hiding stage through its public header alone: micropolygons and samples in, coverage out.
#include <catch2/catch.hpp>

#include "renderer/hider/coverage.h"
#include "renderer/hider/hider.h"
#include "renderer/hider/testing.h"
#include "renderer/util/keys.h"
#include "renderer/util/random.h"

using namespace penumbra;

namespace {

// A one-micropolygon grid over the raster square [x0, x1] x [y0, y1] at depth z.
struct Square {
    std::vector<Vec3> P;
    std::vector<Color> Ci, Oi;
    Square(float x0, float y0, float x1, float y1, float z, Color c = Color(1.0f), float o = 1)
        : P{Vec3(x0, y0, z), Vec3(x1, y0, z), Vec3(x0, y1, z), Vec3(x1, y1, z)},
          Ci(4, c * o),
          Oi(4, Color(o)) {}
    MicroGrid grid() const {
        MicroGrid g;
        g.nu = g.nv = 1;
        g.positions = {P.data()};
        g.Ci = Ci.data();
        g.Oi = Oi.data();
        return g;
    }
};

SampleSet samples(int w, int h, int n, uint64_t seed = 1) {
    SampleSettings s;
    s.nx = s.ny = n;
    s.seed = seed;
    SampleSet set;
    generateSamples(s, PixelRect{0, 0, w, h}, set);
    return set;
}

double coverage(const Hider &h) {
    double a = 0;
    for (size_t i = 0; i < h.samples().size(); ++i) a += h.alpha(i);
    return a / h.samples().perPixel;
}

}  // namespace

TEST_CASE("an opaque square covers its area in pixels") {
    SampleSet set = samples(32, 32, 4);
    Hider hider(HiderSettings{}, set);
    Square sq(5.25f, 3.5f, 21.75f, 19.0f, 2);
    hider.insert(sq.grid());
    hider.resolve();
    CHECK(coverage(hider) == Approx(16.5 * 15.5).epsilon(0.01));
    // Depth where covered, infinity elsewhere.
    for (size_t i = 0; i < set.size(); ++i) {
        bool in = set.x[i] > 5.25f && set.x[i] < 21.75f && set.y[i] > 3.5f && set.y[i] < 19;
        if (in) CHECK(hider.depth(i) == 2);
        if (set.x[i] < 5 || set.x[i] > 22) CHECK(std::isinf(hider.depth(i)));
    }
}

TEST_CASE("the nearer surface wins, transparency composites in depth order") {
    SampleSet set = samples(8, 8, 2);
    Hider hider(HiderSettings{}, set);
    Square back(0, 0, 8, 8, 5, Color(1, 0, 0));
    Square front(0, 0, 8, 8, 2, Color(0, 1, 0), 0.5f);
    Square hidden(0, 0, 8, 8, 9, Color(0, 0, 1), 0.5f);
    hider.insert(front.grid());
    hider.insert(back.grid());
    hider.insert(hidden.grid());
    hider.resolve();
    for (size_t i = 0; i < set.size(); ++i) {
        const float *c = hider.color(i);
        CHECK(c[0] == Approx(0.5f));  // red seen through half-opaque green
        CHECK(c[1] == Approx(0.5f));
        CHECK(c[2] == 0);  // behind the opaque red
        CHECK(hider.alpha(i) == Approx(1));
    }
}

TEST_CASE("matte objects cut holes: no colour, no alpha, but they hide what is behind") {
    SampleSet set = samples(8, 8, 2);
    Hider hider(HiderSettings{}, set);
    Square back(0, 0, 8, 8, 5, Color(1, 0, 0));
    Square hole(0, 0, 4, 8, 2);
    MicroGrid g = hole.grid();
    g.matte = true;
    hider.insert(back.grid());
    hider.insert(g);
    hider.resolve();
    for (size_t i = 0; i < set.size(); ++i) {
        if (set.x[i] < 4) {
            CHECK(hider.alpha(i) == 0);
            CHECK(hider.color(i)[0] == 0);
        } else {
            CHECK(hider.alpha(i) == 1);
        }
    }
}

TEST_CASE("midpoint depth averages the two nearest opaque surfaces") {
    SampleSet set = samples(4, 4, 1);
    HiderSettings hs;
    hs.depthFilter = DepthFilter::Midpoint;
    Hider hider(hs, set);
    Square a(0, 0, 4, 4, 2), b(0, 0, 4, 4, 6), c(0, 0, 4, 4, 9);
    hider.insert(c.grid());
    hider.insert(a.grid());
    hider.insert(b.grid());
    hider.resolve();
    for (size_t i = 0; i < set.size(); ++i) CHECK(hider.depth(i) == 4);
}

TEST_CASE("bow-tie and zero-area micropolygons stay finite") {
    SampleSet set = samples(8, 8, 4);
    Hider hider(HiderSettings{}, set);
    // Bow-tie: corners 10 and 11 swapped; zero area: all corners equal.
    Square bow(1, 1, 7, 7, 3);
    std::swap(bow.P[1], bow.P[3]);
    Square zero(4, 4, 4, 4, 1);
    hider.insert(bow.grid());
    hider.insert(zero.grid());
    hider.resolve();
    for (size_t i = 0; i < set.size(); ++i) {
        CHECK(std::isfinite(hider.alpha(i)));
        CHECK(std::isfinite(hider.color(i)[0]));
        CHECK((std::isinf(hider.depth(i)) || hider.depth(i) == 3));
    }
    // The bow-tie covers its two lobes: half the square.
    CHECK(coverage(hider) == Approx(18).epsilon(0.05));
}

TEST_CASE("samples are stratified in each pixel and the same for the same seed") {
    SampleSet a = samples(4, 4, 4, 9), b = samples(4, 4, 4, 9), c = samples(4, 4, 4, 10);
    CHECK(a.x == b.x);
    CHECK(a.y == b.y);
    CHECK(a.x != c.x);
    // Each 1/4 x 1/4 stratum of pixel (2, 1) holds exactly one sample.
    std::vector<int> strata(16, 0);
    size_t base = a.pixelIndex(2, 1) * 16;
    for (int k = 0; k < 16; ++k) {
        int sx = int((a.x[base + k] - 2) * 4), sy = int((a.y[base + k] - 1) * 4);
        ++strata[sy * 4 + sx];
    }
    for (int s : strata) CHECK(s == 1);
}

TEST_CASE("the occlusion depth is the farthest opaque depth the samples in a bound see") {
    SampleSet S = samples(8, 8, 2);
    Hider h(HiderSettings{}, S);
    Bounds2f left{Vec2(0.5f, 0.5f), Vec2(3.5f, 7.5f)}, all{Vec2(0.0f), Vec2(8.0f)};
    CHECK(std::isinf(h.occlusionDepth(all)));  // nothing seen yet
    Square near(0, 0, 4, 8, 2), far(4, 0, 8, 8, 5), glass(0, 0, 8, 8, 1, Color(1.0f), 0.5f);
    h.insert(glass.grid());  // transparent: hides nothing
    CHECK(std::isinf(h.occlusionDepth(all)));
    h.insert(near.grid());
    CHECK(h.occlusionDepth(left) == 2);
    CHECK(std::isinf(h.occlusionDepth(all)));  // the right half still sees nothing
    h.insert(far.grid());
    CHECK(h.occlusionDepth(all) == 5);
    CHECK(h.occlusionDepth(left) == 2);
    // A bound that holds no sample of the set.
    CHECK(h.occlusionDepth(Bounds2f{Vec2(20.0f), Vec2(30.0f)}) == -Infinity);
}

TEST_CASE("every sample that sees a moving or defocused micropolygon finds it") {
    // Against a test of every sample of the bucket with the hider's own per-sample operations:
    // the interval and lens bounds, and the gathers four lanes at once, skip only samples that
    // cannot see it. 2x2, 3x3 (partial batches) and 4x4 samples per pixel.
    Rng rng(11);
    int hits = 0;
    for (int n : {2, 3, 4})
        for (int effects : {1, 2, 3}) {
            const bool motion = effects & 1, lens = effects & 2;
            const SampleSet S = test::makeSamples(48, 40, n, motion, lens, uint64_t(n));
            HiderSettings hs;
            hs.depthOfField = lens;
            hs.invFocalDistance = 0.5f;
            hs.lensScaleX = hs.lensScaleY = lens ? 6.0f : 0.0f;
            for (int trial = 0; trial < 16; ++trial) {
                const float x = 6 + 34 * rng.uniform(), y = 6 + 26 * rng.uniform(),
                            size = 0.2f + 3 * rng.uniform();
                const float dx = motion ? 24 * (rng.uniform() - 0.5f) : 0,
                            dy = motion ? 16 * (rng.uniform() - 0.5f) : 0;
                // Two keys, or three (a turn at 0.4: lanes then take corners from different keys).
                std::vector<float> times{0};
                std::vector<Vec4> rects{Vec4(x, y, x + size, y + size)};
                if (motion && trial % 2) {
                    times.push_back(0.4f);
                    rects.push_back(Vec4(x + dx, y, x + dx + size, y + size));
                }
                if (motion) {
                    times.push_back(1);
                    rects.push_back(Vec4(x + dx, y + dy, x + dx + size, y + dy + size));
                }
                test::MovingQuad q(times, rects, 1);
                // Corners on both sides of the focal plane (z = 2), at depths of their own.
                for (auto &key : q.keys)
                    for (Vec3 &p : key) p.z = 1 + 3 * rng.uniform();
                const MicroGrid g = q.grid();
                Hider h(hs, S);
                h.insert(g);
                h.resolve();
                int wrong = 0;
                for (size_t s = 0; s < S.size(); ++s) {
                    int k = 0;
                    float f = 0;
                    findKey(g.keyTimes, S.time[s], &k, &f);
                    const int k1 = std::min(k + 1, int(g.keyTimes.size()) - 1);
                    Vec3 v[4];
                    for (int c = 0; c < 4; ++c) {
                        v[c] = lerp(g.positions[size_t(k)][c], g.positions[size_t(k1)][c], f);
                        const float w = hs.invFocalDistance - 1 / v[c].z;
                        v[c].x += S.lensU[s] * hs.lensScaleX * w;
                        v[c].y += S.lensV[s] * hs.lensScaleY * w;
                    }
                    const bool sees = insideQuad(Vec2(v[0]), Vec2(v[1]), Vec2(v[2]), Vec2(v[3]),
                                                 Vec2(S.x[s], S.y[s]));
                    hits += sees;
                    wrong += sees != (h.alpha(s) > 0);
                }
                INFO("n " << n << " motion " << motion << " lens " << lens << " trial " << trial);
                CHECK(wrong == 0);
            }
        }
    CHECK(hits > 2000);  // the quads were seen: the comparison is not vacuous
}

TEST_CASE("samples are binned only in sets whose pixels the bins can pack") {
    // Columns in the low 16 bits, rows in the high ones, compared as signed lanes.
    SampleSet S;
    S.rect = PixelRect{0, 0, 65535, 32767};
    CHECK(LensBins::fits(S));
    S.rect = PixelRect{100, -40000, 200, -7232};
    CHECK(!LensBins::fits(S));  // 32768 rows
    S.rect = PixelRect{0, 0, 65536, 32};
    CHECK(!LensBins::fits(S));
}

TEST_CASE(
    "lens bins hold every sample once: half-pixel cells unless they would swamp the samples") {
    // Bins over the whole set at one lens weight: every sample lands in exactly one cell, and
    // the cells are half a pixel when 16 samples a pixel fill them; a circle of confusion much
    // wider than the set spreads its samples over so many cells that whole pixels are kept.
    const SampleSet S = test::makeSamples(24, 20, 4, false, true, 3);
    for (float scale : {3.0f, 400.0f}) {
        const float w = 0.5f;  // the lens weight: shifts up to scale * w pixels
        const Bounds2f all{Vec2(-scale * w, -scale * w), Vec2(24 + scale * w, 20 + scale * w)};
        LensBins B;
        B.build(S, all, w, w, scale, scale, 0, S.perPixel);
        INFO("scale " << scale);
        CHECK(B.perPixel == (scale < 10 ? 2 : 1));
        CHECK(B.start.size() == size_t(B.width) * size_t(B.height) + 1);
        CHECK(B.start.back() == S.size());
        std::vector<int> seen(S.size(), 0);
        for (size_t c = 0; c + 1 < B.start.size(); ++c)
            for (uint32_t i = B.start[c]; i < B.start[c + 1]; ++i) {
                ++seen[B.index[i]];
                // In the cell its shifted position falls in.
                const size_t s = B.index[i];
                const float k = float(B.perPixel);
                const int cx = int(std::floor((S.x[s] - S.lensU[s] * scale * w) * k)) - B.x0,
                          cy = int(std::floor((S.y[s] - S.lensV[s] * scale * w) * k)) - B.y0;
                CHECK(size_t(cy) * size_t(B.width) + size_t(cx) == c);
            }
        CHECK(std::count(seen.begin(), seen.end(), 1) == long(S.size()));
    }
}

TEST_CASE("a defocused grid's binned samples see what its micropolygons one at a time see") {
    // A grid large enough, and defocused enough, that its samples are binned through the lens;
    // the same micropolygons inserted one by one search their circles of confusion instead.
    // Every sample's colour, alpha and depth agree to the bit, and so does the number of tests.
    Rng rng(5);
    for (int n : {2, 3, 4})
        for (float z0 : {2.5f, 1.2f}) {  // behind and before the focal plane (z = 2)
            const SampleSet S = test::makeSamples(48, 40, n, false, true, uint64_t(n));
            HiderSettings hs;
            hs.depthOfField = true;
            hs.invFocalDistance = 0.5f;
            hs.lensScaleX = 20, hs.lensScaleY = 16;
            const int nu = 12, nv = 10, row = nu + 1;
            const Vec2 origin(-4 + 34 * rng.uniform(), -3 + 28 * rng.uniform());
            const float spacing = 1 + rng.uniform();
            std::vector<Vec3> P;
            std::vector<Color> Ci, Oi;
            for (int j = 0; j <= nv; ++j)
                for (int i = 0; i <= nu; ++i) {
                    P.push_back(Vec3(origin.x + spacing * i + 0.3f * rng.uniform(),
                                     origin.y + spacing * j + 0.3f * rng.uniform(),
                                     z0 + (z0 > 2 ? 1.0f : 0.3f) * float(i + j) / (nu + nv)));
                    Ci.push_back(Color(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5f);
                    Oi.push_back(Color(j < nv / 2 ? 1.0f : 0.5f));  // transparent fragments too
                }
            MicroGrid whole;
            whole.nu = nu, whole.nv = nv;
            whole.positions = {P.data()};
            whole.Ci = Ci.data(), whole.Oi = Oi.data();
            whole.smooth = true;
            Hider binned(hs, S), alone(hs, S);
            binned.insert(whole);
            std::vector<Vec3> p(4);
            std::vector<Color> c(4), o(4);
            for (int j = 0; j < nv; ++j)
                for (int i = 0; i < nu; ++i) {
                    const int idx[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i,
                                        (j + 1) * row + i + 1};
                    for (int k = 0; k < 4; ++k)
                        p[k] = P[idx[k]], c[k] = Ci[idx[k]], o[k] = Oi[idx[k]];
                    MicroGrid one;
                    one.nu = one.nv = 1;
                    one.positions = {p.data()};
                    one.Ci = c.data(), one.Oi = o.data();
                    one.smooth = true;
                    alone.insert(one);
                }
            binned.resolve(), alone.resolve();
            INFO("n " << n << " z0 " << z0);
            CHECK(binned.counters().lensBinnedGrids == 1);
            CHECK(alone.counters().lensBinnedGrids == 0);
            CHECK(binned.counters().sampleTests == alone.counters().sampleTests);
            CHECK(binned.counters().sampleHits > 200);  // the grid was seen
            int differ = 0;
            for (size_t s = 0; s < S.size(); ++s) {
                const bool same = binned.alpha(s) == alone.alpha(s) &&
                                  binned.depth(s) == alone.depth(s) &&
                                  std::equal(binned.color(s), binned.color(s) + 3, alone.color(s));
                differ += !same;
            }
            CHECK(differ == 0);
        }
}

TEST_CASE(
    "a defocused grid nearly at the eye searches rather than binning into millions of cells") {
    // Its lens weights reach -1/z: circles of confusion of 10^5 pixels, and bins over the set
    // shifted that far would need some 10^10 cells. It searches instead, and is still seen.
    const SampleSet S = test::makeSamples(16, 16, 4, false, true, 5);
    HiderSettings hs;
    hs.depthOfField = true;
    hs.invFocalDistance = 0.5f;
    hs.lensScaleX = hs.lensScaleY = 20;
    const int nu = 8, nv = 8;
    std::vector<Vec3> P;
    std::vector<Color> Ci, Oi;
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            P.push_back(Vec3(2.0f * i, 2.0f * j, i + j == 0 ? 1e-4f : 2.0f));
            Ci.push_back(Color(0.5f)), Oi.push_back(Color(1.0f));
        }
    MicroGrid g;
    g.nu = nu, g.nv = nv;
    g.positions = {P.data()};
    g.Ci = Ci.data(), g.Oi = Oi.data();
    Hider h(hs, S);
    h.insert(g);
    h.resolve();
    CHECK(h.counters().lensBinnedGrids == 0);
    CHECK(h.counters().sampleHits > 1000);
}

TEST_CASE(
    "a moving grid's samples binned by time stratum see what its micropolygons one at a time see") {
    // A grid moving far (and through the lens) has its samples binned per pair of time strata,
    // each vertex bounded over each stratum; one-micropolygon grids search their intervals.
    // Every sample's colour, alpha and depth agree to the bit. Two keys, or three with a turn.
    Rng rng(9);
    for (int n : {2, 3, 4})
        for (int effects : {1, 3})
            for (int keys : {2, 3}) {
                const bool lens = effects & 2;
                const SampleSet S = test::makeSamples(64, 48, n, true, lens, uint64_t(n + keys));
                HiderSettings hs;
                hs.depthOfField = lens;
                hs.invFocalDistance = 0.5f;
                hs.lensScaleX = hs.lensScaleY = lens ? 12.0f : 0.0f;
                const int nu = 10, nv = 8, row = nu + 1;
                const size_t vertices = size_t(row) * (nv + 1);
                const Vec2 origin(22 + 8 * rng.uniform(), 8 + 20 * rng.uniform());
                // Far enough that the bins cost less than the search.
                const Vec2 motion((rng.uniform() < 0.5f ? -1 : 1) * (20 + 8 * rng.uniform()),
                                  10 * (rng.uniform() - 0.5f));
                std::vector<float> times;
                for (int k = 0; k < keys; ++k) times.push_back(float(k) / float(keys - 1));
                std::vector<std::vector<Vec3>> P(static_cast<size_t>(keys));
                std::vector<Color> Ci, Oi;
                for (int j = 0; j <= nv; ++j)
                    for (int i = 0; i <= nu; ++i) {
                        const Vec2 at =
                            origin + Vec2(i + 0.2f * rng.uniform(), j + 0.2f * rng.uniform());
                        for (int k = 0; k < keys; ++k) {
                            // The middle key turns aside.
                            const Vec2 d = motion * times[size_t(k)] +
                                           (k == 1 && keys == 3 ? Vec2(-motion.y, motion.x) * 0.3f
                                                                : Vec2(0.0f));
                            P[size_t(k)].push_back(
                                Vec3(at + d, 3 + 0.3f * float(i + j + k) / (nu + nv)));
                        }
                        Ci.push_back(Color(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5f);
                        Oi.push_back(Color(i < nu / 2 ? 1.0f : 0.5f));
                    }
                MicroGrid whole;
                whole.nu = nu, whole.nv = nv;
                whole.keyTimes = times;
                for (const auto &key : P) whole.positions.push_back(key.data());
                whole.Ci = Ci.data(), whole.Oi = Oi.data();
                whole.smooth = true;
                Hider binned(hs, S), alone(hs, S);
                binned.insert(whole);
                std::vector<std::vector<Vec3>> p(static_cast<size_t>(keys), std::vector<Vec3>(4));
                std::vector<Color> c(4), o(4);
                for (int j = 0; j < nv; ++j)
                    for (int i = 0; i < nu; ++i) {
                        const int idx[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i,
                                            (j + 1) * row + i + 1};
                        MicroGrid one;
                        one.nu = one.nv = 1;
                        one.keyTimes = times;
                        for (int k = 0; k < keys; ++k) {
                            for (int v = 0; v < 4; ++v)
                                p[size_t(k)][size_t(v)] = P[size_t(k)][size_t(idx[v])];
                            one.positions.push_back(p[size_t(k)].data());
                        }
                        for (int v = 0; v < 4; ++v)
                            c[size_t(v)] = Ci[idx[v]], o[size_t(v)] = Oi[idx[v]];
                        one.Ci = c.data(), one.Oi = o.data();
                        one.smooth = true;
                        alone.insert(one);
                    }
                binned.resolve(), alone.resolve();
                INFO("n " << n << " lens " << lens << " keys " << keys << " vertices " << vertices);
                CHECK(binned.counters().movingBinnedGrids == 1);
                CHECK(alone.counters().movingBinnedGrids == 0);
                CHECK(binned.counters().sampleHits == alone.counters().sampleHits);
                CHECK(binned.counters().sampleHits > 200);  // the grid was seen
                int differ = 0;
                for (size_t s = 0; s < S.size(); ++s)
                    differ +=
                        !(binned.alpha(s) == alone.alpha(s) && binned.depth(s) == alone.depth(s) &&
                          std::equal(binned.color(s), binned.color(s) + 3, alone.color(s)));
                CHECK(differ == 0);
            }
}

TEST_CASE("a still grid among time-ordered samples sees the same through rows of image strata") {
    // In a frame with motion blur the samples are stored by time stratum; a still grid reads
    // rows of image strata from the set's copies in image order (imageX, imageY), each lane
    // naming its sample through imageOrder. Without the copies it takes the strata one by one:
    // both see the same, to the bit, with the same number of tests, opaque and transparent.
    Rng rng(13);
    for (int n : {4, 3}) {  // 4x4: rows of four lanes; 3x3 never has the copies used
        const SampleSet rows = test::makeSamples(40, 32, n, true, false, uint64_t(n));
        SampleSet single = rows;
        single.imageX.clear(), single.imageY.clear();
        CHECK(rows.imageX.size() == rows.size());
        const int nu = 14, nv = 11;
        std::vector<Vec3> P;
        std::vector<Color> Ci, Oi;
        const Vec2 origin(2 + 6 * rng.uniform(), 1 + 6 * rng.uniform());
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) {
                P.push_back(Vec3(origin.x + 2.1f * i + 0.4f * rng.uniform(),
                                 origin.y + 2.3f * j + 0.4f * rng.uniform(),
                                 2 + 0.5f * rng.uniform()));
                Ci.push_back(Color(rng.uniform(), rng.uniform(), rng.uniform()));
                Oi.push_back(Color(j < nv / 2 ? 1.0f : 0.6f));
            }
        MicroGrid g;
        g.nu = nu, g.nv = nv;
        g.positions = {P.data()};
        g.Ci = Ci.data(), g.Oi = Oi.data();
        g.smooth = true;
        HiderSettings hs;
        Hider a(hs, rows), b(hs, single);
        for (int pass = 0; pass < 2; ++pass) {  // twice: the second meets the first's depths
            a.insert(g), b.insert(g);
            for (Vec3 &p : P) p.z -= 0.25f;
        }
        a.resolve(), b.resolve();
        INFO("n " << n);
        CHECK(a.counters().sampleTests == b.counters().sampleTests);
        CHECK(a.counters().sampleHits == b.counters().sampleHits);
        CHECK(a.counters().sampleHits > 1000);
        int differ = 0;
        for (size_t s = 0; s < rows.size(); ++s)
            differ += !(a.alpha(s) == b.alpha(s) && a.depth(s) == b.depth(s) &&
                        std::equal(a.color(s), a.color(s) + 3, b.color(s)));
        CHECK(differ == 0);
    }
}
