// The ray-traced mode against the same analytic answers as the REYES hider: coverage, motion
// blur (ramps, areas, stop-start), the defocused edge, penumbras by shadow rays, the white
// furnace for gloss and glass, Snell's law through a plate, a mirror, and agreement with REYES
// where both are exact.
#include <catch2/catch.hpp>

#include <cstring>

#include "helpers.h"
#include "renderer/hider/testing.h"
#include "renderer/raytrace/geometrycache.h"
#include "renderer/scene/camera.h"
#include "shading/rays.h"

using namespace penumbra;

namespace {

const HiderKind RT = HiderKind::RayTrace;

FrameResult trace(const std::string &rib, int threads = 2, uint64_t seed = 0) {
    return test::renderRib(rib, threads, seed, RT);
}

// A half-plane x > 16 moving `dx` over the shutter through the given keys, seen head-on.
std::string movingEdge(const std::string &motion, int samples) {
    return test::orthoHeader(64, 8, samples) + "Shutter 0 1\nWorldBegin\nSurface \"constant\"\n" +
           motion + "Polygon \"P\" [16 -10 0  1000 -10 0  1000 100 0  16 100 0]\nWorldEnd\n";
}

}  // namespace

TEST_CASE("ray traced: a moving edge gives the analytic linear ramp") {
    FrameResult r =
        trace(movingEdge("MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 32 0 5\nMotionEnd\n", 8));
    std::vector<double> col = test::filmProfile(*r.film, 3, 0);
    double worst = 0, sum = 0;
    for (int x = 0; x < 64; ++x) {
        double e = std::abs(col[x] - std::clamp((x + 0.5 - 16) / 32, 0.0, 1.0));
        worst = std::max(worst, e);
        sum += e;
    }
    CHECK(worst < 0.05);
    CHECK(sum / 64 < 0.015);
}

TEST_CASE("ray traced: stop-start motion gives the time-weighted coverage") {
    // Still for the first half of the shutter, then the edge moves from 16 to 48.
    FrameResult r = trace(movingEdge(
        "MotionBegin [0 0.5 1]\nTranslate 0 0 5\nTranslate 0 0 5\nTranslate 32 0 5\nMotionEnd\n",
        8));
    std::vector<double> col = test::filmProfile(*r.film, 3, 0);
    double worst = 0;
    for (int x = 0; x < 64; ++x) {
        double cx = x + 0.5;
        double expected = cx < 16 ? 0 : std::min(1.0, 0.5 + (cx - 16) / 64);
        worst = std::max(worst, std::abs(col[x] - expected));
    }
    CHECK(worst < 0.05);
    // A direction change at mid-shutter: out and back, so the far side is covered half the time.
    FrameResult back = trace(movingEdge(
        "MotionBegin [0 0.5 1]\nTranslate 0 0 5\nTranslate 32 0 5\nTranslate 0 0 5\nMotionEnd\n",
        8));
    std::vector<double> c2 = test::filmProfile(*back.film, 3, 0);
    for (int x = 18; x < 46; ++x) CHECK(std::abs(c2[x] - (x + 0.5 - 16) / 32) < 0.06);
}

TEST_CASE("ray traced: a moving square keeps its area to 0.5%") {
    for (Vec2 d : {Vec2(40, 0), Vec2(0, 25), Vec2(33, 21)}) {
        std::ostringstream rib;
        rib << test::orthoHeader(80, 48, 16) << "Shutter 0 1\nWorldBegin\nSurface \"constant\"\n"
            << "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate " << d.x << " " << d.y
            << " 5\nMotionEnd\nPolygon \"P\" [10 10 0  20 10 0  20 20 0  10 20 0]\nWorldEnd\n";
        FrameResult r = trace(rib.str());
        INFO("motion " << d.x << " " << d.y);
        CHECK(test::channelSum(*r.film, 3) == Approx(100).epsilon(0.005));
    }
}

TEST_CASE("ray traced: a defocused edge follows the disk-convolution profile") {
    // A half-plane at depth 4 with the lens focused at 2: its circle of confusion has the
    // paper's radius, R (1/P - 1/D) in screen units per lens unit, here in pixels.
    Options o;
    o.projection = ProjectionKind::Perspective;
    o.fov = 40, o.xres = 64, o.yres = 16;
    o.fstop = 2, o.focalLength = 4, o.focalDistance = 2;
    Camera cam = Camera::fromOptions(o);
    float coc = std::abs(cam.cocRadiusX(4));
    REQUIRE(coc > 4);
    std::string rib =
        "Format 64 16 1\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
        "Projection \"perspective\" \"fov\" 40\nDepthOfField 2 4 2\nWorldBegin\n"
        "Surface \"constant\"\nPolygon \"P\" [0 -10 4  100 -10 4  100 10 4  0 10 4]\nWorldEnd\n";
    FrameResult r = trace(rib);
    std::vector<double> col = test::filmProfile(*r.film, 3, 0);
    // The edge x = 0 at depth 4 projects to the frame's centre column.
    double worst = 0;
    for (int x = 0; x < 64; ++x) {
        double expected = 0;
        for (int k = 0; k < 16; ++k)
            expected += test::diskCdf((x + (k + 0.5) / 16 - 32) / coc) / 16;
        worst = std::max(worst, std::abs(col[x] - expected));
    }
    CHECK(worst < 0.05);
}

