#include "shading/shadowmap.h"

#include <cstring>
#include <limits>

#include "renderer/image/imagefile.h"
#include "renderer/util/random.h"

namespace penumbra {

std::shared_ptr<ShadowMap> ShadowMap::load(const std::string &path, std::string *error) {
    Image image;
    *error = readImageFile(path, image);
    if (!error->empty()) return nullptr;
    const std::vector<float> *wc = image.attributes.findFloats("worldtocamera", 16);
    const std::vector<float> *ws = image.attributes.findFloats("worldtoscreen", 16);
    if (!wc || !ws) {
        *error = "it has no worldtocamera and worldtoscreen matrices";
        return nullptr;
    }
    // Rendered colour images carry the camera too: a map is one channel of float depth.
    if (image.channelCount() != 1 || image.types[0] != PixelType::Float) {
        *error = "it is not one channel of float depth";
        return nullptr;
    }
    // Stored as RenderMan's row-vector matrices: glm's column-major storage, element for element.
    auto toMat = [](const std::vector<float> &v) {
        Mat4 m;
        for (int i = 0; i < 16; ++i) (&m[0][0])[i] = v[size_t(i)];
        return m;
    };
    return std::make_shared<ShadowMap>(image.width, image.height, std::move(image.pixels),
                                       toMat(*wc), toMat(*ws));
}

ShadowMap::ShadowMap(int w, int h, std::vector<float> depth, const Mat4 &cameraFromWorld,
                     const Mat4 &screenFromWorld)
    : w_(w),
      h_(h),
      depth_(std::move(depth)),
      cameraFromWorld_(cameraFromWorld),
      screenFromWorld_(screenFromWorld) {
    Mat4 screenFromCamera = screenFromWorld_ * glm::inverse(cameraFromWorld_);
    texelsPerTangentX_ = 0.5 * w_ * screenFromCamera[0][0];
    texelsPerTangentY_ = 0.5 * h_ * screenFromCamera[1][1];
    nearestDepth_ = std::numeric_limits<float>::infinity();
    for (float z : depth_)
        if (z > 0 && z < nearestDepth_) nearestDepth_ = z;
    for (int lw = w_, lh = h_; lw > 1 || lh > 1;) {
        const float *src = minLevels_.empty() ? depth_.data() : minLevels_.back().data();
        int nw = (lw + 1) / 2, nh = (lh + 1) / 2;
        std::vector<float> level(size_t(nw) * nh);
        for (int y = 0; y < nh; ++y)
            for (int x = 0; x < nw; ++x) {
                float m = src[size_t(2 * y) * lw + 2 * x];
                if (2 * x + 1 < lw) m = std::min(m, src[size_t(2 * y) * lw + 2 * x + 1]);
                if (2 * y + 1 < lh) {
                    m = std::min(m, src[size_t(2 * y + 1) * lw + 2 * x]);
                    if (2 * x + 1 < lw) m = std::min(m, src[size_t(2 * y + 1) * lw + 2 * x + 1]);
                }
                level[size_t(y) * nw + x] = m;
            }
        minLevels_.push_back(std::move(level));
        lw = nw, lh = nh;
    }
}

float ShadowMap::minDepth(int x0, int y0, int x1, int y1) const {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0);
    x1 = std::min(x1, w_ - 1), y1 = std::min(y1, h_ - 1);
    if (x0 > x1 || y0 > y1) return std::numeric_limits<float>::infinity();
    int level = 0;
    while (((x1 - x0) >> level) > 2 || ((y1 - y0) >> level) > 2) ++level;
    level = std::min(level, int(minLevels_.size()));
    float m = std::numeric_limits<float>::infinity();
    int lw = w_, lh = h_;
    for (int l = 0; l < level; ++l) lw = (lw + 1) / 2, lh = (lh + 1) / 2;
    const float *d = level == 0 ? depth_.data() : minLevels_[level - 1].data();
    for (int y = y0 >> level; y <= (y1 >> level) && y < lh; ++y)
        for (int x = x0 >> level; x <= (x1 >> level) && x < lw; ++x)
            m = std::min(m, d[size_t(y) * lw + x]);
    return m;
}

namespace {

// Taps stratified over n x n cells, jittered from a hash of the point: the same answer on
// every run and thread.
Rng tapRng(const Vec3 &P, uint32_t salt) {
    uint32_t bits[3];
    std::memcpy(bits, &P, sizeof bits);
    return Rng(hashValues(bits[0], bits[1], bits[2], salt));
}

int tapsPerSide(int samples) {
    return std::max(1, int(std::lround(std::sqrt(float(std::max(samples, 1))))));
}

}  // namespace

