// penumbra compare: each metric against a hand computation, FLIP against NVIDIA's reference
// implementation, and the command's exit codes, JSON and scene mode.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imagebuf.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "helpers.h"
#include "renderer/compare/flip.h"
#include "renderer/compare/metrics.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

CompareImage image(int w, int h, std::vector<float> rgb) {
    CompareImage i;
    i.width = w, i.height = h, i.channels = 3;
    i.rgb = std::move(rgb);
    return i;
}

std::string data(const std::string &name) {
    return std::string(PENUMBRA_SOURCE_DIR) + "/tests/data/flip/" + name;
}

using Run = test::CommandRun;

Run run(const std::string &args, const fs::path &dir) {
    return test::runPenumbra("compare " + args, dir);
}

void writeImage(const std::string &path, int w, int h, float value) {
    test::writeConstantImage(path, w, h, value);
}

}  // namespace

TEST_CASE("each compare metric matches a hand computation") {
    // Two pixels: the test is (0.5, 0.5, 0.5) and (1, 0, 0.25); the reference (0.25, 0.5, 0.5)
    // and (1, 0.5, 0.25). The errors over the six values: 0.25, 0, 0, 0, -0.5, 0.
    CompareImage test = image(2, 1, {0.5f, 0.5f, 0.5f, 1, 0, 0.25f}),
                 ref = image(2, 1, {0.25f, 0.5f, 0.5f, 1, 0.5f, 0.25f});
    CompareMetrics m = compareImages(test, ref);
    CHECK(m.rmse == Approx(std::sqrt((0.0625 + 0.25) / 6)));
    CHECK(m.psnr == Approx(20 * std::log10(1 / std::sqrt(0.3125 / 6))));
    CHECK(m.mae == Approx(0.75 / 6));
    CHECK(m.maxAbs == Approx(0.5));
    // Relative: 0.0625 / (0.0625 + 0.01) + 0.25 / (0.25 + 0.01), over six.
    CHECK(m.relmse == Approx((0.0625 / 0.0725 + 0.25 / 0.26) / 6));
    // SSIM of constant images (no variance): (2 a b + C1) / (a^2 + b^2 + C1) per channel.
    CompareImage a = image(16, 16, std::vector<float>(16 * 16 * 3, 0.5f)),
                 b = image(16, 16, std::vector<float>(16 * 16 * 3, 0.25f));
    CHECK(ssim(a, b) == Approx((2 * 0.125 + 1e-4) / (0.25 + 0.0625 + 1e-4)));
    CHECK(ssim(a, a) == Approx(1));
    // Identical images: no error of any kind.
    CompareMetrics same = compareImages(a, a);
    CHECK(same.rmse == 0);
    CHECK(same.flip == 0);
    CHECK(same.maxAbs == 0);
}

TEST_CASE("FLIP matches NVIDIA's reference implementation (flip-evaluator 1.7)") {
    // tools/flip_reference.py computed these with the reference (LDR FLIP at its default 67
    // pixels per degree; 8-bit images as sRGB, the EXR pair as linear values).
    struct Pair {
        const char *test, *reference;
        double flip;
    } pairs[] = {{"render_reyes.png", "render_raytrace.png", 0.0327571},
                 {"gradient_noisy.png", "gradient.png", 0.1068135},
                 {"edge_shifted.exr", "edge.exr", 0.0603888}};
    for (const Pair &p : pairs) {
        INFO(p.test);
        CompareImage t, r;
        std::string error;
        REQUIRE(readCompareImage(data(p.test), &t, &error));
        REQUIRE(readCompareImage(data(p.reference), &r, &error));
        CHECK(compareImages(t, r).flip == Approx(p.flip).epsilon(2e-4));
    }
    CHECK(FlipDefaultPPD == Approx(67.02f).epsilon(1e-3));
}

TEST_CASE("penumbra compare: JSON with exactly the metrics, --diff, --fail-above, exit codes") {
    test::Scratch dir("compare");
    writeImage(dir.path("a.tif"), 8, 8, 0.5f);
    writeImage(dir.path("b.tif"), 8, 8, 0.25f);
    writeImage(dir.path("small.tif"), 4, 8, 0.5f);
    Run r = run("a.tif b.tif --json --diff d.png", dir.dir);
    CHECK(r.status == 0);
    for (const char *key :
         {"\"rmse\"", "\"psnr\"", "\"relmse\"", "\"mae\"", "\"max_abs\"", "\"ssim\"", "\"flip\""})
        CHECK(r.out.find(key) != std::string::npos);
    CHECK(std::count(r.out.begin(), r.out.end(), ':') == 7);
    CHECK(r.out.find("\"rmse\": 0.25") != std::string::npos);
    CHECK(fs::exists(dir.path("d.png")));
    CHECK(run("a.tif b.tif --fail-above rmse=0.3", dir.dir).status == 0);
    Run fail = run("a.tif b.tif --fail-above rmse=0.01", dir.dir);
    CHECK(fail.status == 1);
    CHECK(fail.err.find("rmse") != std::string::npos);
    CHECK(run("a.tif b.tif --fail-above sharpness=1", dir.dir).status == 2);
    Run missing = run("a.tif nothere.tif", dir.dir);
    CHECK(missing.status == 1);
    CHECK(missing.err.find("nothere.tif: no such file") != std::string::npos);
    Run size = run("a.tif small.tif", dir.dir);
    CHECK(size.status == 1);
    CHECK(size.err.find("8x8") != std::string::npos);
    std::ofstream(dir.path("junk.tif")) << "not an image";
    Run junk = run("a.tif junk.tif", dir.dir);
    CHECK(junk.status == 1);
    CHECK(junk.err.find("junk.tif") != std::string::npos);
    CHECK(run("a.tif", dir.dir).status == 2);
}

TEST_CASE("penumbra compare FILE.rib renders both hiders and a reference, and reports them") {
    test::Scratch dir("compare-scene");
    std::ofstream(dir.path("s.rib"))
        << "Format 32 24 1\nPixelSamples 2 2\nDisplay \"s.exr\" \"openexr\" \"rgba\"\n"
           "Projection \"perspective\" \"fov\" 40\nTranslate 0 0 4\nWorldBegin\n"
           "LightSource \"distantlight\" 1\nSurface \"matte\"\nSphere 1 -1 1 360\nWorldEnd\n";
    Run r = run("s.rib --json", dir.dir);
    REQUIRE(r.status == 0);
    for (const char *f : {"s.reyes.exr", "s.raytrace.exr", "s.reference.exr", "s.reyes.diff.png",
                          "s.raytrace.diff.png"})
        CHECK(fs::exists(dir.path(f)));
    CHECK(r.out.find("\"method\": \"reyes\"") != std::string::npos);
    CHECK(r.out.find("\"method\": \"raytrace\"") != std::string::npos);
    OIIO::ImageBuf ref(dir.path("s.reference.exr"));
    CHECK(ref.spec().width == 32);
    CHECK(r.out.find("\"reference\": {\"image\": \"s.reference.exr\"") != std::string::npos);
    // The plain table names every method.
    Run t = run("s.rib", dir.dir);
    CHECK(t.status == 0);
    CHECK(t.out.find("reference") != std::string::npos);
    CHECK(run("missing.rib", dir.dir).status == 1);
}
