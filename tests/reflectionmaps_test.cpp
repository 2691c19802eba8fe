// Reflection maps made by the pipeline: a mirror floor asks for a map of the scene and shows
// what it reflects, where a mirror would show it.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include "helpers.h"

#include "renderer/render/reflectionmaps.h"
#include "shading/texture.h"

using namespace penumbra;

namespace {

// A white constant sphere above a mirror floor, seen level from (0, 1, -5).
std::string mirrorScene(bool automatic, const std::string &from = "") {
    std::string rib =
        "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 60\n"
        "Translate 0 -1 5\nWorldBegin\nAttributeBegin\n";
    if (automatic)
        rib += "Attribute \"reflection\" \"map\" [\"floor.env\"] \"mapsize\" [128]" + from + "\n";
    rib +=
        "Surface \"glossy\" \"Ka\" [0] \"Kd\" [0] \"Ks\" [0] \"Kr\" [1] \"roughness\" [0.0001] "
        "\"samples\" [4] \"envname\" [\"floor.env\"]\n"
        "Polygon \"P\" [-6 0 -6  6 0 -6  6 0 6  -6 0 6]\nAttributeEnd\n"
        "Surface \"constant\"\nTranslate 0 1 0\nSphere 0.3 -0.3 0.3 360\nWorldEnd\n";
    return rib;
}

}  // namespace

TEST_CASE("a mirror floor's automatic map shows the sphere where a mirror would") {
    FrameResult r = test::renderRib(mirrorScene(true));
    CHECK(r.stats.reflectionMaps == 1);
    // The sphere straight ahead; its mirror image 2 units lower, atan(2/5) below the horizon.
    float row = 32 + 32 * (2.0f / 5) / std::tan(radians(30));
    CHECK(r.film->pixel(32, 32)[0] == Approx(1).epsilon(0.01));
    CHECK(r.film->pixel(32, int(row))[0] > 0.9f);
    CHECK(r.film->pixel(32, int(row) + 7)[0] < 0.05f);  // the floor beyond it reflects black
    CHECK(r.film->pixel(32, int(row) - 7)[0] < 0.05f);
    CHECK(r.film->pixel(12, int(row))[0] < 0.05f);
}

TEST_CASE("without the attribute there is no map, and the missing name only warns") {
    FrameResult r = test::renderRib(mirrorScene(false));
    CHECK(r.stats.reflectionMaps == 0);
    float row = 32 + 32 * (2.0f / 5) / std::tan(radians(30));
    CHECK(r.film->pixel(32, int(row))[0] == 0);
}

TEST_CASE("sceneFromCamera re-expresses primitives and lights in the new camera") {
    auto scenes = test::parseScenes(
        "Format 8 8 1\nTranslate 0 0 5\nWorldBegin\nLightSource \"pointlight\" 1 \"from\" [0 2 "
        "0]\nSphere 1 -1 1 360\nWorldEnd\n");
    const Scene &s = *scenes[0];
    Mat4 cam = glm::translate(Mat4(1.0), glm::dvec3(1, 0, 3));
    Scene t = sceneFromCamera(s, TransformKeys::fromKeys({0.0f}, {cam}));
    Vec3 centre = transformPoint(t.primitives[0].cameraFromObject[0], Vec3(0.0f));
    CHECK(glm::length(centre - Vec3(1, 0, 3)) < 1e-5f);
    // The light's position in the new camera: world (0, 2, 0) is at (1, 2, 3).
    Diagnostics quiet;
    TextureService textures(quiet);
    Vec3 P(1, 0, 3), L;
    Color Cl;
    t.lights[0].shader->illuminate(1, &P, &L, &Cl, textures);
    CHECK(glm::length(L - Vec3(0, 2, 0)) < 1e-5f);
}
