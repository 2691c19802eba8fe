// Option "accuracy": frame-wide overrides of the settings that trade accuracy for time. The RI
// context applies them to the frame it hands on; `penumbra accuracy` sweeps them and writes its
// choice as this option, so a tuned RIB renders as the sweep measured it.
#pragma once

#include <string>
#include <vector>

namespace penumbra {

struct Scene;
struct Primitive;
struct ParamList;

struct AccuracyOverrides {
    int pixelSamples = 0;              // per axis; 0: PixelSamples as the RIB gives it
    float pixelVariance = -1;          // < 0: PixelVariance as given
    float shadingRateScale = 1;        // every ShadingRate, times this
    float motionFactor = -1;           // < 0: GeometricApproximation "motionfactor" as given
    float focusFactor = -1;            // < 0: "focusfactor" as given
    float lightSamplesScale = 1;       // lights' "samples": area-light points, shadow-map lookups
    float shadowMapSizeScale = 1;      // Attribute "light" "shadowmapsize"
    float shadowMapCountScale = 1;     // Attribute "light" "shadowmapcount" (area lights)
    float glossSamplesScale = 1;       // glossy and glass surfaces' "samples"
    float reflectionMapSizeScale = 1;  // Attribute "reflection" "mapsize"
    std::string hider;                 // "hidden" or "raytrace"; empty: Hider as given

    bool any() const { return *this != AccuracyOverrides{}; }
    bool operator==(const AccuracyOverrides &) const = default;
};

// `then` on top of `first`: scales multiply, values set in `then` replace those of `first`.
AccuracyOverrides compose(const AccuracyOverrides &first, const AccuracyOverrides &then);

// Reads Option "accuracy" parameters into `o` (each one given replaces its own setting); an
// invalid value throws std::invalid_argument naming it.
void parseAccuracyOption(const ParamList &params, AccuracyOverrides *o);

// The Option "accuracy" request that sets `o` (empty when it changes nothing).
std::string accuracyOptionRib(const AccuracyOverrides &o);

// Applies scene.options.accuracy to the frame's options, lights and primitives (its
// procedurals take it when they are read): the RI context's last step for a frame.
void applyAccuracy(Scene &scene);

// The scene with `more` on top of what it already has (procedurals included).
Scene withAccuracy(const Scene &scene, const AccuracyOverrides &more);

// Applies `o` to primitives read from a procedural (which start from unscaled attributes).
void applyAccuracy(std::vector<Primitive> &primitives, const AccuracyOverrides &o);

}  // namespace penumbra
