// Shutter times are absolute and motion keys may lie anywhere: each frame sees exactly its own
// interval of the motion, so a sequence's blur streaks tile the path.
#include <catch2/catch.hpp>

#include <cmath>

#include "helpers.h"

using namespace penumbra;

namespace {

// A bar 4 pixels wide over all 8 rows; its left edge at x = 4 + 8 t, from keys at t = 0 and 4
// (one pair for the whole shot, unless `keys` says otherwise).
std::string barRib(float open, float close, const std::string &keys = "[0 4]", float x0 = 4,
                   float x1 = 36) {
    std::ostringstream o;
    o << test::orthoHeader(48, 8, 8) << "Shutter " << open << " " << close << "\n"
      << "WorldBegin\nSurface \"constant\"\nMotionBegin " << keys << "\nTranslate " << x0
      << " 0 5\nTranslate " << x1 << " 0 5\nMotionEnd\n"
      << "Polygon \"P\" [0 0 0  4 0 0  4 8 0  0 8 0]\nWorldEnd\n";
    return o.str();
}

// The fraction of [open, close] during which column px is covered, averaged over the column,
// for a left edge at a + b t.
double coverage(int px, double open, double close, double a, double b) {
    constexpr int steps = 4000;
    double sum = 0;
    for (int i = 0; i < steps; ++i) {
        double t = open + (close - open) * (i + 0.5) / steps, left = a + b * t;
        sum += std::max(0.0, std::min(px + 1.0, left + 4) - std::max(double(px), left));
    }
    return sum / steps;
}

std::vector<double> alphaRow(const FrameResult &r) { return test::filmProfile(*r.film, 3, 0); }

// The RMS error of a row of alpha against coverage(px, open, close, a, b); checks that the
// columns the bar never reaches stay empty.
double coverageError(const std::vector<double> &alpha, double open, double close, double a,
                     double b) {
    double se = 0;
    for (int px = 0; px < int(alpha.size()); ++px) {
        double want = coverage(px, open, close, a, b);
        se += (alpha[px] - want) * (alpha[px] - want);
        if (want == 0) CHECK(alpha[px] == 0);
    }
    return std::sqrt(se / double(alpha.size()));
}

// Renders with the hider of the section being run (both hiders see the same time).
FrameResult render(const std::string &rib, HiderKind hider) {
    return test::renderRib(rib, 2, 0, hider);
}

}  // namespace

TEST_CASE(
    "consecutive frames' streaks tile the path: no gap, no overlap, under a 360-degree "
    "shutter, in both hiders") {
    HiderKind hider = GENERATE(HiderKind::Hidden, HiderKind::RayTrace);
    INFO(test::hiderName(hider));
    std::vector<double> sum(48, 0.0);
    for (int f = 0; f < 4; ++f) {
        INFO("frame " << f);
        std::vector<double> a = alphaRow(render(barRib(float(f), float(f + 1)), hider));
        // Outside this frame's stretch of the path nothing is drawn at all.
        CHECK(coverageError(a, f, f + 1, 4, 8) < 0.02);
        for (int px = 0; px < 48; ++px) sum[px] += a[px];
    }
    // Every column inside the path is covered for 4 / 8 of a time unit, whichever frame saw it.
    for (int px = 8; px < 36; ++px) {
        INFO("column " << px);
        CHECK(sum[px] == Approx(0.5).margin(0.03));
    }
}

TEST_CASE(
    "an exporter's per-frame keys past the shutter: Shutter 12 12.5 over MotionBegin "
    "[12 13] shows half the step, in both hiders") {
    HiderKind hider = GENERATE(HiderKind::Hidden, HiderKind::RayTrace);
    INFO(test::hiderName(hider));
    // The edge goes from 4 to 12 over [12, 13]: 4 + 8 (t - 12).
    std::vector<double> a = alphaRow(render(barRib(12, 12.5f, "[12 13]", 4, 12), hider));
    CHECK(coverageError(a, 12, 12.5, 4 - 8 * 12, 8) < 0.02);
    // The bar's far edge reaches 12 at the close, not the 20 of the key at 13.
    CHECK(a[11] > 0.05);
    CHECK(a[12] == 0);
}

TEST_CASE(
    "a closed shutter inside a shot's keys shows the primitive where it is then, in both "
    "hiders") {
    HiderKind hider = GENERATE(HiderKind::Hidden, HiderKind::RayTrace);
    INFO(test::hiderName(hider));
    // Keys [0 100] carry the edge from 0 to 40; at t = 25 it is at 10 (not held at t = 0).
    std::vector<double> a = alphaRow(render(barRib(25, 25, "[0 100]", 0, 40), hider));
    for (int px = 0; px < 48; ++px) CHECK(a[px] == Approx(px >= 10 && px < 14 ? 1 : 0));
}

TEST_CASE(
    "a still scene under an open shutter renders the closed shutter's pixels to the bit, in "
    "both hiders") {
    HiderKind hider = GENERATE(HiderKind::Hidden, HiderKind::RayTrace);
    INFO(test::hiderName(hider));
    // A still scene's samples carry no times (nothing could use them), so nothing changes.
    auto scene = [](const std::string &shutter, const std::string &place) {
        return test::orthoHeader(40, 24, 4, "gaussian 2 2") + shutter +
               "WorldBegin\nSurface \"matte\"\nLightSource \"distantlight\" 1\n"
               "AttributeBegin\n" +
               place +
               "Sphere 7.2 -7.2 7.2 360\nAttributeEnd\n"
               "Polygon \"P\" [1.5 1.5 8  13.5 2.5 8  12 20.5 8]\nWorldEnd\n";
    };
    auto pixels = [](const FrameResult &r) {
        const Film &f = *r.film;
        std::vector<float> out;
        for (int y = 0; y < f.height(); ++y)
            for (int x = 0; x < f.width(); ++x)
                out.insert(out.end(), f.pixel(x, y), f.pixel(x, y) + f.floatsPerPixel());
        return out;
    };
    const std::string still = "Translate 20.3 11.7 6\n";
    const std::vector<float> closed = pixels(render(scene("Shutter 0 0\n", still), hider));
    CHECK(pixels(render(scene("Shutter 0 1\n", still), hider)) == closed);
    float sum = 0;
    for (float v : closed) sum += v;
    CHECK(sum > 100);  // the sphere and the polygon are there
    // The same shutter with the sphere moving: now the samples' times matter.
    const std::string moving =
        "MotionBegin [0 1]\nTranslate 20.3 11.7 6\nTranslate 24.3 11.7 6\nMotionEnd\n";
    CHECK(pixels(render(scene("Shutter 0 1\n", moving), hider)) != closed);
}

TEST_CASE("Shutter with open after close is a FILE:LINE error") {
    CHECK(test::parseErrorAt("Format 8 8 1\nShutter 2 1\nWorldBegin\nWorldEnd\n") == "test.rib:2");
}
