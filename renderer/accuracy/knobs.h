// The knobs `penumbra accuracy` sweeps: the settings that trade accuracy for time, only those a
// scene actually uses (a static pinhole scene has no motionfactor), and the ladder of values
// tried for each, cheapest first.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/scene/accuracy.h"
#include "renderer/scene/options.h"

namespace penumbra {

struct Scene;

struct Knob {
    std::string name;            // as the report names it: "pixelsamples", "shadingrate_scale"
    std::vector<double> ladder;  // cheapest first; the last is the most accurate
    double base = 1;             // the scene's own value (1 for the scales)
    bool reyesOnly = false;      // the ray tracer ignores it (dicing, maps)
};

// The knobs of `scene` as it renders with `hider`, in report order; the first is the one the
// other hider's series climbs (PixelVariance when it is set, else PixelSamples).
std::vector<Knob> sceneKnobs(const Scene &scene, HiderKind hider);

// Sets knob `name` to `value` in `o`. Throws std::invalid_argument for an unknown name.
void setKnob(AccuracyOverrides &o, const std::string &name, double value);

// Each knob's value in `o`, for those in `knobs`.
std::map<std::string, double> knobValues(const std::vector<Knob> &knobs,
                                         const AccuracyOverrides &o);

}  // namespace penumbra
