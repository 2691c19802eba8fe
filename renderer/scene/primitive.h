// A primitive as the renderer sees it: shapes per deformation key, transforms per motion key.
#pragma once

#include <memory>
#include <vector>

#include "renderer/geometry/shape.h"
#include "renderer/scene/attributes.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

struct Primitive {
    std::shared_ptr<const Attributes> attributes;
    // Combined motion keys: the union of transform and deformation key times.
    std::vector<float> times{0.0f};
    std::vector<Mat4> cameraFromObject{Mat4(1.0)};
    // Deformation keys (one shape when the primitive does not deform).
    std::vector<std::shared_ptr<const Shape>> shapes;
    std::vector<float> shapeTimes{0.0f};
    bool flipNormals = false;
    SourceLocation where;
    int id = 0;

    bool isMoving() const { return times.size() > 1; }
    // Camera-space positions at combined key k for n parameter points.
    void positions(int key, int n, const Vec2 *uv, Vec3 *P) const;
};

}  // namespace penumbra
