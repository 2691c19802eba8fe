#include "renderer/raytrace/rayscene.h"

#include <atomic>
#include <cmath>
#include <cstring>

#include <tbb/parallel_for.h>

#include "renderer/raytrace/geometrycache.h"
#include "renderer/raytrace/tessellate.h"
#include "renderer/scene/transform.h"
#include "renderer/util/random.h"

namespace penumbra {

namespace {

constexpr float Tolerance = 0.1f;  // pixels: how far a tessellation may stray from its surface
constexpr int MaxTimeSegments = 64;

// Embree's uniform time steps over the shutter: the fewest segments (up to 64) that put every
// key inside the shutter on a step, so linear interpolation between steps is the motion itself.
int timeSegments(const std::vector<float> &times, float open, float close) {
    float duration = close - open;
    for (int s = 1; s <= MaxTimeSegments; ++s) {
        bool fits = true;
        for (float t : times) {
            if (t <= open || t >= close) continue;
            float f = (t - open) / duration * s;
            fits = fits && std::abs(f - std::round(f)) < 1e-4f;
        }
        if (fits) return s;
    }
    return MaxTimeSegments;
}

float stepTime(int k, int segments, float open, float duration) {
    return open + duration * float(k) / float(segments);
}

void boundsOf(const struct RTCBoundsFunctionArguments *args) {
    const RayGeometry &g = *static_cast<const RayGeometry *>(args->geometryUserPtr);
    Bounds3f box = g.shape->bound(), world;
    // The box at this step, and at any key between it and its neighbours (keys off the steps
    // bend the path; including them keeps the interpolated boxes around it).
    auto add = [&](float t) {
        Mat4 m = g.worldFromObjectAt(t);
        for (int c = 0; c < 8; ++c)
            world.extend(
                transformPoint(m, Vec3((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y,
                                       (c & 4) ? box.hi.z : box.lo.z)));
    };
    if (g.times.size() <= 1) {
        add(0);
    } else {
        float t = stepTime(int(args->timeStep), g.timeSegments, g.shutterOpen, g.shutterDuration);
        float dt = g.shutterDuration / float(g.timeSegments);
        add(t);
        for (float k : g.times)
            if (k > t - dt && k < t + dt) add(k);
    }
    // A hair wider: the box must hold the surface the intersection finds.
    Vec3 pad = 1e-5f * (glm::abs(world.lo) + glm::abs(world.hi) + Vec3(1e-3f));
    args->bounds_o->lower_x = world.lo.x - pad.x, args->bounds_o->lower_y = world.lo.y - pad.y;
    args->bounds_o->lower_z = world.lo.z - pad.z;
    args->bounds_o->upper_x = world.hi.x + pad.x, args->bounds_o->upper_y = world.hi.y + pad.y;
    args->bounds_o->upper_z = world.hi.z + pad.z;
}

// The exact intersection of one ray of a packet with a quadric, in object space at its time.
template <bool Occlusion, typename Args>
void intersectExact(const Args *args, RTCRayN *rays) {
    const RayGeometry &g = *static_cast<const RayGeometry *>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        unsigned N = args->N;
        DVec3 o(RTCRayN_org_x(rays, N, i), RTCRayN_org_y(rays, N, i), RTCRayN_org_z(rays, N, i));
        DVec3 d(RTCRayN_dir_x(rays, N, i), RTCRayN_dir_y(rays, N, i), RTCRayN_dir_z(rays, N, i));
        float &tfar = RTCRayN_tfar(rays, N, i);
        Mat4 objectFromWorld = g.objectFromWorld;
        if (g.times.size() > 1)
            objectFromWorld = glm::inverse(
                g.worldFromObjectAt(g.shutterOpen + RTCRayN_time(rays, N, i) * g.shutterDuration));
        DVec3 oo = DVec3(objectFromWorld * DVec4(o, 1.0)),
              od = DVec3(objectFromWorld * DVec4(d, 0.0));
        double t;
        Vec2 uv;
        if (!g.shape->intersect(oo, od, RTCRayN_tnear(rays, N, i), tfar, &t, &uv)) continue;
        if constexpr (Occlusion) {
            tfar = -Infinity;
        } else {
            RTCHitN *hit = RTCRayHitN_HitN(reinterpret_cast<RTCRayHitN *>(rays), N);
            tfar = float(t);
            RTCHitN_u(hit, N, i) = uv.x;
            RTCHitN_v(hit, N, i) = uv.y;
            RTCHitN_Ng_x(hit, N, i) = float(-d.x);
            RTCHitN_Ng_y(hit, N, i) = float(-d.y);
            RTCHitN_Ng_z(hit, N, i) = float(-d.z);
            RTCHitN_primID(hit, N, i) = args->primID;
            RTCHitN_geomID(hit, N, i) = args->geomID;
            RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
        }
    }
}

void intersectOf(const struct RTCIntersectFunctionNArguments *args) {
    intersectExact<false>(args, RTCRayHitN_RayN(args->rayhit, args->N));
}
void occludedOf(const struct RTCOccludedFunctionNArguments *args) {
    intersectExact<true>(args, args->ray);
}

// Quadrics are intersected exactly in object space, which a projective transform (mapping part
// of them through infinity) does not allow: those are tessellated.
bool intersectExactly(const Primitive &p) {
    if (p.shapes.size() != 1 || !p.shapes[0]->intersectsExactly()) return false;
    for (const Mat4 &m : p.worldFromObject)
        if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1) return false;
    return true;
}

// Builds one primitive's geometry (committed, not yet attached).
std::shared_ptr<RayGeometry> buildGeometry(RTCDevice device, const Primitive &p,
                                           const Camera &camera, float open, float close,
                                           const Tessellation *tessellation, RTCGeometry *out) {
    auto g = std::make_shared<RayGeometry>();
    bool moving = p.isMoving() && close > open;
    int segments = moving ? timeSegments(p.times, open, close) : 0;
    g->shutterOpen = open;
    g->shutterDuration = close - open;
    g->timeSegments = segments;
    if (intersectExactly(p)) {
        g->exact = true;
        g->shape = p.shapes[0];
        if (moving) {
            g->times = p.times;
            g->worldFromObject = p.worldFromObject;
        } else {
            g->times = {open};
            g->worldFromObject = {p.worldFromObjectAt(open)};
            g->objectFromWorld = glm::inverse(g->worldFromObject[0]);
        }
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(geom, 1);
        if (moving) rtcSetGeometryTimeStepCount(geom, unsigned(segments + 1));
        rtcSetGeometryUserData(geom, g.get());
        rtcSetGeometryBoundsFunction(geom, boundsOf, nullptr);
        rtcSetGeometryIntersectFunction(geom, intersectOf);
        rtcSetGeometryOccludedFunction(geom, occludedOf);
        rtcCommitGeometry(geom);
        *out = geom;
        return g;
    }
    g->tessellation = tessellation ? *tessellation : tessellate(p, camera, Tolerance);
    const Tessellation &t = g->tessellation;
    int nu = t.nu, nv = t.nv, row = nu + 1;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto *index = static_cast<unsigned *>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), size_t(2) * nu * nv));
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            unsigned a = unsigned(j * row + i), b = a + 1, c = a + unsigned(row), d = c + 1;
            unsigned *q = index + 6 * (size_t(j) * nu + i);
            q[0] = a, q[1] = b, q[2] = d;
            q[3] = a, q[4] = d, q[5] = c;
            // Trimmed away: degenerate triangles, which Embree never hits.
            if (p.attributes->trim &&
                p.shapes[0]->trimmed(0.25f * (t.a[a] + t.a[b] + t.a[c] + t.a[d])))
                std::fill(q, q + 6, a);
        }
    g->triangles = uint64_t(2) * nu * nv;
    int steps = moving ? segments + 1 : 1;
    if (moving) rtcSetGeometryTimeStepCount(geom, unsigned(steps));
    std::vector<Vec3> P;
    for (int k = 0; k < steps; ++k) {
        float time = moving ? stepTime(k, segments, open, close - open) : open;
        t.positions(p, time, P);
        auto *v = static_cast<float *>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX,
                                                               unsigned(k), RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), P.size()));
        std::memcpy(v, P.data(), P.size() * sizeof(Vec3));
    }
    rtcCommitGeometry(geom);
    *out = geom;
    return g;
}

