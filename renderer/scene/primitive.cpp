#include "renderer/scene/primitive.h"

#include "renderer/scene/transform.h"

namespace penumbra {

void Primitive::positions(int key, int n, const Vec2 *uv, Vec3 *P) const {
    float time = times[key];
    int k;
    float f;
    findKey(shapeTimes, time, &k, &f);
    shapes[k]->evaluate(n, uv, P, nullptr, nullptr);
    if (f > 0 && k + 1 < int(shapes.size())) {
        std::vector<Vec3> next(n);
        shapes[k + 1]->evaluate(n, uv, next.data(), nullptr, nullptr);
        for (int i = 0; i < n; ++i) P[i] = lerp(P[i], next[i], f);
    }
    const Mat4 &m = cameraFromObject[key];
    for (int i = 0; i < n; ++i) P[i] = transformPoint(m, P[i]);
}

}  // namespace penumbra
