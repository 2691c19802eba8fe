#include "renderer/render/automaps.h"

#include <map>

#include "renderer/film/film.h"
#include "renderer/scene/camera.h"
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

std::shared_ptr<ShadowMap> renderSpotShadowMap(const Scene &scene, const LightInstance &light,
                                               const RenderSettings &settings,
                                               Diagnostics &diagnostics) {
    const Options &o = scene.options;
    Mat4 worldFromCamera = glm::inverse(o.cameraFromWorld.matrices[0]);
    Mat4 worldFromLight = worldFromCamera * light.cameraFromLight;
    auto point = [&](const char *name, Vec3 fallback) {
        std::vector<float> v = light.params.getFloats(name);
        return transformPoint(worldFromLight, v.size() >= 3 ? Vec3(v[0], v[1], v[2]) : fallback);
    };
    Vec3 from = point("from", Vec3(0, 0, 0)), to = point("to", Vec3(0, 0, 1));
    Mat4 lightFromWorld = lookAt(from, to);
    float cone = light.params.getFloat("coneangle", radians(30));

    // The depth pass: a square view wide enough for the cone, one centred sample per pixel, the
    // midpoint of the two nearest surfaces, no blur of any kind.
    Scene depth;
    depth.frame = scene.frame;
    Options &d = depth.options;
    d.xres = d.yres = light.mapSize;
    d.projection = ProjectionKind::Perspective;
    d.fov = std::clamp(2 * cone * 180 / Pi * 1.1f, 5.0f, 170.0f);
    d.nearClip = std::max(o.nearClip, 1e-4f);
    d.farClip = o.farClip;
    d.pixelSamplesX = d.pixelSamplesY = 1;
    d.jitter = false;
    d.filter = {"box", 1, 1};
    d.depthFilter = DepthFilter::Midpoint;
    d.cameraFromWorld = TransformKeys::fromKeys({0.0f}, {lightFromWorld});
    d.gridSize = o.gridSize;
    d.searchPaths = o.searchPaths;
    // The same primitives seen from the light, shading nothing but their depth.
    Mat4 lightFromCamera = lightFromWorld * worldFromCamera;
    std::map<const Attributes *, std::shared_ptr<const Attributes>> depthAttributes;
    auto null = makeSurfaceShader("null", ParamList{});
    for (const Primitive &p : scene.primitives) {
        Primitive q = p;
        for (Mat4 &m : q.cameraFromObject) m = lightFromCamera * m;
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
    return std::make_shared<ShadowMap>(d.xres, d.yres, std::move(z), lightFromWorld,
                                       cam.screenFromCamera() * lightFromWorld);
}

}  // namespace penumbra