bool isMovingIn(const Primitive &p, float open, float close) {
    return p.isMoving() && close > open;
}

}  // namespace

EmbreeDevice::EmbreeDevice() : device(rtcNewDevice(nullptr)) {
    if (!device) throw std::runtime_error("cannot start Embree");
}
EmbreeDevice::~EmbreeDevice() { rtcReleaseDevice(device); }

Mat4 RayGeometry::worldFromObjectAt(float time) const {
    return matrixAt(times, worldFromObject, time);
}

GeometryCache::~GeometryCache() {
    for (auto &[key, e] : entries_) rtcReleaseGeometry(e.geometry);
}

std::shared_ptr<EmbreeDevice> GeometryCache::device() {
    std::lock_guard lock(mutex_);
    if (!device_) device_ = std::make_shared<EmbreeDevice>();
    return device_;
}

bool GeometryCache::find(uint64_t key, RTCGeometry *geometry,
                         std::shared_ptr<const RayGeometry> *record) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) return false;
    it->second.used = true;
    rtcRetainGeometry(it->second.geometry);
    *geometry = it->second.geometry;
    *record = it->second.record;
    return true;
}

void GeometryCache::insert(uint64_t key, RTCGeometry geometry,
                           std::shared_ptr<const RayGeometry> record) {
    std::lock_guard lock(mutex_);
    auto [it, added] = entries_.try_emplace(key, Entry{geometry, std::move(record), true});
    if (added) rtcRetainGeometry(geometry);
}

