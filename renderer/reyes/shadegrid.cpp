#include "renderer/reyes/shadegrid.h"

#include <algorithm>

#include "renderer/scene/view.h"

namespace penumbra {

MicroGrid ShadedGrid::micro() const {
    MicroGrid m;
    m.nu = nu;
    m.nv = nv;
    m.keyTimes = primitive->times;
    for (const auto &k : raster) m.positions.push_back(k.data());
    for (const auto &k : cameraP) m.cameraPositions.push_back(k.data());
    m.Ci = Ci.data();
    m.Oi = Oi.data();
    m.channels = channels.data();
    m.skip = skip.data();
    m.matte = primitive->attributes().matte;
    m.smooth = primitive->attributes().smoothShading;
    return m;
}

namespace {

// Bilinear interpolation of a (nu+1) x (nv+1) vertex array at grid coordinates (x, y).
template <typename T>
T sampleGrid(const T *values, int nu, int nv, float x, float y) {
    int i = std::min(int(x), nu - 1), j = std::min(int(y), nv - 1);
    float fx = x - i, fy = y - j;
    const T *row = values + size_t(j) * (nu + 1);
    T bottom = row[i] * (1 - fx) + row[i + 1] * fx;
    T top = row[i + nu + 1] * (1 - fx) + row[i + nu + 2] * fx;
    return bottom * (1 - fy) + top * fy;
}

// Micropolygons whose centre the primitive's trim curves cut away are skipped.
void skipTrimmed(const Grid &g, std::vector<uint8_t> &skip) {
    const ViewPrimitive &view = *g.primitive;
    if (!view.attributes().trim) return;
    const Shape &shape = *view.primitive->shapes[0];
    int nu = g.nu, row = nu + 1;
    for (int j = 0; j < g.nv; ++j)
        for (int i = 0; i < nu; ++i) {
            int k = j * row + i;
            Vec2 centre = 0.25f * (g.uv[k] + g.uv[k + 1] + g.uv[k + row] + g.uv[k + row + 1]);
            if (shape.trimmed(centre)) skip[size_t(j) * nu + i] = 1;
        }
}

// Raster positions per motion key; moving grids keep camera space too: the hider
// interpolates there and projects per sample.
void project(const Grid &g, const Camera &camera, ShadedGrid &out) {
    int n = g.vertexCount();
    out.raster.resize(g.P.size());
    for (size_t k = 0; k < g.P.size(); ++k) {
        out.raster[k].resize(n);
        for (int i = 0; i < n; ++i) out.raster[k][i] = camera.rasterFromCamera(g.P[k][i]);
    }
    if (g.P.size() > 1) out.cameraP = g.P;
}

}  // namespace

ShadedGrid shadeGrid(const Grid &g, const Camera &camera, const ShadingSetup &setup,
                     ShadingPoints &pts) {
    const ViewPrimitive &view = *g.primitive;
    const Attributes &attr = view.attributes();
    int n = g.vertexCount(), nu = g.nu, nv = g.nv;
    // A blurred grid is shaded on a coarser grid over the same parameters and its values
    // spread to the fine vertices: blur coarsens shading, never the outline.
    int su = g.shadeNu > 0 ? std::min(g.shadeNu, nu) : nu;
    int sv = g.shadeNv > 0 ? std::min(g.shadeNv, nv) : nv;
    if (su < nu || sv < nv) {
        Grid coarse;
        coarse.primitive = g.primitive;
        coarse.nu = su, coarse.nv = sv;
        coarse.P.resize(1);
        for (int j = 0; j <= sv; ++j)
            for (int i = 0; i <= su; ++i) {
                float x = float(i) * nu / su, y = float(j) * nv / sv;
                coarse.uv.push_back(sampleGrid(g.uv.data(), nu, nv, x, y));
                coarse.P[0].push_back(sampleGrid(g.P[0].data(), nu, nv, x, y));
            }
        ShadedGrid shaded = shadeGrid(coarse, camera, setup, pts);
        ShadedGrid out;
        out.nu = nu, out.nv = nv;
        out.primitive = &view;
        out.Ci.resize(n), out.Oi.resize(n);
        int channels = int(shaded.channels.size()) / coarse.vertexCount();
        out.channels.resize(size_t(n) * channels);
        std::vector<float> facing(n);
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) {
                int k = j * (nu + 1) + i;
                float x = float(i) * su / nu, y = float(j) * sv / nv;
                out.Ci[k] = sampleGrid(shaded.Ci.data(), su, sv, x, y);
                out.Oi[k] = sampleGrid(shaded.Oi.data(), su, sv, x, y);
                for (int c = 0; c < channels; ++c) {
                    // Channel c of every coarse vertex, a stride apart.
                    auto at = [&](int ci, int cj) {
                        return shaded.channels[(size_t(cj) * (su + 1) + ci) * channels + c];
                    };
                    int ci = std::min(int(x), su - 1), cj = std::min(int(y), sv - 1);
                    float fx = x - ci, fy = y - cj;
                    out.channels[size_t(k) * channels + c] =
                        (at(ci, cj) * (1 - fx) + at(ci + 1, cj) * fx) * (1 - fy) +
                        (at(ci, cj + 1) * (1 - fx) + at(ci + 1, cj + 1) * fx) * fy;
                }
            }
        // Sides 1: a fine micropolygon is skipped when the coarse ones it lies in all are.
        out.skip.assign(size_t(nu) * nv, 0);
        if (attr.sides == 1)
            for (int j = 0; j < nv; ++j)
                for (int i = 0; i < nu; ++i) {
                    int ci = std::min(i * su / nu, su - 1), cj = std::min(j * sv / nv, sv - 1);
                    out.skip[j * nu + i] = shaded.skip[cj * su + ci];
                }
        skipTrimmed(g, out.skip);
        project(g, camera, out);
        return out;
    }
    const std::vector<Vec3> &P = g.P[0];
    float time = view.times[0];

