#include "renderer/raytrace/raytracer.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "renderer/hider/composite.h"
#include "renderer/shade/shadebatch.h"
#include "renderer/util/random.h"
#include "shading/sampling.h"
#include "shading/surface.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int MaxLayers = 64;  // transparent surfaces one ray passes through at most

// Screen-footprint derivatives of s and t at hits (ray differentials from the cone): the
// cone's cross-section laid on the tangent plane (stretched along the ray where it meets the
// surface obliquely), in (u,v) through the surface's derivatives, then in (s,t) by finite
// differences of the primitive's texture coordinates.
void rayFootprints(const Primitive &prim, ShadingPoints &pts) {
    int n = pts.size;
    constexpr float h = 1e-3f;
    std::vector<Vec2> uv(2 * size_t(n));
    std::vector<float> hu(n), hv(n);
    for (int i = 0; i < n; ++i) {
        // Step inward, so the difference stays on the surface.
        hu[i] = pts.u[i] + h <= 1 ? h : -h;
        hv[i] = pts.v[i] + h <= 1 ? h : -h;
        uv[i] = Vec2(pts.u[i] + hu[i], pts.v[i]);
        uv[n + i] = Vec2(pts.u[i], pts.v[i] + hv[i]);
    }
    std::vector<float> s(2 * size_t(n)), t(2 * size_t(n));
    textureCoordinates(prim, 2 * n, uv.data(), s.data(), t.data());
    pts.dsdx.resize(n), pts.dtdx.resize(n), pts.dsdy.resize(n), pts.dtdy.resize(n);
    for (int i = 0; i < n; ++i) {
        Vec2 sDuv((s[i] - pts.s[i]) / hu[i], (s[n + i] - pts.s[i]) / hv[i]);
        Vec2 tDuv((t[i] - pts.t[i]) / hu[i], (t[n + i] - pts.t[i]) / hv[i]);
        Vec3 N = pts.Ng[i], d = pts.I[i];
        float nl = glm::length(N), dl = glm::length(d), w = pts.coneWidth[i];
        Vec3 along(0.0f), across(0.0f);
        if (nl > 0 && dl > 0) {
            N /= nl, d /= dl;
            float c = std::abs(glm::dot(d, N));
            along = d - glm::dot(d, N) * N;
            if (glm::dot(along, along) < 1e-12f) {
                Vec3 b;
                frameAround(N, &along, &b);
            }
            along = glm::normalize(along);
            across = glm::cross(N, along) * w;
            along *= w / std::max(c, 0.05f);
        }
        // Footprint vectors to (du, dv): least squares on the surface's derivatives.
        const Vec3 &A = pts.dPdu[i], &B = pts.dPdv[i];
        float aa = glm::dot(A, A), ab = glm::dot(A, B), bb = glm::dot(B, B);
        float det = aa * bb - ab * ab;
        auto toUV = [&](const Vec3 &X) {
            if (!(std::abs(det) > 1e-30f)) return Vec2(0.0f);
            float xa = glm::dot(X, A), xb = glm::dot(X, B);
            return Vec2((bb * xa - ab * xb) / det, (aa * xb - ab * xa) / det);
        };
        Vec2 x = toUV(across), y = toUV(along);
        pts.dsdx[i] = glm::dot(sDuv, x), pts.dtdx[i] = glm::dot(tDuv, x);
        pts.dsdy[i] = glm::dot(sDuv, y), pts.dtdy[i] = glm::dot(tDuv, y);
    }
}

