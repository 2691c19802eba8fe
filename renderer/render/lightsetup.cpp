#include "renderer/render/lightsetup.h"

#include <chrono>

#include "renderer/render/automaps.h"
#include "shading/arealight.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;

// The base name of a standard light: "shadowspot" and "spotlight" are both "spot".
std::string baseName(const std::string &name) {
    if (name == "shadowspot" || name == "spotlight") return "spot";
    if (name == "shadowdistant" || name == "distantlight") return "distant";
    if (name == "shadowpoint" || name == "pointlight") return "point";
    return name;
}

Vec3 lightPoint(const LightInstance &light, const char *name, Vec3 fallback) {
    std::vector<float> v = light.params.getFloats(name);
    return transformPoint(light.worldFromLight, v.size() >= 3 ? Vec3(v[0], v[1], v[2]) : fallback);
}

// Every primitive's world samples, for views that must cover the scene.
Bounds3f sceneBox(const Scene &scene, const WorldPoints &points, int excludeAreaLight) {
    Bounds3f b;
    for (size_t i = 0; i < scene.primitives.size(); ++i) {
        if (isEmitterOf(scene.primitives[i], excludeAreaLight)) continue;
        for (const Vec3 &q : points[i]) b.extend(q);
    }
    return b;
}

struct MapTally {
    LightStats &stats;
    void count(MapSource s, const ShadowMap &map) {
        if (s == MapSource::Rendered) ++stats.maps;
        if (s == MapSource::Reused) ++stats.mapsReused;
        stats.mapBytes += map.bytes();
    }
};

// The depth maps of a spot, distant or point light.
std::vector<std::shared_ptr<const ShadowMap>> standardMaps(const Scene &scene,
                                                           const LightInstance &light,
                                                           const RenderSettings &settings,
                                                           Diagnostics &diagnostics, MapTally tally,
                                                           const WorldPoints &points) {
    Vec3 from = lightPoint(light, "from", Vec3(0, 0, 0));
    Vec3 to = lightPoint(light, "to", Vec3(0, 0, 1));
    std::string kind = baseName(light.name);
    std::vector<std::shared_ptr<const ShadowMap>> maps;
    MapSource cached = MapSource::Rendered;
    DepthView view;
    view.size = light.mapSize;
    if (kind == "spot") {
        // A square view wide enough for the cone.
        float cone = light.params.getFloat("coneangle", radians(30));
        view.lightFromWorld = lookAt(from, to);
        view.fov = std::clamp(2 * cone * 180 / Pi * 1.1f, 5.0f, 170.0f);
        maps.push_back(renderDepthMap(scene, view, settings, diagnostics, points, &cached));
        tally.count(cached, *maps.back());
    } else if (kind == "distant") {
        // An orthographic view along the light over the whole scene, its eye outside it.
        Bounds3f b = sceneBox(scene, points, -1);
        if (b.empty()) return maps;
        Vec3 centre = 0.5f * (b.lo + b.hi);
        float radius = std::max(0.5f * glm::length(b.hi - b.lo), 1e-3f);
        Vec3 dir = glm::normalize(to - from);
        view.perspective = false;
        view.lightFromWorld = lookAt(centre - dir * (2 * radius), centre);
        view.halfWidth = radius * 1.01f;
        maps.push_back(renderDepthMap(scene, view, settings, diagnostics, points, &cached));
        tally.count(cached, *maps.back());
    } else if (kind == "point") {
        // Six 90-degree faces (px nx py ny pz nz), a little wider so that their seams overlap.
        const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const Vec3 &a : axes) {
            view.lightFromWorld = lookAt(from, from + a);
            view.fov = 92;
            maps.push_back(renderDepthMap(scene, view, settings, diagnostics, points, &cached));
            tally.count(cached, *maps.back());
        }
    }
    return maps;
}

// The depth maps of an area light: one from the centre of each stratum of its emitter.
AreaShadowMaps areaMaps(const Scene &scene, int index, const Emitter &emitter, bool twoSided,
                        const RenderSettings &settings, Diagnostics &diagnostics, MapTally tally,
                        const WorldPoints &points) {
    const LightInstance &light = scene.lights[index];
    AreaShadowMaps shadows;
    int m = std::max(1, int(std::lround(std::sqrt(float(std::max(light.mapCount, 1))))));
    shadows.mx = shadows.my = m;
    shadows.lookup.samples = light.params.getCount("shadowsamples", 16);
    shadows.lookup.bias = light.params.getFloat("bias", shadows.lookup.bias);
    Bounds3f all = sceneBox(scene, points, index);
    Vec3 centroid = all.empty() ? Vec3(0.0f) : 0.5f * (all.lo + all.hi);
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a) {
            // The map at the stratum's centre looks along the emitter's normal (toward the
            // scene for a two-sided emitter), wide enough for all the scene in front of it.
            Emitter::Point c = emitter.sample(Vec2((a + 0.5f) / m, (b + 0.5f) / m));
            Vec3 origin = c.P, axis = glm::normalize(c.N);
            if (twoSided && glm::dot(centroid - origin, axis) < 0) axis = -axis;
            DepthView view;
            view.size = light.mapSize;
            view.excludeAreaLight = index;
            view.depthFilter = DepthFilter::Min;
            view.jitter = true;
            view.lightFromWorld = lookAt(origin, origin + axis);
            float tangent = 0.1f;
            for (size_t i = 0; i < scene.primitives.size(); ++i) {
                if (isEmitterOf(scene.primitives[i], index)) continue;
                for (const Vec3 &q : points[i]) {
                    Vec3 l = transformPoint(view.lightFromWorld, q);
                    if (l.z > 1e-4f)
                        tangent = std::max({tangent, std::abs(l.x) / l.z, std::abs(l.y) / l.z});
                }
            }
            view.fov = 2 * std::atan(std::min(tangent * 1.05f, 3.7320508f)) * 180 / Pi;
            MapSource cached = MapSource::Rendered;
            shadows.maps.push_back(
                renderDepthMap(scene, view, settings, diagnostics, points, &cached));
            tally.count(cached, *shadows.maps.back());
            // The stratum's half extent along the map's axes, from its corners.
            Bounds3f extent;
            for (int k = 0; k < 4; ++k) {
                float e = 1e-4f;
                Vec2 u((a + (k & 1 ? 1 - e : e)) / m, (b + (k & 2 ? 1 - e : e)) / m);
                extent.extend(transformPoint(view.lightFromWorld, emitter.sample(u).P));
            }
            shadows.halfSize.push_back(0.5f * Vec2(extent.hi - extent.lo));
        }
    return shadows;
}

