#include "shading/shadowmap.h"

#include <OpenImageIO/imageio.h>

#include <cstring>

#include "renderer/util/random.h"

namespace penumbra {

std::shared_ptr<ShadowMap> ShadowMap::load(const std::string &path, std::string *error) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        *error = OIIO::geterror();
        return nullptr;
    }
    const OIIO::ImageSpec &spec = in->spec();
    const OIIO::ParamValue *wc = spec.find_attribute("worldtocamera", OIIO::TypeMatrix);
    const OIIO::ParamValue *ws = spec.find_attribute("worldtoscreen", OIIO::TypeMatrix);
    if (!wc || !ws || spec.nchannels < 1) {
        *error = "it has no worldtocamera and worldtoscreen matrices";
        return nullptr;
    }
    // Stored as RenderMan's row-vector matrices: glm's column-major storage, element for element.
    auto toMat = [](const OIIO::ParamValue *p) {
        const float *v = static_cast<const float *>(p->data());
        Mat4 m;
        for (int i = 0; i < 16; ++i) (&m[0][0])[i] = v[i];
        return m;
    };
    std::vector<float> depth(size_t(spec.width) * spec.height);
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, depth.data())) {
        *error = in->geterror();
        return nullptr;
    }
    error->clear();
    return std::make_shared<ShadowMap>(spec.width, spec.height, std::move(depth), toMat(wc),
                                       toMat(ws));
}

float ShadowMap::occlusion(const Vec3 &P, const ShadowLookup &lk) const {
    DVec4 pc = cameraFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    DVec4 ps = screenFromWorld_ * DVec4(P.x, P.y, P.z, 1.0);
    if (pc.z <= 0 || ps.w <= 0) return 0;  // behind the light: not in its map
    double sx = (ps.x / ps.w + 1) * 0.5 * w_, sy = (1 - ps.y / ps.w) * 0.5 * h_;
    float z = float(pc.z) - lk.bias;
    float half = 0.5f * std::max(lk.width, 1.0f) + 0.5f * lk.blur * float(std::max(w_, h_));
    int n = std::max(1, int(std::lround(std::sqrt(float(std::max(lk.samples, 1))))));
    uint32_t bits[3];
    std::memcpy(bits, &P, sizeof bits);
    Rng rng(hashValues(bits[0], bits[1], bits[2]));
    int occluded = 0, taps = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double tx = sx + half * (2 * (i + rng.uniform()) / n - 1);
            double ty = sy + half * (2 * (j + rng.uniform()) / n - 1);
            int x = int(std::floor(tx)), y = int(std::floor(ty));
            ++taps;
            if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;  // outside the map: lit
            occluded += depthAt(x, y) < z;
        }
    return float(occluded) / float(taps);
}

}  // namespace penumbra
