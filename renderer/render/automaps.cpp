#include "renderer/render/automaps.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include <tbb/parallel_for.h>

#include "renderer/film/film.h"
#include "renderer/scene/camera.h"
#include "renderer/util/random.h"
#include "shading/arealight.h"
#include "shading/surface.h"

namespace penumbra {

Mat4 lookAt(const Vec3 &from, const Vec3 &to) {
    glm::dvec3 z = glm::normalize(glm::dvec3(to - from));
    glm::dvec3 up = std::abs(z.y) > 0.99 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
    // Left-handed camera space: x = up x z, y = z x x (the numeric cross products).
    glm::dvec3 x = glm::normalize(glm::cross(up, z)), y = glm::cross(z, x);
    glm::dvec3 f(from);
    Mat4 m(1.0);
    for (int c = 0; c < 3; ++c) {
        m[c][0] = x[c];
        m[c][1] = y[c];
        m[c][2] = z[c];
    }
    m[3][0] = -glm::dot(x, f), m[3][1] = -glm::dot(y, f), m[3][2] = -glm::dot(z, f);
    return m;
}

// World-space points spread over a primitive at every motion key (each through the camera of
// its own time): enough to bound it.
std::vector<Vec3> worldSamples(const Primitive &p, const TransformKeys &cameraFromWorld) {
    constexpr int n = 5;  // samplesPerKey = n * n
    Vec2 uv[n * n];
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) uv[j * n + i] = Vec2(i / float(n - 1), j / float(n - 1));
    std::vector<Vec3> out;
    Vec3 P[n * n];
    for (int key = 0; key < int(p.times.size()); ++key) {
        p.positions(key, n * n, uv, P);
        Mat4 worldFromCamera = glm::inverse(cameraFromWorld.at(p.times[key]));
        for (const Vec3 &q : P) out.push_back(transformPoint(worldFromCamera, q));
    }
    return out;
}

WorldPoints sceneWorldPoints(const Scene &scene) {
    WorldPoints points(scene.primitives.size());
    tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
        points[i] = worldSamples(scene.primitives[i], scene.options.cameraFromWorld);
    });
    return points;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr int samplesPerKey = 25;  // of worldSamples

bool isEmitterOf(const Primitive &p, int areaLight) {
    return areaLight >= 0 && p.attributes->areaLight == areaLight;
}

// Whether a primitive moves in the world (not only against a moving camera).
bool movesInWorld(const Primitive &p, const std::vector<Vec3> &w) {
    if (!p.isMoving()) return false;
    float extent = 0;
    for (int i = 0; i < samplesPerKey; ++i) extent = std::max(extent, glm::length(w[i] - w[0]));
    for (size_t i = samplesPerKey; i < w.size(); ++i)
        if (glm::length(w[i] - w[i % samplesPerKey]) > 1e-5f * std::max(extent, 1.0f)) return true;
    return false;
}

