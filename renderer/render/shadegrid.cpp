#include "renderer/render/shadegrid.h"

#include "shading/surface.h"

namespace penumbra {

int standardOutputComponents(const std::string &n) {
    if (n == "Ci" || n == "Oi" || n == "N" || n == "Ng" || n == "P" || n == "Cs" || n == "Os" ||
        n == "dPdu" || n == "dPdv" || n == "I")
        return 3;
    if (n == "s" || n == "t" || n == "u" || n == "v") return 1;
    return 0;
}

MicroGrid ShadedGrid::micro() const {
    MicroGrid m;
    m.nu = grid.nu;
    m.nv = grid.nv;
    m.keyTimes = grid.primitive->times;
    for (const auto &k : grid.raster) m.positions.push_back(k.data());
    for (const auto &k : cameraP) m.cameraPositions.push_back(k.data());
    m.Ci = grid.Ci.data();
    m.Oi = grid.Oi.data();
    m.channels = channels.data();
    m.skip = skip.data();
    m.matte = grid.primitive->attributes->matte;
    m.smooth = grid.primitive->attributes->smoothShading;
    return m;
}

void shadeGrid(ShadedGrid &out, const Scene &scene, const Camera &camera,
               const ChannelLayout &layout, const TextureService &textures) {
    Grid &g = out.grid;
    const Attributes &attr = *g.primitive->attributes;
    int n = g.vertexCount(), nu = g.nu, nv = g.nv;
    const std::vector<Vec3> &P = g.P[0];

    // I: from the eye to the point (orthographic: straight along z).
    std::vector<Vec3> I(n);
    for (int i = 0; i < n; ++i)
        I[i] = camera.projection == ProjectionKind::Perspective ? P[i] : Vec3(0, 0, P[i].z);
    // Texture footprints from neighbouring vertices (forward differences, backward at the end).
    std::vector<float> dsdx(n), dtdx(n), dsdy(n), dtdy(n);
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            int k = j * (nu + 1) + i;
            int ku = i < nu ? k + 1 : k - 1, kv = j < nv ? k + nu + 1 : k - nu - 1;
            float su = i < nu ? 1.0f : -1.0f, sv = j < nv ? 1.0f : -1.0f;
            dsdx[k] = su * (g.s[ku] - g.s[k]);
            dtdx[k] = su * (g.t[ku] - g.t[k]);
            dsdy[k] = sv * (g.s[kv] - g.s[k]);
            dtdy[k] = sv * (g.t[kv] - g.t[k]);
        }
    g.Ci.assign(n, Color(0.0f));
    g.Oi.assign(n, Color(1.0f));

    ShadingBatch b;
    b.size = n;
    b.P = P.data(), b.N = g.N.data(), b.Ng = g.Ng.data(), b.I = I.data();
    b.dPdu = g.dPdu.data(), b.dPdv = g.dPdv.data();
    b.u = g.u.data(), b.v = g.v.data(), b.s = g.s.data(), b.t = g.t.data();
    b.dsdx = dsdx.data(), b.dtdx = dtdx.data(), b.dsdy = dsdy.data(), b.dtdy = dtdy.data();
    b.Cs = g.Cs.data(), b.Os = g.Os.data();
    for (const GridVar &v : g.vars) b.vars.push_back({v.name, v.components, v.data.data()});
    b.worldFromCamera = glm::inverse(scene.options.cameraFromWorld.matrices[0]);
    b.Ci = g.Ci.data(), b.Oi = g.Oi.data();

    LightList lights;
    for (size_t l = 0; l < scene.lights.size(); ++l)
        if (l < attr.lightsOn.size() && attr.lightsOn[l] && scene.lights[l].shader)
            lights.lights.push_back(scene.lights[l].shader.get());
    attr.surface->shade(b, lights, textures);

    // Output variables, in the film's layout; normals unit length so that maps read directly.
    out.channels.assign(size_t(n) * layout.aovFloats, 0.0f);
    std::vector<Vec3> unitN, unitNg;
    if (layout.find("N")) {
        unitN.resize(n);
        for (int i = 0; i < n; ++i) unitN[i] = glm::normalize(g.N[i]);
    }
    if (layout.find("Ng")) {
        unitNg.resize(n);
        for (int i = 0; i < n; ++i) unitNg[i] = glm::normalize(g.Ng[i]);
    }
    for (const ChannelLayout::Aov &aov : layout.aovs) {
        const float *src = nullptr;
        int comps = aov.components;
        const std::string &name = aov.name;
        if (name == "N")
            src = &unitN[0].x;
        else if (name == "Ng")
            src = &unitNg[0].x;
        else if (name == "P")
            src = &P[0].x;
        else if (name == "I")
            src = &I[0].x;
        else if (name == "Cs")
            src = &g.Cs[0].x;
        else if (name == "Os")
            src = &g.Os[0].x;
        else if (name == "Ci")
            src = &g.Ci[0].x;
        else if (name == "Oi")
            src = &g.Oi[0].x;
        else if (name == "dPdu")
            src = &g.dPdu[0].x;
        else if (name == "dPdv")
            src = &g.dPdv[0].x;
        else if (name == "s")
            src = g.s.data();
        else if (name == "t")
            src = g.t.data();
        else if (name == "u")
            src = g.u.data();
        else if (name == "v")
            src = g.v.data();
        else
            for (const GridVar &v : g.vars)
                if (v.name == name && v.components == comps) src = v.data.data();
        if (!src) continue;
        for (int i = 0; i < n; ++i)
            for (int c = 0; c < comps; ++c)
                out.channels[size_t(i) * layout.aovFloats + aov.offset + c] = src[i * comps + c];
    }

    // Sides 1: skip micropolygons whose four corners all face away.
    out.skip.assign(size_t(nu) * nv, 0);
    if (attr.sides == 1) {
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                int k = j * (nu + 1) + i;
                int c[4] = {k, k + 1, k + nu + 1, k + nu + 2};
                bool away = true;
                for (int q : c) away = away && glm::dot(g.Ng[q], I[q]) > 0;
                out.skip[j * nu + i] = away;
            }
    }

    // Raster positions per motion key.
    g.raster.resize(g.P.size());
    for (size_t k = 0; k < g.P.size(); ++k) {
        g.raster[k].resize(n);
        for (int i = 0; i < n; ++i) g.raster[k][i] = camera.rasterFromCamera(g.P[k][i]);
    }
    // Moving grids keep camera space: the hider interpolates there and projects per sample.
    if (g.P.size() > 1) out.cameraP = g.P;
    // The hider needs only raster positions and values: free the shading inputs now.
    g.P = {};
    g.N = g.Ng = g.dPdu = g.dPdv = {};
    g.u = g.v = g.s = g.t = {};
    g.Cs = g.Os = {};
    g.vars = {};
}

}  // namespace penumbra