TEST_CASE("ray traced: a defocused small object keeps its energy") {
    auto render = [](const char *dof) {
        std::string rib = std::string(
                              "Format 96 96 1\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
                              "Projection \"perspective\" \"fov\" 60\n") +
                          dof +
                          "WorldBegin\nSurface \"constant\"\nTranslate 0 0 0.5\nDisk 0 0.02 "
                          "360\nWorldEnd\n";
        return trace(rib);
    };
    double sharp = test::channelSum(*render("").film, 3),
           blurred = test::channelSum(*render("DepthOfField 0.5 0.1 10\n").film, 3);
    CHECK(blurred == Approx(sharp).epsilon(0.03));
}

namespace {

// A square light of side W at height H over a floor at y = 0 and, with `occluder`, a
// half-plane x < 0 at height h; the floor's x from -1 to 1 across the image, seen from an
// orthographic camera at height h / 2 looking down (below the occluder, so it sees the floor).
std::string penumbraScene(float W, float H, float h, bool occluder) {
    std::ostringstream o;
    float a = W / 2;
    o << "Format 200 20 1\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
         "Projection \"orthographic\"\nScreenWindow -1 1 -0.1 0.1\n"
         "Rotate -90 1 0 0\nTranslate 0 -0.5 0\nWorldBegin\n"
         "AttributeBegin\nAttribute \"light\" \"shadows\" [\"on\"]\n"
         "AreaLightSource \"arealight\" 1 \"intensity\" [1] \"samples\" [64]\n"
         "Surface \"constant\"\nColor [0 0 0]\n"
      << "Polygon \"P\" [" << -a << " " << H << " " << -a << "  " << a << " " << H << " " << -a
      << "  " << a << " " << H << " " << a << "  " << -a << " " << H << " " << a << "]\n"
      << "AttributeEnd\nIlluminate 1 1\nSurface \"matte\" \"Ka\" [0]\n"
      << "Polygon \"P\" [-2 0 -2  2 0 -2  2 0 2  -2 0 2]\n";
    if (occluder)
        o << "AttributeBegin\nIlluminate 1 0\nPolygon \"P\" [-3 " << h << " -3  0 " << h
          << " -3  0 " << h << " 3  -3 " << h << " 3]\nAttributeEnd\n";
    o << "WorldEnd\n";
    return o.str();
}

}  // namespace

TEST_CASE(
    "ray traced: a straight edge under a square light casts a penumbra of width W h / (H - h)") {
    const float W = 1, H = 4, h = 1, width = W * h / (H - h);
    FrameResult lit = trace(penumbraScene(W, H, h, false)),
                shadowed = trace(penumbraScene(W, H, h, true));
    CHECK(shadowed.stats.rays[int(RayKind::Shadow)] > 0);
    std::vector<double> e0 = test::filmProfile(*lit.film, 0, 0),
                        e1 = test::filmProfile(*shadowed.film, 0, 0);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (int c = 0; c < 200; ++c) {
        double x = -1 + (c + 0.5) / 100, r = e1[c] / e0[c];
        if (x < -width / 2 - 0.03) CHECK(r < 0.01);  // umbra
        if (x > width / 2 + 0.03) CHECK(r > 0.99);   // lit
        if (std::abs(x) < 0.4 * width) sx += x, sy += r, sxx += x * x, sxy += x * r, ++n;
    }
    REQUIRE(n > 10);
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    double intercept = (sy - slope * sx) / n;
    CHECK(1 / slope == Approx(width).epsilon(0.05));
    CHECK((0.5 - intercept) / slope == Approx(0).margin(0.02));
}