struct Box {
    Vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
    void add(const Vec3 &p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
    bool empty() const { return !(lo.x <= hi.x); }
};

// Whether a light-space box can touch the view's frustum (conservatively).
bool touchesView(const Box &b, const DepthView &v) {
    if (b.empty()) return false;
    if (!v.perspective)
        return b.hi.x >= -v.halfWidth && b.lo.x <= v.halfWidth && b.hi.y >= -v.halfWidth &&
               b.lo.y <= v.halfWidth && b.hi.z > 0;
    float t = std::tan(radians(v.fov) / 2) * b.hi.z;
    return b.hi.z > 0 && b.lo.x <= t && b.hi.x >= -t && b.lo.y <= t && b.hi.y >= -t;
}

// What a map depends on: a hash of its discrete settings, and the numbers that are compared
// with a tolerance (the view, and the positions at every key, times and opacity of what it can
// see), so the roundings of another camera, or of a camera moving between frames, do not make
// a still scene look changed.
struct ViewPrint {
    uint64_t key;
    std::vector<float> values;
};

ViewPrint viewPrint(const Scene &scene, const DepthView &view, const WorldPoints &points) {
    ViewPrint f;
    f.key = hashValues(uint64_t(view.size), view.perspective, uint64_t(view.depthFilter),
                       uint64_t(int64_t(view.excludeAreaLight)));
    f.key = hashValues(f.key, view.jitter);
    f.values = {view.fov, view.halfWidth, scene.options.shutterOpen, scene.options.shutterClose};
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) f.values.push_back(float(view.lightFromWorld[c][r]));
    for (size_t i = 0; i < scene.primitives.size(); ++i) {
        const Primitive &p = scene.primitives[i];
        if (isEmitterOf(p, view.excludeAreaLight)) continue;
        const std::vector<Vec3> &pts = points[i];
        Box b;
        for (const Vec3 &q : pts) b.add(transformPoint(view.lightFromWorld, q));
        if (!touchesView(b, view)) continue;
        f.key = hashValues(f.key, uint64_t(p.times.size()));
        f.values.push_back(p.attributes->opacity.x);
        f.values.insert(f.values.end(), p.times.begin(), p.times.end());
        for (const Vec3 &q : pts) f.values.insert(f.values.end(), {q.x, q.y, q.z});
    }
    f.key = hashValues(f.key, f.values.size());
    return f;
}

}  // namespace

std::shared_ptr<const ShadowMap> renderDepthMap(const Scene &scene, const DepthView &view,
                                                const RenderSettings &settings,
                                                Diagnostics &diagnostics, const WorldPoints &points,
                                                MapSource *source) {
    const Options &o = scene.options;
    ViewPrint print;
    if (source) *source = MapSource::Rendered;
    if (settings.mapCache) {
        print = viewPrint(scene, view, points);
        bool earlier = false;
        if (auto map = settings.mapCache->find(print.key, print.values, &earlier)) {
            if (source) *source = earlier ? MapSource::Reused : MapSource::Shared;
            return map;
        }
    }
    // One sample per texel: centred for a still frame, with its own time when the shutter is
    // open; no filter.
    Scene depth;
    depth.frame = scene.frame;
    depth.makeReflectionMaps = false;
    Options &d = depth.options;
    d.xres = d.yres = view.size;
    d.projection = view.perspective ? ProjectionKind::Perspective : ProjectionKind::Orthographic;
    d.fov = view.fov;
    if (!view.perspective) {
        d.screenWindowSet = true;
        d.screenWindow[0] = d.screenWindow[2] = -view.halfWidth;
        d.screenWindow[1] = d.screenWindow[3] = view.halfWidth;
    }
    d.nearClip = std::max(o.nearClip, 1e-4f);
    d.farClip = o.farClip;
    d.pixelSamplesX = d.pixelSamplesY = 1;
    d.shutterOpen = o.shutterOpen;
    d.shutterClose = o.shutterClose;
    // Time-sampled depth only when something moves: a still scene pays nothing for its shutter.
    bool moving = false;
    for (size_t i = 0; i < scene.primitives.size() && o.motionBlur() && !moving; ++i)
        moving = movesInWorld(scene.primitives[i], points[i]);
    if (!moving) d.shutterOpen = d.shutterClose = 0;
    d.jitter = view.jitter || moving;
    d.tiledTime = moving;
    d.filter = {"box", 1, 1};
    d.depthFilter = view.depthFilter;
    d.cameraFromWorld = TransformKeys::fromKeys({0.0f}, {view.lightFromWorld});
    d.gridSize = o.gridSize;
    d.searchPaths = o.searchPaths;
    // The same primitives seen from the light, shading nothing but their depth; each motion
    // key through the camera of its own time.
    std::map<const Attributes *, std::shared_ptr<const Attributes>> depthAttributes;
    auto null = makeSurfaceShader("null", ParamList{});
    for (const Primitive &p : scene.primitives) {
        if (isEmitterOf(p, view.excludeAreaLight)) continue;
        Primitive q = p;
        for (size_t k = 0; k < q.times.size(); ++k)
            q.cameraFromObject[k] = view.lightFromWorld *
                                    glm::inverse(o.cameraFromWorld.at(q.times[k])) *
                                    q.cameraFromObject[k];
        auto &a = depthAttributes[p.attributes.get()];
        if (!a) {
            auto copy = std::make_shared<Attributes>(*p.attributes);
            copy->surface = null;
            copy->matte = false;
            a = copy;
        }
        q.attributes = a;
        depth.primitives.push_back(std::move(q));
    }
    RenderSettings s = settings;
    s.progress = s.summary = false;
    s.outputOverride.clear();
    FrameResult r = renderFrame(depth, s, diagnostics);
    std::vector<float> z(size_t(d.xres) * d.yres);
    for (int y = 0; y < d.yres; ++y)
        for (int x = 0; x < d.xres; ++x) {
            float v = r.film->pixel(x, y)[4];
            z[size_t(y) * d.xres + x] = std::isinf(v) ? 1e30f : v;
        }
    Camera cam = Camera::fromOptions(d);
    auto map = std::make_shared<ShadowMap>(d.xres, d.yres, std::move(z), view.lightFromWorld,
                                           cam.screenFromCamera() * view.lightFromWorld);
    map->setTimeSampled(moving);
    if (settings.mapCache) settings.mapCache->insert(print.key, std::move(print.values), map);
    return map;
}

