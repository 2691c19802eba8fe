#include "renderer/geometry/shape.h"

namespace penumbra {

void interpolateCorners(const float *c, int comps, int n, const Vec2 *uv, float *out) {
    for (int i = 0; i < n; ++i) {
        float u = uv[i].x, v = uv[i].y;
        float w00 = (1 - u) * (1 - v), w10 = u * (1 - v), w01 = (1 - u) * v, w11 = u * v;
        for (int k = 0; k < comps; ++k)
            out[i * comps + k] =
                w00 * c[k] + w10 * c[comps + k] + w01 * c[2 * comps + k] + w11 * c[3 * comps + k];
    }
}

void Shape::interpolateVertex(const Primvar &var, int n, const Vec2 *uv, float *out) const {
    interpolateCorners(var.data.data(), var.decl.components(), n, uv, out);
}

}  // namespace penumbra
