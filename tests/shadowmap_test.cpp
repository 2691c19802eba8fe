// Shadow maps: percentage-closer filtering against a brute-force answer, bias, and the two
// failure cases (a missing map, a file that is not a shadow map).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <fstream>

#include "helpers.h"
#include "shading/shadowmap.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

// A 64x64 map seen straight down +z, screen = world x, y in [-1, 1]: an occluder at depth 1 on
// x < 0, nothing (depth 1000) on x >= 0.
ShadowMap halfOccluded() {
    std::vector<float> depth(64 * 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) depth[y * 64 + x] = x < 32 ? 1.0f : 1000.0f;
    return ShadowMap(64, 64, depth, Mat4(1.0), Mat4(1.0));
}

int run(const std::string &dir, const std::string &rib, std::string *err) {
    std::ofstream(fs::path(dir) / "in.rib") << rib;
    std::string cmd = "cd " + dir + " && " + PENUMBRA_BINARY + " in.rib 2> err.txt > /dev/null";
    int status = std::system(cmd.c_str());
    std::ifstream e(fs::path(dir) / "err.txt");
    err->assign(std::istreambuf_iterator<char>(e), {});
    return WEXITSTATUS(status);
}

float meanRed(const std::string &path, int x0, int y0, int w, int h) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec &spec = in->spec();
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
    double sum = 0;
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) sum += px[(size_t(y) * spec.width + x) * spec.nchannels];
    return float(sum / (w * h));
}

// A floor lit by a spotlight from above and the side; "LIGHT" is replaced by the light.
const std::string floorScene =
    "FrameBegin 1\nFormat 128 128 1\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nShadingRate 2\n"
    "Display \"light.z\" \"zfile\" \"z\"\nProjection \"perspective\" \"fov\" 70\n"
    // The light's camera: at (0, 4, -3) looking at the origin, 53.13 degrees down.
    "Rotate -53.1301 1 0 0\nTranslate 0 -4 3\nWorldBegin\nSurface \"null\"\n"
    "Polygon \"P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]\nWorldEnd\nFrameEnd\n"
    "MakeShadow \"light.z\" \"light.shad\"\n"
    "FrameBegin 2\nFormat 64 64 1\nPixelSamples 2 2\nDisplay \"out.exr\" \"openexr\" \"rgba\"\n"
    "Projection \"perspective\" \"fov\" 50\nTranslate 0 0 6\nRotate -45 1 0 0\nWorldBegin\n"
    "LIGHT\nSurface \"matte\"\nPolygon \"P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 "
    "5]\nWorldEnd\nFrameEnd\n";

std::string withLight(const std::string &light) {
    std::string s = floorScene;
    return s.replace(s.find("LIGHT"), 5, light);
}

}  // namespace

TEST_CASE("percentage-closer filtering matches a brute-force integral over the filter region") {
    ShadowMap map = halfOccluded();
    ShadowLookup lk;
    lk.samples = 256;
    lk.bias = 0.01f;
    lk.blur = 0.25f;  // a square of 16 texels plus the unit width: half-size 8.5 texels
    for (float x : {-0.6f, -0.2f, -0.1f, 0.0f, 0.05f, 0.15f, 0.5f}) {
        // Brute force: the fraction of the filter square over the occluded half (x < 32 texels).
        double centre = (x + 1) * 0.5 * 64, half = 8.5;
        double expected = std::clamp((32 - (centre - half)) / (2 * half), 0.0, 1.0);
        INFO("x " << x);
        CHECK(map.occlusion(Vec3(x, 0.1f, 5), lk) == Approx(expected).margin(0.05));
    }
    // Nearer than the occluder, behind the light, or off the map: lit.
    CHECK(map.occlusion(Vec3(-0.5f, 0, 0.5f), lk) == 0);
    CHECK(map.occlusion(Vec3(-0.5f, 0, -3), lk) == 0);
    CHECK(map.occlusion(Vec3(-3, 0, 5), lk) == 0);
    // The same point always gives the same answer (taps hashed from the point).
    CHECK(map.occlusion(Vec3(0.02f, 0.3f, 5), lk) == map.occlusion(Vec3(0.02f, 0.3f, 5), lk));
}

