// The frame's memory: the estimate against the limit, and what --stats says held it.
#include <catch2/catch.hpp>

#include <thread>

#include "helpers.h"
#include "renderer/render/memory.h"

using namespace penumbra;

TEST_CASE("a memory gauge keeps the most held at once, not the total ever added") {
    MemoryGauge g;
    g.add(100);
    g.add(50);
    g.remove(100);
    g.add(30);  // 80 held now; 150 at most
    CHECK(g.peak() == 150);
    g.remove(80);
    std::thread a([&] {
        for (int i = 0; i < 10000; ++i) g.add(1), g.remove(1);
    });
    std::thread b([&] {
        for (int i = 0; i < 10000; ++i) g.add(1), g.remove(1);
    });
    a.join(), b.join();
    CHECK(g.peak() == 150);  // two threads holding 1 byte each never come near it
}

TEST_CASE("the memory categories of --stats name what held the frame's memory") {
    std::string rib =
        "Format 64 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 45\n"
        "Option \"limits\" \"texturememory\" [65536]\nTranslate 0 0 6\nRotate -35 1 0 0\n"
        "WorldBegin\nAttribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [256]\n"
        "LightSource \"spotlight\" 1 \"from\" [1.5 4 -1] \"to\" [0 0 0] \"intensity\" 25\n"
        "Surface \"paintedplastic\" \"texturename\" \"" PENUMBRA_SOURCE_DIR
        "/scenes/textures/checker.tif\"\nPolygon \"P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "
        "\"st\" [0 0 1 0 1 1 0 1]\nSurface \"matte\"\nTranslate 0 1 0\nSphere 0.7 -0.7 0.7 360\n"
        "WorldEnd\n";
    FrameResult r = test::renderRib(rib);
    const MemoryStats &m = r.stats.memory;
    CHECK(m.film == uint64_t(64) * 48 * r.film->floatsPerPixel() * sizeof(float));
    CHECK(m.samples >= 16 * 16 * 4 * 5 * sizeof(float));  // a bucket's samples, at least
    CHECK(m.hiders >= 16 * 16 * 4 * sizeof(float));       // a bucket's depths, at least
    CHECK(m.grids > 0);
    CHECK(m.pieces > 0);
    // The map: 256 x 256 depths (the spot's cone may widen it, never narrow it).
    CHECK(m.shadowMaps >= 256 * 256 * sizeof(float));
    CHECK(m.shadowMaps == r.stats.lights.at(0).mapBytes);
    CHECK(m.textureCache > 0);
    CHECK(m.textureCache <= 64 << 20);
    CHECK(r.stats.memoryPeakBytes >= m.film + m.shadowMaps);
}

TEST_CASE("Option limits texturememory takes kilobytes, at least one megabyte") {
    CHECK(test::parseErrorAt("Option \"limits\" \"texturememory\" [10]\n") == "test.rib:1");
    CHECK(test::parseErrorAt("\nOption \"limits\" \"texturememory\" [-1]\n") == "test.rib:2");
    CHECK(test::parseErrorAt("Option \"limits\" \"texturememory\" [2048]\n").empty());
}

TEST_CASE(
    "a frame that dices into more grids than the memory limit allows fails at the primitive") {
    // 64 MB allow 8192 pieces; a sphere over a 64x64 frame at ShadingRate 0.002 dices into
    // about 8,000 per bucket row. The error names the Sphere's line, not std::bad_alloc.
    std::string rib =
        "Option \"limits\" \"memory\" [64]\nFormat 64 64 1\nPixelSamples 1 1\n"
        "Projection \"perspective\" \"fov\" [40]\nWorldBegin\n"
        "ShadingRate 0.002\nSurface \"constant\"\nTranslate 0 0 3\n"
        "Sphere 1 -1 1 360\nWorldEnd\n";
    std::string where, what;
    try {
        test::renderRib(rib);
    } catch (const RibError &e) {
        where = e.where().str(), what = e.what();
    }
    CHECK(where == "test.rib:9");
    CHECK_THAT(what, Catch::Contains("over what the memory limit allows"));
    // Within the budget the same sphere renders.
    std::string fine = rib;
    fine.replace(fine.find("0.002"), 5, "0.5");
    CHECK(test::renderRib(fine).stats.grids > 0);
}
