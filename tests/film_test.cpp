#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "helpers.h"
#include "renderer/film/film.h"
#include "renderer/film/filter.h"
#include "renderer/util/random.h"

using namespace penumbra;

TEST_CASE(
    "every filter turns a full-frame constant object into exactly its colour, in both hiders") {
    for (HiderKind hider : test::bothHiders)
        for (const char *filter : {"box 1 1", "box 2 2", "triangle 2 2", "catmull-rom 4 4",
                                   "gaussian 2 2", "sinc 4 4", "mitchell 4 4", "gaussian 3 1"}) {
            INFO(filter << " " << test::hiderName(hider));
            std::string rib = test::orthoHeader(24, 16, 3, filter) +
                              "WorldBegin\nColor [0.25 0.5 0.75]\nSurface \"constant\"\n"
                              "Polygon \"P\" [-10 -10 1  40 -10 1  40 40 1  -10 40 1]\nWorldEnd\n";
            FrameResult r = test::renderRib(rib, 2, 0, hider);
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 24; ++x) {
                    const float *p = r.film->pixel(x, y);
                    REQUIRE(p[0] == Approx(0.25f).epsilon(1e-5));
                    REQUIRE(p[1] == Approx(0.5f).epsilon(1e-5));
                    REQUIRE(p[2] == Approx(0.75f).epsilon(1e-5));
                    REQUIRE(p[3] == Approx(1).epsilon(1e-5));
                    REQUIRE(p[4] == Approx(1).epsilon(1e-5));
                }
        }
}

TEST_CASE("filters have their RI shapes") {
    PixelFilterSpec g{"gaussian", 2, 2};
    CHECK(evaluateFilter(g, 0, 0) == 1);
    CHECK(evaluateFilter(g, 0.5f, 0) == Approx(std::exp(-2 * 0.25f)));
    CHECK(evaluateFilter(g, 1.01f, 0) == 0);
    PixelFilterSpec t{"triangle", 2, 2};
    CHECK(evaluateFilter(t, 0.5f, 0.5f) == Approx(0.25f));
    PixelFilterSpec m{"mitchell", 4, 4};
    CHECK(evaluateFilter(m, 0, 0) == Approx(16.0f / 18 * 16.0f / 18));  // ((6 - 2B)/6)^2, B = 1/3
    PixelFilterSpec c{"catmull-rom", 4, 4};
    CHECK(evaluateFilter(c, 1, 0) == Approx(0).margin(1e-6));
    CHECK(evaluateFilter(c, 0, 0) == 1);
}

namespace {

// RMS error, against the analytic profile, of a square moving 40 pixels to the right (from
// x = 20 to 60, 40 wide, rows 10 to 54) seen through `filter` at 4 x 4 samples.
double movingSquareNoise(const std::string &filter) {
    std::istringstream f(filter);
    PixelFilterSpec spec;
    f >> spec.name >> spec.xwidth >> spec.ywidth;
    std::string rib = test::orthoHeader(128, 64, 4, filter) +
                      "Shutter 0 1\nWorldBegin\nSurface \"constant\"\nMotionBegin [0 1]\n"
                      "Translate 20 0 5\nTranslate 60 0 5\nMotionEnd\n"
                      "Polygon \"P\" [0 10 0  40 10 0  40 54 0  0 54 0]\nWorldEnd\n";
    FrameResult r = test::renderRib(rib);
    // The fraction of the shutter during which column x is covered, filtered along x (the
    // rows are wholly inside the square, so the filter's y part cancels).
    auto covered = [](double x) {
        return std::max(0.0, std::min(1.0, (x - 20) / 40) - std::max(0.0, (x - 60) / 40));
    };
    double sum = 0;
    int n = 0;
    for (int px = 22; px < 98; ++px) {
        double num = 0, den = 0;
        for (int k = 0; k < 2000; ++k) {
            double dx = (k + 0.5) / 2000 * spec.xwidth - spec.xwidth / 2;
            double w = evaluateFilter(spec, float(dx), 0);
            num += w * covered(px + 0.5 + dx);
            den += w;
        }
        for (int py = 16; py < 48; ++py) {
            double e = r.film->pixel(px, py)[3] - num / den;
            sum += e * e;
            ++n;
        }
    }
    return std::sqrt(sum / n);
}

}  // namespace

TEST_CASE("motion-blur noise falls as the filter takes in more samples, for every filter shape") {
    // A filter wider than a pixel takes parts of its neighbours' samples: those parts must hold
    // times spread over the shutter too, or wider is noisier (box 2 was 0.036 against box 1's
    // 0.027 when each pixel's times were shuffled on their own).
    for (const char *family : {"box", "gaussian", "catmull-rom"}) {
        int first = std::string(family) == "catmull-rom" ? 2 : 1;
        double previous = 1e9;
        for (int width = first; width <= first + 2; ++width) {
            std::string filter =
                std::string(family) + " " + std::to_string(width) + " " + std::to_string(width);
            double noise = movingSquareNoise(filter);
            INFO(filter << ": rms " << noise);
            CHECK(noise < 0.85 * previous);
            previous = noise;
        }
    }
}