TEST_CASE("ray traced: white furnace for glossy, glass and shinymetal") {
    // A glossy disk and a glass sphere before a mirror, alone in a uniform environment of 0.7:
    // every ray escapes to it (through the glass, after its refractions), so all come back 0.7.
    test::Scratch dir("furnace");
    test::writeConstantImage(dir.path("grey.tif"), 64, 32, 0.7f);
    for (float roughness : {0.0f, 0.05f, 0.3f}) {
        std::ostringstream rib;
        rib << "MakeLatLongEnvironment \"" << dir.path("grey.tif") << "\" \""
            << dir.path("grey.env") << "\"\nFormat 48 24 1\nPixelSamples 4 4\n"
            << "Projection \"perspective\" \"fov\" 40\nTranslate 0 0 5\nWorldBegin\n"
            << "AttributeBegin\nTranslate -1.2 0 0\nRotate 20 1 0 0\nSurface \"glossy\" \"Ka\" "
               "[0] \"Kd\" [0] \"Ks\" [0] \"Kr\" [1] \"roughness\" ["
            << std::max(roughness, 0.01f) << "] \"envname\" [\"" << dir.path("grey.env")
            << "\"]\nDisk 0 0.9 360\nAttributeEnd\n"
            << "AttributeBegin\nTranslate 1.2 0 0\nSurface \"glass\" \"Kr\" [0] \"Kt\" [1] "
               "\"roughness\" ["
            << roughness << "] \"envname\" [\"" << dir.path("grey.env")
            << "\"]\nSphere 0.9 -0.9 0.9 360\nAttributeEnd\n"
            << "AttributeBegin\nTranslate 0 0 2\nSurface \"shinymetal\" \"Ka\" [0] \"Ks\" [0] "
               "\"Kr\" [1] \"texturename\" [\""
            << dir.path("grey.env")
            << "\"]\nPolygon \"P\" [-9 -9 0  9 -9 0  9 9 0  -9 9 0]\nAttributeEnd\nWorldEnd\n";
        FrameResult r = test::renderRibWithJobs(rib.str(), RT);
        INFO("roughness " << roughness);
        CHECK(r.stats.rays[int(RayKind::Reflection)] > 0);
        CHECK(r.stats.rays[int(RayKind::Refraction)] > 0);
        // The centres of the disk and of the sphere, and the mirror behind them (shinymetal),
        // which reflects what the rays it sends find: the environment, or the glossy disk and
        // the glass sphere, both 0.7 themselves.
        CHECK(r.film->pixel(12, 12)[0] == Approx(0.7f).epsilon(0.01));
        CHECK(r.film->pixel(36, 12)[0] == Approx(0.7f).epsilon(0.01));
        CHECK(r.film->pixel(24, 2)[0] == Approx(0.7f).epsilon(0.01));
    }
}

TEST_CASE("ray traced: a glass plate displaces an edge behind it as Snell's law predicts") {
    // An orthographic view through a slab of thickness T tilted by theta about y, at an edge
    // x > 0 behind it. Refracted in and out again, each ray leaves parallel to itself, shifted
    // sideways; the edge appears shifted by as much.
    const float T = 1, eta = 1.5f, theta = radians(40);
    std::ostringstream rib;
    rib << "Format 200 10 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\n"
           "Projection \"orthographic\"\nScreenWindow -2 2 -0.1 0.1\nWorldBegin\n"
           "AttributeBegin\nTranslate 0 0 3\nRotate "
        << theta * 180 / Pi << " 0 1 0\nSurface \"glass\" \"Kr\" [0] \"Kt\" [1] \"ior\" [" << eta
        << "]\n"
        // The front face toward the camera, the back face away (RI's orientation: a polygon
        // whose vertices run clockwise as the camera sees it faces the camera).
        << "Polygon \"P\" [-5 -5 0  -5 5 0  5 5 0  5 -5 0]\n"
        << "Polygon \"P\" [-5 -5 " << T << "  5 -5 " << T << "  5 5 " << T << "  -5 5 " << T
        << "]\nAttributeEnd\n"
        << "Surface \"constant\"\nPolygon \"P\" [0 -5 10  20 -5 10  20 5 10  0 5 10]\nWorldEnd\n";
    FrameResult r = trace(rib.str());
    CHECK(r.stats.rays[int(RayKind::Refraction)] > 0);
    // Where the edge appears: the column where coverage of white crosses one half.
    std::vector<double> col = test::filmProfile(*r.film, 0, 0);
    double seen = 0;
    for (int c = 1; c < 200; ++c)
        if (col[c - 1] < 0.5 && col[c] >= 0.5)
            seen = -2 + (c - 0.5 + (0.5 - col[c - 1]) / (col[c] - col[c - 1])) * 0.02;
    // The ray along +z meets the slab's normal at theta; inside it runs at asin(sin/eta) and
    // crosses T / cos of that; the exit ray is parallel to +z again.
    Vec3 n(-std::sin(theta), 0, -std::cos(theta));  // the front face's normal, toward the eye
    Vec3 in = glm::refract(Vec3(0, 0, 1), n, 1 / eta);
    float length = T / std::abs(glm::dot(in, n));
    // The sideways offset of the exit point (a ray straight through would keep x): an edge at
    // x = 0 behind the slab is seen where the ray that reaches it entered, x = -shift.
    float shift = (in * length).x, expected = -shift;
    CHECK(std::abs(shift) > 0.2f);
    CHECK(seen == Approx(expected).margin(0.02));
}

