// Adaptive sampling (PixelVariance): where the samples go, and the error they leave against the
// analytic profile of a defocused edge.
#include <catch2/catch.hpp>

#include <cmath>

#include "renderer/hider/testing.h"
#include "renderer/render/stats.h"
#include "renderer/scene/camera.h"
#include "tests/helpers.h"

using namespace penumbra;
using namespace penumbra::test;

namespace {

// A white half-plane x > 0 at depth 5, focused at 2: its edge at raster x = W/2 is blurred by a
// circle of confusion of radius cocRadius() pixels.
std::string edgeRib(const Scratch &scratch, const std::string &sampling, int w = 128, int h = 24) {
    return "Format " + std::to_string(w) + " " + std::to_string(h) +
           " 1\n"
           "PixelFilter \"box\" 1 1\n"
           "Projection \"perspective\" \"fov\" [20]\n"
           "DepthOfField 1 0.4 2\n"
           "Hider \"hidden\" \"string sampler\" \"sobol\"\n" +
           sampling + "\nDisplay \"" + scratch.path("edge.exr") +
           "\" \"file\" \"rgba\"\n"
           "Display \"+" +
           scratch.path("count.exr") +
           "\" \"file\" \"float samplecount\"\n"
           "WorldBegin\nSurface \"constant\"\n"
           "Polygon \"P\" [0 -10 5  10 -10 5  10 10 5  0 10 5]\nWorldEnd\n";
}

float cocRadius(const std::string &rib) {
    Diagnostics quiet;
    auto scenes = parseScenes(rib, &quiet);
    return std::abs(Camera::fromOptions(scenes[0]->options).cocRadiusX(5));
}

// The edge's coverage of pixel column x: the disk's cumulative profile averaged over the pixel.
double edgeCoverage(int x, double edge, double radius) {
    double sum = 0;
    const int steps = 256;
    for (int k = 0; k < steps; ++k) sum += diskCdf((x + (k + 0.5) / steps - edge) / radius);
    return sum / steps;
}

// RMS of the difference from the analytic coverage (red channel), over the pixels of the
// blurred band (where there is an error to make) or over all.
double edgeRmse(const Film &film, double radius, bool bandOnly = true) {
    double sq = 0, edge = film.width() / 2.0;
    int n = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (bandOnly && (x + 1 <= edge - radius || x >= edge + radius)) continue;
            double d = film.pixel(x, y)[0] - edgeCoverage(x, edge, radius);
            sq += d * d, ++n;
        }
    return std::sqrt(sq / n);
}

float sampleCount(const Film &film, int x, int y) {
    return film.pixel(x, y)[5 + film.layout().find("samplecount")->offset];
}

}  // namespace

TEST_CASE("a flat image takes only its PixelSamples") {
    Scratch scratch("adaptive-flat");
    std::string rib =
        "Format 48 32 1\nPixelSamples 4 4\nPixelVariance 1e-6\n"
        "Projection \"perspective\" \"fov\" [20]\nDepthOfField 2.8 0.05 2\n"
        "Display \"" +
        scratch.path("flat.exr") +
        "\" \"file\" \"rgba\"\n"
        "Display \"+" +
        scratch.path("count.exr") +
        "\" \"file\" \"float samplecount\"\n"
        "WorldBegin\nSurface \"constant\"\nColor [0.3 0.6 0.9]\n"
        "Polygon \"P\" [-10 -10 5  10 -10 5  10 10 5  -10 10 5]\nWorldEnd\n";
    for (HiderKind h : bothHiders) {
        INFO(hiderName(h));
        FrameResult r = renderRib(rib, 2, 0, h);
        CHECK(r.stats.samples == 48u * 32 * 16);
        REQUIRE(r.stats.adaptive.pixelsByBatches.size() == 16);
        CHECK(r.stats.adaptive.pixelsByBatches[0] == 48u * 32);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 48; ++x) REQUIRE(sampleCount(*r.film, x, y) == 16);
        CHECK(r.film->pixel(20, 20)[1] == Approx(0.6f));
        std::string json = statsJson({r.stats});
        CHECK(json.find("\"pixels_by_samples\": {\"16\": 1536}") != std::string::npos);
    }
}

TEST_CASE("a defocused edge takes more samples only in its blurred band") {
    Scratch scratch("adaptive-band");
    std::string rib = edgeRib(scratch, "PixelSamples 4 4\nPixelVariance 3.6e-5");
    float radius = cocRadius(rib);
    REQUIRE(radius > 4);
    REQUIRE(radius < 20);
    for (HiderKind h : bothHiders) {
        INFO(hiderName(h));
        FrameResult r = renderRib(rib, 2, 0, h);
        const Film &film = *r.film;
        double edge = film.width() / 2.0;
        int inside = 0, insideMore = 0;
        for (int y = 0; y < film.height(); ++y)
            for (int x = 0; x < film.width(); ++x) {
                float n = sampleCount(film, x, y);
                double d = std::min(std::abs(x - edge), std::abs(x + 1 - edge));
                // Beyond the band and its neighbours, the pixels agree: PixelSamples only.
                if (d > radius + 1) REQUIRE(n == 16);
                if (d < radius - 1) ++inside, insideMore += n > 16;
            }
        CHECK(insideMore > 0.9 * inside);
    }
}

