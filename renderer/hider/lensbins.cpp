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
    x0 = int(std::floor(std::max(bound.lo.x - lx, reachLoX)));
    y0 = int(std::floor(std::max(bound.lo.y - ly, reachLoY)));
    width = std::max(0, int(std::floor(std::min(bound.hi.x + lx, reachHiX))) - x0 + 1);
    height = std::max(0, int(std::floor(std::min(bound.hi.y + ly, reachHiY))) - y0 + 1);
    const int px0 = std::max(S.rect.x0, int(std::floor(bound.lo.x - lx - rx))),
              px1 = std::min(S.rect.x1 - 1, int(std::floor(bound.hi.x + lx + rx)));
    const int py0 = std::max(S.rect.y0, int(std::floor(bound.lo.y - ly - ry))),
              py1 = std::min(S.rect.y1 - 1, int(std::floor(bound.hi.y + ly + ry)));
    const size_t cells = size_t(width) * size_t(height);
    start.assign(cells + 1, 0);
    const int N = S.perPixel;
    const size_t pixelsX = size_t(std::max(0, px1 - px0 + 1)),
                 candidates = cells ? pixelsX * size_t(std::max(0, py1 - py0 + 1)) * count : 0;
    // Each candidate's cell (or none), counted per cell; then placed cell by cell. (Locals and
    // raw pointers throughout: a store through a uint32_t could alias the int members.)
    constexpr uint32_t None = ~0u;
    cell_.resize(candidates);
    uint32_t *const cellOf = cell_.data(), *const count_ = start.data() + 1;
    const float fx0 = float(x0), fy0 = float(y0), fw = float(width), fh = float(height), mid = wmid;
    const uint32_t w = uint32_t(width);
    // Whole batches of a pixel's samples, and cell indices that floats hold exactly.
    const bool lanes = count % int(SampleLanes) == 0 && cells < (size_t(1) << 24);
    size_t i = 0;
    for (int py = py0; py <= py1 && candidates; ++py)
        for (int px = px0; px <= px1; ++px, i += size_t(count)) {
            const size_t p = S.pixelIndex(px, py), s0 = p * N + size_t(first);
            if (!S.isActive(p)) {
                std::fill_n(cellOf + i, count, None);
                continue;
            }
            const float *xs = &S.x[s0], *ys = &S.y[s0], *us = &S.lensU[s0], *vs = &S.lensV[s0];
            if (lanes) {
                // The scalar loop's operations, lanes at once; the cell index is exact in float.
                for (int k = 0; k < count; k += int(SampleLanes)) {
                    const FloatBatch cx = xsimd::floor(FloatBatch::load_unaligned(xs + k) -
                                                       FloatBatch::load_unaligned(us + k) *
                                                           FloatBatch(scaleX) * FloatBatch(mid)) -
                                          FloatBatch(fx0),
                                     cy = xsimd::floor(FloatBatch::load_unaligned(ys + k) -
                                                       FloatBatch::load_unaligned(vs + k) *
                                                           FloatBatch(scaleY) * FloatBatch(mid)) -
                                          FloatBatch(fy0);
                    const auto in = (cx >= FloatBatch(0.0f)) & (cx < FloatBatch(fw)) &
                                    (cy >= FloatBatch(0.0f)) & (cy < FloatBatch(fh));
                    // (-1 converts to None.)
                    xsimd::to_int(xsimd::select(in, cy * FloatBatch(fw) + cx, FloatBatch(-1.0f)))
                        .store_unaligned(reinterpret_cast<int32_t *>(cellOf + i + size_t(k)));
                }
                for (int k = 0; k < count; ++k)
                    if (const uint32_t c = cellOf[i + size_t(k)]; c != None) ++count_[c];
                continue;
            }
            for (int k = 0; k < count; ++k) {
                const float cx = std::floor(xs[k] - us[k] * scaleX * mid) - fx0,
                            cy = std::floor(ys[k] - vs[k] * scaleY * mid) - fy0;
                const bool in = cx >= 0 && cx < fw && cy >= 0 && cy < fh;
                const uint32_t c = in ? uint32_t(cy) * w + uint32_t(cx) : None;
                cellOf[i + size_t(k)] = c;
                if (in) ++count_[c];
            }
        }
    for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    const size_t n = cells ? start[cells] : 0;
    // (Resized, not refilled: the padding is read, never used; its indices name sample 0, so
    // that reading what they name stays inside the set.)
    index.resize(n + Padding), pixel.resize(n + Padding);
    std::fill_n(index.begin() + std::ptrdiff_t(n), Padding, 0u);
    x.resize(n + Padding), y.resize(n + Padding), u.resize(n + Padding), v.resize(n + Padding);
    cursor_.assign(start.begin(), start.end() - 1);
    uint32_t *const cursor = cursor_.data(), *const toIndex = index.data(),
                    *const toPixel = pixel.data();
    float *const toX = x.data(), *const toY = y.data(), *const toU = u.data(),
                 *const toV = v.data();
    i = 0;
    for (int py = py0; py <= py1 && candidates; ++py)
        for (int px = px0; px <= px1; ++px) {
            const size_t p = S.pixelIndex(px, py);
            const uint32_t at0 = uint32_t(px - S.rect.x0) | uint32_t(py - S.rect.y0) << 16;
            for (size_t s = p * N + size_t(first), e = s + size_t(count); s < e; ++s, ++i) {
                const uint32_t c = cellOf[i];
                if (c == None) continue;
                const uint32_t at = cursor[c]++;
                toIndex[at] = uint32_t(s), toPixel[at] = at0;
                toX[at] = S.x[s], toY[at] = S.y[s];
                toU[at] = S.lensU[s] * scaleX, toV[at] = S.lensV[s] * scaleY;
            }
        }
}

}  // namespace penumbra
