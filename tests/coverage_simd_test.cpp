#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "renderer/hider/coverage_simd.h"
#include "renderer/util/random.h"

using namespace penumbra;

namespace {

// The batched test's answers for `samples`, lane by lane, against insideQuad's.
int disagreements(const Vec2 q[4], const std::vector<Vec2> &samples) {
    QuadEdges edges{q[0], q[1], q[2], q[3]};
    int wrong = 0;
    for (size_t k = 0; k < samples.size(); k += SampleLanes) {
        alignas(xsimd::default_arch::alignment()) float x[SampleLanes], y[SampleLanes];
        for (size_t l = 0; l < SampleLanes; ++l) {
            const Vec2 &s = samples[std::min(k + l, samples.size() - 1)];
            x[l] = s.x, y[l] = s.y;
        }
        unsigned in =
            laneMask(edges.inside(FloatBatch::load_aligned(x), FloatBatch::load_aligned(y)));
        for (size_t l = 0; l < SampleLanes && k + l < samples.size(); ++l)
            wrong += bool(in & (1u << l)) != insideQuad(q[0], q[1], q[2], q[3], samples[k + l]);
    }
    return wrong;
}

}  // namespace

TEST_CASE("the batched sample test agrees with the scalar one to the bit") {
    Rng rng(7);
    auto f = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    int quads = 0, wrong = 0, inside = 0;
    for (int t = 0; t < 2000; ++t) {
        // Convex, concave, bow-tie and degenerate quads, and samples on their corners and edges
        // (exactly representable midpoints), on horizontal edges and at random.
        Vec2 q[4];
        for (Vec2 &p : q) p = Vec2(std::round(f(0, 8)) / 4, std::round(f(0, 8)) / 4);
        if (t % 5 == 0) q[1].y = q[0].y;  // a horizontal edge
        if (t % 7 == 0) q[3] = q[2];      // a collapsed edge
        if (t % 11 == 0)
            for (Vec2 &p : q) p = Vec2(f(-1e3f, 1e3f), f(-1e-3f, 1e-3f));  // a sliver
        std::vector<Vec2> samples;
        for (int a = 0; a < 4; ++a) {
            samples.push_back(q[a]);
            for (int b = 0; b < 4; ++b) samples.push_back(0.5f * (q[a] + q[b]));
        }
        for (int k = 0; k < 40; ++k) samples.push_back(Vec2(f(-0.5f, 2.5f), f(-0.5f, 2.5f)));
        for (const Vec2 &s : samples) inside += insideQuad(q[0], q[1], q[2], q[3], s);
        wrong += disagreements(q, samples);
        ++quads;
    }
    CHECK(wrong == 0);
    CHECK(inside > 10000);  // the cases include many hits, not only misses
}

TEST_CASE("the batched sample test rejects what is not a number, as the scalar one does") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    Vec2 square[4] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 1)};
    std::vector<Vec2> samples = {Vec2(nan, 0.5f), Vec2(0.5f, nan), Vec2(inf, 0.5f),
                                 Vec2(-inf, 0.5f), Vec2(0.5f, 0.5f)};
    CHECK(disagreements(square, samples) == 0);
    Vec2 broken[4] = {Vec2(0, 0), Vec2(nan, 0), Vec2(0, 1), Vec2(1, inf)};
    CHECK(disagreements(broken, samples) == 0);
    QuadEdges edges{square[0], square[1], square[2], square[3]};
    CHECK(laneMask(edges.inside(FloatBatch(0.5f), FloatBatch(0.5f))) == (1u << SampleLanes) - 1);
    CHECK(laneMask(edges.inside(FloatBatch(nan), FloatBatch(0.5f))) == 0);
}

TEST_CASE("the batched test of corners that move per sample agrees with the scalar one") {
    Rng rng(11);
    auto f = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    int wrong = 0, inside = 0;
    for (int t = 0; t < 4000; ++t) {
        // Each lane its own quad (a lens shift moves every corner), on a coarse lattice so that
        // samples land on corners, on edges and on horizontal edges.
        alignas(xsimd::default_arch::alignment()) float qx[4][SampleLanes], qy[4][SampleLanes],
            sx[SampleLanes], sy[SampleLanes];
        for (size_t l = 0; l < SampleLanes; ++l) {
            for (int c = 0; c < 4; ++c)
                qx[c][l] = std::round(f(0, 8)) / 4, qy[c][l] = std::round(f(0, 8)) / 4;
            if (t % 3 == 0) qy[1][l] = qy[0][l];
            int c = int(f(0, 3.99f));
            sx[l] = t % 2 ? qx[c][l] : std::round(f(-1, 9)) / 4;
            sy[l] = t % 4 < 2 ? qy[(c + 1) % 4][l] : std::round(f(-1, 9)) / 4;
        }
        FloatBatch px[4], py[4];
        for (int c = 0; c < 4; ++c)
            px[c] = FloatBatch::load_aligned(qx[c]), py[c] = FloatBatch::load_aligned(qy[c]);
        unsigned in = laneMask(
            insideQuad(px, py, FloatBatch::load_aligned(sx), FloatBatch::load_aligned(sy)));
        for (size_t l = 0; l < SampleLanes; ++l) {
            bool scalar =
                insideQuad(Vec2(qx[0][l], qy[0][l]), Vec2(qx[1][l], qy[1][l]),
                           Vec2(qx[2][l], qy[2][l]), Vec2(qx[3][l], qy[3][l]), Vec2(sx[l], sy[l]));
            inside += scalar;
            wrong += scalar != bool(in & (1u << l));
        }
    }
    CHECK(wrong == 0);
    CHECK(inside > 1000);
}