    evaluateShadingInputs(*view.primitive, n, g.uv.data(), nullptr, time, pts);
    // I: from the eye to the point (orthographic: straight along the view), in world space.
    Mat4 worldFromCamera = glm::inverse(camera.cameraFromWorld.at(time));
    for (int i = 0; i < n; ++i)
        pts.I[i] = transformVector(worldFromCamera, camera.projection == ProjectionKind::Perspective
                                                        ? P[i]
                                                        : Vec3(0, 0, P[i].z));
    // Texture footprints from neighbouring vertices (forward differences, backward at the end).
    pts.dsdx.resize(n), pts.dtdx.resize(n), pts.dsdy.resize(n), pts.dtdy.resize(n);
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            int k = j * (nu + 1) + i;
            int ku = i < nu ? k + 1 : k - 1, kv = j < nv ? k + nu + 1 : k - nu - 1;
            float su = i < nu ? 1.0f : -1.0f, sv = j < nv ? 1.0f : -1.0f;
            pts.dsdx[k] = su * (pts.s[ku] - pts.s[k]);
            pts.dtdx[k] = su * (pts.t[ku] - pts.t[k]);
            pts.dsdy[k] = sv * (pts.s[kv] - pts.s[k]);
            pts.dtdy[k] = sv * (pts.t[kv] - pts.t[k]);
        }
    ShadedGrid out;
    out.nu = nu, out.nv = nv;
    out.primitive = &view;
    pts.gridNu = nu, pts.gridNv = nv;
    shadeBatch(pts, attr, setup, 0, out.channels);
    out.Ci = std::move(pts.Ci);
    out.Oi = std::move(pts.Oi);

    // Sides 1: skip micropolygons whose four corners all face away.
    out.skip.assign(size_t(nu) * nv, 0);
    if (attr.sides == 1) {
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                int k = j * (nu + 1) + i;
                int c[4] = {k, k + 1, k + nu + 1, k + nu + 2};
                bool away = true;
                for (int q : c) away = away && glm::dot(pts.Ng[q], pts.I[q]) > 0;
                out.skip[j * nu + i] = away;
            }
    }
    skipTrimmed(g, out.skip);
    project(g, camera, out);
    return out;
}

}  // namespace penumbra