void GeometryCache::nextFrame() {
    std::lock_guard lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end();) {
        if (!it->second.used) {
            rtcReleaseGeometry(it->second.geometry);
            it = entries_.erase(it);
        } else {
            it->second.used = false;
            ++it;
        }
    }
}

struct RayScene::Parts {
    std::shared_ptr<EmbreeDevice> device;
    RTCScene scene = nullptr;
    std::vector<std::shared_ptr<const RayGeometry>> geometries;  // by Embree geometry id
    std::vector<int> primitive;                                  // by Embree geometry id
};

RayScene::RayScene(const Scene &scene, GeometryCache *cache, Diagnostics &)
    : scene_(scene), parts_(std::make_unique<Parts>()) {
    Parts &parts = *parts_;
    const Options &o = scene.options;
    shutterOpen_ = o.shutterOpen;
    shutterDuration_ = o.motionBlur() ? o.shutterClose - o.shutterOpen : 0;
    float open = o.shutterOpen, close = o.motionBlur() ? o.shutterClose : o.shutterOpen;
    parts.device = cache ? cache->device() : std::make_shared<EmbreeDevice>();
    RTCDevice device = parts.device->device;
    Camera camera = Camera::fromOptions(o);
    camera_ = camera;
    parts.scene = rtcNewScene(device);
    rtcSetSceneFlags(parts.scene, RTC_SCENE_FLAG_ROBUST);

    // Each primitive's geometry: a static one kept from an earlier frame when its fingerprint
    // (surfaces, transform, tessellation rates: the rates are cheap, edges only) matches.
    size_t n = scene.primitives.size();
    std::vector<RTCGeometry> geoms(n);
    std::vector<std::shared_ptr<const RayGeometry>> records(n);
    std::atomic<uint64_t> reused{0};
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
        const Primitive &p = scene.primitives[i];
        bool still = !isMovingIn(p, open, close);
        bool exact = intersectExactly(p);
        Tessellation tess;
        if (!exact) tess = tessellate(p, camera, Tolerance);
        uint64_t key = 0;
        if (cache && still) {
            key = 0x57a7;
            for (const auto &s : p.shapes) key = hashValues(key, s->fingerprint());
            Mat4 m = p.worldFromObjectAt(open);
            float mf[16];
            for (int c = 0; c < 16; ++c) mf[c] = float(m[c / 4][c % 4]);
            key = hashFloats(mf, 16, key);
            if (!exact)
                key = hashValues(key, uint64_t(tess.nu) << 32 | uint32_t(tess.nv),
                                 uint64_t(tess.edges[0]) << 32 | uint32_t(tess.edges[1]),
                                 uint64_t(tess.edges[2]) << 32 | uint32_t(tess.edges[3]));
            if (cache->find(key, &geoms[i], &records[i])) {
                ++reused;
                return;
            }
        }
        records[i] =
            buildGeometry(device, p, camera, open, close, exact ? nullptr : &tess, &geoms[i]);
        if (cache && still) cache->insert(key, geoms[i], records[i]);
    });
    reused_ = reused;
    for (size_t i = 0; i < n; ++i) {
        unsigned id = rtcAttachGeometry(parts.scene, geoms[i]);
        rtcReleaseGeometry(geoms[i]);
        if (id >= parts.geometries.size())
            parts.geometries.resize(id + 1), parts.primitive.resize(id + 1, -1);
        parts.geometries[id] = records[i];
        parts.primitive[id] = int(i);
        triangles_ += records[i]->exact ? 0 : records[i]->triangles;
    }
    rtcCommitScene(parts.scene);
}

