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

void setKnob(AccuracyOverrides &o, const std::string &name, double v) {
    float f = float(v);
    if (name == "pixelsamples")
        o.pixelSamples = int(v);
    else if (name == "pixelvariance")
        o.pixelVariance = f;
    else if (name == "shadingrate_scale")
        o.shadingRateScale = f;
    else if (name == "motionfactor")
        o.motionFactor = f;
    else if (name == "focusfactor")
        o.focusFactor = f;
    else if (name == "lightsamples_scale")
        o.lightSamplesScale = f;
    else if (name == "shadowmapsize_scale")
        o.shadowMapSizeScale = f;
    else if (name == "shadowmapcount_scale")
        o.shadowMapCountScale = f;
    else if (name == "glosssamples_scale")
        o.glossSamplesScale = f;
    else if (name == "reflectionmapsize_scale")
        o.reflectionMapSizeScale = f;
    else
        throw std::invalid_argument("unknown accuracy knob \"" + name + "\"");
}

std::map<std::string, double> knobValues(const std::vector<Knob> &knobs,
                                         const AccuracyOverrides &o) {
    std::map<std::string, double> out;
    for (const Knob &k : knobs) {
        double v = k.base;
        const std::string &n = k.name;
        if (n == "pixelsamples" && o.pixelSamples > 0) v = o.pixelSamples;
        if (n == "pixelvariance" && o.pixelVariance >= 0) v = o.pixelVariance;
        if (n == "shadingrate_scale") v = o.shadingRateScale;
        if (n == "motionfactor" && o.motionFactor >= 0) v = o.motionFactor;
        if (n == "focusfactor" && o.focusFactor >= 0) v = o.focusFactor;
        if (n == "lightsamples_scale") v = o.lightSamplesScale;
        if (n == "shadowmapsize_scale") v = o.shadowMapSizeScale;
        if (n == "shadowmapcount_scale") v = o.shadowMapCountScale;
        if (n == "glosssamples_scale") v = o.glossSamplesScale;
        if (n == "reflectionmapsize_scale") v = o.reflectionMapSizeScale;
        out[n] = v;
    }
    return out;
}

}  // namespace penumbra
