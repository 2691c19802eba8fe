// Automatic shadow maps: rendered before the frame for the lights that ask, by the same pipeline.
#include <catch2/catch.hpp>

#include "helpers.h"
#include "renderer/render/automaps.h"

using namespace penumbra;

namespace {

std::string scene(bool shadows, bool second) {
    std::string rib =
        "Format 96 72 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 45\nTranslate 0 0 6\n"
        "Rotate -35 1 0 0\nWorldBegin\n";
    if (shadows) rib += "Attribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [256]\n";
    rib +=
        "LightSource \"spotlight\" 2 \"from\" [1.5 4 -1] \"to\" [0 0 0] \"intensity\" 25 "
        "\"coneangle\" 0.6\n";
    if (second)
        rib +=
            "Attribute \"light\" \"shadows\" [\"off\"]\n"
            "LightSource \"spotlight\" 3 \"from\" [-2 4 -1] \"to\" [0 0 0] \"intensity\" 5 "
            "\"coneangle\" 0.6\n";
    rib +=
        "Surface \"matte\"\nPolygon \"P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4]\n"
        "Translate 0 1 0\nSphere 0.7 -0.7 0.7 360\nWorldEnd\n";
    return rib;
}

}  // namespace

TEST_CASE("lookAt places the light's camera at its position, looking at its target") {
    Mat4 m = lookAt(Vec3(1, 4, -1), Vec3(0, 0, 0));
    Vec3 eye = transformPoint(m, Vec3(1, 4, -1)), target = transformPoint(m, Vec3(0, 0, 0));
    CHECK(glm::length(eye) < 1e-5f);
    CHECK(target.x == Approx(0).margin(1e-5));
    CHECK(target.y == Approx(0).margin(1e-5));
    CHECK(target.z == Approx(std::sqrt(18.0f)));
    CHECK(glm::determinant(m) == Approx(1));  // a rotation, no flip of handedness
}

TEST_CASE("a spotlight with Attribute light shadows on casts a shadow; others get no map") {
    FrameResult plain = test::renderRib(scene(false, false)),
                shadowed = test::renderRib(scene(true, false));
    CHECK(plain.stats.shadowMaps == 0);
    CHECK(shadowed.stats.shadowMaps == 1);
    int darker = 0, changed = 0, total = 96 * 72;
    for (int y = 0; y < 72; ++y)
        for (int x = 0; x < 96; ++x) {
            float a = plain.film->pixel(x, y)[0], b = shadowed.film->pixel(x, y)[0];
            CHECK(b <= a + 1e-5f);  // shadows only take light away
            if (b < a * 0.5f) ++darker;
            if (std::abs(a - b) > 0.01f * std::max(a, 1e-3f)) ++changed;
        }
    CHECK(darker > total / 50);  // the sphere's shadow on the floor
    CHECK(changed < total / 4);  // and no self-shadowing elsewhere
    // Two lights, one asking for shadows: one map.
    CHECK(test::renderRib(scene(true, true)).stats.shadowMaps == 1);
}