RayScene::~RayScene() {
    if (parts_ && parts_->scene) rtcReleaseScene(parts_->scene);
}

float RayScene::embreeTime(float time) const {
    if (!(shutterDuration_ > 0)) return 0;
    return std::clamp((time - shutterOpen_) / shutterDuration_, 0.0f, 1.0f);
}

float RayScene::offset(const Vec3 &p) const {
    float m = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    return scene_.options.traceBias + 2e-5f * (m + 1e-2f);
}

float RayScene::tessellationTolerance(const Vec3 &p) const {
    float pixelsPerUnit = camera_.screenScale * camera_.rasterPerScreenX();
    float distance = 1;
    if (camera_.projection == ProjectionKind::Perspective)
        distance = glm::length(transformPoint(camera_.cameraFromWorld.matrices[0], p));
    return Tolerance * distance / pixelsPerUnit;
}

bool RayScene::intersect(const Vec3 &o, const Vec3 &d, float tmin, float tmax, float time,
                         RayHit *hit) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = tmin;
    rh.ray.tfar = tmax;
    rh.ray.time = embreeTime(time);
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(parts_->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    const RayGeometry *g = parts_->geometries[rh.hit.geomID].get();
    hit->primitive = parts_->primitive[rh.hit.geomID];
    hit->t = rh.ray.tfar;
    hit->tessellated = !g->exact;
    if (g->exact) {
        hit->uv = Vec2(rh.hit.u, rh.hit.v);
    } else {
        // Barycentrics of the triangle to the shape's parameters.
        const Tessellation &t = g->tessellation;
        unsigned quad = rh.hit.primID / 2, row = unsigned(t.nu + 1);
        unsigned a = (quad / unsigned(t.nu)) * row + quad % unsigned(t.nu);
        unsigned b = a + 1, c = a + row + 1, dd = a + row;
        unsigned i1 = b, i2 = c;
        if (rh.hit.primID & 1) i1 = c, i2 = dd;
        float u = rh.hit.u, v = rh.hit.v;
        hit->uv = t.uv(int(a)) * (1 - u - v) + t.uv(int(i1)) * u + t.uv(int(i2)) * v;
    }
    return true;
}

bool RayScene::occluded(const Vec3 &o, const Vec3 &d, float tmin, float tmax, float time) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = o.x, ray.org_y = o.y, ray.org_z = o.z;
    ray.dir_x = d.x, ray.dir_y = d.y, ray.dir_z = d.z;
    ray.tnear = tmin;
    ray.tfar = tmax;
    ray.time = embreeTime(time);
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(parts_->scene, &context, &ray);
    return ray.tfar < 0;
}

void RayScene::addStats(FrameStats &stats) const {
    stats.rayGeometries += scene_.primitives.size();
    stats.rayGeometriesReused += reused_;
    stats.rayTriangles += triangles_;
}

}  // namespace penumbra
