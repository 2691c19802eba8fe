// RenderMan pixel filters (box, triangle, catmull-rom, gaussian, sinc, mitchell), tabulated.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/options.h"

namespace penumbra {

bool isKnownFilter(const std::string &name);
// The filter's value at offset (x, y) pixels from the pixel centre, within its widths.
float evaluateFilter(const PixelFilterSpec &spec, float x, float y);

// A table of filter weights over the filter's support, so the film pays no exp() per sample.
class FilterTable {
  public:
    explicit FilterTable(const PixelFilterSpec &spec);
    float radiusX() const { return rx_; }
    float radiusY() const { return ry_; }
    float weight(float dx, float dy) const {
        float fx = (dx + rx_) * scaleX_, fy = (dy + ry_) * scaleY_;
        if (!(fx >= 0 && fy >= 0 && fx < Size && fy < Size)) return 0;
        if (separable_) return tableX_[int(fx)] * tableY_[int(fy)];
        return table_[int(fy) * Size + int(fx)];
    }
    // A separable filter's factors: weight(dx, dy) == weightX(dx) * weightY(dy), to the bit.
    bool separable() const { return separable_; }
    float weightX(float dx) const {
        float fx = (dx + rx_) * scaleX_;
        return fx >= 0 && fx < Size ? tableX_[int(fx)] : 0;
    }
    float weightY(float dy) const {
        float fy = (dy + ry_) * scaleY_;
        return fy >= 0 && fy < Size ? tableY_[int(fy)] : 0;
    }
    static constexpr int MaxTaps = 16;  // pixels per row the factors are kept for
    // What weightX and weightY read, for lookups a batch at a time (Film::addSamples).
    struct Factors {
        const float *table;
        float radius, scale;
        int size;
    };
    Factors factorsX() const { return {tableX_.data(), rx_, scaleX_, Size}; }
    Factors factorsY() const { return {tableY_.data(), ry_, scaleY_, Size}; }

  private:
    static constexpr int Size = 64;
    float rx_, ry_, scaleX_, scaleY_;
    bool separable_;
    std::vector<float> table_, tableX_, tableY_;
};

}  // namespace penumbra
