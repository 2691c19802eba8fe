// A grid's samples, binned once by where they look through the lens (a static grid's all of
// them, a moving grid's a pair of time strata at a time; with no lens, by where they lie), so
// that each of its micropolygons searches a pixel or two of bins instead of its whole circle of
// confusion or interval.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "renderer/sampling/samples.h"
#include "renderer/util/math.h"

namespace penumbra {

// A sample at raster x with lens offset u sees a static vertex of lens weight w (1/focaldistance
// - 1/z, as in HiderSettings) where x - u * lensScaleX * w lies on it. The bins hold the samples
// by that position at the grid's middle weight `wmid`: a micropolygon whose weights lie within
// d of wmid is seen only by samples binned within lensScale * d of its own bound.
struct LensBins {
    // Per binned sample, cell by cell (cells row by row, a pixel or half a pixel of the shifted
    // positions each): its index in the set, its pixel (x | y << 16, from the set's corner),
    // raster position and lens offset times lensScale. Padded past the end, so batches of lanes
    // may read on.
    std::vector<uint32_t> index, pixel;
    std::vector<float> x, y, u, v;
    std::vector<uint32_t> start;                // per cell, its first sample; one more, the end
    int x0 = 0, y0 = 0, width = 0, height = 0;  // the cells' corner and count, in cells
    int perPixel = 1;                           // cells per pixel along x and y
    float wmid = 0;
    float margin = 0;  // raster distance that covers rounding in the shifted positions

    static constexpr size_t Padding = 16;  // lanes a batch may read past a run
    // Whether a set's pixels fit the 16-bit halves of `pixel` (rows below 32768: the search
    // compares the packed pixels as signed 32-bit lanes).
    static bool fits(const SampleSet &S) {
        return S.rect.width() < 65536 && S.rect.height() < 32768;
    }

    // Bins samples first .. first + count - 1 of each pixel of S (active pixels) whose lens
    // offsets, at weights in [wlo, whi], can place them in `bound`.
    void build(const SampleSet &S, const Bounds2f &bound, float wlo, float whi, float scaleX,
               float scaleY, int first, int count);

    // visit(first, end) for each run of binned samples whose shifted position can lie in b grown
    // by (dx, dy) (plus the margin); runs are rows of cells.
    template <typename Visit>
    void forRuns(const Bounds2f &b, float dx, float dy, Visit &&visit) const {
        dx += margin, dy += margin;
        const float k = float(perPixel);
        const int cx0 = std::max(0, int(std::floor((b.lo.x - dx) * k)) - x0),
                  cx1 = std::min(width - 1, int(std::floor((b.hi.x + dx) * k)) - x0);
        const int cy0 = std::max(0, int(std::floor((b.lo.y - dy) * k)) - y0),
                  cy1 = std::min(height - 1, int(std::floor((b.hi.y + dy) * k)) - y0);
        if (cx0 > cx1) return;
        for (int cy = cy0; cy <= cy1; ++cy) {
            const size_t row = size_t(cy) * size_t(width);
            const uint32_t first = start[row + size_t(cx0)], end = start[row + size_t(cx1) + 1];
            if (first < end) visit(first, end);
        }
    }

    size_t bytes() const {
        return heapBytes(index) + heapBytes(pixel) + heapBytes(x) + heapBytes(y) + heapBytes(u) +
               heapBytes(v) + heapBytes(start) + heapBytes(cell_) + heapBytes(cursor_);
    }

  private:
    std::vector<uint32_t> cell_, cursor_;  // scratch of build()
};

}  // namespace penumbra