TEST_CASE("a bucket's samples splat to the bit as one sample at a time would, for every filter") {
    // Film::addSamples finds a narrow filter's pixels and factors a batch of samples at a time;
    // here each pixel sums its samples one by one, in order, by FilterTable's own weights.
    // Two pixels wide or less, wider, and the radial (not separable) Catmull-Rom, 2 wide too.
    for (const char *name : {"gaussian 2 2", "box 1 1", "triangle 2 1", "gaussian 3 3", "sinc 4 4",
                             "catmull-rom 4 4", "catmull-rom 2 2"}) {
        INFO(name);
        PixelFilterSpec spec;
        std::istringstream(name) >> spec.name >> spec.xwidth >> spec.ywidth;
        const FilterTable filter(spec);
        Film film(13, 11, spec, ChannelLayout{});
        const PixelRect pixels{5, 3, 13, 11};  // a bucket at the film's right and bottom edges
        const PixelRect rect = film.sampleRect(pixels);
        SampleSet S;
        SampleResults R;
        std::vector<float> weights;
        Rng rng(7);
        // Seven samples a pixel: the batches of four end with a partial one.
        const size_t n = size_t(rect.width()) * rect.height() * 7;
        R.reset(n, 0);
        for (size_t s = 0; s < n; ++s) {
            S.x.push_back(float(rect.x0) + rng.uniform() * float(rect.width()));
            S.y.push_back(float(rect.y0) + rng.uniform() * float(rect.height()));
            for (int c = 0; c < 3; ++c) R.color[3 * s + size_t(c)] = rng.uniform();
            R.alpha[s] = rng.uniform();
            R.depth[s] = s % 5 ? 1 + rng.uniform() : Infinity;
            weights.push_back(s % 3 ? rng.uniform() : 1.0f);
        }
        film.addSamples(S, R, pixels, weights.data());
        const float rx = filter.radiusX(), ry = filter.radiusY();
        for (int py = pixels.y0; py < pixels.y1; ++py)
            for (int px = pixels.x0; px < pixels.x1; ++px) {
                float sum[7] = {0, 0, 0, 0, 0, 0, 0};  // r g b a, weight, w z, depth weight
                for (size_t s = 0; s < n; ++s) {
                    const float sx = S.x[s], sy = S.y[s];
                    if (px < int(std::ceil(sx - rx - 0.5f)) ||
                        px > int(std::floor(sx + rx - 0.5f)) ||
                        py < int(std::ceil(sy - ry - 0.5f)) || py > int(std::floor(sy + ry - 0.5f)))
                        continue;
                    const float dx = sx - (float(px) + 0.5f), dy = sy - (float(py) + 0.5f);
                    const float f = filter.separable() ? filter.weightX(dx) * filter.weightY(dy)
                                                       : filter.weight(dx, dy);
                    const float w = weights[s] * f;
                    if (w == 0) continue;
                    const bool seen = !std::isinf(R.depth[s]);
                    const float c[7] = {
                        R.color[3 * s], R.color[3 * s + 1],       R.color[3 * s + 2], R.alpha[s],
                        1.0f,           seen ? R.depth[s] : 0.0f, seen ? 1.0f : 0.0f};
                    for (int k = 0; k < 7; ++k) sum[k] += w * c[k];
                }
                const float inv = sum[4] != 0 ? 1 / sum[4] : 0;
                const float *p = film.pixel(px, py);
                INFO("pixel " << px << " " << py);
                for (int k = 0; k < 4; ++k) REQUIRE(p[k] == sum[k] * inv);
                REQUIRE(p[4] == (sum[6] != 0 ? sum[5] / sum[6] : Infinity));
            }
    }
}

TEST_CASE("a film leaves the pixels its buckets fill to them, and starts the others empty") {
    // An output variable, so every float of a pixel is checked; buckets cover the filled rect.
    ChannelLayout layout;
    layout.aovs.push_back({"v", 2, 0});
    layout.aovFloats = 2;
    const PixelRect filled{3, 2, 9, 7};
    Film film(11, 9, PixelFilterSpec{"box", 1, 1}, layout, filled);
    auto inside = [&](int x, int y) {
        return x >= filled.x0 && x < filled.x1 && y >= filled.y0 && y < filled.y1;
    };
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 11; ++x) {
            if (inside(x, y)) continue;
            const float *p = film.pixel(x, y);
            INFO(x << " " << y);
            CHECK((p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 0 && p[5] == 0 && p[6] == 0));
            CHECK(std::isinf(p[4]));
        }
    // Two buckets of the filled rect, one sample per pixel (the box filter reaches its own pixel
    // only), half of them empty: addSamples sets every float of every pixel it is given.
    for (const PixelRect &bucket : {PixelRect{3, 2, 9, 4}, PixelRect{3, 4, 9, 7}}) {
        SampleSet S;
        SampleResults R;
        R.reset(size_t(bucket.width()) * bucket.height(), 2);
        size_t s = 0;
        for (int y = bucket.y0; y < bucket.y1; ++y)
            for (int x = bucket.x0; x < bucket.x1; ++x, ++s) {
                S.x.push_back(float(x) + 0.5f), S.y.push_back(float(y) + 0.5f);
                const bool hit = (x + y) % 2 == 0;
                for (int c = 0; c < 3; ++c) R.color[3 * s + size_t(c)] = hit ? 0.5f : 0;
                R.alpha[s] = hit ? 1 : 0;
                R.depth[s] = hit ? 2 : Infinity;
                R.values[2 * s] = R.values[2 * s + 1] = hit ? 3 : 0;
            }
        film.addSamples(S, R, bucket);
    }
    for (int y = filled.y0; y < filled.y1; ++y)
        for (int x = filled.x0; x < filled.x1; ++x) {
            const float *p = film.pixel(x, y);
            const bool hit = (x + y) % 2 == 0;
            INFO(x << " " << y);
            CHECK(p[0] == (hit ? 0.5f : 0));
            CHECK(p[3] == (hit ? 1 : 0));
            CHECK((hit ? p[4] == 2 : std::isinf(p[4])));
            CHECK(p[6] == (hit ? 3 : 0));
        }
}
