#include "renderer/film/filter.h"

#include <cmath>

#include "renderer/util/math.h"

namespace penumbra {

namespace {

float sinc(float x) {
    if (std::abs(x) < 1e-6f) return 1;
    return std::sin(Pi * x) / (Pi * x);
}

// Mitchell-Netravali with B = C = 1/3 on [-2, 2].
float mitchell1d(float x) {
    const float B = 1.0f / 3, C = 1.0f / 3;
    x = std::abs(x);
    if (x < 1)
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) /
               6;
    if (x < 2)
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
                (8 * B + 24 * C)) /
               6;
    return 0;
}

}  // namespace

bool isKnownFilter(const std::string &n) {
    return n == "box" || n == "triangle" || n == "catmull-rom" || n == "gaussian" || n == "sinc" ||
           n == "mitchell";
}

float evaluateFilter(const PixelFilterSpec &spec, float x, float y) {
    float hx = spec.xwidth / 2, hy = spec.ywidth / 2;
    if (std::abs(x) > hx || std::abs(y) > hy) return 0;
    const std::string &n = spec.name;
    if (n == "box") return 1;
    if (n == "triangle") return (1 - std::abs(x) / hx) * (1 - std::abs(y) / hy);
    if (n == "catmull-rom") {
        // RI's radial Catmull-Rom, its support [0, 2] scaled to the given widths.
        float r = std::sqrt((x / hx) * (x / hx) + (y / hy) * (y / hy)) * 2;
        if (r < 1) return 1.5f * r * r * r - 2.5f * r * r + 1;
        if (r < 2) return -0.5f * r * r * r + 2.5f * r * r - 4 * r + 2;
        return 0;
    }
    if (n == "sinc") return sinc(x) * sinc(y);
    if (n == "mitchell") return mitchell1d(2 * x / hx) * mitchell1d(2 * y / hy);
    // gaussian (also the fallback): RI's exp(-2 (x'^2 + y'^2)) with x' = 2x / xwidth.
    float xx = x / hx, yy = y / hy;
    return std::exp(-2 * (xx * xx + yy * yy));
}

FilterTable::FilterTable(const PixelFilterSpec &spec)
    : rx_(spec.xwidth / 2),
      ry_(spec.ywidth / 2),
      separable_(spec.name != "catmull-rom"),
      table_(Size * Size),
      tableX_(Size),
      tableY_(Size) {
    scaleX_ = Size / (2 * rx_);
    scaleY_ = Size / (2 * ry_);
    // Every RI filter but the radial Catmull-Rom is a product f(x) g(y), normalised at 0.
    for (int i = 0; i < Size; ++i) {
        tableX_[i] = evaluateFilter(spec, (i + 0.5f) / scaleX_ - rx_, 0);
        tableY_[i] = evaluateFilter(spec, 0, (i + 0.5f) / scaleY_ - ry_);
    }
    for (int j = 0; j < Size; ++j)
        for (int i = 0; i < Size; ++i) {
            float x = (i + 0.5f) / scaleX_ - rx_, y = (j + 0.5f) / scaleY_ - ry_;
            table_[j * Size + i] = evaluateFilter(spec, x, y);
        }
}

}  // namespace penumbra
