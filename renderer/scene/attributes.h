// Attributes a primitive captures at creation: a plain value, shared read-only by its pieces.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/geometry/trim.h"
#include "renderer/scene/declarations.h"
#include "renderer/util/math.h"

namespace penumbra {

class SurfaceShader;

// How a light is shadowed: only as its own parameters say (shadowspot's named maps; RI's rule),
// by maps the renderer makes (Attribute "light" "shadows" ["on"] in the REYES hider), or by
// shadow rays (["raytrace"], or ["on"] in the ray tracer).
enum class LightShadows { None, Automatic, Rays };

struct Basis {
    float m[16];  // row-major, as RIB gives it: weights are [u^3 u^2 u 1] * M
    int step = 3;
    // Weights [t^3 t^2 t 1] * M of the four control points at t, and their derivatives; F is
    // float or a SIMD batch of floats, which computes each lane exactly as float does.
    template <typename F>
    void weights(F t, F w[4], F dw[4]) const {
        const F T[4] = {t * t * t, t * t, t, F(1.0f)};
        const F dT[4] = {3.0f * t * t, 2.0f * t, F(1.0f), F(0.0f)};
        for (int k = 0; k < 4; ++k) {
            w[k] = dw[k] = F(0.0f);
            for (int r = 0; r < 4; ++r) {
                w[k] += T[r] * m[r * 4 + k];
                dw[k] += dT[r] * m[r * 4 + k];
            }
        }
    }
    static Basis bezier();
    static Basis bspline();
    static Basis catmullRom();
    static Basis hermite();
    static Basis power();
};

struct Attributes {
    Color color{1.0f}, opacity{1.0f};
    std::shared_ptr<const SurfaceShader> surface;
    std::string surfaceName = "defaultsurface";
    ParamList surfaceParams;  // as given, so Option "accuracy" can rebuild the shader
    float shadingRate = 1;
    bool smoothShading = false;
    bool matte = false;
    int sides = 2;
    bool orientationInside = false;  // RI "Orientation": outside (lh) or inside (rh)
    Basis uBasis = Basis::bezier(), vBasis = Basis::bezier();
    float textureCoordinates[8] = {0, 0, 1, 0, 0, 1, 1, 1};
    std::vector<bool> lightsOn;  // indexed by scene light index
    // GeometricApproximation: blurred geometry dices coarser (see Dicer::lineRate).
    float motionFactor = 1, focusFactor = 1;
    // Attribute "light" "shadows": how lights declared now are shadowed.
    LightShadows lightShadows = LightShadows::None;
    int shadowMapSize = 512;
    int shadowMapCount = 16;  // area lights: "shadowmapcount" maps spread over the emitter
    int areaLight = -1;       // the area light this primitive emits for (AreaLightSource)
    // Attribute "reflection" "map": an environment map of the scene rendered from this
    // primitive's position (or "from", in world space) before the frame, under that name.
    std::string reflectionMap;
    bool traceReflections = false;  // "map" ["raytrace"]: the reflector traces rays instead
    int reflectionMapSize = 256;
    bool hasReflectionFrom = false;
    Vec3 reflectionFrom{0.0f};
    float detailArea = -1;  // raster area of the Detail bound, -1 when none was given
    bool hasDetailRange = false;
    float detailRange[4] = {0, 0, 1e38f, 1e38f};
    std::string name;
    // RI Bound, in object space: what follows lies inside it, so the camera culls by it first.
    bool hasBound = false;
    Bounds3f bound;
    std::map<std::string, Param> user;  // Attribute "user", keyed "user:NAME"
    // TrimCurve, for the NuPatches that follow; Attribute "trimcurve" "sense" "outside" inverts.
    std::shared_ptr<const TrimRegion> trim;
    bool trimOutside = false;
};

}  // namespace penumbra
