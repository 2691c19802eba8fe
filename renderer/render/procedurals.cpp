#include "renderer/render/procedurals.h"

#include <algorithm>
#include <cmath>

#include "renderer/scene/camera.h"

namespace penumbra {

namespace {

// Whether anything but the camera looks at the scene this frame: light maps or shadow rays,
// reflection maps or traced reflections, or the ray tracer itself.
bool othersLook(const Scene &scene, HiderKind hider) {
    if (hider == HiderKind::RayTrace) return true;
    for (const LightInstance &l : scene.lights)
        if (l.shadows != LightShadows::None) return true;
    auto looks = [](const Attributes &a) { return !a.reflectionMap.empty() || a.traceReflections; };
    for (const Primitive &p : scene.primitives)
        if (looks(*p.attributes)) return true;
    for (const Procedural &p : scene.procedurals)
        if (looks(*p.attributes)) return true;
    return false;
}

// The procedural's bound in camera space over the shutter, held by both its and the camera's
// keys (motion is linear between keys, so the keys' boxes hold the path).
Bounds3f cameraBound(const Procedural &p, const Camera &camera) {
    std::vector<float> times = mergeTimes(p.worldFromObject.times, camera.cameraFromWorld.times);
    Bounds3f box;
    for (float t : times) {
        Mat4 m = camera.cameraFromWorld.at(t) * p.worldFromObject.at(t);
        for (int c = 0; c < 8; ++c)
            box.extend(transformPoint(m, Vec3((c & 1) ? p.bound.hi.x : p.bound.lo.x,
                                              (c & 2) ? p.bound.hi.y : p.bound.lo.y,
                                              (c & 4) ? p.bound.hi.z : p.bound.lo.z)));
    }
    return box;
}

}  // namespace

Scene withVisibleProcedurals(const Scene &scene, HiderKind hider, Diagnostics &diagnostics,
                             ProceduralCounts *counts) {
    Scene out = scene;
    out.procedurals.clear();
    Camera camera = Camera::fromOptions(scene.options);
    bool all = othersLook(scene, hider);
    float margin = std::ceil(std::max(scene.options.filter.xwidth, scene.options.filter.ywidth));
    std::vector<Procedural> pending = scene.procedurals;
    while (!pending.empty()) {
        Procedural p = std::move(pending.back());
        pending.pop_back();
        if (!all && !camera.mayReach(cameraBound(p, camera), margin, margin)) {
            ++counts->unread;
            continue;
        }
        ++counts->read;
        if (!p.reader) throw RibError(p.where, "Procedural: nothing here can read it");
        ProceduralGeometry g = p.reader(p, diagnostics);
        applyAccuracy(g.primitives, p.options.accuracy);
        for (Primitive &prim : g.primitives) out.primitives.push_back(std::move(prim));
        for (Procedural &q : g.procedurals) pending.push_back(std::move(q));
    }
    for (size_t i = 0; i < out.primitives.size(); ++i) out.primitives[i].id = int(i);
    return out;
}

}  // namespace penumbra