// Each hit as a 2 x 2 stencil for a shader that takes derivatives: the hit, then neighbours a
// ray footprint away along u, along v and along both, on the exact surface, moved with the hit
// where it lies on a tessellation. Steps turn inward at a patch's far edge, so the neighbours
// stay on it (the derivatives divide by the signed step). Every neighbour serves the hit's
// camera sample, so its light and ray samples are the hit's.
ShadingPoints stencilOf(const Primitive &prim, const ShadingPoints &hits, const float *times) {
    const int m = hits.size;
    std::vector<Vec2> uv(4 * size_t(m));
    std::vector<float> t(4 * size_t(m));
    for (int j = 0; j < m; ++j) {
        auto step = [&](const Vec3 &dP, float at) {
            float len = glm::length(dP);
            float h = len > 0 ? hits.coneWidth[size_t(j)] / len : 1e-3f;
            h = std::clamp(std::isfinite(h) ? h : 1e-3f, 1e-5f, 0.25f);
            return at + h <= 1 ? h : -h;
        };
        float du = step(hits.dPdu[size_t(j)], hits.u[size_t(j)]);
        float dv = step(hits.dPdv[size_t(j)], hits.v[size_t(j)]);
        Vec2 base(hits.u[size_t(j)], hits.v[size_t(j)]);
        uv[4 * size_t(j)] = base;
        uv[4 * size_t(j) + 1] = base + Vec2(du, 0);
        uv[4 * size_t(j) + 2] = base + Vec2(0, dv);
        uv[4 * size_t(j) + 3] = base + Vec2(du, dv);
        for (int k = 0; k < 4; ++k) t[4 * size_t(j) + size_t(k)] = times[j];
    }
    ShadingPoints st;
    evaluateShadingInputs(prim, 4 * m, uv.data(), t.data(), times[0], st);
    st.sampleIndex.resize(st.size), st.sampleSeed.resize(st.size);
    st.coneWidth.resize(st.size), st.coneSpread.resize(st.size);
    st.pixelSamples = hits.pixelSamples;
    for (int j = 0; j < m; ++j) {
        const Vec3 shift = hits.P[size_t(j)] - st.P[4 * size_t(j)];
        const Vec3 origin = hits.P[size_t(j)] - hits.I[size_t(j)];
        for (size_t i = 4 * size_t(j); i < 4 * size_t(j) + 4; ++i) {
            st.P[i] += shift;
            st.I[i] = st.P[i] - origin;
            st.sampleIndex[i] = hits.sampleIndex[size_t(j)];
            st.sampleSeed[i] = hits.sampleSeed[size_t(j)];
            st.coneWidth[i] = hits.coneWidth[size_t(j)];
            st.coneSpread[i] = hits.coneSpread[size_t(j)];
        }
    }
    st.gridNu = st.gridNv = 1;
    return st;
}

// The start of a ray leaving a surface: a grid vertex (on the exact surface) lifted off it by
// twice what the tessellation may stray, along Ng to the side the ray leaves toward.
Vec3 rayStart(const RayScene &scene, const Vec3 &origin, const Vec3 &dir, const RayOrigin &from) {
    if (!from.exactSurface) return origin;
    float l = glm::length(from.Ng);
    if (!(l > 0)) return origin;
    Vec3 n = from.Ng / l;
    if (glm::dot(n, dir) < 0) n = -n;
    return origin + n * (2 * scene.tessellationTolerance(origin));
}

}  // namespace

RayTracer::RayTracer(const RayScene &scene, const FrameContext &frame)
    : scene_(scene), frame_(frame), maxDepth_(frame.options.traceMaxDepth) {
    primary_ = frame.shading;
    primary_.rays = this;
    secondary_ = primary_;
    secondary_.layout = &noOutputs_;
}