bool needsPreparation(const Scene &scene) {
    return std::any_of(scene.lights.begin(), scene.lights.end(),
                       [](const LightInstance &l) { return l.autoShadows || l.area; });
}

namespace {

// The light's "from" and "to" in world space.
Vec3 lightPoint(const LightInstance &light, const Mat4 &worldFromCamera, const char *name,
                Vec3 fallback) {
    std::vector<float> v = light.params.getFloats(name);
    return transformPoint(worldFromCamera * light.cameraFromLight,
                          v.size() >= 3 ? Vec3(v[0], v[1], v[2]) : fallback);
}

// The base name of a standard light: "shadowspot" and "spotlight" are both "spot".
std::string baseName(const std::string &name) {
    if (name == "shadowspot" || name == "spotlight") return "spot";
    if (name == "shadowdistant" || name == "distantlight") return "distant";
    if (name == "shadowpoint" || name == "pointlight") return "point";
    return name;
}

// Every primitive's world samples, for views that must cover the scene.
Box sceneBox(const Scene &scene, const WorldPoints &points, int excludeAreaLight) {
    Box b;
    for (size_t i = 0; i < scene.primitives.size(); ++i) {
        if (isEmitterOf(scene.primitives[i], excludeAreaLight)) continue;
        for (const Vec3 &q : points[i]) b.add(q);
    }
    return b;
}

struct MapTally {
    LightStats &stats;
    void count(MapSource s) {
        if (s == MapSource::Rendered) ++stats.maps;
        if (s == MapSource::Reused) ++stats.mapsReused;
    }
};

std::vector<std::shared_ptr<const ShadowMap>> standardMaps(const Scene &scene,
                                                           const LightInstance &light,
                                                           const RenderSettings &settings,
                                                           Diagnostics &diagnostics, MapTally tally,
                                                           const WorldPoints &points) {
    Mat4 worldFromCamera = glm::inverse(scene.options.cameraFromWorld.matrices[0]);
    Vec3 from = lightPoint(light, worldFromCamera, "from", Vec3(0, 0, 0));
    Vec3 to = lightPoint(light, worldFromCamera, "to", Vec3(0, 0, 1));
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
        tally.count(cached);
    } else if (kind == "distant") {
        // An orthographic view along the light over the whole scene, its eye outside it.
        Box b = sceneBox(scene, points, -1);
        if (b.empty()) return maps;
        Vec3 centre = 0.5f * (b.lo + b.hi);
        float radius = std::max(0.5f * glm::length(b.hi - b.lo), 1e-3f);
        Vec3 dir = glm::normalize(to - from);
        view.perspective = false;
        view.lightFromWorld = lookAt(centre - dir * (2 * radius), centre);
        view.halfWidth = radius * 1.01f;
        maps.push_back(renderDepthMap(scene, view, settings, diagnostics, points, &cached));
        tally.count(cached);
    } else if (kind == "point") {
        // Six 90-degree faces (px nx py ny pz nz), a little wider so that their seams overlap.
        const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const Vec3 &a : axes) {
            view.lightFromWorld = lookAt(from, from + a);
            view.fov = 92;
            maps.push_back(renderDepthMap(scene, view, settings, diagnostics, points, &cached));
            tally.count(cached);
        }
    }
    return maps;
}