TEST_CASE("the batched inverse bilinear map gives the scalar one's (u, v), to the bit") {
    Rng rng(21);
    auto f = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    int wrong = 0, linear = 0, quadratic = 0;
    for (int t = 0; t < 3000; ++t) {
        // Parallelograms (the linear branch), trapezoids and general quads, bow-ties, collapsed
        // edges and slivers; samples inside, on corners and far outside (clamped answers).
        Vec2 q[4];
        for (Vec2 &p : q) p = Vec2(f(0, 2), f(0, 2));
        if (t % 3 == 0) q[3] = q[1] + q[2] - q[0];
        if (t % 7 == 0) q[3] = q[2];
        if (t % 11 == 0)
            for (Vec2 &p : q) p = Vec2(f(-1e3f, 1e3f), f(-1e-3f, 1e-3f));
        Vec2 g = q[0] - q[1] + q[3] - q[2], fv = q[2] - q[0];
        (std::abs(g.x * fv.y - g.y * fv.x) < 1e-6f ? linear : quadratic)++;
        InverseBilinear inverse{q[0], q[1], q[2], q[3]};
        alignas(xsimd::default_arch::alignment()) float x[SampleLanes], y[SampleLanes],
            u[SampleLanes], v[SampleLanes];
        for (size_t l = 0; l < SampleLanes; ++l) {
            Vec2 s = l == 0 ? q[t % 4] : Vec2(f(-1, 3), f(-1, 3));
            x[l] = s.x, y[l] = s.y;
        }
        FloatBatch bu, bv;
        inverse(FloatBatch::load_aligned(x), FloatBatch::load_aligned(y), &bu, &bv);
        bu.store_aligned(u), bv.store_aligned(v);
        for (size_t l = 0; l < SampleLanes; ++l) {
            Vec2 want = inverseBilinear(q[0], q[1], q[2], q[3], Vec2(x[l], y[l]));
            wrong += std::memcmp(&want.x, &u[l], 4) != 0 || std::memcmp(&want.y, &v[l], 4) != 0;
        }
    }
    CHECK(wrong == 0);
    CHECK(linear > 500);
    CHECK(quadratic > 1000);
}

TEST_CASE("the batched inverse bilinear map with each lane's own corners gives the scalar one's") {
    // Lanes hold different quads (a micropolygon as each sample's time or lens saw it): each
    // lane's (u, v) equals the scalar map of its own quad, to the bit.
    Rng rng(23);
    auto f = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    int wrong = 0;
    for (int t = 0; t < 1000; ++t) {
        alignas(xsimd::default_arch::alignment()) float cx[4][SampleLanes], cy[4][SampleLanes],
            x[SampleLanes], y[SampleLanes], u[SampleLanes], v[SampleLanes];
        Vec2 q[SampleLanes][4];
        for (size_t l = 0; l < SampleLanes; ++l) {
            for (Vec2 &p : q[l]) p = Vec2(f(0, 2), f(0, 2));
            if ((t + l) % 3 == 0) q[l][3] = q[l][1] + q[l][2] - q[l][0];  // linear branch
            if ((t + l) % 7 == 0) q[l][3] = q[l][2];                      // collapsed edge
            for (int c = 0; c < 4; ++c) cx[c][l] = q[l][c].x, cy[c][l] = q[l][c].y;
            const Vec2 s = l == 0 ? q[l][t % 4] : Vec2(f(-1, 3), f(-1, 3));
            x[l] = s.x, y[l] = s.y;
        }
        FloatBatch px[4], py[4], bu, bv;
        for (int c = 0; c < 4; ++c)
            px[c] = FloatBatch::load_aligned(cx[c]), py[c] = FloatBatch::load_aligned(cy[c]);
        InverseBilinear(px, py)(FloatBatch::load_aligned(x), FloatBatch::load_aligned(y), &bu, &bv);
        bu.store_aligned(u), bv.store_aligned(v);
        for (size_t l = 0; l < SampleLanes; ++l) {
            Vec2 want = inverseBilinear(q[l][0], q[l][1], q[l][2], q[l][3], Vec2(x[l], y[l]));
            wrong += std::memcmp(&want.x, &u[l], 4) != 0 || std::memcmp(&want.y, &v[l], 4) != 0;
        }
    }
    CHECK(wrong == 0);
}