std::shared_ptr<LightShader> buildAreaLight(const Scene &scene, int index, HiderKind hider,
                                            const RenderSettings &settings,
                                            Diagnostics &diagnostics, MapTally tally,
                                            const WorldPoints *points) {
    const LightInstance &light = scene.lights[index];
    Emitter emitter;
    bool twoSided = false;
    constexpr int g = 16;
    std::vector<Vec2> uv((g + 1) * (g + 1));
    for (int j = 0; j <= g; ++j)
        for (int i = 0; i <= g; ++i) uv[j * (g + 1) + i] = Vec2(i / float(g), j / float(g));
    for (const Primitive &p : scene.primitives) {
        if (!isEmitterOf(p, index)) continue;
        std::vector<Vec3> P(uv.size());
        p.worldPositions(0, int(uv.size()), uv.data(), P.data());
        // Normals follow the orientation as the frame camera sees it (Primitive::flipNormals).
        bool mirrored = glm::determinant(p.worldFromObject[0]) < 0;
        emitter.addGrid(g, std::move(P), p.flipNormals != mirrored);
        twoSided |= p.attributes->sides == 2;
    }
    if (emitter.empty()) {
        diagnostics.warningOnce("arealight-empty:" + std::to_string(index), light.where,
                                "area light \"" + light.name +
                                    "\" has no geometry in its attribute block; it gives no light");
        return nullptr;
    }
    Color color = light.params.getFloat("intensity", 1.0f) * Color(1.0f);
    if (std::vector<float> c = light.params.getFloats("lightcolor"); c.size() >= 3)
        color *= Color(c[0], c[1], c[2]);
    int samples = light.params.getCount("samples", 16);
    std::shared_ptr<const LightVisibility> visibility;
    if (light.shadows == LightShadows::Rays ||
        (light.shadows == LightShadows::Automatic && hider == HiderKind::RayTrace))
        visibility = makeRayVisibility();
    else if (light.shadows == LightShadows::Automatic)
        visibility = makeAreaMapVisibility(
            areaMaps(scene, index, emitter, twoSided, settings, diagnostics, tally, *points));
    return makeAreaLight(color, samples, std::move(emitter), twoSided, std::move(visibility),
                         uint64_t(index));
}

}  // namespace

FrameLights setupLights(const Scene &scene, HiderKind hider, const RenderSettings &settings,
                        Diagnostics &diagnostics) {
    FrameLights out;
    out.shaders.assign(scene.lights.size(), nullptr);
    out.stats.assign(scene.lights.size(), LightStats{});
    // Maps are rendered only in REYES frames, and only for lights that ask for them.
    bool maps = false;
    for (const LightInstance &l : scene.lights)
        maps |= l.shadows == LightShadows::Automatic && hider == HiderKind::Hidden;
    WorldPoints points;
    if (maps) points = sceneWorldPoints(scene);  // bounds and map keys, once for every map
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const LightInstance &light = scene.lights[i];
        LightStats &stats = out.stats[i];
        stats.name = light.name;
        if (!light.builtin) continue;
        if (light.makeShader) {
            out.shaders[i] = light.makeShader(light.worldFromLight);
            continue;
        }
        auto t0 = Clock::now();
        MapTally tally{stats};
        bool rays = light.shadows == LightShadows::Rays ||
                    (light.shadows == LightShadows::Automatic && hider == HiderKind::RayTrace);
        if (light.area) {
            out.shaders[i] =
                buildAreaLight(scene, int(i), hider, settings, diagnostics, tally, &points);
        } else if (rays) {
            out.shaders[i] = makeLightShader(light.name, light.params, light.worldFromLight,
                                             light.where, makeRayVisibility());
        } else if (light.shadows == LightShadows::Automatic) {
            auto made = standardMaps(scene, light, settings, diagnostics, tally, points);
            std::shared_ptr<const LightVisibility> visibility;
            if (!made.empty())
                visibility =
                    makeMapVisibility(std::move(made), {}, shadowLookupParams(light.params),
                                      lightPoint(light, "from", Vec3(0.0f)), light.where);
            out.shaders[i] = makeLightShader(light.name, light.params, light.worldFromLight,
                                             light.where, visibility);
        } else {
            out.shaders[i] =
                makeLightShader(light.name, light.params, light.worldFromLight, light.where);
        }
        stats.mapSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    return out;
}

}  // namespace penumbra