TEST_CASE("ray traced: a mirror shows a sphere at the predicted pixel") {
    // A white sphere above a mirror floor, seen level from (0, 1, -5): its image lies 2 units
    // lower, atan(2/5) below the horizon.
    std::string rib =
        "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 60\n"
        "Translate 0 -1 5\nWorldBegin\nAttributeBegin\n"
        "Surface \"shinymetal\" \"Ka\" [0] \"Ks\" [0] \"Kr\" [1]\n"
        "Polygon \"P\" [-6 0 -6  6 0 -6  6 0 6  -6 0 6]\nAttributeEnd\n"
        "Surface \"constant\"\nTranslate 0 1 0\nSphere 0.3 -0.3 0.3 360\nWorldEnd\n";
    FrameResult r = trace(rib);
    CHECK(r.stats.rays[int(RayKind::Reflection)] > 0);
    float row = 32 + 32 * (2.0f / 5) / std::tan(radians(30));
    CHECK(r.film->pixel(32, 32)[0] == Approx(1).epsilon(0.01));
    CHECK(r.film->pixel(32, int(row))[0] > 0.9f);
    CHECK(r.film->pixel(32, int(row) + 7)[0] < 0.05f);  // the floor beyond reflects black
    CHECK(r.film->pixel(12, int(row))[0] < 0.05f);
}

TEST_CASE("where both are exact (no shadows, no maps) the two hiders agree within noise") {
    std::string rib =
        "Format 96 64 1\nPixelSamples 4 4\nProjection \"perspective\" \"fov\" 40\n"
        "Translate 0 -0.3 5\nWorldBegin\n"
        "LightSource \"distantlight\" 1 \"from\" [1 2 -1] \"to\" [0 0 0]\n"
        "LightSource \"ambientlight\" 2 \"intensity\" [0.2]\n"
        "Surface \"plastic\"\nColor [0.9 0.5 0.2]\nSphere 1 -1 1 360\n"
        "AttributeBegin\nTranslate 1.5 0.2 1\nColor [0.2 0.5 0.9]\nSurface \"matte\"\n"
        "Cylinder 0.4 -0.5 0.5 300\nAttributeEnd\n"
        "AttributeBegin\nTranslate -1.6 -0.3 0\nRotate 60 1 0 0\nColor [0.3 0.9 0.3]\n"
        "Torus 0.5 0.2 0 360 360\nAttributeEnd\n"
        "Surface \"matte\"\nColor [0.8 0.8 0.8]\n"
        "Polygon \"P\" [-4 -1 -4  4 -1 -4  4 -1 6  -4 -1 6]\nWorldEnd\n";
    FrameResult reyes = test::renderRib(rib), rays = trace(rib);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x)
            for (int c = 0; c < 4; ++c) {
                double d = reyes.film->pixel(x, y)[c] - rays.film->pixel(x, y)[c];
                sum += d, sum2 += d * d, ++n;
            }
    // No bias, and a difference of the size of 16 samples' noise at the edges.
    CHECK(std::abs(sum / n) < 0.002);
    CHECK(std::sqrt(sum2 / n) < 0.03);
    CHECK(test::channelSum(*rays.film, 3) ==
          Approx(test::channelSum(*reyes.film, 3)).epsilon(0.002));
}

TEST_CASE("Hider \"raytrace\" selects the ray tracer, and its options are checked") {
    std::ostringstream log;
    Diagnostics diag(&log);
    auto scenes = test::parseScenes(
        "Hider \"raytrace\" \"jitter\" [0] \"int incremental\" [1] \"int incremental\" [1]\n"
        "WorldBegin\nWorldEnd\n",
        &diag);
    CHECK(scenes.at(0)->options.hider == HiderKind::RayTrace);
    CHECK(!scenes.at(0)->options.jitter);
    CHECK(diag.warningCount() == 1);  // once, naming the option
    CHECK(log.str().find("\"incremental\"") != std::string::npos);
    auto errorAt = [](const std::string &rib) {
        try {
            test::parseScenes(rib);
        } catch (const RibError &e) {
            return e.where().str();
        }
        return std::string("no error");
    };
    CHECK(errorAt("\nOption \"trace\" \"maxdepth\" [-1]\n") == "test.rib:2");
    CHECK(errorAt("Option \"trace\" \"maxdepth\" [2.5]\n") == "test.rib:1");
    CHECK(errorAt("Attribute \"light\" \"shadows\" [\"sometimes\"]\n") == "test.rib:1");
}

