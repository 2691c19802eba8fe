// Automatic shadow maps: rendered before the frame for the lights that ask, by the same pipeline.
#include <catch2/catch.hpp>

#include "helpers.h"
#include "renderer/render/automaps.h"
#include "shading/texture.h"
#include "shading_helpers.h"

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

TEST_CASE("a spotlight with Attribute light shadows on casts a shadow, others get no map") {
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

namespace {

// The scene's lights built (maps rendered), for lookups at chosen points.
test::BuiltLights prepared(const std::string &rib) {
    Diagnostics quiet;
    return test::buildLights(test::parseScenes(rib, &quiet), quiet);
}

float arriving(const LightShader &light, const Vec3 &P) { return test::arrivingAt(light, P); }

std::string sphereAt(const Vec3 &c, float r) {
    std::ostringstream o;
    o << "AttributeBegin\nTranslate " << c.x << " " << c.y << " " << c.z << "\nSphere " << r << " "
      << -r << " " << r << " 360\nAttributeEnd\n";
    return o.str();
}

}  // namespace

TEST_CASE("a point light with automatic shadows gets six faces that shadow in every direction") {
    const Vec3 light(0, 2, 0);
    const Vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    std::string rib =
        "Format 32 32 1\nWorldBegin\nAttribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" "
        "[128]\nLightSource \"pointlight\" 1 \"from\" [0 2 0] \"intensity\" [1]\n";
    for (const Vec3 &d : dirs) rib += sphereAt(light + 1.5f * d, 0.4f);
    rib += "WorldEnd\n";
    test::BuiltLights s = prepared(rib);
    CHECK(s.lights.stats[0].maps == 6);
    const LightShader &l = *s.light();
    for (const Vec3 &d : dirs) {
        CHECK(arriving(l, light + 3.0f * d) == 0);  // behind the sphere on that side
        // Beside it, 40 degrees off: lit, and as bright as the light unshadowed.
        Vec3 side = glm::normalize(d + 0.84f * Vec3(d.y, d.z, d.x));
        CHECK(arriving(l, light + 3.0f * side) == Approx(1.0f / 9));
    }
}

TEST_CASE("a distant light with automatic shadows gets an orthographic map over the scene") {
    std::string rib =
        "Format 32 32 1\nWorldBegin\nAttribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" "
        "[256]\nLightSource \"distantlight\" 1 \"from\" [1 2 0.5] \"to\" [0 0 0]\n"
        "Polygon \"P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4]\n" +
        sphereAt(Vec3(0, 1, 0), 0.5f) + "WorldEnd\n";
    test::BuiltLights s = prepared(rib);
    const LightShader &l = *s.light();
    // The floor point behind the sphere's centre along the light: shadowed; a step aside: lit.
    Vec3 toLight = glm::normalize(Vec3(1, 2, 0.5f));
    Vec3 behind = Vec3(0, 1, 0) - toLight * (1 / toLight.y);
    CHECK(arriving(l, behind) == 0);
    CHECK(arriving(l, behind + Vec3(0, 0, 1.2f)) == 1);
    CHECK(arriving(l, Vec3(-2, 0, -2)) == 1);  // the floor does not shadow itself
}

TEST_CASE("a moving blocker casts a motion-blurred shadow, not one position of it") {
    // A bar 0.2 wide at height 1 sweeps x from 0 to 1 over the shutter, under light from above.
    auto rib = [](const char *shutter) {
        return std::string("Format 32 32 1\nShutter ") + shutter +
               "\nWorldBegin\nAttribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [512]\n"
               "LightSource \"distantlight\" 1 \"from\" [0 1 0] \"to\" [0 0 0]\n"
               "Polygon \"P\" [-2 0 -2  2 0 -2  2 0 2  -2 0 2]\n"
               "AttributeBegin\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\n"
               "Polygon \"P\" [-0.1 1 -1  0.1 1 -1  0.1 1 1  -0.1 1 1]\nAttributeEnd\nWorldEnd\n";
    };
    test::BuiltLights blurred = prepared(rib("0 1")), still = prepared(rib("0 0"));
    const LightShader &l = *blurred.light();
    // Each floor point under the sweep is covered for 0.2 of the shutter.
    double sum = 0;
    int n = 0, dark = 0;
    for (int i = 0; i <= 200; ++i) {
        Vec3 P(0.2f + 0.6f * i / 200.0f, 0, 0.01f * (i % 13) - 0.06f);
        float e = arriving(l, P);
        sum += e, ++n;
        dark += e == 0;
    }
    CHECK(sum / n == Approx(0.8).margin(0.04));
    CHECK(dark == 0);  // no point sees the bar all the time: no strobing
    CHECK(arriving(l, Vec3(-0.3f, 0, 0)) == 1);
    CHECK(arriving(l, Vec3(1.3f, 0, 0)) == 1);
    // With the shutter closed the shadow is the bar at time 0, sharp.
    const LightShader &s = *still.light();
    CHECK(arriving(s, Vec3(0, 0, 0)) == 0);
    CHECK(arriving(s, Vec3(0.5f, 0, 0)) == 1);
}

TEST_CASE("automatic maps are reused by the next frame when nothing they see moved") {
    // A spotlight's map over a sphere; a second sphere far outside the cone moves between frames.
    auto frame = [](float far, float y) {
        return scene(true, false)
            .replace(scene(true, false).find("WorldEnd"), 0,
                     "Translate 0 -1 0\n" + sphereAt(Vec3(0, y, 0), 0.7f) +
                         sphereAt(Vec3(far, 0, -40), 0.5f));
    };
    Diagnostics quiet;
    RenderSettings settings;
    settings.summary = false;
    MapCache cache;
    settings.mapCache = &cache;
    auto render = [&](const std::string &rib) {
        auto scenes = test::parseScenes(rib, &quiet);
        FrameResult r = renderFrame(*scenes[0], settings, quiet);
        cache.nextFrame();
        return r;
    };
    FrameResult a = render(frame(30, 1)), b = render(frame(31, 1)), c = render(frame(31, 1.3f));
    CHECK(a.stats.lights[0].maps == 1);
    CHECK(b.stats.lights[0].maps == 0);  // only something the light cannot see moved
    CHECK(b.stats.lights[0].mapsReused == 1);
    CHECK(c.stats.lights[0].maps == 1);  // the sphere under the light moved
    CHECK(test::channelSum(*a.film, 0) == test::channelSum(*b.film, 0));
    // Per-light lookups: the shadowed light made them.
    CHECK(a.stats.lights[0].lookups > 0);
}

TEST_CASE(
    "across a shot's frames, absolute shutter times keep a still map and re-render a "
    "moving one") {
    // Exporter style: frame f has Shutter f f+0.5; the blocker's keys span the whole shot.
    auto frame = [](int f, bool blockerMoves) {
        std::string rib = "FrameBegin " + std::to_string(f) + "\nFormat 32 32 1\nShutter " +
                          std::to_string(f) + " " + std::to_string(f) +
                          ".5\nProjection \"perspective\" \"fov\" [60]\n"
                          "Translate 0 0 4\nRotate -90 1 0 0\nWorldBegin\nSurface \"matte\"\n" +
                          "Attribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [256]\n"
                          "LightSource \"distantlight\" 1 \"from\" [0 1 0] \"to\" [0 0 0]\n"
                          "Polygon \"P\" [-2 0 -2  2 0 -2  2 0 2  -2 0 2]\nAttributeBegin\n";
        if (blockerMoves)
            rib += "MotionBegin [0 10]\nTranslate -1 0 0\nTranslate 1 0 0\nMotionEnd\n";
        return rib +
               "Polygon \"P\" [-0.1 1 -1  0.1 1 -1  0.1 1 1  -0.1 1 1]\nAttributeEnd\n"
               "WorldEnd\nFrameEnd\n";
    };
    Diagnostics quiet;
    for (bool moves : {false, true}) {
        INFO((moves ? "moving" : "still"));
        auto scenes = test::parseScenes(frame(3, moves) + frame(7, moves), &quiet);
        REQUIRE(scenes.size() == 2);
        RenderSettings settings;
        settings.summary = false;
        MapCache cache;
        settings.mapCache = &cache;
        FrameResult first = renderFrame(*scenes[0], settings, quiet);
        cache.nextFrame();
        FrameResult second = renderFrame(*scenes[1], settings, quiet);
        CHECK(second.stats.lights[0].mapsReused == (moves ? 0 : 1));
        // Frame 7 with the map of its own (a fresh cache) is the frame 7 of the sequence.
        RenderSettings fresh = settings;
        MapCache own;
        fresh.mapCache = &own;
        FrameResult alone = renderFrame(*scenes[1], fresh, quiet);
        CHECK(test::channelSum(*second.film, 0) > 100);  // the lit floor, with a shadow
        CHECK(test::channelSum(*alone.film, 0) == test::channelSum(*second.film, 0));
        if (moves) CHECK(test::channelSum(*first.film, 0) != test::channelSum(*second.film, 0));
    }
}
