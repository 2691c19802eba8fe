#include "renderer/render/automaps.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include <tbb/parallel_for.h>

#include "renderer/film/film.h"
#include "renderer/render/frame.h"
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

// World-space points spread over a primitive at every key the shutter sees: enough to bound it.
std::vector<Vec3> worldSamples(const Primitive &p, float shutterOpen, float shutterClose) {
    constexpr int n = 5;  // samplesPerKey = n * n
    Vec2 uv[n * n];
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) uv[j * n + i] = Vec2(i / float(n - 1), j / float(n - 1));
    std::vector<Vec3> out;
    Vec3 P[n * n];
    for (float t : shutterKeys(p.times, shutterOpen, shutterClose)) {
        p.objectPositions(t, n * n, uv, P);
        Mat4 worldFromObject = p.worldFromObjectAt(t);
        for (Vec3 &q : P) q = transformPoint(worldFromObject, q);
        out.insert(out.end(), P, P + n * n);
    }
    return out;
}

WorldPoints sceneWorldPoints(const Scene &scene) {
    WorldPoints points(scene.primitives.size());
    const Options &o = scene.options;
    tbb::parallel_for(size_t(0), points.size(), [&](size_t i) {
        points[i] = worldSamples(scene.primitives[i], o.shutterOpen, o.shutterClose);
    });
    return points;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr int samplesPerKey = 25;  // of worldSamples

// Whether a primitive moves in the world (not only against a moving camera).
bool movesInWorld(const Primitive &p, const std::vector<Vec3> &w) {
    if (!p.isMoving()) return false;
    float extent = 0;
    for (int i = 0; i < samplesPerKey; ++i) extent = std::max(extent, glm::length(w[i] - w[0]));
    for (size_t i = samplesPerKey; i < w.size(); ++i)
        if (glm::length(w[i] - w[i % samplesPerKey]) > 1e-5f * std::max(extent, 1.0f)) return true;
    return false;
}

// Whether a light-space box can touch the view's frustum (conservatively).
bool touchesView(const Bounds3f &b, const DepthView &v) {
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
    // The shutter enters through the positions it sees (and the times of moving ones), so a
    // still scene's map holds from frame to frame whatever the frames' shutter times.
    f.values = {view.fov, view.halfWidth};
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) f.values.push_back(float(view.lightFromWorld[c][r]));
    for (size_t i = 0; i < scene.primitives.size(); ++i) {
        const Primitive &p = scene.primitives[i];
        if (isEmitterOf(p, view.excludeAreaLight)) continue;
        const std::vector<Vec3> &pts = points[i];
        Bounds3f b;
        for (const Vec3 &q : pts) b.extend(transformPoint(view.lightFromWorld, q));
        if (!touchesView(b, view)) continue;
        size_t keys = pts.size() / samplesPerKey;
        f.key = hashValues(f.key, uint64_t(keys));
        f.values.push_back(p.attributes->opacity.x);
        if (keys > 1) {
            std::vector<float> t =
                shutterKeys(p.times, scene.options.shutterOpen, scene.options.shutterClose);
            f.values.insert(f.values.end(), t.begin(), t.end());
        }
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
    FramePass pass;
    pass.depthOnly = true;
    pass.excludeAreaLight = view.excludeAreaLight;
    pass.writeDisplays = pass.summary = false;
    Options &d = pass.options;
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
    if (!moving) d.shutterClose = d.shutterOpen;  // the scene as it stands at the open
    d.jitter = view.jitter || moving;
    d.tiledTime = moving;
    d.filter = {"box", 1, 1};
    d.depthFilter = view.depthFilter;
    d.cameraFromWorld = TransformKeys::fromKeys({0.0f}, {view.lightFromWorld});
    d.gridSize = o.gridSize;
    d.searchPaths = o.searchPaths;
    d.hider = HiderKind::Hidden;
    RenderSettings s = settings;
    s.progress = s.summary = false;
    s.outputOverride.clear();
    s.hider = HiderKind::Hidden;  // depth maps are the REYES hider's approximation
    FrameResult r = renderView(scene, pass, FrameLights{}, nullptr, s, diagnostics);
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

}  // namespace penumbra