float ShadowMap::boxOcclusion(double sx, double sy, double hx, double hy, double z) const {
    double x0 = sx - hx, x1 = sx + hx, y0 = sy - hy, y1 = sy + hy, sum = 0;
    for (int y = int(std::floor(y0)); y < int(std::ceil(y1)); ++y) {
        double wy = std::min(y + 1.0, y1) - std::max(double(y), y0);
        if (y < 0 || y >= h_ || wy <= 0) continue;  // outside the map: lit
        for (int x = int(std::floor(x0)); x < int(std::ceil(x1)); ++x) {
            double wx = std::min(x + 1.0, x1) - std::max(double(x), x0);
            if (x < 0 || x >= w_ || wx <= 0) continue;
            if (depthAt(x, y) < z) sum += wx * wy;
        }
    }
    return float(sum / (4 * hx * hy));
}

float ShadowMap::boxOcclusion(double sx, double sy, double hx, double hy, double z, int n,
                              Rng &rng) const {
    // Small boxes exactly; larger ones by n x n stratified taps (outside the map: lit).
    if (hx <= 4 && hy <= 4) return boxOcclusion(sx, sy, hx, hy, z);
    int occluded = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int x = int(std::floor(sx + hx * (2 * (i + rng.uniform()) / n - 1)));
            int y = int(std::floor(sy + hy * (2 * (j + rng.uniform()) / n - 1)));
            if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
            occluded += depthAt(x, y) < z;
        }
    return float(occluded) / float(n * n);
}

float ShadowMap::areaOcclusion(const Vec3 &P, Vec2 halfSize, const ShadowLookup &lk) const {
    DVec4 pc = cameraFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    DVec4 ps = screenFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    if (pc.z <= 0 || ps.w <= 0 || !(nearestDepth_ < pc.z)) return 0;
    double sx = (ps.x / ps.w + 1) * 0.5 * w_, sy = (1 - ps.y / ps.w) * 0.5 * h_;
    double zp = pc.z, z = zp - lk.bias;
    double kx = texelsPerTangentX_ * halfSize.x, ky = texelsPerTangentY_ * halfSize.y;
    // A blocker at depth d lies within halfSize * (1/d - 1/zp) (in tangent units) of P's
    // projection. The nearest geometry in the map bounds the region to search; the nearest in
    // that region bounds it tighter, and so on, until it stops shrinking.
    double nearest = nearestDepth_, rx = 0, ry = 0;
    for (int pass = 0; pass < 4; ++pass) {
        double reach = 1 / nearest - 1 / zp;
        rx = std::min(kx * reach, 0.25 * w_), ry = std::min(ky * reach, 0.25 * h_);
        double d = minDepth(int(std::floor(sx - rx)), int(std::floor(sy - ry)),
                            int(std::floor(sx + rx)), int(std::floor(sy + ry)));
        if (!(d < z)) return 0;  // nothing in reach is nearer than P: fully lit
        if (d <= nearest * 1.001) break;
        nearest = d;
    }
    int n = tapsPerSide(lk.samples);
    Rng rng = tapRng(P, 1);
    double inverseDepthSum = 0;
    int blockers = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double ox = rx * (2 * (i + rng.uniform()) / n - 1);
            double oy = ry * (2 * (j + rng.uniform()) / n - 1);
            int x = int(std::floor(sx + ox)), y = int(std::floor(sy + oy));
            if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
            double d = depthAt(x, y);
            if (!(d < z) || d <= 0) continue;
            double r = 1 / d - 1 / zp;
            if (std::abs(ox) <= kx * r + 0.5 && std::abs(oy) <= ky * r + 0.5) {
                inverseDepthSum += 1 / d;
                ++blockers;
            }
        }
    if (blockers == 0) return 0;
    // The penumbra of a blocker at the mean inverse depth, as a PCF box.
    double r = inverseDepthSum / blockers - 1 / zp;
    double least = 0.5 * std::max(lk.width, timeSampled_ ? 8.0f : 1.0f);
    double wx = std::max(kx * r, least), wy = std::max(ky * r, least);
    return boxOcclusion(sx, sy, wx, wy, z, n, rng);
}

float ShadowMap::occlusion(const Vec3 &P, const ShadowLookup &lk) const {
    DVec4 pc = cameraFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    DVec4 ps = screenFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    if (pc.z <= 0 || ps.w <= 0) return 0;  // behind the light: not in its map
    double sx = (ps.x / ps.w + 1) * 0.5 * w_, sy = (1 - ps.y / ps.w) * 0.5 * h_;
    float z = float(pc.z) - lk.bias;
    float half = 0.5f * std::max(lk.width, timeSampled_ ? 8.0f : 1.0f) +
                 0.5f * lk.blur * float(std::max(w_, h_));
    Rng rng = tapRng(P, 0);
    return boxOcclusion(sx, sy, half, half, z, tapsPerSide(lk.samples), rng);
}

}  // namespace penumbra
