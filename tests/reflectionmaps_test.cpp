// Reflection maps made by the pipeline: a mirror floor asks for a map of the scene and shows
// what it reflects, where a mirror would show it.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include "helpers.h"
#include "shading_helpers.h"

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

TEST_CASE("a view places the world-space primitives in its camera, lights stay in world space") {
    Diagnostics quiet;
    auto scenes = test::parseScenes(
        "Format 8 8 1\nTranslate 0 0 5\nWorldBegin\nLightSource \"pointlight\" 1 \"from\" [0 2 "
        "0]\nSphere 1 -1 1 360\nWorldEnd\n",
        &quiet);
    const Scene &s = *scenes[0];
    Mat4 cam = glm::translate(Mat4(1.0), glm::dvec3(1, 0, 3));
    ViewPrimitive v = placeInView(s.primitives[0], TransformKeys::fromKeys({0.0f}, {cam}), 0, 0);
    Vec3 centre = transformPoint(v.cameraFromObject[0], Vec3(0.0f));
    CHECK(glm::length(centre - Vec3(1, 0, 3)) < 1e-5f);
    // The frame camera's view of it is 5 units ahead.
    ViewPrimitive f = placeInView(s.primitives[0], s.options.cameraFromWorld, 0, 0);
    CHECK(glm::length(transformPoint(f.cameraFromObject[0], Vec3(0.0f)) - Vec3(0, 0, 5)) < 1e-5f);
    // The light is where the world has it, whatever the camera: L from the origin is (0, 2, 0).
    test::BuiltLights lights = test::buildLights(scenes, quiet);
    ShadingBatch b;
    Vec3 P(0.0f), L;
    Color Cl;
    b.size = 1;
    b.P = &P;
    LightList none;
    TextureService textures(quiet);
    lights.light()->illuminate(b, ShadingContext{none, textures}, &L, &Cl);
    CHECK(glm::length(L - Vec3(0, 2, 0)) < 1e-5f);
}

namespace {

// A white card standing on a glossy floor, seen level from (0, 1, -5) at 128 x 128.
std::string cardScene(const std::string &extra) {
    return "Format 128 128 1\nPixelSamples 3 3\nProjection \"perspective\" \"fov\" 60\n"
           "Translate 0 -1 5\nWorldBegin\nAttributeBegin\n"
           "Attribute \"reflection\" \"map\" [\"floor.env\"] \"mapsize\" [256]" +
           extra +
           "\nSurface \"glossy\" \"Ka\" [0] \"Kd\" [0] \"Ks\" [0] \"Kr\" [1] \"roughness\" [0.05] "
           "\"samples\" [36] \"envname\" [\"floor.env\"]\n"
           "Polygon \"P\" [-6 0 -6  6 0 -6  6 0 6  -6 0 6]\nAttributeEnd\n"
           "Surface \"constant\"\nPolygon \"P\" [-0.5 0 0  0.5 0 0  0.5 1 0  -0.5 1 0]\nWorldEnd\n";
}

// The width in pixels over which the card's reflection falls from 75% to 25% of the brightness
// at the card's middle, across its right edge: crossings interpolated between pixels, over rows
// y-1..y+1 averaged (so sampling noise does not move it by whole pixels).
float edgeWidth(const Film &film, int y) {
    auto value = [&](int x) {
        return (film.pixel(x, y - 1)[0] + film.pixel(x, y)[0] + film.pixel(x, y + 1)[0]) / 3;
    };
    float peak = value(64);
    auto crossing = [&](float level) {
        int x = 64;
        while (x < 127 && value(x + 1) > level) ++x;
        float v0 = value(x), v1 = value(x + 1);
        return x + (v0 > v1 ? (v0 - level) / (v0 - v1) : 0.0f);
    };
    return crossing(0.25f * peak) - crossing(0.75f * peak);
}

}  // namespace

TEST_CASE("a glossy floor's reflection is sharp where the card touches it and blurs above") {
    // Rows of the reflection of heights 0.05 and 0.9 on the card: atan((1 + h) / 5) below level.
    auto row = [](float h) { return int(64 + 64 * ((1 + h) / 5) / std::tan(radians(30))); };
    FrameResult parallax = test::renderRib(cardScene(""));
    float nearEdge = edgeWidth(*parallax.film, row(0.05f)),
          farEdge = edgeWidth(*parallax.film, row(0.9f));
    CHECK(nearEdge <= 2.5f);
    CHECK(farEdge >= 3 * std::max(nearEdge, 1.0f));
    // A map from a point of the user's choosing has no parallax: the blur is the same angle
    // everywhere, so the contact is as blurred as the top.
    FrameResult plain = test::renderRib(cardScene(" \"from\" [0 -1 -5]"));
    float plainNear = edgeWidth(*plain.film, row(0.05f));
    CHECK(plainNear >= 3 * std::max(nearEdge, 1.0f));
}

TEST_CASE("two reflectors each get a map, and neither warns about the other's") {
    std::string rib =
        "Format 32 32 1\nProjection \"perspective\" \"fov\" 60\nTranslate 0 -1 5\nWorldBegin\n"
        "LightSource \"pointlight\" 1 \"from\" [0 3 -2] \"intensity\" [10]\n"
        "AttributeBegin\nAttribute \"reflection\" \"map\" [\"floor.env\"] \"mapsize\" [32]\n"
        "Surface \"glossy\" \"samples\" [1] \"envname\" [\"floor.env\"]\n"
        "Polygon \"P\" [-6 0 -6  6 0 -6  6 0 6  -6 0 6]\nAttributeEnd\n"
        "AttributeBegin\nAttribute \"reflection\" \"map\" [\"ball.env\"] \"mapsize\" [32]\n"
        "Surface \"glossy\" \"samples\" [1] \"envname\" [\"ball.env\"]\nTranslate 0 1 0\n"
        "Sphere 0.5 -0.5 0.5 360\nAttributeEnd\nWorldEnd\n";
    Diagnostics diag;
    auto scenes = test::parseScenes(rib, &diag);
    RenderSettings settings;
    settings.summary = false;
    FrameResult r = renderFrame(*scenes[0], settings, diag);
    CHECK(r.stats.reflectionMaps == 2);
    CHECK(diag.warningCount() == 0);
}
