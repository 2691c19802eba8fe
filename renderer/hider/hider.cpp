#include "renderer/hider/hider.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "renderer/hider/composite.h"
#include "renderer/hider/coverage.h"
#include "renderer/hider/coverage_simd.h"
#include "renderer/util/keys.h"

namespace penumbra {

namespace {

// Lanes of samples at (x, y) inside the bound lo..hi shifted by their lens offsets (u, v, times
// the lens scale) at lens weights between wlo and whi.
inline __attribute__((always_inline)) FloatBatch::batch_bool_type insideShifted(
    const FloatBatch &x, const FloatBatch &y, const FloatBatch &u, const FloatBatch &v,
    const FloatBatch &loX, const FloatBatch &hiX, const FloatBatch &loY, const FloatBatch &hiY,
    const FloatBatch &wlo, const FloatBatch &whi) {
    return (x >= loX + xsimd::min(u * wlo, u * whi)) & (x <= hiX + xsimd::max(u * wlo, u * whi)) &
           (y >= loY + xsimd::min(v * wlo, v * whi)) & (y <= hiY + xsimd::max(v * wlo, v * whi));
}

}  // namespace

Hider::Hider(const HiderSettings &settings, const SampleSet &samples)
    : settings_(settings),
      samples_(samples),
      channels_(settings.channelCount),
      stride_(6 + settings.channelCount) {
    size_t n = samples.size();
    opaqueZ_.assign(n, Infinity);
    pixelMax_.assign(n / size_t(std::max(samples.perPixel, 1)), Infinity);
    pixelDirty_.assign(pixelMax_.size(), 0);
    if (settings.depthFilter == DepthFilter::Midpoint) secondZ_.assign(n, Infinity);
    opaqueValues_ = std::make_unique_for_overwrite<float[]>(n * size_t(stride_));
    opaqueMatte_.assign(n, 0);
    firstFragment_.assign(n, -1);
    scratch_.resize(stride_);
}

void Hider::store(size_t s, float z, const float *values, bool opaque, bool matte) {
    if (opaque) {
        if (z < opaqueZ_[s]) {
            pixelDirty_[s / size_t(samples_.perPixel)] = 1;
            if (!secondZ_.empty()) secondZ_[s] = opaqueZ_[s];
            opaqueZ_[s] = z;
            std::copy(values, values + stride_, &opaqueValues_[s * size_t(stride_)]);
            opaqueMatte_[s] = matte;
        } else if (!secondZ_.empty() && z < secondZ_[s]) {
            secondZ_[s] = z;
        }
        return;
    }
    if (z >= opaqueZ_[s]) return;
    Fragment f{z, firstFragment_[s], matte, fragmentValues_.size()};
    fragmentValues_.insert(fragmentValues_.end(), values, values + stride_);
    firstFragment_[s] = int(fragments_.size());
    fragments_.push_back(f);
}

float Hider::occlusionDepth(const Bounds2f &raster) {
    if (!(raster.lo.x <= raster.hi.x && raster.lo.y <= raster.hi.y)) return Infinity;
    const SampleSet &S = samples_;
    const int N = S.perPixel;
    int x0 = std::max(S.rect.x0, int(std::floor(raster.lo.x))),
        x1 = std::min(S.rect.x1 - 1, int(std::floor(raster.hi.x)));
    int y0 = std::max(S.rect.y0, int(std::floor(raster.lo.y))),
        y1 = std::min(S.rect.y1 - 1, int(std::floor(raster.hi.y)));
    // Outside the set's pixels the bound reaches no sample at all.
    if (x0 > x1 || y0 > y1) return -Infinity;
    // The farthest per pixel, found again only where a nearer surface came since.
    float farthest = -Infinity;
    for (int py = y0; py <= y1; ++py)
        for (int px = x0; px <= x1; ++px) {
            size_t p = S.pixelIndex(px, py);
            if (pixelDirty_[p]) {
                pixelMax_[p] =
                    *std::max_element(opaqueZ_.begin() + p * N, opaqueZ_.begin() + (p + 1) * N);
                pixelDirty_[p] = 0;
            }
            farthest = std::max(farthest, pixelMax_[p]);
            if (std::isinf(farthest)) return farthest;
        }
    return farthest;
}

template <bool Moving, bool Lens, bool Binned, bool ImageCopies>
void Hider::insertMicropolygon(const MicroGrid &g, int i, int j) {
    const int row = g.nu + 1;
    const int idx[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i, (j + 1) * row + i + 1};
    const int keys = int(g.keyTimes.size());
    const SampleSet &S = samples_;
    const int N = S.perPixel;

    // Moving grids from the renderer come with camera-space keys: positions are interpolated
    // there and projected per sample, which is exact (raster-space lerp is not, for motion in
    // depth), and lets a micropolygon cross the eye plane during the shutter.
    const bool cam = Moving && !g.cameraPositions.empty();
    const float eyeEps = settings_.projection.eyeEpsilon;
    // Raster position of vertex c between keys k and k1; false when it is behind the eye.
    auto at = [&](int c, int k, int k1, float f, Vec3 *out) __attribute__((always_inline)) {
        if (cam) {
            Vec3 p = lerp(g.cameraPositions[k][idx[c]], g.cameraPositions[k1][idx[c]], f);
            if (p.z < eyeEps) return false;
            *out = settings_.projection(p);
            return true;
        }
        *out = lerp(g.positions[k][idx[c]], g.positions[k1][idx[c]], f);
        return true;
    };

    // Bound over all keys.
    Bounds2f box;
    float zmin = Infinity, zmax = -Infinity;
    bool unbounded = false;
    for (int k = 0; k < (Moving ? keys : 1); ++k)
        for (int c = 0; c < 4; ++c) {
            Vec3 p;
            if (!at(c, k, k, 0, &p)) {
                unbounded = true;
                zmin = std::min(zmin, g.cameraPositions[k][idx[c]].z);
                zmax = std::max(zmax, g.cameraPositions[k][idx[c]].z);
                continue;
            }
            box.extend(Vec2(p.x, p.y));
            zmin = std::min(zmin, p.z);
            zmax = std::max(zmax, p.z);
        }
    if (zmax < settings_.nearClip || zmin > settings_.farClip) return;
    if (unbounded) {
        // Behind the eye at some key: its raster path has no bound; it may reach any sample.
        box = Bounds2f{Vec2(float(S.rect.x0), float(S.rect.y0)),
                       Vec2(float(S.rect.x1), float(S.rect.y1))};
        zmin = std::max(zmin, eyeEps);
    }

    // The lens shifts a vertex by lens * lensScale * w with w = 1/focaldistance - 1/z, which is
    // monotonic in z: its range over the micropolygon comes from the depth range.
    float wlo = 0, whi = 0;
    Bounds2f full = box;
    Vec2 coc(0.0f);
    if (Lens) {
        wlo = settings_.invFocalDistance - 1 / zmin;
        whi = settings_.invFocalDistance - 1 / zmax;
        float w = std::max(std::abs(wlo), std::abs(whi));
        coc = Vec2(settings_.lensScaleX * w, settings_.lensScaleY * w);
        full.lo -= coc;
        full.hi += coc;
    }
    const int x0 = std::max(S.rect.x0, int(std::floor(full.lo.x)));
    const int x1 = std::min(S.rect.x1 - 1, int(std::floor(full.hi.x)));
    const int y0 = std::max(S.rect.y0, int(std::floor(full.lo.y)));
    const int y1 = std::min(S.rect.y1 - 1, int(std::floor(full.hi.y)));
    if (x0 > x1 || y0 > y1) return;
    ++counters_.micropolygons;

    const bool opaque = g.Oi[idx[0]] == Color(1.0f) && g.Oi[idx[1]] == Color(1.0f) &&
                        g.Oi[idx[2]] == Color(1.0f) && g.Oi[idx[3]] == Color(1.0f);

    // The visible-surface test of one sample at its own time and lens position.
    const bool earlyZ = opaque && secondZ_.empty();
    // Sample s lies inside the micropolygon with corners v (as it saw them): depth and values
    // by bilinear interpolation at the hit (lerp form: exact where the corners agree).
    auto covered = [&](size_t s, const Vec3 *v) __attribute__((always_inline)) {
        Vec2 sp(S.x[s], S.y[s]);
        Vec2 uv = inverseBilinear(Vec2(v[0]), Vec2(v[1]), Vec2(v[2]), Vec2(v[3]), sp);
        float z = lerp(lerp(v[0].z, v[1].z, uv.x), lerp(v[2].z, v[3].z, uv.x), uv.y);
        if (!(z >= settings_.nearClip && z <= settings_.farClip)) return;
        if (opaque && z >= opaqueZ_[s] && secondZ_.empty()) return;
        hit(g, idx, uv, z, s, opaque);
    };
    auto test = [&](size_t s) __attribute__((always_inline)) {
        // Hidden everywhere behind what this sample already holds: no test needed.
        if (earlyZ && zmin >= opaqueZ_[s]) return;
        ++counters_.sampleTests;
        Vec3 v[4];
        if (Moving) {
            int k;
            float f;
            findKey(g.keyTimes, S.time[s], &k, &f);
            int k1 = std::min(k + 1, keys - 1);
            // A vertex behind the eye at this time: the micropolygon is clipped for this sample.
            for (int c = 0; c < 4; ++c)
                if (!at(c, k, k1, f, &v[c])) return;
        } else {
            for (int c = 0; c < 4; ++c) v[c] = g.positions[0][idx[c]];
        }
        if (Lens) {
            // Each vertex shifts by its own circle of confusion (the thin lens).
            for (int c = 0; c < 4; ++c) {
                float w = settings_.invFocalDistance - 1 / v[c].z;
                v[c].x += S.lensU[s] * settings_.lensScaleX * w;
                v[c].y += S.lensV[s] * settings_.lensScaleY * w;
            }
        }
        Vec2 sp(S.x[s], S.y[s]);
        if (!insideQuad(Vec2(v[0]), Vec2(v[1]), Vec2(v[2]), Vec2(v[3]), sp)) return;
        covered(s, v);
    };
    auto inside = [&](const Bounds2f &b, size_t s) {
        return S.x[s] >= b.lo.x && S.x[s] <= b.hi.x && S.y[s] >= b.lo.y && S.y[s] <= b.hi.y;
    };
    // Calls visit(first sample of the pixel) for each pixel the bound touches.
    auto forPixels = [&](const Bounds2f &b, auto &&visit) {
        int px0 = std::max(x0, int(std::floor(b.lo.x))),
            px1 = std::min(x1, int(std::floor(b.hi.x)));
        int py0 = std::max(y0, int(std::floor(b.lo.y))),
            py1 = std::min(y1, int(std::floor(b.hi.y)));
        for (int py = py0; py <= py1; ++py)
            for (int px = px0; px <= px1; ++px)
                if (size_t p = S.pixelIndex(px, py); S.isActive(p)) visit(p * N);
    };

    // The bound shifted by sample s's own lens position: a vertex at depth z moves by
    // lensU * lensScaleX * w(z), and w(z) lies in [wlo, whi] (rounding keeps that order).
    auto shiftedBound = [&](const Bounds2f &b, size_t s) {
        const float u = S.lensU[s] * settings_.lensScaleX, v = S.lensV[s] * settings_.lensScaleY;
        return Bounds2f{
            Vec2(b.lo.x + std::min(u * wlo, u * whi), b.lo.y + std::min(v * wlo, v * whi)),
            Vec2(b.hi.x + std::max(u * wlo, u * whi), b.hi.y + std::max(v * wlo, v * whi))};
    };
    // A sample that cannot be skipped goes on the list for the batched test (static
    // micropolygons: the corners are the same for every sample, or shift with its lens position).
    SampleList &todo = candidates_;
    todo.clear();
    auto gather = [&](size_t s) {
        if (!(earlyZ && zmin >= opaqueZ_[s])) todo.push_back(uint32_t(s));
    };
    // Appends sampleOf(l) for the lanes l set in `lanes`, without a branch per lane (the lanes
    // kept are hard to predict): every lane is written, the kept ones are counted.
    auto append = [&](unsigned lanes, auto &&sampleOf) __attribute__((always_inline)) {
        uint32_t *out = todo.room(SampleLanes);
        for (size_t l = 0; l < SampleLanes; ++l) {
            *out = sampleOf(l);
            out += (lanes >> l) & 1;
        }
        todo.end(out);
    };
    // At most one gathered sample (common in shadow maps' tiny micropolygons) costs less through
    // the scalar test: true when it took them.
    auto testedAlone = [&]() {
        if (todo.size() > 1) return false;
        if (!todo.empty()) test(todo[0]);
        return true;
    };
    alignas(xsimd::default_arch::alignment()) float lx[SampleLanes], ly[SampleLanes],
        lu[SampleLanes], lv[SampleLanes];
    // Loads lanes of the samples todo[k..]; past the end they repeat the last, unread.
    auto load = [&](size_t k) {
        size_t n = std::min(SampleLanes, todo.size() - k);
        for (size_t l = 0; l < SampleLanes; ++l) {
            uint32_t s = todo[k + std::min(l, n - 1)];
            lx[l] = S.x[s], ly[l] = S.y[s];
            if (Lens) lu[l] = S.lensU[s], lv[l] = S.lensV[s];
        }
        return n;
    };
    // The gathered samples of a static micropolygon seen through the lens: each lane shifts
    // the corners by its own circle of confusion, as test() does, then tests them.
    // covered() for lanes `in` of samples at (x, y), lanes at once: where each sample hits (by
    // `inverse` of its corners) and its depth there (corner depths pz); sampleOf(l) names lane
    // l's sample.
    auto coverLanes = [&](const InverseBilinear &inverse, const FloatBatch pz[4],
                          const FloatBatch &x, const FloatBatch &y, unsigned in, auto &&sampleOf)
        __attribute__((always_inline)) {
        FloatBatch u, w;
        inverse(x, y, &u, &w);
        const FloatBatch bottom = pz[0] + (pz[1] - pz[0]) * u, top = pz[2] + (pz[3] - pz[2]) * u;
        alignas(xsimd::default_arch::alignment()) float hu[SampleLanes], hv[SampleLanes],
            hz[SampleLanes];
        (bottom + (top - bottom) * w).store_aligned(hz);
        u.store_aligned(hu), w.store_aligned(hv);
        for (; in; in &= in - 1) {
            const unsigned l = unsigned(std::countr_zero(in));
            const size_t s = sampleOf(l);
            const float z = hz[l];
            if (!(z >= settings_.nearClip && z <= settings_.farClip)) continue;
            if (opaque && z >= opaqueZ_[s] && secondZ_.empty()) continue;
            hit(g, idx, Vec2(hu[l], hv[l]), z, s, opaque);
        }
    };
    auto testThroughLens = [&]() {
        if (testedAlone()) return;
        counters_.sampleTests += todo.size();
        const Vec3 *P = g.positions[0];
        FloatBatch cx[4], cy[4], cz[4], w[4];
        for (int c = 0; c < 4; ++c) {
            cx[c] = FloatBatch(P[idx[c]].x), cy[c] = FloatBatch(P[idx[c]].y);
            cz[c] = FloatBatch(P[idx[c]].z);
            w[c] = FloatBatch(settings_.invFocalDistance - 1 / P[idx[c]].z);
        }
        const FloatBatch scaleX(settings_.lensScaleX), scaleY(settings_.lensScaleY);
        for (size_t k = 0; k < todo.size(); k += SampleLanes) {
            size_t n = load(k);
            FloatBatch u = FloatBatch::load_aligned(lu) * scaleX,
                       v = FloatBatch::load_aligned(lv) * scaleY;
            FloatBatch px[4], py[4];
            for (int c = 0; c < 4; ++c) px[c] = cx[c] + u * w[c], py[c] = cy[c] + v * w[c];
            const FloatBatch x = FloatBatch::load_aligned(lx), y = FloatBatch::load_aligned(ly);
            const unsigned in = laneMask(insideQuad(px, py, x, y)) & ((1u << n) - 1);
            if (in)
                coverLanes(InverseBilinear(px, py), cz, x, y, in,
                           [&](unsigned l) { return todo[k + l]; });
        }
    };
    // The gathered samples of a moving micropolygon, lanes at once: each lane places the
    // corners at its own time (and shifts them by its own lens position) as test() does.
    auto testMoving = [&]() {
        if (testedAlone()) return;
        counters_.sampleTests += todo.size();
        const Vec3 *const *P = cam ? g.cameraPositions.data() : g.positions.data();
        const RasterProjection &proj = settings_.projection;
        alignas(xsimd::default_arch::alignment()) float a[4][3][SampleLanes], d[4][3][SampleLanes],
            f[SampleLanes];
        for (size_t k = 0; k < todo.size(); k += SampleLanes) {
            const size_t n = load(k);
            int laneKey[SampleLanes];
            bool oneKey = true;  // always so with two keys: the corners are the same in every lane
            for (size_t l = 0; l < SampleLanes; ++l) {
                findKey(g.keyTimes, S.time[todo[k + std::min(l, n - 1)]], &laneKey[l], &f[l]);
                oneKey = oneKey && laneKey[l] == laneKey[0];
            }
            if (!oneKey)
                for (size_t l = 0; l < SampleLanes; ++l) {
                    const int key = laneKey[l], key1 = std::min(key + 1, keys - 1);
                    for (int c = 0; c < 4; ++c)
                        for (int x = 0; x < 3; ++x) {
                            a[c][x][l] = P[key][idx[c]][x];
                            d[c][x][l] = P[key1][idx[c]][x];
                        }
                }
            const int key = laneKey[0], key1 = std::min(key + 1, keys - 1);
            const FloatBatch t = FloatBatch::load_aligned(f);
            FloatBatch px[4], py[4], pz[4];
            auto front = FloatBatch::batch_bool_type(true);
            for (int c = 0; c < 4; ++c) {
                FloatBatch p[3];
                for (int x = 0; x < 3; ++x) {
                    const FloatBatch lo = oneKey ? FloatBatch(P[key][idx[c]][x])
                                                 : FloatBatch::load_aligned(a[c][x]),
                                     hi = oneKey ? FloatBatch(P[key1][idx[c]][x])
                                                 : FloatBatch::load_aligned(d[c][x]);
                    p[x] = lo + (hi - lo) * t;
                }
                if (cam) {
                    front = front & !(p[2] < FloatBatch(proj.eyeEpsilon));
                    proj.project(p[0], p[1], p[2]);
                }
                if (Lens) {
                    const FloatBatch w = FloatBatch(settings_.invFocalDistance) - 1.0f / p[2];
                    p[0] =
                        p[0] + FloatBatch::load_aligned(lu) * FloatBatch(settings_.lensScaleX) * w;
                    p[1] =
                        p[1] + FloatBatch::load_aligned(lv) * FloatBatch(settings_.lensScaleY) * w;
                }
                px[c] = p[0], py[c] = p[1], pz[c] = p[2];
            }
            const FloatBatch x = FloatBatch::load_aligned(lx), y = FloatBatch::load_aligned(ly);
            const unsigned in = laneMask(front & insideQuad(px, py, x, y)) & ((1u << n) - 1);
            if (in)
                coverLanes(InverseBilinear(px, py), pz, x, y, in,
                           [&](unsigned l) { return todo[k + l]; });
        }
    };
    // Gathers those of samples first .. first + count - 1 that `keep` lets through and that the
    // depth test cannot skip, lanes at once (keep(s) decides samples s .. s + SampleLanes - 1);
    // `one(s)`, keep's scalar form, takes the bucket's last samples, past which no lane can read.
    const FloatBatch nearest(zmin);
    auto gatherLanes = [&](size_t first, size_t count, auto &&keep, auto &&one)
        __attribute__((always_inline)) {
        auto take = [&](size_t s, size_t n) __attribute__((always_inline)) {
            auto k = keep(s);
            if (earlyZ) k = k & !(nearest >= FloatBatch::load_unaligned(&opaqueZ_[s]));
            if (const unsigned lanes = laneMask(k) & ((1u << n) - 1))
                append(lanes, [s](size_t l) { return uint32_t(s + l); });
        };
        const size_t end = first + count;
        size_t s = first;
        for (; s + SampleLanes <= end; s += SampleLanes) take(s, SampleLanes);
        if (s == end) return;
        if (s + SampleLanes <= S.size())
            take(s, end - s);
        else
            for (; s < end; ++s)
                if (one(s)) gather(s);
    };
    // Lanes inside bound b.
    auto insideLanes = [&](const Bounds2f &b) {
        return [
            &S, loX = FloatBatch(b.lo.x), hiX = FloatBatch(b.hi.x), loY = FloatBatch(b.lo.y),
            hiY = FloatBatch(b.hi.y)
        ](size_t s) __attribute__((always_inline)) {
            const FloatBatch x = FloatBatch::load_unaligned(&S.x[s]),
                             y = FloatBatch::load_unaligned(&S.y[s]);
            return (x >= loX) & (x <= hiX) & (y >= loY) & (y <= hiY);
        };
    };
    // Lanes inside bound b shifted by their own lens positions (shiftedBound's operations).
    const FloatBatch scaleX(settings_.lensScaleX), scaleY(settings_.lensScaleY), lensLo(wlo),
        lensHi(whi);
    auto shiftedLanes = [&](const Bounds2f &b) {
        // By value: the batches stay in registers while gathering writes memory.
        return [
            &S, scaleX, scaleY, lensLo, lensHi, loX = FloatBatch(b.lo.x), hiX = FloatBatch(b.hi.x),
            loY = FloatBatch(b.lo.y), hiY = FloatBatch(b.hi.y)
        ](size_t s) __attribute__((always_inline)) {
            const FloatBatch u = FloatBatch::load_unaligned(&S.lensU[s]) * scaleX,
                             v = FloatBatch::load_unaligned(&S.lensV[s]) * scaleY;
            const FloatBatch x = FloatBatch::load_unaligned(&S.x[s]),
                             y = FloatBatch::load_unaligned(&S.y[s]);
            return insideShifted(x, y, u, v, loX, hiX, loY, hiY, lensLo, lensHi);
        };
    };
    // Gathers the binned samples of B that bound b (shifted by each one's lens position) lets
    // through, with the operations of shiftedLanes or insideLanes on the bins' copies, lanes at
    // once, if they lie in pixels px0..px1 x py0..py1: the samples the pixel search below would
    // gather from those pixels, so the same hits.
    auto gatherBinned = [&](const LensBins &B, const Bounds2f &b, int px0, int px1, int py0,
                            int py1) __attribute__((always_inline)) {
        const FloatBatch loX(b.lo.x), hiX(b.hi.x), loY(b.lo.y), hiY(b.hi.y);
        auto keep = [&](uint32_t i) __attribute__((always_inline)) {
            const FloatBatch x = FloatBatch::load_unaligned(&B.x[i]),
                             y = FloatBatch::load_unaligned(&B.y[i]);
            if constexpr (Lens) {
                // (B.u, B.v: lens offsets already times the lens scale.)
                return insideShifted(x, y, FloatBatch::load_unaligned(&B.u[i]),
                                     FloatBatch::load_unaligned(&B.v[i]), loX, hiX, loY, hiY,
                                     lensLo, lensHi);
            } else {
                return (x >= loX) & (x <= hiX) & (y >= loY) & (y <= hiY);
            }
        };
        // The pixel range, as the bins hold pixels (16-bit halves, from the set's corner).
        const IntBatch cx0(px0 - S.rect.x0), cx1(px1 - S.rect.x0), cy0(py0 - S.rect.y0),
            cy1(py1 - S.rect.y0);
        const float dw = std::max(std::abs(wlo - B.wmid), std::abs(whi - B.wmid));
        B.forRuns(
            b, Lens ? std::abs(settings_.lensScaleX) * dw : 0.0f,
            Lens ? std::abs(settings_.lensScaleY) * dw : 0.0f,
            [&](uint32_t first, uint32_t end) __attribute__((always_inline)) {
                for (uint32_t i = first; i < end; i += uint32_t(SampleLanes)) {
                    const uint32_t n = std::min(uint32_t(SampleLanes), end - i);
                    const IntBatch p =
                        IntBatch::load_unaligned(reinterpret_cast<const int32_t *>(&B.pixel[i]));
                    const IntBatch px = p & IntBatch(0xffff), py = p >> 16;
                    const auto inPixels = (px >= cx0) & (px <= cx1) & (py >= cy0) & (py <= cy1);
                    unsigned lanes = laneMask(keep(i)) & laneMask(inPixels) & ((1u << n) - 1);
                    if (!lanes) continue;
                    // gather()'s depth test, lane by lane (the padding's indices are valid).
                    const uint32_t *const index = &B.index[i];
                    if (earlyZ)
                        for (size_t l = 0; l < SampleLanes; ++l)
                            lanes &= ~(unsigned(zmin >= opaqueZ_[index[l]]) << l);
                    if (lanes) append(lanes, [index](size_t l) { return index[l]; });
                }
            });
    };
    if constexpr (Lens && !Moving && Binned) {
        // Defocus, the grid's samples binned by where they look at its middle lens weight.
        gatherBinned(lensBins_, box, x0, x1, y0, y1);
        testThroughLens();
    } else if constexpr (Moving && Binned) {
        // Motion, the grid's samples binned per pair of time strata: each pair's bound from its
        // corners' (through the lens, widened as below).
        const size_t vertices = size_t(g.nu + 1) * size_t(g.nv + 1);
        for (size_t q = 0; q < size_t(strata_); ++q) {
            const Bounds2f *vb = &strataVertexBounds_[q * vertices];
            Bounds2f b = vb[idx[0]];
            for (int c = 1; c < 4; ++c) b.extend(vb[idx[c]]);
            Bounds2f all = b;
            if (Lens) all.lo -= coc, all.hi += coc;
            const int ax0 = std::max(x0, int(std::floor(all.lo.x))),
                      ax1 = std::min(x1, int(std::floor(all.hi.x)));
            const int ay0 = std::max(y0, int(std::floor(all.lo.y))),
                      ay1 = std::min(y1, int(std::floor(all.hi.y)));
            if (ax0 <= ax1 && ay0 <= ay1) gatherBinned(strataBins_[q], b, ax0, ax1, ay0, ay1);
        }
        testMoving();
    } else if constexpr (Lens && !Moving) {
        // Defocus: each sample of the pixels the widened bound touches against the bound shifted
        // by its own lens position (tighter than one bound per lens stratum).
        const auto keep = shiftedLanes(box);
        forPixels(
            full, [&](size_t base) __attribute__((always_inline)) {
                gatherLanes(base, size_t(N), keep,
                            [&](size_t t) { return inside(shiftedBound(box, t), t); });
            });
        testThroughLens();
    } else if constexpr (Moving) {
        // Motion: cut the shutter into intervals with their own, tighter bounds. Samples are
        // time-sorted in each pixel, so an interval is a run of sample indices.
        float extent = std::max(box.hi.x - box.lo.x, box.hi.y - box.lo.y);
        // An interval's samples are gathered lanes at once, so each keeps at least half a batch
        // of them, or a whole one through a lens (whose wider bounds gain less from more
        // intervals): measured on the benchmark and corpus scenes.
        const int most = std::max(1, (Lens ? N : 2 * N) / int(SampleLanes));
        int intervals = std::clamp(int(extent / 2), 1, most);
        float dur = S.shutterClose - S.shutterOpen;
        // The bound of a stretch of the shutter: positions at its ends and at any key inside.
        // Between keys a vertex moves on a line in camera space, so on a line in raster space
        // too while it stays in front of the eye. `behind`: every vertex is behind the eye
        // throughout (then no sample of that stretch can see it); `open`: some vertex crosses
        // the eye plane (then the bound is the whole bucket).
        auto stretch = [&](float ta, float tb, bool *behind, bool *open)
            __attribute__((always_inline)) {
            Bounds2f b;
            *behind = true, *open = false;
            auto addTime = [&](float t) __attribute__((always_inline)) {
                int k;
                float f;
                findKey(g.keyTimes, t, &k, &f);
                int k1 = std::min(k + 1, keys - 1);
                for (int c = 0; c < 4; ++c) {
                    Vec3 p;
                    if (at(c, k, k1, f, &p)) {
                        b.extend(Vec2(p.x, p.y));
                        *behind = false;
                    } else {
                        *open = true;
                    }
                }
            };
            addTime(ta);
            addTime(tb);
            for (float kt : g.keyTimes)
                if (kt > ta && kt < tb) addTime(kt);
            if (*behind) *open = false;
            return b;
        };
        for (int iv = 0; iv < intervals; ++iv) {
            int s0 = iv * N / intervals, s1 = (iv + 1) * N / intervals;
            Bounds2f b = box;
            if (intervals > 1) {
                float ta = S.shutterOpen + dur * s0 / N, tb = S.shutterOpen + dur * s1 / N;
                bool behind, open;
                b = stretch(ta, tb, &behind, &open);
                if (behind) continue;
                if (open) {
                    // Passing the eye plane in this interval: finer stretches of time, each
                    // with its own bound, so only the samples of the moments the micropolygon
                    // crosses near the eye are tested everywhere.
                    constexpr int Fine = 16;
                    Bounds2f fine[Fine];
                    bool skip[Fine];
                    Bounds2f all;
                    for (int f = 0; f < Fine; ++f) {
                        bool fb, fo;
                        fine[f] = stretch(ta + (tb - ta) * f / Fine,
                                          ta + (tb - ta) * (f + 1) / Fine, &fb, &fo);
                        if (fo) fine[f] = box;
                        if (Lens) fine[f].lo -= coc, fine[f].hi += coc;
                        skip[f] = fb;
                        if (!fb) all.extend(fine[f].lo), all.extend(fine[f].hi);
                    }
                    if (all.empty()) continue;
                    forPixels(all, [&](size_t base) {
                        for (int si = s0; si < s1; ++si) {
                            size_t s = base + si;
                            int f =
                                std::clamp(int((S.time[s] - ta) / (tb - ta) * Fine), 0, Fine - 1);
                            if (!skip[f] && inside(fine[f], s)) gather(s);
                        }
                    });
                    continue;
                }
            }
            if (Lens) {
                // Motion and defocus: each sample's bound is its interval's, shifted by its
                // own lens position.
                Bounds2f all = b;
                all.lo -= coc;
                all.hi += coc;
                const auto keep = shiftedLanes(b);
                forPixels(
                    all, [&](size_t base) __attribute__((always_inline)) {
                        gatherLanes(base + size_t(s0), size_t(s1 - s0), keep,
                                    [&](size_t t) { return inside(shiftedBound(b, t), t); });
                    });
                continue;
            }
            const auto keep = insideLanes(b);
            forPixels(
                b, [&](size_t base) __attribute__((always_inline)) {
                    gatherLanes(base + size_t(s0), size_t(s1 - s0), keep,
                                [&](size_t t) { return inside(b, t); });
                });
        }
        testMoving();
    } else {
        // Static: the samples of the image strata the bound touches that the test cannot skip,
        // tested SampleLanes at a time (each sample once, so the order of hits changes nothing).
        const Vec3 v[4] = {g.positions[0][idx[0]], g.positions[0][idx[1]], g.positions[0][idx[2]],
                           g.positions[0][idx[3]]};
        const QuadEdges edges{Vec2(v[0]), Vec2(v[1]), Vec2(v[2]), Vec2(v[3])};
        const InverseBilinear inverse{Vec2(v[0]), Vec2(v[1]), Vec2(v[2]), Vec2(v[3])};
        const FloatBatch z[4] = {FloatBatch(v[0].z), FloatBatch(v[1].z), FloatBatch(v[2].z),
                                 FloatBatch(v[3].z)};
        // Tests the lanes set in `lanes` of samples at (x, y); sampleOf(l) names lane l's sample.
        auto testLanes = [&](const FloatBatch &x, const FloatBatch &y, unsigned lanes,
                             auto &&sampleOf) __attribute__((always_inline)) {
            counters_.sampleTests += unsigned(std::popcount(lanes));
            unsigned in = laneMask(edges.inside(x, y)) & lanes;
            if (in) coverLanes(inverse, z, x, y, in, sampleOf);
        };
        const int nx = S.nx, ny = S.ny;
        // A row of 4 strata is one batch: the bound and early-z tests of the scalar path lane by
        // lane, then the test of the lanes kept. Samples stored in time order are read in image
        // order from their copies (imageX, imageY), each lane naming its sample by imageOrder.
        constexpr bool timeOrdered = ImageCopies;
        const bool rowBatches = ImageCopies || (!S.timeOrdered && nx == int(SampleLanes));
        const FloatBatch loX(box.lo.x), hiX(box.hi.x), loY(box.lo.y), hiY(box.hi.y);
        auto testRow = [&](size_t base, size_t row, int sx0, int sx1) {
            const float *xs = timeOrdered ? &S.imageX[row] : &S.x[row],
                        *ys = timeOrdered ? &S.imageY[row] : &S.y[row];
            [[maybe_unused]] const uint16_t *order = timeOrdered ? &S.imageOrder[row] : nullptr;
            const FloatBatch x = FloatBatch::load_unaligned(xs), y = FloatBatch::load_unaligned(ys);
            auto keep = (x >= loX) & (x <= hiX) & (y >= loY) & (y <= hiY);
            if (earlyZ) {
                if constexpr (timeOrdered) {
                    alignas(xsimd::default_arch::alignment()) float z[SampleLanes];
                    for (size_t l = 0; l < SampleLanes; ++l) z[l] = opaqueZ_[base + order[l]];
                    keep = keep & !(nearest >= FloatBatch::load_aligned(z));
                } else {
                    keep = keep & !(nearest >= FloatBatch::load_unaligned(&opaqueZ_[row]));
                }
            }
            unsigned lanes = laneMask(keep) & ((2u << sx1) - 1) & ~((1u << sx0) - 1);
            if (!lanes) return;
            if constexpr (timeOrdered)
                testLanes(x, y, lanes, [&](unsigned l) { return base + order[l]; });
            else
                testLanes(x, y, lanes, [&](unsigned l) { return row + l; });
        };
        for (int py = y0; py <= y1; ++py) {
            int sy0 = std::clamp(int((box.lo.y - py) * ny), 0, ny - 1);
            int sy1 = std::clamp(int((box.hi.y - py) * ny), 0, ny - 1);
            for (int px = x0; px <= x1; ++px) {
                int sx0 = std::clamp(int((box.lo.x - px) * nx), 0, nx - 1);
                int sx1 = std::clamp(int((box.hi.x - px) * nx), 0, nx - 1);
                if (!S.isActive(S.pixelIndex(px, py))) continue;
                size_t base = S.pixelIndex(px, py) * N;
                if (rowBatches) {
                    for (int sy = sy0; sy <= sy1; ++sy)
                        testRow(base, base + size_t(sy) * nx, sx0, sx1);
                    continue;
                }
                for (int sy = sy0; sy <= sy1; ++sy)
                    for (int sx = sx0; sx <= sx1; ++sx) {
                        size_t stratum = base + sy * nx + sx;
                        size_t s = S.timeOrdered ? base + S.imageOrder[stratum] : stratum;
                        if (inside(box, s)) gather(s);
                    }
            }
        }
        for (size_t k = 0; k < todo.size(); k += SampleLanes) {
            size_t n = load(k);
            testLanes(FloatBatch::load_aligned(lx), FloatBatch::load_aligned(ly), (1u << n) - 1,
                      [&](unsigned l) { return todo[k + l]; });
        }
    }
}

void Hider::hit(const MicroGrid &g, const int idx[4], Vec2 uv, float z, size_t s, bool opaque) {
    ++counters_.sampleHits;
    float *values = scratch_.data();
    if (g.smooth) {
        auto bilerp = [&](const Color &a, const Color &b, const Color &c, const Color &d) {
            return lerp(lerp(a, b, uv.x), lerp(c, d, uv.x), uv.y);
        };
        Color ci = bilerp(g.Ci[idx[0]], g.Ci[idx[1]], g.Ci[idx[2]], g.Ci[idx[3]]);
        Color oi = bilerp(g.Oi[idx[0]], g.Oi[idx[1]], g.Oi[idx[2]], g.Oi[idx[3]]);
        values[0] = ci.x, values[1] = ci.y, values[2] = ci.z;
        values[3] = oi.x, values[4] = oi.y, values[5] = oi.z;
        const float *ch = g.channels;
        for (int c = 0; c < channels_; ++c)
            values[6 + c] =
                lerp(lerp(ch[idx[0] * channels_ + c], ch[idx[1] * channels_ + c], uv.x),
                     lerp(ch[idx[2] * channels_ + c], ch[idx[3] * channels_ + c], uv.x), uv.y);
    } else {
        int v0 = idx[0];
        values[0] = g.Ci[v0].x, values[1] = g.Ci[v0].y, values[2] = g.Ci[v0].z;
        values[3] = g.Oi[v0].x, values[4] = g.Oi[v0].y, values[5] = g.Oi[v0].z;
        for (int c = 0; c < channels_; ++c) values[6 + c] = g.channels[v0 * channels_ + c];
    }
    store(s, z, values, opaque, g.matte);
}

bool Hider::binThroughLens(const MicroGrid &g) {
    if (!LensBins::fits(samples_)) return false;
    const Vec3 *P = g.positions[0];
    const size_t n = size_t(g.nu + 1) * size_t(g.nv + 1);
    Bounds2f bound;
    float zmin = Infinity, zmax = -Infinity;
    for (size_t i = 0; i < n; ++i) {
        bound.extend(Vec2(P[i]));
        zmin = std::min(zmin, P[i].z), zmax = std::max(zmax, P[i].z);
    }
    if (!(zmin > 0 && zmax < Infinity && std::isfinite(bound.lo.x + bound.lo.y) &&
          std::isfinite(bound.hi.x + bound.hi.y)))
        return false;
    const float wlo = settings_.invFocalDistance - 1 / zmin,
                whi = settings_.invFocalDistance - 1 / zmax;
    const float scale = std::max(std::abs(settings_.lensScaleX), std::abs(settings_.lensScaleY));
    // Circles of confusion (radius) and the spread of the grid's lens weights, in pixels.
    const float coc = scale * std::max(std::abs(wlo), std::abs(whi)),
                spread = scale * (whi - wlo) * 0.5f;
    // Pixels searched: each micropolygon's widened bound, against the bins' pixels once and a
    // pixel or two of bins per micropolygon (a sample binned costs about as much as a batch).
    const SampleSet &S = samples_;
    auto clipped = [](float lo, float hi, int a, int b) {
        return std::max(0.0f, std::min(hi, float(b)) - std::max(lo, float(a)) + 1);
    };
    const float reach = coc + spread;
    const float binned = clipped(bound.lo.x - reach, bound.hi.x + reach, S.rect.x0, S.rect.x1) *
                         clipped(bound.lo.y - reach, bound.hi.y + reach, S.rect.y0, S.rect.y1) *
                         float(SampleLanes);
    const float micropolygons = float(g.nu) * float(g.nv);
    const float searched = micropolygons * (2 * coc + 2) * (2 * coc + 2),
                near = micropolygons * (2 * spread + 3) * (2 * spread + 3);
    // The bins' cells (whole pixels at most): the bound widened by the spread, within the set
    // shifted by its circles of confusion. A grid nearly at the eye would need millions.
    const float cells =
        (std::min(bound.hi.x - bound.lo.x + 2 * spread, float(S.rect.width()) + 2 * coc) + 3) *
        (std::min(bound.hi.y - bound.lo.y + 2 * spread, float(S.rect.height()) + 2 * coc) + 3);
    if (!(binned + near < searched && cells < MaxLensCells)) return false;
    lensBins_.build(S, bound, wlo, whi, settings_.lensScaleX, settings_.lensScaleY, 0, S.perPixel);
    ++counters_.lensBinnedGrids;
    return true;
}

template <bool Lens>
bool Hider::binMoving(const MicroGrid &g) {
    const SampleSet &S = samples_;
    const int N = S.perPixel, keys = int(g.keyTimes.size());
    const int micropolygons = g.nu * g.nv;
    // Small grids cost less searched; very many samples per pixel would keep too many bins.
    if (!S.timeOrdered || micropolygons < 4 || N > 64 || !LensBins::fits(S)) return false;
    const bool cam = !g.cameraPositions.empty();
    const size_t vertices = size_t(g.nu + 1) * size_t(g.nv + 1);
    // Every vertex at the strata's ends, as insertMicropolygon places it; none may pass behind
    // the eye (that grid takes the search, which bounds such stretches on its own).
    const float dur = S.shutterClose - S.shutterOpen;
    auto placeAt = [&](float t, Vec2 *out) {
        int k;
        float f;
        findKey(g.keyTimes, t, &k, &f);
        const int k1 = std::min(k + 1, keys - 1);
        for (size_t v = 0; v < vertices; ++v) {
            if (cam) {
                const Vec3 p = lerp(g.cameraPositions[k][v], g.cameraPositions[k1][v], f);
                if (p.z < settings_.projection.eyeEpsilon) return false;
                out[v] = Vec2(settings_.projection(p));
            } else {
                out[v] = Vec2(lerp(g.positions[k][v], g.positions[k1][v], f));
            }
        }
        return true;
    };
    strataPositions_.resize(3 * vertices);
    // Two time strata per set of bins (three when N is odd): one alone costs more in bounds and
    // short runs than its tighter bounds save, more lets the bound grow with the motion.
    const int per = N % 2 == 0 ? 2 : N % 3 == 0 ? 3 : N, slots = N / per;
    if (slots < 2) return false;
    // The depth range over the keys, for the lens weights (insertMicropolygon's, per grid), and
    // the raster bounds at the first and last keys.
    float zmin = Infinity, zmax = -Infinity;
    Bounds2f first, last;
    for (int k = 0; k < keys; ++k)
        for (size_t v = 0; v < vertices; ++v) {
            const Vec3 &p = g.positions[k][v];
            const float z = cam ? g.cameraPositions[k][v].z : p.z;
            zmin = std::min(zmin, z), zmax = std::max(zmax, z);
            if (k == 0) first.extend(Vec2(p));
            if (k == keys - 1) last.extend(Vec2(p));
        }
    float wlo = 0, whi = 0;
    if (Lens) {
        wlo = settings_.invFocalDistance - 1 / zmin, whi = settings_.invFocalDistance - 1 / zmax;
        if (!(std::isfinite(wlo) && std::isfinite(whi))) return false;
    }
    // What each costs, in batches of lanes tested, from the grid's size and motion: the search
    // (insertMicropolygon's intervals, each widened by the circle of confusion) against placing
    // the vertices, binning the samples and searching a stratum's bins per micropolygon.
    {
        const Vec2 size = first.hi - first.lo,
                   motion = glm::abs((last.lo + last.hi) - (first.lo + first.hi)) * 0.5f;
        if (!(std::isfinite(size.x + size.y + motion.x + motion.y))) return false;
        const float scale =
            Lens ? std::max(std::abs(settings_.lensScaleX), std::abs(settings_.lensScaleY)) : 0;
        const float coc = scale * std::max(std::abs(wlo), std::abs(whi)),
                    spread = scale * (whi - wlo) * 0.5f;
        const float m = std::sqrt(size.x * size.y / float(micropolygons));  // one's size
        const int most = std::max(1, (Lens ? N : 2 * N) / int(SampleLanes));
        const float iv = float(std::clamp(int((m + std::max(motion.x, motion.y)) / 2), 1, most));
        // (A searched batch, with its pixel's early depth test, costs about three binned ones.)
        const float searched = 3 * float(micropolygons) * iv * (m + motion.x / iv + 2 * coc + 1) *
                               (m + motion.y / iv + 2 * coc + 1) *
                               std::max(1.0f, float(N) / iv / float(SampleLanes));
        const float q = float(slots), lanes = float(SampleLanes);
        const float near = float(micropolygons) * q *
                           ((m + motion.x / q + 2 * spread + 2) *
                                (m + motion.y / q + 2 * spread + 2) * per / lanes +
                            3);
        const float binned = q * (size.x + motion.x / q + 2 * (coc + spread) + 2) *
                                 (size.y + motion.y / q + 2 * (coc + spread) + 2) * per * 2 +
                             (q + 1) * float(vertices) * 4;
        // Micropolygons of several pixels (coarse dicing of fast motion) search well as they are,
        // unless the lens blurs them more.
        // (A stratum's cells: the grid's bound over it widened by the spread, as for a still
        // grid.)
        const float cells =
            (std::min(size.x + motion.x / q + 2 * spread, float(S.rect.width()) + 2 * coc) + 3) *
            (std::min(size.y + motion.y / q + 2 * spread, float(S.rect.height()) + 2 * coc) + 3);
        if (!((m <= 2 || m < coc) && binned + near < searched && cells < MaxLensCells))
            return false;
    }
    strata_ = slots;
    strataVertexBounds_.resize(size_t(slots) * vertices);
    if (strataBins_.size() < size_t(slots)) strataBins_.resize(size_t(slots));
    Vec2 *ends[2] = {strataPositions_.data(), strataPositions_.data() + vertices},
         *key = strataPositions_.data() + 2 * vertices;
    for (int q = 0; q < slots; ++q) {
        // The stretch of time strata q * per .. (q + 1) * per - 1, as insertMicropolygon's
        // intervals take it (its start is the last one's end).
        const float ta = S.shutterOpen + dur * (q * per) / N,
                    tb = S.shutterOpen + dur * ((q + 1) * per) / N;
        if (q > 0) std::swap(ends[0], ends[1]);
        if ((q == 0 && !placeAt(ta, ends[0])) || !placeAt(tb, ends[1])) return false;
        Bounds2f *vb = &strataVertexBounds_[size_t(q) * vertices];
        Bounds2f grid;
        for (size_t v = 0; v < vertices; ++v) {
            vb[v] = Bounds2f{glm::min(ends[0][v], ends[1][v]), glm::max(ends[0][v], ends[1][v])};
            grid.extend(vb[v]);
        }
        for (float kt : g.keyTimes)
            if (kt > ta && kt < tb) {
                if (!placeAt(kt, key)) return false;
                for (size_t v = 0; v < vertices; ++v) vb[v].extend(key[v]), grid.extend(vb[v]);
            }
        if (!(std::isfinite(grid.lo.x + grid.lo.y) && std::isfinite(grid.hi.x + grid.hi.y)))
            return false;
        strataBins_[size_t(q)].build(S, grid, wlo, whi, Lens ? settings_.lensScaleX : 0.0f,
                                     Lens ? settings_.lensScaleY : 0.0f, q * per, per);
    }
    ++counters_.movingBinnedGrids;
    return true;
}

void Hider::insert(const MicroGrid &g) {
    bool moving = g.keyTimes.size() > 1 && samples_.shutterClose > samples_.shutterOpen;
    bool lens = settings_.depthOfField;
    auto each = [&](auto &&insertOne) {
        for (int j = 0; j < g.nv; ++j)
            for (int i = 0; i < g.nu; ++i)
                if (!(g.skip && g.skip[j * g.nu + i])) insertOne(i, j);
    };
    // (The binned forms are instances of their own, so the searches' code stays as it was.)
    if (moving && lens && binMoving<true>(g))
        each([&](int i, int j) { insertMicropolygon<true, true, true>(g, i, j); });
    else if (moving && lens)
        each([&](int i, int j) { insertMicropolygon<true, true, false>(g, i, j); });
    else if (moving && binMoving<false>(g))
        each([&](int i, int j) { insertMicropolygon<true, false, true>(g, i, j); });
    else if (moving)
        each([&](int i, int j) { insertMicropolygon<true, false, false>(g, i, j); });
    else if (lens && binThroughLens(g))
        each([&](int i, int j) { insertMicropolygon<false, true, true>(g, i, j); });
    else if (lens)
        each([&](int i, int j) { insertMicropolygon<false, true, false>(g, i, j); });
    else if (samples_.timeOrdered && samples_.nx == int(SampleLanes) &&
             samples_.imageX.size() == samples_.size())
        each([&](int i, int j) { insertMicropolygon<false, false, false, true>(g, i, j); });
    else
        each([&](int i, int j) { insertMicropolygon<false, false, false>(g, i, j); });
}

void Hider::resolve() {
    size_t n = samples_.size();
    results_.reset(n, channels_);
    std::vector<int> order;
    for (size_t s = 0; s < n; ++s) {
        SampleComposite out;
        float *ch = results_.values.data() + s * channels_;
        auto add = [&](const float *v, bool matte) {
            out.add(Color(v[0], v[1], v[2]), Color(v[3], v[4], v[5]), matte, v + 6, channels_, ch);
        };
        float nearest = opaqueZ_[s];
        if (firstFragment_[s] >= 0) {
            order.clear();
            for (int f = firstFragment_[s]; f >= 0; f = fragments_[f].next) order.push_back(f);
            // Depth order, ties by insertion order (deterministic).
            std::sort(order.begin(), order.end(), [&](int a, int b) {
                return fragments_[a].z < fragments_[b].z ||
                       (fragments_[a].z == fragments_[b].z && a < b);
            });
            nearest = std::min(nearest, fragments_[order[0]].z);
            for (int f : order) {
                const Fragment &fr = fragments_[f];
                if (fr.z >= opaqueZ_[s]) break;
                add(&fragmentValues_[fr.values], fr.matte);
            }
        }
        if (!std::isinf(opaqueZ_[s])) add(&opaqueValues_[s * size_t(stride_)], opaqueMatte_[s]);
        results_.color[3 * s] = out.C.x, results_.color[3 * s + 1] = out.C.y;
        results_.color[3 * s + 2] = out.C.z;
        results_.alpha[s] = out.alpha();
        // Midpoint depth: the mean of the two nearest opaque surfaces (shadow maps want it).
        if (!secondZ_.empty())
            results_.depth[s] =
                std::isinf(secondZ_[s]) ? opaqueZ_[s] : 0.5f * (opaqueZ_[s] + secondZ_[s]);
        else
            results_.depth[s] = nearest;
    }
}

size_t Hider::bytes() const {
    size_t strataBytes = heapBytes(strataVertexBounds_) + heapBytes(strataPositions_);
    for (const LensBins &b : strataBins_) strataBytes += b.bytes();
    return heapBytes(opaqueZ_) + heapBytes(secondZ_) +
           opaqueZ_.size() * size_t(stride_) * sizeof(float) + heapBytes(pixelMax_) +
           heapBytes(pixelDirty_) + heapBytes(opaqueMatte_) + heapBytes(firstFragment_) +
           heapBytes(fragments_) + heapBytes(fragmentValues_) + results_.bytes() +
           heapBytes(candidates_.storage()) + lensBins_.bytes() + strataBytes;
}

}  // namespace penumbra
