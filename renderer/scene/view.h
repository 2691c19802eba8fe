// A primitive as one camera sees it over the shutter: its key times merged with the camera's (a
// moving camera moves everything) and clipped to the shutter, and the camera-space transform at
// each key. Built per view and frame from
// the world-space Primitive, so views share the scene instead of copying it.
#pragma once

#include <vector>

#include "renderer/scene/primitive.h"
#include "renderer/scene/transform.h"

namespace penumbra {

struct ViewPrimitive {
    const Primitive *primitive = nullptr;
    std::vector<float> times{0.0f};
    std::vector<Mat4> cameraFromObject{Mat4(1.0)};

    bool projective = false;  // a transform with a perspective part: w may reach 0

    bool isMoving() const { return times.size() > 1; }
    const Attributes &attributes() const { return *primitive->attributes; }
    // Camera-space positions at key k for n parameter points.
    void positions(int key, int n, const Vec2 *uv, Vec3 *P) const;
    // The same before the division by w, for projective transforms: finite where w is 0.
    void homogeneousPositions(int key, int n, const Vec2 *uv, Vec4 *P) const;
};

// Keys at the shutter's open and close and at every key between; one key, at open, when the
// shutter is closed or nothing moves.
ViewPrimitive placeInView(const Primitive &primitive, const TransformKeys &cameraFromWorld,
                          float shutterOpen, float shutterClose);

}  // namespace penumbra
