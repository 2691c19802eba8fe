#include "renderer/render/reflectionmaps.h"

#include <algorithm>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/film/film.h"
#include "renderer/render/automaps.h"
#include "shading/envmap.h"

namespace penumbra {

namespace {

// Where a reflector's map is rendered from: for a flat reflector, the camera's mirror image
// across its plane, from where the map is exact for a mirror (a reflected ray at any point
// continues the ray from the mirrored eye); otherwise the centre of its bound.
Vec3 reflectorViewpoint(const Scene &scene, const std::vector<size_t> &members, bool *planar) {
    *planar = false;
    std::vector<Vec3> pts;  // never empty: every primitive has samples
    for (size_t m : members) {
        std::vector<Vec3> w = worldSamples(scene.primitives[m], scene.options.shutterOpen,
                                           scene.options.shutterClose);
        pts.insert(pts.end(), w.begin(), w.end());
    }
    Vec3 lo(1e30f), hi(-1e30f);
    for (const Vec3 &p : pts) lo = glm::min(lo, p), hi = glm::max(hi, p);
    Vec3 centre = 0.5f * (lo + hi);
    // A plane through the samples: the first point, the farthest from it, and the one farthest
    // from the line through both.
    Vec3 far = pts[0], normal(0.0f);
    for (const Vec3 &p : pts)
        if (glm::length(p - pts[0]) > glm::length(far - pts[0])) far = p;
    for (const Vec3 &p : pts) {
        Vec3 c = glm::cross(far - pts[0], p - pts[0]);
        if (glm::dot(c, c) > glm::dot(normal, normal)) normal = c;
    }
    float extent = glm::length(hi - lo);
    if (!(glm::length(normal) > 0) || !(extent > 0)) return centre;
    normal = glm::normalize(normal);
    for (const Vec3 &p : pts)
        if (std::abs(glm::dot(p - pts[0], normal)) > 1e-4f * extent) return centre;  // curved
    Vec3 eye = transformPoint(glm::inverse(scene.options.cameraFromWorld.matrices[0]), Vec3(0.0f));
    *planar = true;
    return eye - 2 * glm::dot(eye - pts[0], normal) * normal;
}

}  // namespace

bool needsReflectionMaps(const Scene &scene) {
    return std::any_of(scene.primitives.begin(), scene.primitives.end(),
                       [](const Primitive &p) { return !p.attributes->reflectionMap.empty(); });
}

std::map<std::string, MadeEnvironment> makeReflectionMaps(const Scene &scene,
                                                          const FrameLights &lights,
                                                          const RayScene *rays,
                                                          const RenderSettings &settings,
                                                          Diagnostics &diagnostics,
                                                          const std::string &directory, int *maps) {
    *maps = 0;
    // The reflectors of each map, and where they are.
    std::map<std::string, std::vector<size_t>> reflectors;
    for (size_t i = 0; i < scene.primitives.size(); ++i)
        if (!scene.primitives[i].attributes->reflectionMap.empty())
            reflectors[scene.primitives[i].attributes->reflectionMap].push_back(i);
    // What the faces of one map see of the others: those made so far, black for the rest.
    std::map<std::string, MadeEnvironment> made;
    for (const auto &entry : reflectors) made[entry.first] = MadeEnvironment{};
    for (const auto &[name, members] : reflectors) {
        const Attributes &a = *scene.primitives[members[0]].attributes;
        const SourceLocation &where = scene.primitives[members[0]].where;
        Vec3 from = a.reflectionFrom;
        bool planar = false;
        if (!a.hasReflectionFrom) from = reflectorViewpoint(scene, members, &planar);
        // A mirror-eye map keeps the distance to what it sees, for lookups with parallax.
        int channels = planar ? 4 : 3;
        int size = a.reflectionMapSize;
        std::vector<std::vector<float>> faces(6);
        for (int k = 0; k < 6; ++k) {
            // The scene as the six face cameras see it: without its reflectors, which still cast
            // shadows (the lights' maps are the frame's).
            FramePass face;
            face.hiddenReflector = name;
            face.environments = made;
            face.writeDisplays = face.summary = false;
            Options &o = face.options;
            o = scene.options;
            o.cameraFromWorld = TransformKeys::fromKeys(
                {0.0f},
                {cubeFaceCameraFromWorld(k) * glm::translate(Mat4(1.0), -glm::dvec3(from))});
            o.xres = o.yres = size;
            o.pixelAspect = 1;
            o.frameAspect = 0;
            o.screenWindowSet = false;
            std::fill(std::begin(o.cropWindow), std::end(o.cropWindow), 0.0f);
            o.cropWindow[1] = o.cropWindow[3] = 1;
            o.projection = ProjectionKind::Perspective;
            o.fov = 90;
            o.fstop = 1e30f;  // a pinhole: reflections are focused where they are seen
            o.displays.clear();
            o.pixelSamplesX = std::min(o.pixelSamplesX, 4);
            o.pixelSamplesY = std::min(o.pixelSamplesY, 4);
            o.filter = {"box", 1, 1};
            RenderSettings s = settings;
            s.progress = s.summary = false;
            s.outputOverride.clear();
            FrameResult r = renderView(scene, face, lights, rays, s, diagnostics);
            faces[k].resize(size_t(size) * size * channels);
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x) {
                    const float *px = r.film->pixel(x, y);
                    float *out = &faces[k][(size_t(y) * size + x) * channels];
                    for (int c = 0; c < 3; ++c) out[c] = px[c];
                    if (channels == 4) {
                        // Depth along the face's axis to distance along the pixel's ray.
                        float tx = 2 * (x + 0.5f) / size - 1, ty = 2 * (y + 0.5f) / size - 1;
                        float z = px[4];
                        out[3] = std::isfinite(z) ? z * std::sqrt(1 + tx * tx + ty * ty) : 1e6f;
                    }
                }
        }
        std::string file = directory + "/" + std::to_string(*maps) + ".env.tx";
        auto distance = planar ? std::make_shared<DistanceMap>() : nullptr;
        if (makeCubeFaceEnvironment(faces, size, channels, file, 90, diagnostics, where,
                                    distance.get())) {
            made[name] = MadeEnvironment{file, from, distance};
            ++*maps;
        }
    }
    return made;
}

}  // namespace penumbra
