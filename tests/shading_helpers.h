// Test helper: shade one point with a built-in surface, seen along +z.
#pragma once

#include <string>

#include "shading/surface.h"
#include "shading/texture.h"

namespace penumbra::test {

inline Color shadeOnePoint(const std::string &surface, const ParamList &params,
                           const LightList &lights, Vec3 P, Vec3 N, Color Cs) {
    Diagnostics diag;
    TextureService textures(diag);
    Vec3 I(0, 0, 1);
    float zero = 0;
    Color Os(1.0f), Ci, Oi;
    ShadingBatch b;
    b.size = 1;
    b.P = &P, b.N = &N, b.Ng = &N, b.I = &I, b.dPdu = &P, b.dPdv = &P;
    b.u = b.v = b.s = b.t = &zero;
    b.dsdx = b.dtdx = b.dsdy = b.dtdy = &zero;
    b.Cs = &Cs, b.Os = &Os, b.Ci = &Ci, b.Oi = &Oi;
    makeSurfaceShader(surface, params)->shade(b, lights, textures);
    return Ci;
}

}  // namespace penumbra::test