TEST_CASE("a flat floor does not shadow itself at the default bias") {
    const test::Scratch scratch("shadow");
    const fs::path &dir = scratch.dir;
    std::string err;
    const std::string spot = "\"from\" [0 4 -3] \"to\" [0 0 0] \"intensity\" 30 \"coneangle\" 0.9";
    REQUIRE(run(dir.string(), withLight("LightSource \"spotlight\" 1 " + spot), &err) == 0);
    fs::rename(dir / "out.exr", dir / "plain.exr");
    REQUIRE(
        run(dir.string(),
            withLight("LightSource \"shadowspot\" 1 " + spot + " \"shadowname\" \"light.shad\""),
            &err) == 0);
    float plain = meanRed((dir / "plain.exr").string(), 16, 16, 32, 32);
    float shadowed = meanRed((dir / "out.exr").string(), 16, 16, 32, 32);
    REQUIRE(plain > 0.05f);
    CHECK(shadowed == Approx(plain).epsilon(0.01));

    // A missing map: one warning, and the light is unshadowed.
    REQUIRE(
        run(dir.string(),
            withLight("LightSource \"shadowspot\" 1 " + spot + " \"shadowname\" \"nothing.shad\""),
            &err) == 0);
    CHECK(err.find("warning: cannot find shadow map \"nothing.shad\"") != std::string::npos);
    CHECK(meanRed((dir / "out.exr").string(), 16, 16, 32, 32) == Approx(plain).epsilon(0.01));

    // A file that is not a shadow map: a FILE:LINE error at the light.
    std::string tex = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/textures/checker.tif";
    std::string rib =
        withLight("LightSource \"shadowspot\" 1 " + spot + " \"shadowname\" \"" + tex + "\"");
    CHECK(run(dir.string(), rib, &err) == 1);
    CHECK(err.find("in.rib:24: error: \"" + tex + "\" is not a shadow map") != std::string::npos);
    // Nor is a rendered colour image, though it carries its camera's matrices.
    std::string colour = (dir / "out.exr").string();
    rib = withLight("LightSource \"shadowspot\" 1 " + spot + " \"shadowname\" \"" + colour + "\"");
    CHECK(run(dir.string(), rib, &err) == 1);
    CHECK(err.find("is not a shadow map: it is not one channel of float depth") !=
          std::string::npos);
}

TEST_CASE("a shadowed light declared before WorldBegin finds its map like one inside the world") {
    const test::Scratch scratch("shadow");
    const fs::path &dir = scratch.dir;
    std::string err;
    // The light's depth pass, with a square above the floor to cast a shadow.
    std::string pass = floorScene.substr(0, floorScene.find("FrameBegin 2"));
    pass.replace(pass.find("WorldEnd"), 0, "Polygon \"P\" [-1 1 -1  1 1 -1  1 1 1  -1 1 1]\n");
    REQUIRE(run(dir.string(), pass, &err) == 0);
    std::string map = (dir / "light.shad").string();
    const std::string camera =
        "Format 48 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 50\n";
    const std::string view = "Translate 0 0 6\nRotate -45 1 0 0\n";
    auto light = [&](const std::string &from, const std::string &to) {
        return "LightSource \"shadowspot\" 1 \"from\" [" + from + "] \"to\" [" + to +
               "] \"intensity\" 30 \"coneangle\" 0.9 \"shadowname\" \"" + map + "\"\n";
    };
    const std::string world =
        "Surface \"matte\"\nPolygon \"P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]\nWorldEnd\n";
    std::string inside = camera + view + "WorldBegin\n" + light("0 4 -3", "0 0 0") + world;
    // The same light before the camera transform: its points in camera space.
    Mat4 cameraFromWorld = test::parseScenes(inside)[0]->options.cameraFromWorld.matrices[0];
    auto cam = [&](Vec3 p) {
        Vec3 c = transformPoint(cameraFromWorld, p);
        char b[96];
        std::snprintf(b, sizeof b, "%.9g %.9g %.9g", c.x, c.y, c.z);
        return std::string(b);
    };
    std::string before = camera + light(cam(Vec3(0, 4, -3)), cam(Vec3(0, 0, 0))) + view +
                         "WorldBegin\nIlluminate 1 1\n" + world;
    FrameResult a = test::renderRib(inside), b = test::renderRib(before);
    double shadowed = 0, diff = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            diff =
                std::max(diff, double(std::abs(a.film->pixel(x, y)[0] - b.film->pixel(x, y)[0])));
            shadowed += a.film->pixel(x, y)[0] < 0.01f;
        }
    CHECK(shadowed > 20);  // the square's shadow is there
    CHECK(diff < 1e-4);
}