void RayTracer::follow(int n, const Path *paths, int depth, PathResults &out) const {
    const ShadingSetup &setup = depth == 0 ? primary_ : secondary_;
    const int channels = setup.layout->aovFloats;
    const Scene &scene = scene_.scene();
    out.color.assign(n, Color(0.0f));
    out.alpha.assign(n, 0.0f);
    out.depth.assign(n, Infinity);
    out.values.assign(size_t(n) * channels, 0.0f);
    out.hit.assign(n, 0);
    out.opaqueT.assign(n, Infinity);
    std::vector<SampleComposite> composite(n);
    std::vector<float> tmin(n);
    std::vector<int> active(n);
    for (int i = 0; i < n; ++i) tmin[i] = paths[i].tmin;
    std::iota(active.begin(), active.end(), 0);
    std::vector<RayHit> hits;
    std::vector<int> order, next;
    std::vector<uint64_t> keys;
    std::vector<float> batchValues;
    for (int layer = 0; layer < MaxLayers && !active.empty(); ++layer) {
        // Every active path to its next surface.
        hits.assign(active.size(), RayHit{});
        order.clear();
        for (size_t k = 0; k < active.size(); ++k) {
            const Path &p = paths[active[k]];
            if (scene_.intersect(p.origin, p.dir, tmin[active[k]], p.tmax, p.time, &hits[k]))
                order.push_back(int(k));
        }
        // Grouped by primitive, each group a batch for its shader (in a fixed order: the image
        // does not depend on threads).
        keys.resize(order.size());
        for (size_t k = 0; k < order.size(); ++k)
            keys[k] = uint64_t(uint32_t(hits[order[k]].primitive)) << 32 | uint32_t(order[k]);
        std::sort(keys.begin(), keys.end());
        for (size_t k = 0; k < order.size(); ++k) order[k] = int(uint32_t(keys[k]));
        next.clear();
        for (size_t g0 = 0; g0 < order.size();) {
            size_t g1 = g0;
            int primIndex = hits[order[g0]].primitive;
            while (g1 < order.size() && hits[order[g1]].primitive == primIndex) ++g1;
            const Primitive &prim = scene.primitives[primIndex];
            const Attributes &attr = *prim.attributes;
            int m = int(g1 - g0);
            std::vector<Vec2> uv(m);
            std::vector<float> times(m);
            for (int j = 0; j < m; ++j) {
                uv[j] = hits[order[g0 + j]].uv;
                times[j] = paths[active[order[g0 + j]]].time;
            }
            ShadingPoints pts;
            evaluateShadingInputs(prim, m, uv.data(), times.data(), times[0], pts);
            pts.sampleIndex.resize(m), pts.sampleSeed.resize(m);
            pts.coneWidth.resize(m), pts.coneSpread.resize(m);
            pts.pixelSamples = frame_.sampling.perPixel();
            for (int j = 0; j < m; ++j) {
                const RayHit &h = hits[order[g0 + j]];
                const Path &p = paths[active[order[g0 + j]]];
                // On a tessellation the shading point is where the ray met it (rays leaving it
                // then start on the surface they could meet again).
                Vec3 at = p.origin + p.dir * h.t;
                if (h.tessellated) pts.P[j] = at;
                pts.I[j] = at - p.origin;
                pts.sampleIndex[j] = p.sampleIndex;
                pts.sampleSeed[j] = p.sampleSeed;
                pts.coneWidth[j] = p.width + p.spread * h.t;
                pts.coneSpread[j] = p.spread;
            }
            // Hit j is point j * stride of what is shaded (stride 4: with its stencil).
            int stride = 1;
            if (attr.surface->takesDerivatives()) {
                pts = stencilOf(prim, pts, times.data());
                stride = 4;
            }
            if (attr.surface->readsTextures()) rayFootprints(prim, pts);
            shadeBatch(pts, attr, setup, depth, batchValues);
            counts_.local().shaded += uint64_t(m);
            for (int j = 0; j < m; ++j) {
                int k = order[g0 + j], path = active[k];
                const size_t at = size_t(j) * size_t(stride);
                const RayHit &h = hits[k];
                // One-sided surfaces seen from behind let the ray through.
                bool away = attr.sides == 1 && glm::dot(pts.Ng[at], pts.I[at]) > 0;
                if (!away) {
                    if (!out.hit[path]) out.depth[path] = h.t * paths[path].depthPerT;
                    out.hit[path] = 1;
                    composite[path].add(pts.Ci[at], pts.Oi[at], attr.matte,
                                        batchValues.data() + at * channels, channels,
                                        out.values.data() + size_t(path) * channels);
                }
                bool opaque = !away && (pts.Oi[at] == Color(1.0f) || composite[path].opaque());
                if (!away && pts.Oi[at] == Color(1.0f)) out.opaqueT[path] = h.t;
                if (!opaque) {
                    tmin[path] = h.t + scene_.offset(pts.P[at]);
                    next.push_back(path);
                }
            }
            g0 = g1;
        }
        std::sort(next.begin(), next.end());
        active.swap(next);
    }
    for (int i = 0; i < n; ++i) {
        out.color[i] = composite[i].C;
        out.alpha[i] = composite[i].alpha();
    }
}

void RayTracer::occluded(int n, const ShadowRay *rays, uint8_t *blocked) const {
    auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) {
        const ShadowRay &r = rays[i];
        Vec3 o = rayStart(scene_, r.origin, r.dir, r.from);
        float offset = scene_.offset(o);
        blocked[i] = r.tfar > offset && scene_.occluded(o, r.dir, offset, r.tfar, r.time);
    }
    Counts &c = counts_.local();
    c.rays[int(RayKind::Shadow)] += uint64_t(n);
    c.time.add(t0, Clock::now());
}

void RayTracer::trace(int n, const TraceRay *rays, RayKind kind, int depth, Color *radiance,
                      uint8_t *hit) const {
    if (depth + 1 > maxDepth_) {
        std::fill(radiance, radiance + n, Color(0.0f));
        std::fill(hit, hit + n, 0);
        return;
    }
    counts_.local().rays[int(kind)] += uint64_t(n);
    std::vector<Path> paths(n);
    for (int i = 0; i < n; ++i) {
        const TraceRay &r = rays[i];
        Path &p = paths[i];
        p.origin = rayStart(scene_, r.origin, r.dir, r.from);
        p.dir = r.dir;
        p.tmin = scene_.offset(p.origin);
        p.time = r.time;
        p.width = r.width;
        p.spread = r.spread;
        p.sampleIndex = r.sampleIndex;
        p.sampleSeed = r.sampleSeed;
    }
    PathResults result;
    follow(n, paths.data(), depth + 1, result);
    for (int i = 0; i < n; ++i) {
        radiance[i] = result.color[i];
        hit[i] = result.hit[i];
    }
}