namespace {

// Two parallel mirrors, the planes x = -1 and x = 1, running ahead of a camera between them:
// rays that leave it sideways bounce from one to the other as far as the depth limit lets them.
std::string facingMirrors(int maxdepth) {
    std::ostringstream o;
    o << "Option \"trace\" \"maxdepth\" [" << maxdepth << "]\n"
      << "Format 32 32 1\nPixelSamples 1 1\nProjection \"perspective\" \"fov\" 60\n"
         "WorldBegin\nSurface \"shinymetal\" \"Ka\" [0] \"Ks\" [0] \"Kr\" [0.9]\n"
         "Polygon \"P\" [-1 -50 0  -1 50 0  -1 50 100  -1 -50 100]\n"
         "Polygon \"P\" [1 -50 0  1 -50 100  1 50 100  1 50 0]\n"
         "WorldEnd\n";
    return o.str();
}

}  // namespace

TEST_CASE("Option \"trace\" \"maxdepth\" bounds the chain of reflections") {
    uint64_t previous = 0;
    for (int depth : {0, 1, 2, 4}) {
        FrameResult r = trace(facingMirrors(depth));
        uint64_t reflections = r.stats.rays[int(RayKind::Reflection)];
        INFO("maxdepth " << depth);
        if (depth == 0) CHECK(reflections == 0);
        if (depth > 0) CHECK(reflections > previous);  // each level traces on from the last
        previous = reflections;
    }
    // The chain is one ray per level per camera ray at most.
    CHECK(previous <= 4 * trace(facingMirrors(4)).stats.rays[int(RayKind::Camera)]);
}

namespace {

// A floor under a spotlight with a ball above it; `shadows` as Attribute "light" "shadows"
// says. An orthographic camera below the ball looks straight down at the floor.
std::string shadowScene(const std::string &shadows) {
    return "Format 48 48 1\nPixelSamples 2 2\nProjection \"orthographic\"\n"
           "ScreenWindow -2 2 -2 2\nRotate -90 1 0 0\nTranslate 0 -0.5 0\nWorldBegin\n"
           "AttributeBegin\n" +
           (shadows.empty() ? "" : "Attribute \"light\" \"shadows\" [\"" + shadows + "\"]\n") +
           "LightSource \"spotlight\" 1 \"from\" [0 5 0] \"to\" [0 0 0] \"intensity\" [25] "
           "\"coneangle\" [0.6]\nAttributeEnd\nIlluminate 1 1\nSurface \"matte\"\n"
           "Polygon \"P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4]\n"
           "AttributeBegin\nTranslate 0 1.5 0\nSphere 0.5 -0.5 0.5 360\nAttributeEnd\nWorldEnd\n";
}

// Brightness of the floor right under the ball (the image's centre), relative to 1.5 aside.
float shadowDepth(const FrameResult &r) {
    return r.film->pixel(24, 24)[0] / std::max(r.film->pixel(24, 6)[0], 1e-6f);
}

}  // namespace

TEST_CASE("shadow rays only for lights that ask, in either hider, maps only in REYES") {
    // No shadows asked: no rays, no maps, the floor under the ball lit.
    for (HiderKind h : test::bothHiders) {
        INFO(test::hiderName(h));
        FrameResult r = test::renderRib(shadowScene(""), 2, 0, h);
        CHECK(r.stats.rays[int(RayKind::Shadow)] == 0);
        CHECK(r.stats.shadowMaps == 0);
        CHECK(shadowDepth(r) > 0.5f);
    }
    // "on": maps in REYES, rays in the ray tracer; both shadow.
    FrameResult maps = test::renderRib(shadowScene("on")), rays = trace(shadowScene("on"));
    CHECK(maps.stats.shadowMaps == 1);
    CHECK(maps.stats.rays[int(RayKind::Shadow)] == 0);
    CHECK(rays.stats.shadowMaps == 0);
    CHECK(rays.stats.rays[int(RayKind::Shadow)] > 0);
    CHECK(shadowDepth(maps) < 0.05f);
    CHECK(shadowDepth(rays) < 0.05f);
    // "raytrace" in REYES: the hybrid, shadow rays from grid vertices instead of a map.
    FrameResult hybrid = test::renderRib(shadowScene("raytrace"));
    CHECK(hybrid.stats.shadowMaps == 0);
    CHECK(hybrid.stats.rays[int(RayKind::Shadow)] > 0);
    CHECK(hybrid.stats.rays[int(RayKind::Camera)] == 0);
    CHECK(shadowDepth(hybrid) < 0.05f);
}

