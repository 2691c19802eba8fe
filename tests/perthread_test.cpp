#include <catch2/catch.hpp>

#include <set>
#include <thread>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "helpers.h"
#include "renderer/util/perthread.h"

using namespace penumbra;

TEST_CASE("per-thread counts sum to what every thread added") {
    struct Count {
        uint64_t n = 0, odd = 0;
        Count &operator+=(const Count &o) {
            n += o.n, odd += o.odd;
            return *this;
        }
    };
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    const PerThread<Count> counts;  // const, as inside a const light
    std::mutex mutex;
    std::set<const Count *> locals;
    tbb::parallel_for(0, 200000, [&](int i) {
        Count &c = counts.local();
        ++c.n;
        c.odd += uint64_t(i % 2);
        if (i % 1000 == 0) {
            std::lock_guard lock(mutex);
            locals.insert(&c);
        }
    });
    Count total = counts.sum();
    CHECK(total.n == 200000);
    CHECK(total.odd == 100000);
    CHECK(!locals.empty());
    CHECK(locals.size() <= 2);  // one per thread, not one per call
}

TEST_CASE("a frame's counts are the same on 1 and 2 threads, in both hiders") {
    std::string rib =
        "Format 96 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n"
        "Option \"limits\" \"bucketsize\" [8 8]\nTranslate 0 0 5\nWorldBegin\n"
        "Attribute \"light\" \"shadows\" \"on\"\n"
        "LightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\n"
        "Surface \"plastic\"\nSphere 1 -1 1 360\nTranslate 0.8 0.5 -1.5\n"
        "Opacity [0.5 0.5 0.5]\nSphere 0.5 -0.5 0.5 360\nWorldEnd\n";
    for (HiderKind h : test::bothHiders) {
        INFO(test::hiderName(h));
        FrameStats a = test::renderRib(rib, 1, 3, h).stats, b = test::renderRib(rib, 2, 3, h).stats;
        CHECK(a.samples == b.samples);
        CHECK(a.shadedPoints == b.shadedPoints);
        CHECK(a.shadedPoints > 0);
        CHECK(a.grids == b.grids);
        CHECK(a.micropolygons == b.micropolygons);
        CHECK(a.sampleTests == b.sampleTests);
        CHECK(a.sampleHits == b.sampleHits);
        CHECK(a.piecesCulled == b.piecesCulled);
        for (int k = 0; k < 4; ++k) CHECK(a.rays[k] == b.rays[k]);
        REQUIRE(a.lights.size() == b.lights.size());
        for (size_t l = 0; l < a.lights.size(); ++l)
            CHECK(a.lights[l].lookups == b.lights[l].lookups);
        if (h == HiderKind::Hidden) {
            CHECK(a.micropolygons > 0);
            CHECK(a.sampleTests > a.sampleHits);
        } else {
            CHECK(a.rays[0] >= a.samples);  // a camera ray per sample (margins twice)
        }
        CHECK(a.lights.at(0).lookups > 0);  // shadow rays toward the light
    }
}
