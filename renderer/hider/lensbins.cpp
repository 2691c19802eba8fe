#include "renderer/hider/lensbins.h"

#include "renderer/hider/coverage_simd.h"

namespace penumbra {

void LensBins::build(const SampleSet &S, const Bounds2f &bound, float wlo, float whi, float scaleX,
                     float scaleY, int first, int count) {
    const float sx = std::abs(scaleX), sy = std::abs(scaleY);
    wmid = 0.5f * (wlo + whi);
    // Lens offsets lie on the unit disk: no sample shifts by more than `reach` lens weights.
    const float reach = std::max(std::abs(wlo), std::abs(whi));
    const float extent = std::max({std::abs(bound.lo.x), std::abs(bound.hi.x), std::abs(bound.lo.y),
                                   std::abs(bound.hi.y)}) +
                         std::max(sx, sy) * reach;
    margin = 1e-2f + 1e-5f * extent;
    // Shifted positions that can fall on the bound, and the pixels whose samples can shift there
    // (the cells go no farther than those pixels reach).
    const float lx = sx * (whi - wlo) * 0.5f + margin, ly = sy * (whi - wlo) * 0.5f + margin;
    const float rx = sx * reach + margin, ry = sy * reach + margin;
    const float reachLoX = float(S.rect.x0) - rx - 1, reachHiX = float(S.rect.x1) + rx + 1;
    const float reachLoY = float(S.rect.y0) - ry - 1, reachHiY = float(S.rect.y1) + ry + 1;
    const int px0 = std::max(S.rect.x0, int(std::floor(bound.lo.x - lx - rx))),
              px1 = std::min(S.rect.x1 - 1, int(std::floor(bound.hi.x + lx + rx)));
    const int py0 = std::max(S.rect.y0, int(std::floor(bound.lo.y - ly - ry))),
              py1 = std::min(S.rect.y1 - 1, int(std::floor(bound.hi.y + ly + ry)));
    const size_t pixels = size_t(std::max(0, px1 - px0 + 1)) * size_t(std::max(0, py1 - py0 + 1));
    auto place = [&](int k) {
        perPixel = k;
        x0 = int(std::floor(std::max(bound.lo.x - lx, reachLoX) * float(k)));
        y0 = int(std::floor(std::max(bound.lo.y - ly, reachLoY) * float(k)));
        width =
            std::max(0, int(std::floor(std::min(bound.hi.x + lx, reachHiX) * float(k))) - x0 + 1);
        height =
            std::max(0, int(std::floor(std::min(bound.hi.y + ly, reachHiY) * float(k))) - y0 + 1);
    };
    // Half-pixel cells when a pixel holds enough samples to fill them (a micropolygon of about a
    // pixel then searches fewer samples), unless they would outnumber the samples (a wide circle
    // of confusion spreads a few pixels' samples over many cells). Scaling by two is exact, so
    // cells split no rounding.
    place(1);
    if (count >= 16 && size_t(width) * size_t(height) * 4 <= pixels * size_t(count)) place(2);
    const size_t cells = size_t(width) * size_t(height);
    // One count more than the cells': candidates that fall in none count there (cell `cells`),
    // so that neither pass branches on whether a sample lands.
    start.assign(cells + 2, 0);
    const int N = S.perPixel;
    const size_t candidates = cells ? pixels * size_t(count) : 0;
    // Each candidate's cell, counted per cell; then placed cell by cell. (Locals and raw pointers
    // throughout: a store through a uint32_t could alias the int members and the set's data.)
    const uint32_t none = uint32_t(cells);
    cell_.resize(candidates);
    uint32_t *const cellOf = cell_.data(), *const count_ = start.data() + 1;
    const float fx0 = float(x0), fy0 = float(y0), fw = float(width), fh = float(height), mid = wmid,
                k = float(perPixel);
    const uint32_t w = uint32_t(width);
    const float *const Sx = S.x.data(), *const Sy = S.y.data(), *const Su = S.lensU.data(),
                       *const Sv = S.lensV.data();
    // Whole batches of a pixel's samples, and cell indices that floats hold exactly.
    const bool lanes = count % int(SampleLanes) == 0 && cells < (size_t(1) << 24);
    size_t i = 0;
    for (int py = py0; py <= py1 && candidates; ++py)
        for (int px = px0; px <= px1; ++px, i += size_t(count)) {
            const size_t p = S.pixelIndex(px, py), s0 = p * N + size_t(first);
            if (!S.isActive(p)) continue;  // (the second pass skips it too)
            const float *xs = Sx + s0, *ys = Sy + s0, *us = Su + s0, *vs = Sv + s0;
            if (lanes) {
                // The scalar loop's operations, lanes at once; the cell index is exact in float.
                const auto outside = FloatBatch(float(none));
                for (int j = 0; j < count; j += int(SampleLanes)) {
                    const FloatBatch cx = xsimd::floor((FloatBatch::load_unaligned(xs + j) -
                                                        FloatBatch::load_unaligned(us + j) *
                                                            FloatBatch(scaleX) * FloatBatch(mid)) *
                                                       FloatBatch(k)) -
                                          FloatBatch(fx0),
                                     cy = xsimd::floor((FloatBatch::load_unaligned(ys + j) -
                                                        FloatBatch::load_unaligned(vs + j) *
                                                            FloatBatch(scaleY) * FloatBatch(mid)) *
                                                       FloatBatch(k)) -
                                          FloatBatch(fy0);
                    const auto in = (cx >= FloatBatch(0.0f)) & (cx < FloatBatch(fw)) &
                                    (cy >= FloatBatch(0.0f)) & (cy < FloatBatch(fh));
                    xsimd::to_int(xsimd::select(in, cy * FloatBatch(fw) + cx, outside))
                        .store_unaligned(reinterpret_cast<int32_t *>(cellOf + i + size_t(j)));
                }
                for (int j = 0; j < count; ++j) ++count_[cellOf[i + size_t(j)]];
                continue;
            }
            for (int j = 0; j < count; ++j) {
                const float cx = std::floor((xs[j] - us[j] * scaleX * mid) * k) - fx0,
                            cy = std::floor((ys[j] - vs[j] * scaleY * mid) * k) - fy0;
                const bool in = cx >= 0 && cx < fw && cy >= 0 && cy < fh;
                const uint32_t c = in ? uint32_t(cy) * w + uint32_t(cx) : none;
                cellOf[i + size_t(j)] = c;
                ++count_[c];
            }
        }
    for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    const size_t n = cells ? start[cells] : 0;
    index.resize(n + Padding), pixel.resize(n + Padding);
    x.resize(n + Padding), y.resize(n + Padding), u.resize(n + Padding), v.resize(n + Padding);
    // Candidates in no cell are all written to the first slot of the padding (their cursor,
    // start[cells] = n, never moves).
    cursor_.assign(start.begin(), start.end() - 1);
    start.pop_back();
    uint32_t *const cursor = cursor_.data(), *const toIndex = index.data(),
                    *const toPixel = pixel.data();
    float *const toX = x.data(), *const toY = y.data(), *const toU = u.data(),
                 *const toV = v.data();
    i = 0;
    for (int py = py0; py <= py1 && candidates; ++py)
        for (int px = px0; px <= px1; ++px) {
            const size_t p = S.pixelIndex(px, py);
            if (!S.isActive(p)) {
                i += size_t(count);
                continue;
            }
            const uint32_t at0 = uint32_t(px - S.rect.x0) | uint32_t(py - S.rect.y0) << 16;
            for (size_t s = p * N + size_t(first), e = s + size_t(count); s < e; ++s, ++i) {
                const uint32_t c = cellOf[i], at = cursor[c];
                cursor[c] = at + (c != none);
                toIndex[at] = uint32_t(s), toPixel[at] = at0;
                toX[at] = Sx[s], toY[at] = Sy[s];
                toU[at] = Su[s] * scaleX, toV[at] = Sv[s] * scaleY;
            }
        }
    // (The padding is read, never used; its indices name sample 0, so that reading what they
    // name stays inside the set.)
    std::fill_n(index.begin() + std::ptrdiff_t(n), Padding, 0u);
}

}  // namespace penumbra
