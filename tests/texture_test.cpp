// The texture service: names resolved once and looked up without a lock from many threads, and
// files read afresh when a new frame starts.
#include <catch2/catch.hpp>

#include <tbb/parallel_for.h>

#include <atomic>

#include "shading/texture.h"
#include "tests/helpers.h"

using namespace penumbra;

namespace {

float lookup(const TextureService &textures, const std::string &name) {
    float out[3] = {-1, -1, -1};
    if (!textures.texture(name, 0.5f, 0.5f, 0.01f, 0, 0, 0.01f, 3, out)) return -1;
    return out[0];
}

}  // namespace

TEST_CASE("texture lookups from many threads at once find each name's own file") {
    test::Scratch dir("texture-threads");
    const float values[3] = {0.25f, 0.5f, 0.75f};
    std::vector<std::string> names;
    for (int i = 0; i < 3; ++i) {
        std::string file = "t";  // built in steps: GCC 12 warns falsely on "t" + ... + ".tif"
        file += std::to_string(i);
        file += ".tif";
        names.push_back(dir.path(file));
        test::writeConstantImage(names.back(), 8, 8, values[i]);
    }
    Diagnostics quiet;
    TextureService::startFrame(256);
    TextureService textures(quiet);
    std::atomic<int> wrong{0};
    // The first lookups of each name race with each other: one resolves it, the rest wait.
    tbb::parallel_for(0, 3000, [&](int k) {
        float v = lookup(textures, names[k % 3]);
        if (std::abs(v - values[k % 3]) > 1e-3f) ++wrong;
    });
    CHECK(wrong == 0);
    CHECK(lookup(textures, dir.path("missing.tif")) == -1);
    CHECK(textures.resolve(dir.path("missing.tif")).empty());
}

TEST_CASE("a texture rewritten between frames is read afresh by the next frame") {
    test::Scratch dir("texture-frames");
    std::string name = dir.path("t.tif");
    Diagnostics quiet;
    test::writeConstantImage(name, 8, 8, 0.25f);
    TextureService::startFrame(256);
    {
        TextureService textures(quiet);
        CHECK(lookup(textures, name) == Approx(0.25f).margin(1e-3));
    }
    test::writeConstantImage(name, 8, 8, 0.75f);
    TextureService::startFrame(256);
    TextureService textures(quiet);
    CHECK(lookup(textures, name) == Approx(0.75f).margin(1e-3));
}