TEST_CASE("adaptive sampling meets its error target against the analytic profile") {
    // PixelVariance 3.6e-5: a standard error of 0.006 per pixel. Uniform sampling at 16 x 16
    // leaves more error than that in the band, with more than four times the samples.
    Scratch scratch("adaptive-target");
    for (HiderKind h : bothHiders) {
        INFO(hiderName(h));
        std::string rib =
            edgeRib(scratch, "PixelSamples 4 4\nPixelVariance 3.6e-5\nHider \"" +
                                 std::string(hiderName(h)) + "\" \"int maxsamples\" [1024]");
        double radius = cocRadius(rib);
        FrameResult adaptive = renderRib(rib, 2, 0, h);
        FrameResult uniform = renderRib(edgeRib(scratch, "PixelSamples 16 16"), 2, 0, h);
        double band = edgeRmse(*adaptive.film, radius),
               all = edgeRmse(*adaptive.film, radius, false);
        double uniformBand = edgeRmse(*uniform.film, radius);
        INFO("band rmse " << band << " (uniform " << uniformBand << "), image rmse " << all
                          << ", samples " << adaptive.stats.samples << " (uniform "
                          << uniform.stats.samples << ")");
        CHECK(band <= 0.006);
        CHECK(all <= 0.006);
        CHECK(uniformBand > band);
        CHECK(4 * adaptive.stats.samples <= uniform.stats.samples);
        // Reported: the estimate the sampler stopped on, within a factor of two of the truth
        // (it reads low, which is why the sampler stops at a quarter of the target variance).
        double estimated = adaptive.stats.adaptive.estimatedRmse;
        CHECK(estimated >= 0.5 * all);
        CHECK(estimated <= 2 * all);
    }
}

TEST_CASE("adaptive sampling is deterministic and independent of the thread count") {
    Scratch scratch("adaptive-threads");
    std::string rib = edgeRib(scratch, "PixelSamples 2 2\nPixelVariance 1e-4", 80, 20);
    for (HiderKind h : bothHiders) {
        INFO(hiderName(h));
        FrameResult a = renderRib(rib, 1, 3, h), b = renderRib(rib, 2, 3, h),
                    c = renderRib(rib, 2, 3, h);
        CHECK(a.stats.samples == b.stats.samples);
        CHECK(a.stats.samples > 80u * 20 * 4);
        bool same = true;
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 80; ++x)
                for (int k = 0; k < a.film->floatsPerPixel(); ++k)
                    same = same && a.film->pixel(x, y)[k] == b.film->pixel(x, y)[k] &&
                           b.film->pixel(x, y)[k] == c.film->pixel(x, y)[k];
        CHECK(same);
    }
}

TEST_CASE("adaptive sampling meets its error target on a moving edge") {
    // A half-plane whose edge moves from x = 24 to 40 over the shutter: pixel x's coverage is
    // the time average of the part of it right of the edge.
    auto rib = [](const std::string &sampling) {
        return orthoHeader(96, 16, 4) + sampling +
               "\nHider \"hidden\" \"string sampler\" \"sobol\" \"int maxsamples\" [1024]\n"
               "Shutter 0 1\nWorldBegin\nSurface \"constant\"\n"
               "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 16 0 5\nMotionEnd\n"
               "Polygon \"P\" [24 -10 0  1000 -10 0  1000 100 0  24 100 0]\nWorldEnd\n";
    };
    auto bandRmse = [](const Film &film) {
        double sq = 0;
        int n = 0;
        for (int x = 23; x < 41; ++x) {
            double expected = 0;
            for (int k = 0; k < 1000; ++k)
                expected += std::clamp(x + 1 - (24 + 16 * (k + 0.5) / 1000), 0.0, 1.0) / 1000;
            for (int y = 0; y < film.height(); ++y) {
                double d = film.pixel(x, y)[3] - expected;
                sq += d * d, ++n;
            }
        }
        return std::sqrt(sq / n);
    };
    for (HiderKind h : bothHiders) {
        INFO(hiderName(h));
        FrameResult adaptive = renderRib(rib("PixelVariance 3.6e-5"), 2, 0, h);
        FrameResult uniform = renderRib(rib("PixelSamples 16 16"), 2, 0, h);
        double band = bandRmse(*adaptive.film), uniformBand = bandRmse(*uniform.film);
        INFO("band rmse " << band << " (uniform " << uniformBand << "), samples "
                          << adaptive.stats.samples << " (uniform " << uniform.stats.samples
                          << ")");
        // The band is a sixth of the frame here, so the saving is smaller than on the
        // defocused edge: less error than uniform 16x16 with under half its samples.
        CHECK(band <= 0.006);
        CHECK(band <= uniformBand);
        CHECK(2 * adaptive.stats.samples <= uniform.stats.samples);
        CHECK(adaptive.stats.adaptive.pixelsByBatches[0] >= 96u * 16 * 3 / 4);  // outside it
    }
}
