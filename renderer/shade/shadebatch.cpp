#include "renderer/shade/shadebatch.h"

#include "renderer/shade/queries.h"
#include "shading/surface.h"

namespace penumbra {

int standardOutputComponents(const std::string &n) {
    if (n == "Ci" || n == "Oi" || n == "N" || n == "Ng" || n == "P" || n == "Cs" || n == "Os" ||
        n == "dPdu" || n == "dPdv" || n == "I")
        return 3;
    if (n == "s" || n == "t" || n == "u" || n == "v") return 1;
    return 0;
}

void shadeBatch(ShadingPoints &g, const Attributes &attr, const ShadingSetup &setup, int depth,
                std::vector<float> &channels) {
    int n = g.size;
    const ChannelLayout &layout = *setup.layout;
    g.Ci.assign(n, Color(0.0f));
    g.Oi.assign(n, Color(1.0f));
    if (setup.depthOnly) {
        // What a depth map sees of a surface: its opacity (the null shader).
        g.Oi = g.Os;
        channels.assign(size_t(n) * layout.aovFloats, 0.0f);
        return;
    }
    g.outputs.clear();
    ShadingBatch b = g.batch();
    LightList lights;
    const auto &all = *setup.lights;
    lights.lights.reserve(all.size());
    for (size_t l = 0; l < all.size(); ++l)
        if (l < attr.lightsOn.size() && attr.lightsOn[l] && all[l])
            lights.lights.push_back(all[l].get());
    ShadingContext ctx{lights, *setup.textures};
    ctx.rays = setup.rays;
    ctx.traceReflections = setup.traceReflections || attr.traceReflections;
    ctx.depth = depth;
    ctx.shutterOpen = setup.shutterOpen, ctx.shutterClose = setup.shutterClose;
    ctx.specular = setup.specular;
    ctx.spaces = setup.spaces;
    ctx.shaderLoopLimit = setup.shaderLoopLimit;
    ctx.counts = setup.counts;
    ShadingQueries queries(attr, setup.options);
    ctx.queries = &queries;
    attr.surface->shade(b, ctx);

    // Output variables, in the film's layout: geometric ones in camera space, normals unit
    // length so that maps read directly.
    channels.assign(size_t(n) * layout.aovFloats, 0.0f);
    if (layout.aovs.empty()) return;
    const Mat4 &m = setup.cameraFromWorld;
    Mat4 normalMatrix = glm::transpose(glm::inverse(m));
    std::vector<Vec3> camera(n);
    auto inCamera = [&](const std::vector<Vec3> &src, char kind) {
        for (int i = 0; i < n; ++i)
            camera[i] = kind == 'p'   ? transformPoint(m, src[i])
                        : kind == 'n' ? glm::normalize(transformNormal(normalMatrix, src[i]))
                                      : transformVector(m, src[i]);
        return &camera[0].x;
    };
    for (const ChannelLayout::Aov &aov : layout.aovs) {
        const float *src = nullptr;
        int comps = aov.components;
        const std::string &name = aov.name;
        if (name == "N")
            src = inCamera(g.N, 'n');
        else if (name == "Ng")
            src = inCamera(g.Ng, 'n');
        else if (name == "P")
            src = inCamera(g.P, 'p');
        else if (name == "I")
            src = inCamera(g.I, 'v');
        else if (name == "dPdu")
            src = inCamera(g.dPdu, 'v');
        else if (name == "dPdv")
            src = inCamera(g.dPdv, 'v');
        else if (name == "Cs")
            src = &g.Cs[0].x;
        else if (name == "Os")
            src = &g.Os[0].x;
        else if (name == "Ci")
            src = &g.Ci[0].x;
        else if (name == "Oi")
            src = &g.Oi[0].x;
        else if (name == "s")
            src = g.s.data();
        else if (name == "t")
            src = g.t.data();
        else if (name == "u")
            src = g.u.data();
        else if (name == "v")
            src = g.v.data();
        else
            for (const BatchOutput &v : g.outputs)
                if (v.name == name && v.components == comps) src = v.data.data();
        if (!src)
            for (const PointVar &v : g.vars)
                if (v.name == name && v.components == comps) src = v.data.data();
        if (!src || n == 0) continue;
        for (int i = 0; i < n; ++i)
            for (int c = 0; c < comps; ++c)
                channels[size_t(i) * layout.aovFloats + aov.offset + c] = src[i * comps + c];
    }
}

}  // namespace penumbra