namespace {

// The ray-traced mode: each sample's camera ray (its own image position, time and lens point),
// followed through what it meets.
class CameraRays : public VisibilityMethod {
  public:
    CameraRays(const RayTracer &tracer, const FrameContext &frame)
        : tracer_(tracer), frame_(frame) {}

    void renderBucket(const Bucket &, BucketSampler &sampler) override {
        while (const SampleSet *set = sampler.next()) {
            SampleResults results;
            trace(*set, results);
            sampler.add(std::move(results));
        }
    }

    void addStats(FrameStats &stats) const override {
        TimedCount c = counts_.sum();
        stats.rays[int(RayKind::Camera)] += c.count;
        stats.hide += c.time.seconds();
    }

  private:
    // The camera rays of a batch's pixels.
    void trace(const SampleSet &S, SampleResults &results) {
        auto t0 = Clock::now();
        const Camera &camera = frame_.camera;
        size_t n = S.size();
        int N = S.perPixel;
        // A pixel's footprint per unit of distance (perspective) or its width (orthographic).
        float pixel = 1 / (camera.screenScale * camera.rasterPerScreenX());
        bool perspective = camera.projection == ProjectionKind::Perspective;
        // Only the pixels the batch takes: the others' samples trace nothing.
        std::vector<uint32_t> traced;
        traced.reserve(n);
        for (size_t s = 0; s < n; ++s)
            if (S.isActive(s / N)) traced.push_back(uint32_t(s));
        std::vector<RayTracer::Path> paths(traced.size());
        for (size_t t = 0; t < traced.size(); ++t) {
            size_t s = traced[t], p = s / N;
            int px = S.rect.x0 + int(p % size_t(S.rect.width())),
                py = S.rect.y0 + int(p / size_t(S.rect.width()));
            CameraRay r = camera.ray(Vec2(S.x[s], S.y[s]), Vec2(S.lensU[s], S.lensV[s]), S.time[s]);
            RayTracer::Path &path = paths[t];
            path.origin = r.origin;
            path.dir = r.dir;
            path.tmin = r.tmin;
            path.tmax = r.tmax;
            path.time = S.time[s];
            path.depthPerT = r.depthPerT;
            path.width = perspective ? 0 : pixel;
            path.spread = perspective ? pixel * r.depthPerT : 0;
            path.sampleIndex = uint32_t(S.batch * N) + uint32_t(s % N);
            path.sampleSeed =
                uint32_t(hashValues(uint64_t(frame_.scene.frame), uint64_t(uint32_t(px)),
                                    uint64_t(uint32_t(py)), frame_.settings.seed ^ 0xd157));
        }
        RayTracer::PathResults out;
        tracer_.follow(int(paths.size()), paths.data(), 0, out);
        const int A = frame_.layout.aovFloats;
        results.reset(n, A);
        for (size_t t = 0; t < traced.size(); ++t) {
            size_t s = traced[t];
            results.color[3 * s] = out.color[t].x;
            results.color[3 * s + 1] = out.color[t].y;
            results.color[3 * s + 2] = out.color[t].z;
            results.alpha[s] = out.alpha[t];
            results.depth[s] = out.depth[t];
            std::copy_n(out.values.begin() + t * size_t(A), A, results.values.begin() + s * A);
        }
        if (frame_.options.depthFilter == DepthFilter::Midpoint) {
            // Midpoint depth (shadow passes): the mean of the two nearest opaque surfaces.
            for (size_t t = 0; t < traced.size(); ++t) {
                if (std::isinf(out.opaqueT[t])) continue;
                const RayTracer::Path &p = paths[t];
                float t1 = out.opaqueT[t], z1 = t1 * p.depthPerT;
                RayHit second;
                if (tracer_.scene().intersect(p.origin, p.dir,
                                              t1 + tracer_.scene().offset(p.origin + p.dir * t1),
                                              p.tmax, p.time, &second))
                    results.depth[traced[t]] = 0.5f * (z1 + second.t * p.depthPerT);
                else
                    results.depth[traced[t]] = z1;
            }
        }
        TimedCount &c = counts_.local();
        c.count += traced.size();
        c.time.add(t0, Clock::now());
    }

    const RayTracer &tracer_;
    const FrameContext &frame_;
    PerThread<TimedCount> counts_;  // camera rays and the time tracing them
};

}  // namespace

std::unique_ptr<VisibilityMethod> RayTracer::cameraRays() {
    return std::make_unique<CameraRays>(*this, frame_);
}

void RayTracer::addStats(FrameStats &stats) const {
    Counts c = counts_.sum();
    for (int k = 1; k < int(RayKind::Count); ++k) stats.rays[k] += c.rays[k];
    stats.shadedPoints += c.shaded;
    stats.rayThreadSeconds += c.time.seconds();
}

}  // namespace penumbra