TEST_CASE("Attribute \"reflection\" \"map\" [\"raytrace\"]: a REYES reflector traces instead") {
    std::string rib =
        "Format 64 64 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 60\n"
        "Translate 0 -1 5\nWorldBegin\nAttributeBegin\n"
        "Attribute \"reflection\" \"map\" [\"raytrace\"]\n"
        "Surface \"glossy\" \"Ka\" [0] \"Kd\" [0] \"Ks\" [0] \"Kr\" [1] \"roughness\" [0.0001] "
        "\"samples\" [4]\nPolygon \"P\" [-6 0 -6  6 0 -6  6 0 6  -6 0 6]\nAttributeEnd\n"
        "Surface \"constant\"\nTranslate 0 1 0\nSphere 0.3 -0.3 0.3 360\nWorldEnd\n";
    FrameResult r = test::renderRib(rib);
    CHECK(r.stats.reflectionMaps == 0);
    CHECK(r.stats.rays[int(RayKind::Reflection)] > 0);
    CHECK(r.stats.grids > 0);  // still REYES for what the camera sees
    float row = 32 + 32 * (2.0f / 5) / std::tan(radians(30));
    CHECK(r.film->pixel(32, int(row))[0] > 0.9f);
    CHECK(r.film->pixel(32, int(row) + 7)[0] < 0.05f);
}

TEST_CASE("ray traced: only what is called for (no time with a closed shutter, no lens)") {
    // A square with motion keys but a closed shutter is the square at the shutter's time.
    std::string keys =
        "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 20 0 5\nMotionEnd\n"
        "Polygon \"P\" [10 10 0  20 10 0  20 20 0  10 20 0]\nWorldEnd\n";
    std::string still =
        "Translate 0 0 5\nPolygon \"P\" [10 10 0  20 10 0  20 20 0  10 20 0]\n"
        "WorldEnd\n";
    std::string head =
        test::orthoHeader(48, 32, 3) + "Shutter 0 0\nWorldBegin\nSurface \"constant\"\n";
    FrameResult a = trace(head + keys), b = trace(head + still);
    size_t n = size_t(a.film->width()) * a.film->height() * a.film->floatsPerPixel();
    CHECK(std::memcmp(a.film->pixel(0, 0), b.film->pixel(0, 0), n * sizeof(float)) == 0);
    CHECK(!a.stats.cameraMotion);
    CHECK(a.stats.motionPrimitives == 0);
}

TEST_CASE("ray traced: a sequence keeps its static geometry from frame to frame") {
    // Two frames: the ground and a ball still, another ball moving between them.
    auto frame = [](float x) {
        std::ostringstream o;
        o << "FrameBegin 1\nFormat 32 24 1\nPixelSamples 1 1\nProjection \"perspective\"\n"
             "Translate 0 0 6\nWorldBegin\nSphere 1 -1 1 360\nPatch \"bicubic\" \"P\" [-3 -1 -3 "
             "-1 -1 -3 1 -1 -3 3 -1 -3 -3 -1 -1 -1 0 -1 1 0 -1 3 -1 -1 -3 -1 1 -1 0 1 1 0 1 3 -1 "
             "1 -3 -1 3 -1 -1 3 1 -1 3 3 -1 3]\n"
             "Translate "
          << x << " 1 0\nSphere 0.3 -0.3 0.3 360\nWorldEnd\nFrameEnd\n";
        return o.str();
    };
    Diagnostics quiet;
    GeometryCache cache;
    RenderSettings settings;
    settings.summary = false;
    settings.hider = RT;
    settings.geometryCache = &cache;
    auto a = test::parseScenes(frame(-1), &quiet), b = test::parseScenes(frame(1), &quiet),
         c = test::parseScenes(frame(1), &quiet);
    // A frame that traces no rays starts no Embree device.
    RenderSettings reyes = settings;
    reyes.hider = HiderKind::Hidden;
    renderFrame(*a[0], reyes, quiet);
    CHECK_FALSE(cache.deviceStarted());
    FrameStats first = renderFrame(*a[0], settings, quiet).stats;
    CHECK(cache.deviceStarted());
    CHECK(first.rayGeometriesReused == 0);
    cache.nextFrame();
    // The small ball moved between the frames: the sphere and the patch are kept, it is not.
    FrameResult second = renderFrame(*b[0], settings, quiet);
    CHECK(second.stats.rayGeometriesReused == 2);
    cache.nextFrame();
    FrameResult third = renderFrame(*c[0], settings, quiet);
    CHECK(third.stats.rayGeometriesReused == 3);
    CHECK(third.stats.rayTriangles == second.stats.rayTriangles);
    // And the kept geometry renders the same image as geometry built afresh.
    Diagnostics q2;
    RenderSettings fresh = settings;
    fresh.geometryCache = nullptr;
    FrameResult rebuilt = renderFrame(*c[0], fresh, q2);
    size_t count = size_t(32) * 24 * rebuilt.film->floatsPerPixel();
    CHECK(std::memcmp(rebuilt.film->pixel(0, 0), third.film->pixel(0, 0), count * sizeof(float)) ==
          0);
}

