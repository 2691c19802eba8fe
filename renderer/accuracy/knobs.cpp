#include "renderer/accuracy/knobs.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "renderer/scene/scene.h"

namespace penumbra {

namespace {

// The ladder with the scene's own value in it, cheapest first (`descending`: larger is cheaper).
std::vector<double> withBase(std::vector<double> ladder, double base, bool descending) {
    if (std::find(ladder.begin(), ladder.end(), base) == ladder.end()) ladder.push_back(base);
    std::sort(ladder.begin(), ladder.end());
    if (descending) std::reverse(ladder.begin(), ladder.end());
    return ladder;
}

bool moves(const Scene &scene) {
    if (!scene.options.motionBlur()) return false;
    if (scene.options.cameraFromWorld.isMoving()) return true;
    for (const Primitive &p : scene.primitives)
        if (p.isMoving() || p.shapes.size() > 1) return true;
    return !scene.procedurals.empty();  // what they hold is not known before they are read
}

}  // namespace

std::vector<Knob> sceneKnobs(const Scene &scene, HiderKind hider) {
    const Options &o = scene.options;
    bool reyes = hider == HiderKind::Hidden;
    std::vector<Knob> knobs;
    // Under PixelVariance the error target leads, and PixelSamples is the size of each batch.
    if (o.pixelVariance > 0) {
        double v = o.pixelVariance;
        knobs.push_back({"pixelvariance", {4 * v, 2 * v, v, v / 2, v / 4}, v, false});
    }
    double n = o.pixelSamplesX;
    knobs.push_back({"pixelsamples", withBase({1, 2, 4, 8}, n, false), n, false});
    if (reyes) knobs.push_back({"shadingrate_scale", {4, 2, 1, 0.5, 0.25}, 1, true});
    // GeometricApproximation's factors, as the first primitive has them.
    auto factor = [&](float Attributes::*f) {
        return scene.primitives.empty() ? 1.0 : double(scene.primitives[0].attributes.get()->*f);
    };
    if (reyes && moves(scene)) {
        double f = factor(&Attributes::motionFactor);
        knobs.push_back({"motionfactor", withBase({4, 2, 1, 0}, f, true), f, true});
    }
    if (reyes && o.depthOfField()) {
        double f = factor(&Attributes::focusFactor);
        knobs.push_back({"focusfactor", withBase({4, 2, 1, 0}, f, true), f, true});
    }
    bool sampledLights = false, maps = false, areaMaps = false;
    for (const LightInstance &l : scene.lights) {
        bool mapped = l.shadows == LightShadows::Automatic && reyes;
        bool named = l.params.find("shadowname") != nullptr;
        sampledLights |= l.area || mapped || named;
        maps |= mapped;
        areaMaps |= mapped && l.area;
    }
    if (sampledLights) knobs.push_back({"lightsamples_scale", {0.25, 0.5, 1, 2, 4}, 1, false});
    if (maps) knobs.push_back({"shadowmapsize_scale", {0.5, 1, 2}, 1, true});
    if (areaMaps) knobs.push_back({"shadowmapcount_scale", {0.25, 0.5, 1, 2}, 1, true});
    std::set<const Attributes *> seen;
    bool gloss = false, reflectionMaps = false;
    for (const Primitive &p : scene.primitives) {
        const Attributes *a = p.attributes.get();
        if (!seen.insert(a).second) continue;
        gloss |= a->surfaceName == "glossy" || a->surfaceName == "glass";
        reflectionMaps |= reyes && !a->reflectionMap.empty() && !a->traceReflections;
    }
    if (gloss) knobs.push_back({"glosssamples_scale", {0.25, 0.5, 1, 2, 4}, 1, false});
    if (reflectionMaps) knobs.push_back({"reflectionmapsize_scale", {0.5, 1, 2}, 1, true});
    return knobs;
}

namespace {

// The knobs held in a float of AccuracyOverrides: a scale (1 leaves it as it is), or a value
// (negative leaves it as the RIB gives it).
struct FloatKnob {
    const char *name;
    float AccuracyOverrides::*member;
    bool scale;
};
constexpr FloatKnob floatKnobs[] = {
    {"pixelvariance", &AccuracyOverrides::pixelVariance, false},
    {"shadingrate_scale", &AccuracyOverrides::shadingRateScale, true},
    {"motionfactor", &AccuracyOverrides::motionFactor, false},
    {"focusfactor", &AccuracyOverrides::focusFactor, false},
    {"lightsamples_scale", &AccuracyOverrides::lightSamplesScale, true},
    {"shadowmapsize_scale", &AccuracyOverrides::shadowMapSizeScale, true},
    {"shadowmapcount_scale", &AccuracyOverrides::shadowMapCountScale, true},
    {"glosssamples_scale", &AccuracyOverrides::glossSamplesScale, true},
    {"reflectionmapsize_scale", &AccuracyOverrides::reflectionMapSizeScale, true},
};

const FloatKnob *floatKnob(const std::string &name) {
    for (const FloatKnob &k : floatKnobs)
        if (name == k.name) return &k;
    return nullptr;
}

}  // namespace

void setKnob(AccuracyOverrides &o, const std::string &name, double v) {
    if (name == "pixelsamples")
        o.pixelSamples = int(v);
    else if (const FloatKnob *k = floatKnob(name))
        o.*(k->member) = float(v);
    else
        throw std::invalid_argument("unknown accuracy knob \"" + name + "\"");
}

std::map<std::string, double> knobValues(const std::vector<Knob> &knobs,
                                         const AccuracyOverrides &o) {
    std::map<std::string, double> out;
    for (const Knob &k : knobs) {
        double v = k.base;
        if (k.name == "pixelsamples") {
            if (o.pixelSamples > 0) v = o.pixelSamples;
        } else if (const FloatKnob *f = floatKnob(k.name)) {
            float set = o.*(f->member);
            if (f->scale || set >= 0) v = set;
        }
        out[k.name] = v;
    }
    return out;
}

}  // namespace penumbra
