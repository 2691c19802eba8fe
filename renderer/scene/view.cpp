#include "renderer/scene/view.h"

namespace penumbra {

ViewPrimitive placeInView(const Primitive &p, const TransformKeys &cameraFromWorld,
                          float shutterOpen, float shutterClose) {
    bool cameraMoves = cameraFromWorld.isMoving();
    // Only the shutter's stretch of the motion, so a frame sees its own interval only. (Built
    // in place: the members' defaults would each allocate for every primitive of the view.)
    ViewPrimitive v{&p,
                    shutterKeys(cameraMoves ? mergeTimes(p.times, cameraFromWorld.times) : p.times,
                                shutterOpen, shutterClose),
                    {}};
    v.cameraFromObject.reserve(v.times.size());
    for (float t : v.times) {
        Mat4 m = cameraFromWorld.at(t) * p.worldFromObjectAt(t);
        // (glm is column-major: m[c][3] is the bottom row.)
        v.projective |= m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1;
        v.cameraFromObject.push_back(m);
    }
    return v;
}

void ViewPrimitive::homogeneousPositions(int key, int n, const Vec2 *uv, Vec4 *P) const {
    std::vector<Vec3> object(static_cast<size_t>(n));
    primitive->objectPositions(times[key], n, uv, object.data());
    const Mat4 &m = cameraFromObject[key];
    for (int i = 0; i < n; ++i) P[i] = Vec4(m * DVec4(DVec3(object[i]), 1.0));
}

void ViewPrimitive::positions(int key, int n, const Vec2 *uv, Vec3 *P) const {
    primitive->objectPositions(times[key], n, uv, P);
    const Mat4 &m = cameraFromObject[key];
    for (int i = 0; i < n; ++i) P[i] = transformPoint(m, P[i]);
}

}  // namespace penumbra