TEST_CASE("transparency, matte and midpoint depth composite alike in both hiders") {
    // A half-opaque green card in front of an opaque red one, a matte card over the left half,
    // and a blue card hidden behind everything.
    std::string rib = test::orthoHeader(8, 8, 2) +
                      "Display \"z.tif\" \"zfile\" \"z\"\nHider \"hidden\" \"depthfilter\" "
                      "\"midpoint\"\nWorldBegin\nSurface \"constant\"\n"
                      "AttributeBegin\nColor [1 0 0]\nPolygon \"P\" [0 0 5  8 0 5  8 8 5  0 8 5]\n"
                      "AttributeEnd\nAttributeBegin\nColor [0 1 0]\nOpacity [0.5 0.5 0.5]\n"
                      "Polygon \"P\" [0 0 2  8 0 2  8 8 2  0 8 2]\nAttributeEnd\n"
                      "AttributeBegin\nColor [0 0 1]\nPolygon \"P\" [0 0 9  8 0 9  8 8 9  0 8 9]\n"
                      "AttributeEnd\nAttributeBegin\nMatte 1\n"
                      "Polygon \"P\" [0 0 1  2 0 1  2 8 1  0 8 1]\nAttributeEnd\nWorldEnd\n";
    for (HiderKind h : test::bothHiders) {
        INFO(test::hiderName(h));
        FrameResult r = test::renderRib(rib, 2, 0, h);
        const float *right = r.film->pixel(6, 4), *left = r.film->pixel(0, 4);
        CHECK(right[0] == Approx(0.5f));  // red through half-opaque green
        CHECK(right[1] == Approx(0.5f));
        CHECK(right[2] == 0);  // the blue card is hidden
        CHECK(right[3] == Approx(1));
        CHECK(right[4] == Approx(7));  // midpoint of the red (5) and blue (9) cards
        CHECK(left[3] == 0);           // the matte card: no alpha, no colour
        CHECK(left[0] == 0);
    }
}

TEST_CASE("CropWindow and the clipping planes hold in both hiders") {
    std::string crop = test::orthoHeader(40, 20, 2) +
                       "CropWindow 0.25 0.75 0.5 1\nWorldBegin\nSurface \"constant\"\n"
                       "Polygon \"P\" [-10 -10 1 50 -10 1 50 30 1 -10 30 1]\nWorldEnd\n";
    // Three cards at depths 1, 5 and 20 over thirds of the frame; Clipping 2 10 keeps the
    // middle one only.
    std::string clip = test::orthoHeader(30, 10, 2) +
                       "Clipping 2 10\nWorldBegin\nSurface \"constant\"\n"
                       "Polygon \"P\" [0 0 1  10 0 1  10 10 1  0 10 1]\n"
                       "Polygon \"P\" [10 0 5  20 0 5  20 10 5  10 10 5]\n"
                       "Polygon \"P\" [20 0 20  30 0 20  30 10 20  20 10 20]\nWorldEnd\n";
    for (HiderKind h : test::bothHiders) {
        INFO(test::hiderName(h));
        FrameResult r = test::renderRib(crop, 2, 0, h);
        int wrong = 0;
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 40; ++x) {
                bool in = x >= 10 && x < 30 && y >= 10;
                wrong += r.film->pixel(x, y)[3] != (in ? 1.0f : 0.0f);
            }
        CHECK(wrong == 0);
        FrameResult c = test::renderRib(clip, 2, 0, h);
        CHECK(c.film->pixel(5, 5)[3] == 0);
        CHECK(c.film->pixel(15, 5)[3] == 1);
        CHECK(c.film->pixel(25, 5)[3] == 0);
    }
}

TEST_CASE("ray traced: a moving camera blurs like the world moving the other way") {
    // The camera moves 20 units left: the square moves 20 right on screen, as if it moved.
    std::string square = "Polygon \"P\" [10 10 0  20 10 0  20 20 0  10 20 0]\nWorldEnd\n";
    std::string head = test::orthoHeader(48, 32, 6) + "Shutter 0 1\n";
    FrameResult camera = trace(head +
                               "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 20 0 5\n"
                               "MotionEnd\nWorldBegin\nSurface \"constant\"\n" +
                               square);
    FrameResult object = trace(head +
                               "WorldBegin\nSurface \"constant\"\nMotionBegin [0 1]\n"
                               "Translate 0 0 5\nTranslate 20 0 5\nMotionEnd\n" +
                               square);
    CHECK(camera.stats.cameraMotion);
    std::vector<double> a = test::filmProfile(*camera.film, 3, 0),
                        b = test::filmProfile(*object.film, 3, 0);
    for (int x = 0; x < 48; ++x) CHECK(a[x] == Approx(b[x]).margin(0.05));
    CHECK(test::channelSum(*camera.film, 3) == Approx(100).epsilon(0.01));
}

