// Cube-face environments resampled to lat-long: each axis direction finds its own face.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <filesystem>

#include "scratch.h"
#include "shading/envmap.h"
#include "shading/texture.h"

using namespace penumbra;
namespace fs = std::filesystem;

TEST_CASE("lat-long directions invert OIIO's convention") {
    CHECK(glm::length(latlongDirection(0.5f, 0.5f) - Vec3(0, 0, 1)) < 1e-5f);
    CHECK(latlongDirection(0.5f, 0.0001f).y == Approx(1).margin(1e-3));
    CHECK(glm::length(latlongDirection(0.25f, 0.5f) - Vec3(1, 0, 0)) < 1e-5f);
}

TEST_CASE("MakeCubeFaceEnvironment: every axis direction looks up its own face") {
    const penumbra::test::Scratch scratch("envmap");
    const fs::path &dir = scratch.dir;
    const Color colors[6] = {Color(1, 0, 0), Color(0, 1, 1), Color(0, 1, 0),
                             Color(1, 0, 1), Color(0, 0, 1), Color(1, 1, 0)};
    std::string faces[6];
    for (int k = 0; k < 6; ++k) {
        faces[k] = (dir / ("face" + std::to_string(k) + ".tif")).string();
        OIIO::ImageBuf img(OIIO::ImageSpec(32, 32, 3, OIIO::TypeDesc::FLOAT));
        float c[3] = {colors[k].x, colors[k].y, colors[k].z};
        OIIO::ImageBufAlgo::fill(img, c);
        REQUIRE(img.write(faces[k]));
    }
    Diagnostics diag;
    std::string out = (dir / "cube.env").string();
    REQUIRE(makeCubeFaceEnvironment(faces, out, 90, diag, {"t.rib", 1}));
    TextureService textures(diag);
    const Vec3 axes[6] = {Vec3(1, 0, 0),  Vec3(-1, 0, 0), Vec3(0, 1, 0),
                          Vec3(0, -1, 0), Vec3(0, 0, 1),  Vec3(0, 0, -1)};
    for (int k = 0; k < 6; ++k) {
        float c[3] = {0, 0, 0};
        REQUIRE(textures.environment(out, axes[k], Vec3(0.0f), Vec3(0.0f), 3, c));
        INFO("face " << k);
        CHECK(c[0] == Approx(colors[k].x).margin(0.02));
        CHECK(c[1] == Approx(colors[k].y).margin(0.02));
        CHECK(c[2] == Approx(colors[k].z).margin(0.02));
    }
}