std::shared_ptr<LightShader> buildAreaLight(const Scene &scene, int index,
                                            const RenderSettings &settings,
                                            Diagnostics &diagnostics, MapTally tally,
                                            const WorldPoints &points) {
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
        p.positions(0, int(uv.size()), uv.data(), P.data());
        emitter.addGrid(g, std::move(P), p.flipNormals);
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
    int samples = int(light.params.getFloat("samples", 16));
    Mat4 worldFromCamera = glm::inverse(scene.options.cameraFromWorld.matrices[0]);

    AreaShadowMaps shadows;
    if (light.autoShadows) {
        int m = std::max(1, int(std::lround(std::sqrt(float(std::max(light.mapCount, 1))))));
        shadows.mx = shadows.my = m;
        shadows.lookup.samples = int(light.params.getFloat("shadowsamples", 16));
        shadows.lookup.bias = light.params.getFloat("bias", shadows.lookup.bias);
        Box all = sceneBox(scene, points, index);
        Vec3 centroid = all.empty() ? Vec3(0.0f) : 0.5f * (all.lo + all.hi);
        for (int b = 0; b < m; ++b)
            for (int a = 0; a < m; ++a) {
                // The map at the stratum's centre looks along the emitter's normal (toward the
                // scene for a two-sided emitter), wide enough for all the scene in front of it.
                Emitter::Point c = emitter.sample(Vec2((a + 0.5f) / m, (b + 0.5f) / m));
                Vec3 origin = transformPoint(worldFromCamera, c.P);
                Vec3 axis = glm::normalize(Vec3(worldFromCamera * glm::dvec4(c.N, 0.0)));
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
                tally.count(cached);
                // The stratum's half extent along the map's axes, from its corners.
                Box extent;
                for (int k = 0; k < 4; ++k) {
                    float e = 1e-4f;
                    Vec2 u((a + (k & 1 ? 1 - e : e)) / m, (b + (k & 2 ? 1 - e : e)) / m);
                    Vec3 w = transformPoint(worldFromCamera, emitter.sample(u).P);
                    extent.add(transformPoint(view.lightFromWorld, w));
                }
                shadows.halfSize.push_back(0.5f * Vec2(extent.hi - extent.lo));
            }
    }
    return makeAreaLight(color, samples, std::move(emitter), twoSided, worldFromCamera,
                         std::move(shadows));
}

}  // namespace

Scene prepareLights(const Scene &scene, const RenderSettings &settings, Diagnostics &diagnostics,
                    std::vector<LightStats> &stats) {
    Scene out = scene;
    Mat4 worldFromCamera = glm::inverse(scene.options.cameraFromWorld.matrices[0]);
    stats.assign(scene.lights.size(), LightStats{});
    WorldPoints points = sceneWorldPoints(scene);  // bounds and map keys, once for every map
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        LightInstance &light = out.lights[i];
        stats[i].name = light.name;
        if (!light.autoShadows && !light.area) continue;
        auto t0 = Clock::now();
        MapTally tally{stats[i]};
        if (light.area) {
            light.shader = buildAreaLight(scene, int(i), settings, diagnostics, tally, points);
        } else {
            auto maps = standardMaps(scene, light, settings, diagnostics, tally, points);
            if (!maps.empty())
                light.shader = makeMappedLight(baseName(light.name) + "light", light.params,
                                               light.cameraFromLight, worldFromCamera, maps);
        }
        light.autoShadows = light.area = false;
        stats[i].mapSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    return out;
}

}  // namespace penumbra