TEST_CASE("ray traced: keys off any even spacing stay exact (the time steps hold every key)") {
    // Still until 0.3, then the edge moves 30 by 1: coverage 0.3 + 0.7 (cx - 16) / 30.
    FrameResult r = trace(movingEdge(
        "MotionBegin [0 0.3 1]\nTranslate 0 0 5\nTranslate 0 0 5\nTranslate 30 0 5\nMotionEnd\n",
        8));
    std::vector<double> col = test::filmProfile(*r.film, 3, 0);
    double worst = 0;
    for (int x = 0; x < 64; ++x) {
        double cx = x + 0.5;
        double expected = cx < 16 ? 0 : std::min(1.0, 0.3 + 0.7 * (cx - 16) / 30);
        worst = std::max(worst, std::abs(col[x] - expected));
    }
    CHECK(worst < 0.05);
}

TEST_CASE("REYES with ray-traced shadows: a grid vertex's shadow rays spread over the shutter") {
    // A bar 0.2 wide at height 1 sweeps x from 0 to 1 under light from above; an orthographic
    // camera below it looks down at the floor. Each floor point is covered for 0.2 of the
    // shutter, so it keeps 0.8 of the light on average, as the time-sampled map gives.
    std::string rib =
        "Format 50 20 1\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nShutter 0 1\n"
        "Projection \"orthographic\"\nScreenWindow -0.5 1.5 -0.4 0.4\n"
        "Rotate -90 1 0 0\nTranslate 0 -0.5 0\nWorldBegin\nAttributeBegin\n"
        "Attribute \"light\" \"shadows\" [\"raytrace\"]\n"
        "LightSource \"distantlight\" 1 \"from\" [0 1 0] \"to\" [0 0 0]\nAttributeEnd\n"
        "Illuminate 1 1\nSurface \"matte\" \"Ka\" [0]\nShadingRate 0.25\n"
        "Polygon \"P\" [-2 0 -2  2 0 -2  2 0 2  -2 0 2]\n"
        "AttributeBegin\nIlluminate 1 0\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\n"
        "MotionEnd\nPolygon \"P\" [-0.1 1 -1  0.1 1 -1  0.1 1 1  -0.1 1 "
        "1]\nAttributeEnd\nWorldEnd\n";
    FrameResult r = test::renderRib(rib);
    CHECK(r.stats.rays[int(RayKind::Shadow)] > 0);
    std::vector<double> col = test::filmProfile(*r.film, 0, 0);
    double sum = 0;
    int n = 0;
    for (int c = 0; c < 50; ++c) {
        double x = -0.5 + (c + 0.5) / 25;
        if (x < -0.3 || x > 1.3) CHECK(col[c] == Approx(1).margin(0.01));
        if (x > 0.2 && x < 0.8) {
            // (Not one position of the bar, 0 or 1; each vertex's one ray has its own time.)
            CHECK(col[c] == Approx(0.8).margin(0.2));
            sum += col[c], ++n;
        }
    }
    CHECK(sum / n == Approx(0.8).margin(0.03));
}

TEST_CASE("REYES with ray-traced shadows: a curved patch does not shadow itself") {
    // Grid vertices lie on the exact surface, which the tessellation the rays meet may pass just
    // above; the rays leave from a little above it. Nothing blocks the light here, so the
    // shadowed render equals the unshadowed one.
    auto rib = [](bool shadows) {
        return std::string(
                   "Format 96 64 1\nPixelSamples 2 2\nProjection \"perspective\" "
                   "\"fov\" 40\nTranslate -1.5 -1.3 5\nWorldBegin\n") +
               (shadows ? "Attribute \"light\" \"shadows\" [\"raytrace\"]\n" : "") +
               "LightSource \"pointlight\" 1 \"from\" [3 3 -2] \"intensity\" 12\n"
               "LightSource \"distantlight\" 2 \"from\" [-4 6 -3] \"to\" [0 0 0]\n"
               "Surface \"plastic\"\nPatch \"bicubic\" \"P\" [0 0 0  1 0.8 0  2 0.8 0  3 0 0  "
               "0 0.8 0.3  1 2 0.3  2 2 0.3  3 0.8 0.3  0 1.6 0.6  1 2.4 0.6  2 2.4 0.6  3 1.6 "
               "0.6  0 2.4 0.9  1 2.6 0.9  2 2.6 0.9  3 2.4 0.9]\nWorldEnd\n";
    };
    FrameResult lit = test::renderRib(rib(false)), shadowed = test::renderRib(rib(true));
    CHECK(shadowed.stats.rays[int(RayKind::Shadow)] > 0);
    int dark = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x)
            dark += shadowed.film->pixel(x, y)[0] < 0.99f * lit.film->pixel(x, y)[0];
    CHECK(dark == 0);
}
