#include "renderer/hider/hider.h"

#include <algorithm>
#include <cmath>

#include "renderer/hider/coverage.h"
#include "renderer/scene/transform.h"

namespace penumbra {

Hider::Hider(const HiderSettings &settings, const SampleSet &samples)
    : settings_(settings), samples_(samples), channels_(settings.channelCount),
      stride_(6 + settings.channelCount) {
    size_t n = samples.size();
    opaqueZ_.assign(n, Infinity);
    if (settings.depthFilter == DepthFilter::Midpoint) secondZ_.assign(n, Infinity);
    opaqueValues_.assign(n * stride_, 0.0f);
    opaqueMatte_.assign(n, 0);
    firstFragment_.assign(n, -1);
    scratch_.resize(stride_);
}

float Hider::depth(size_t sample) const {
    if (settings_.depthFilter == DepthFilter::Midpoint) {
        float z1 = opaqueZ_[sample], z2 = secondZ_[sample];
        if (std::isinf(z2)) return z1;
        return 0.5f * (z1 + z2);
    }
    return nearestZ_.empty() ? opaqueZ_[sample] : nearestZ_[sample];
}

void Hider::store(size_t s, float z, const float *values, bool opaque, bool matte) {
    if (opaque) {
        if (z < opaqueZ_[s]) {
            if (!secondZ_.empty()) secondZ_[s] = opaqueZ_[s];
            opaqueZ_[s] = z;
            std::copy(values, values + stride_, &opaqueValues_[s * stride_]);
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

template <bool Moving, bool Lens>
void Hider::insertMicropolygon(const MicroGrid &g, int i, int j) {
    const int row = g.nu + 1;
    const int idx[4] = {j * row + i, j * row + i + 1, (j + 1) * row + i, (j + 1) * row + i + 1};
    const int keys = int(g.keyTimes.size());
    const SampleSet &S = samples_;
    const int N = S.perPixel;

    // Bound over all keys and the lens.
    Bounds2f box;
    float zmin = Infinity, zmax = -Infinity;
    for (int k = 0; k < (Moving ? keys : 1); ++k)
        for (int c = 0; c < 4; ++c) {
            const Vec3 &p = g.positions[k][idx[c]];
            box.extend(Vec2(p.x, p.y));
            zmin = std::min(zmin, p.z);
            zmax = std::max(zmax, p.z);
        }
    if (zmax < settings_.nearClip || zmin > settings_.farClip) return;
    // The lens widens the bound by the largest circle of confusion over the depth range.
    Vec2 coc(0.0f);
    if (Lens) {
        auto radius = [&](float scale) {
            return std::max(std::abs(scale * (settings_.invFocalDistance - 1 / zmin)),
                            std::abs(scale * (settings_.invFocalDistance - 1 / zmax)));
        };
        coc = Vec2(radius(settings_.lensScaleX), radius(settings_.lensScaleY));
        box.lo -= coc;
        box.hi += coc;
    }
    int x0 = std::max(S.rect.x0, int(std::floor(box.lo.x)));
    int x1 = std::min(S.rect.x1 - 1, int(std::floor(box.hi.x)));
    int y0 = std::max(S.rect.y0, int(std::floor(box.lo.y)));
    int y1 = std::min(S.rect.y1 - 1, int(std::floor(box.hi.y)));
    if (x0 > x1 || y0 > y1) return;
    ++counters_.micropolygons;

    // Moving: cut the shutter into intervals with their own, tighter bounds.
    int intervals = 1;
    if (Moving) {
        float extent = std::max(box.hi.x - box.lo.x, box.hi.y - box.lo.y);
        intervals = std::clamp(int(extent / 2), 1, N);
    }
    const Vec3 *P0[4];
    for (int c = 0; c < 4; ++c) P0[c] = &g.positions[0][idx[c]];
    float *values = scratch_.data();
    const bool opaque = g.Oi[idx[0]] == Color(1.0f) && g.Oi[idx[1]] == Color(1.0f) &&
                        g.Oi[idx[2]] == Color(1.0f) && g.Oi[idx[3]] == Color(1.0f);

    for (int iv = 0; iv < intervals; ++iv) {
        int s0 = iv * N / intervals, s1 = (iv + 1) * N / intervals;
        int ix0 = x0, ix1 = x1, iy0 = y0, iy1 = y1;
        Bounds2f bound = box;
        if (Moving && intervals > 1) {
            // Interval bound: positions at its ends and at any key inside (piecewise linear).
            float dur = S.shutterClose - S.shutterOpen;
            float ta = S.shutterOpen + dur * s0 / N, tb = S.shutterOpen + dur * s1 / N;
            Bounds2f ib;
            auto addTime = [&](float t) {
                int k;
                float f;
                findKey(g.keyTimes, t, &k, &f);
                for (int c = 0; c < 4; ++c) {
                    const Vec3 &a = g.positions[k][idx[c]];
                    const Vec3 &b = g.positions[std::min(k + 1, keys - 1)][idx[c]];
                    ib.extend(Vec2(a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f));
                }
            };
            addTime(ta);
            addTime(tb);
            for (float kt : g.keyTimes)
                if (kt > ta && kt < tb) addTime(kt);
            ib.lo -= coc;
            ib.hi += coc;
            bound = ib;
            ix0 = std::max(x0, int(std::floor(ib.lo.x)));
            ix1 = std::min(x1, int(std::floor(ib.hi.x)));
            iy0 = std::max(y0, int(std::floor(ib.lo.y)));
            iy1 = std::min(y1, int(std::floor(ib.hi.y)));
        }
        for (int py = iy0; py <= iy1; ++py)
            for (int px = ix0; px <= ix1; ++px) {
                size_t base = S.pixelIndex(px, py) * N;
                for (int si = s0; si < s1; ++si) {
                    size_t s = base + si;
                    // Only samples inside the bound are tested.
                    if (S.x[s] < bound.lo.x || S.x[s] > bound.hi.x || S.y[s] < bound.lo.y ||
                        S.y[s] > bound.hi.y)
                        continue;
                    ++counters_.sampleTests;
                    Vec3 v[4];
                    if (Moving) {
                        int k;
                        float f;
                        findKey(g.keyTimes, S.time[s], &k, &f);
                        int k1 = std::min(k + 1, keys - 1);
                        for (int c = 0; c < 4; ++c)
                            v[c] = lerp(g.positions[k][idx[c]], g.positions[k1][idx[c]], f);
                    } else {
                        for (int c = 0; c < 4; ++c) v[c] = *P0[c];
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
                    float wa, wb, wc;
                    int ia, ib, ic;
                    if (insideTriangle(Vec2(v[0]), Vec2(v[1]), Vec2(v[3]), sp, &wa, &wb, &wc)) {
                        ia = 0, ib = 1, ic = 3;
                    } else if (insideTriangle(Vec2(v[0]), Vec2(v[3]), Vec2(v[2]), sp, &wa, &wb,
                                              &wc)) {
                        ia = 0, ib = 3, ic = 2;
                    } else {
                        continue;
                    }
                    float z = wa * v[ia].z + wb * v[ib].z + wc * v[ic].z;
                    if (!(z >= settings_.nearClip && z <= settings_.farClip)) continue;
                    if (opaque && z >= opaqueZ_[s] && secondZ_.empty()) continue;
                    ++counters_.sampleHits;
                    int va = idx[ia], vb = idx[ib], vc = idx[ic];
                    if (g.smooth) {
                        Color ci = wa * g.Ci[va] + wb * g.Ci[vb] + wc * g.Ci[vc];
                        Color oi = wa * g.Oi[va] + wb * g.Oi[vb] + wc * g.Oi[vc];
                        values[0] = ci.x, values[1] = ci.y, values[2] = ci.z;
                        values[3] = oi.x, values[4] = oi.y, values[5] = oi.z;
                        for (int c = 0; c < channels_; ++c)
                            values[6 + c] = wa * g.channels[va * channels_ + c] +
                                            wb * g.channels[vb * channels_ + c] +
                                            wc * g.channels[vc * channels_ + c];
                    } else {
                        int v0 = idx[0];
                        values[0] = g.Ci[v0].x, values[1] = g.Ci[v0].y, values[2] = g.Ci[v0].z;
                        values[3] = g.Oi[v0].x, values[4] = g.Oi[v0].y, values[5] = g.Oi[v0].z;
                        for (int c = 0; c < channels_; ++c)
                            values[6 + c] = g.channels[v0 * channels_ + c];
                    }
                    store(s, z, values, opaque, g.matte);
                }
            }
    }
}

void Hider::insert(const MicroGrid &g) {
    bool moving = g.keyTimes.size() > 1 && samples_.shutterClose > samples_.shutterOpen;
    bool lens = settings_.depthOfField;
    for (int j = 0; j < g.nv; ++j)
        for (int i = 0; i < g.nu; ++i) {
            if (g.skip && g.skip[j * g.nu + i]) continue;
            if (moving && lens) insertMicropolygon<true, true>(g, i, j);
            else if (moving) insertMicropolygon<true, false>(g, i, j);
            else if (lens) insertMicropolygon<false, true>(g, i, j);
            else insertMicropolygon<false, false>(g, i, j);
        }
}

void Hider::resolve() {
    size_t n = samples_.size();
    color_.assign(3 * n, 0.0f);
    alpha_.assign(n, 0.0f);
    channelOut_.assign(n * channels_, 0.0f);
    if (!fragments_.empty()) nearestZ_ = opaqueZ_;
    std::vector<int> order;
    for (size_t s = 0; s < n; ++s) {
        Color C(0.0f), T(1.0f);  // accumulated colour and transmittance
        float *ch = &channelOut_[s * channels_];
        auto over = [&](const float *v, bool matte) {
            Color ci(v[0], v[1], v[2]), oi(v[3], v[4], v[5]);
            float a = (oi.x + oi.y + oi.z) / 3;
            float t = (T.x + T.y + T.z) / 3;
            if (!matte) {
                C += T * ci;
                for (int c = 0; c < channels_; ++c) ch[c] += t * a * v[6 + c];
            }
            T *= (Color(1.0f) - oi);
        };
        float alphaHeld = 0;  // transmittance lost to matte layers (those add no alpha)
        if (firstFragment_[s] >= 0) {
            order.clear();
            for (int f = firstFragment_[s]; f >= 0; f = fragments_[f].next) order.push_back(f);
            // Depth order, ties by insertion order (deterministic).
            std::sort(order.begin(), order.end(), [&](int a, int b) {
                return fragments_[a].z < fragments_[b].z ||
                       (fragments_[a].z == fragments_[b].z && a < b);
            });
            nearestZ_[s] = std::min(opaqueZ_[s], fragments_[order[0]].z);
            for (int f : order) {
                const Fragment &fr = fragments_[f];
                if (fr.z >= opaqueZ_[s]) break;
                float before = (T.x + T.y + T.z) / 3;
                over(&fragmentValues_[fr.values], fr.matte);
                if (fr.matte) alphaHeld += before - (T.x + T.y + T.z) / 3;
            }
        }
        if (!std::isinf(opaqueZ_[s])) {
            float before = (T.x + T.y + T.z) / 3;
            over(&opaqueValues_[s * stride_], opaqueMatte_[s]);
            if (opaqueMatte_[s]) alphaHeld += before;
        }
        color_[3 * s] = C.x, color_[3 * s + 1] = C.y, color_[3 * s + 2] = C.z;
        alpha_[s] = std::clamp(1 - (T.x + T.y + T.z) / 3 - alphaHeld, 0.0f, 1.0f);
    }
}

}  // namespace penumbra
