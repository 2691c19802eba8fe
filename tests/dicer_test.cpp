// Dicing, through the renderer: blur coarsens shading, never the outline.
#include <catch2/catch.hpp>

#include "helpers.h"

using namespace penumbra;

namespace {

// A constant white shape moving `travel` pixels along x under an orthographic unit-per-pixel
// view, at the default motionfactor.
FrameResult moving(const std::string &shape, float travel, int width = 400) {
    std::string rib = test::orthoHeader(width, 120, 4) + "Shutter 0 1\nWorldBegin\n" +
                      "MotionBegin [0 1]\nTranslate 60 60 5\nTranslate " +
                      std::to_string(60 + travel) + " 60 5\nMotionEnd\n" +
                      "Surface \"constant\"\n" + shape + "\nWorldEnd\n";
    return test::renderRib(rib);
}

}  // namespace

TEST_CASE("a fast-moving disk and sphere keep their blurred area within 0.5%") {
    // Motion coarsening once diced a disk 240 pixels fast into a 16-gon (2.6% short) and a fast
    // sphere into less (11%). The streaks lie inside the frame: alpha sums to the area.
    for (float travel : {45.0f, 240.0f}) {
        INFO("moving " << travel << " pixels");
        FrameResult disk = moving("Disk 0 40 360", travel);
        CHECK(test::channelSum(*disk.film, 3) == Approx(Pi * 40 * 40).epsilon(0.005));
        FrameResult sphere = moving("Sphere 30 -30 30 360", travel);
        CHECK(test::channelSum(*sphere.film, 3) == Approx(Pi * 30 * 30).epsilon(0.005));
        // Every piece lies within the buckets its primitive's bound, over the motion, reaches.
        CHECK(disk.stats.piecesClipped == 0);
        CHECK(sphere.stats.piecesClipped == 0);
        // Shading still coarsens with the blur: fewer points shaded than vertices diced.
        if (travel > 100) CHECK(sphere.stats.shadedPoints < sphere.stats.micropolygons);
    }
}

TEST_CASE("a moving lit sphere is shaded coarser without a seam where its pieces meet") {
    // Lit from above and blurred sideways, against the same frame without coarsening
    // (motionfactor 0, same samples): coarse shading may differ a little, smoothly. A seam
    // (pieces shaded at different coarseness, once seen at mid-height, flat-shaded in blocks)
    // is a step between neighbouring rows of that difference.
    auto render = [](const char *factor) {
        std::string rib = std::string(
                              "Format 200 160 1\nPixelSamples 10 10\nShutter 0 1\n"
                              "Projection \"perspective\" \"fov\" 40\nWorldBegin\n"
                              "LightSource \"distantlight\" 1 \"from\" [0 1 0] \"to\" "
                              "[0 0 0]\nMotionBegin [0 1]\nTranslate -0.4 0 6\n"
                              "Translate 0.4 0 6\nMotionEnd\n") +
                          factor +
                          "Surface \"matte\" \"Ka\" 0\nSphere 1.5 -1.5 1.5 360\nWorldEnd\n";
        return test::renderRib(rib);
    };
    FrameResult coarse = render(""), fine = render("GeometricApproximation \"motionfactor\" 0\n");
    CHECK(coarse.stats.shadedPoints * 2 < fine.stats.shadedPoints);
    // Row means over the middle columns, rows inside the sphere (it spans rows 25 to 135).
    std::vector<double> rows;
    for (int y = 50; y < 120; ++y) {
        double d = 0;
        for (int x = 70; x <= 130; ++x)
            d += coarse.film->pixel(x, y)[0] - fine.film->pixel(x, y)[0];
        rows.push_back(d / 61);
    }
    double worst = 0, step = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
        worst = std::max(worst, std::abs(rows[i]));
        if (i > 0) step = std::max(step, std::abs(rows[i] - rows[i - 1]));
    }
    CHECK(worst < 0.012);  // (0.0188 when coarse grids were diced coarse, shaded flat)
    CHECK(step < 0.003);   // (0.0040 then)
}

TEST_CASE("a primitive whose RI Bound lies outside the view is culled before it is diced") {
    auto render = [](const std::string &bound) {
        return test::renderRib(
                   "Format 32 32 1\nProjection \"perspective\" \"fov\" 40\n"
                   "Translate 0 0 5\nWorldBegin\n" +
                   bound + "Sphere 1 -1 1 360\nWorldEnd\n")
            .stats;
    };
    CHECK(render("").grids > 0);
    CHECK(render("Bound -1 1 -1 1 -1 1\n").grids == render("").grids);
    // The Bound is trusted, as RenderMan trusts it: one to the side, above or behind the eye
    // culls the sphere.
    CHECK(render("Bound 30 32 -1 1 -1 1\n").grids == 0);
    CHECK(render("Bound -1 1 -1 1 -10 -6\n").grids == 0);
    CHECK(render("Bound -1 1 30 32 -1 1\n").grids == 0);
}
