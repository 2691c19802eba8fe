#include "renderer/scene/accuracy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>

#include "renderer/scene/scene.h"
#include "shading/surface.h"

namespace penumbra {

namespace {

// Every built-in sample count ("samples" of lights, glossy and glass) defaults to 16.
constexpr int DefaultSamples = 16;

void scaleCount(ParamList &params, const std::string &name, float scale) {
    int n = params.getCount(name, DefaultSamples);
    float scaled = std::max(1.0f, std::round(float(n) * scale));
    for (Param &p : params.params)
        if (p.name == name && !p.floats.empty()) {
            p.floats[0] = scaled;
            return;
        }
    Param p;
    p.name = name;
    p.floats = {scaled};
    params.params.push_back(p);
}

// A scale of 1 leaves the size as the RIB gave it, below `least` too.
int scaleSize(int size, float scale, int least) {
    if (scale == 1) return size;
    return std::max(least, int(std::lround(double(size) * scale)));
}

bool hasGlossSamples(const std::string &surface) {
    return surface == "glossy" || surface == "glass";
}

// What `o` does to one attribute state (shared by the primitives that captured it).
std::shared_ptr<const Attributes> applied(const Attributes &a, const AccuracyOverrides &o) {
    auto out = std::make_shared<Attributes>(a);
    out->shadingRate = a.shadingRate * o.shadingRateScale;
    if (o.motionFactor >= 0) out->motionFactor = o.motionFactor;
    if (o.focusFactor >= 0) out->focusFactor = o.focusFactor;
    out->shadowMapSize = scaleSize(a.shadowMapSize, o.shadowMapSizeScale, 16);
    out->shadowMapCount = scaleSize(a.shadowMapCount, o.shadowMapCountScale, 1);
    out->reflectionMapSize = scaleSize(a.reflectionMapSize, o.reflectionMapSizeScale, 8);
    if (o.glossSamplesScale != 1 && hasGlossSamples(a.surfaceName)) {
        scaleCount(out->surfaceParams, "samples", o.glossSamplesScale);
        if (auto s = makeSurfaceShader(a.surfaceName, out->surfaceParams)) out->surface = s;
    }
    return out;
}

void applyToPrimitives(std::vector<Primitive> &primitives, const AccuracyOverrides &o) {
    // Primitives share attribute states: each is changed once.
    std::map<const Attributes *, std::shared_ptr<const Attributes>> done;
    for (Primitive &p : primitives) {
        auto &to = done[p.attributes.get()];
        if (!to) to = applied(*p.attributes, o);
        p.attributes = to;
    }
}

void applyLayer(Scene &scene, const AccuracyOverrides &o) {
    Options &opt = scene.options;
    if (o.pixelSamples > 0) opt.pixelSamplesX = opt.pixelSamplesY = o.pixelSamples;
    if (o.pixelVariance >= 0) opt.pixelVariance = o.pixelVariance;
    if (!o.hider.empty())
        opt.hider = o.hider == "raytrace" ? HiderKind::RayTrace : HiderKind::Hidden;
    for (LightInstance &l : scene.lights) {
        if (o.lightSamplesScale != 1) scaleCount(l.params, "samples", o.lightSamplesScale);
        l.mapSize = scaleSize(l.mapSize, o.shadowMapSizeScale, 16);
        l.mapCount = scaleSize(l.mapCount, o.shadowMapCountScale, 1);
    }
    applyToPrimitives(scene.primitives, o);
}

float positive(const ParamList &params, const char *name, float fallback, float least) {
    const Param *p = params.find(name);
    if (!p || p->floats.empty()) return fallback;
    float v = p->floats[0];
    if (!std::isfinite(v) || v < least || v > 1e6f)
        throw std::invalid_argument(std::string("Option \"accuracy\" \"") + name +
                                    "\" must be a finite number " +
                                    (least > 0 ? "above 0" : "of at least 0"));
    return v;
}

}  // namespace

AccuracyOverrides compose(const AccuracyOverrides &first, const AccuracyOverrides &then) {
    AccuracyOverrides o = first;
    if (then.pixelSamples > 0) o.pixelSamples = then.pixelSamples;
    if (then.pixelVariance >= 0) o.pixelVariance = then.pixelVariance;
    o.shadingRateScale *= then.shadingRateScale;
    if (then.motionFactor >= 0) o.motionFactor = then.motionFactor;
    if (then.focusFactor >= 0) o.focusFactor = then.focusFactor;
    o.lightSamplesScale *= then.lightSamplesScale;
    o.shadowMapSizeScale *= then.shadowMapSizeScale;
    o.shadowMapCountScale *= then.shadowMapCountScale;
    o.glossSamplesScale *= then.glossSamplesScale;
    o.reflectionMapSizeScale *= then.reflectionMapSizeScale;
    if (!then.hider.empty()) o.hider = then.hider;
    return o;
}

void parseAccuracyOption(const ParamList &params, AccuracyOverrides *o) {
    if (const Param *p = params.find("pixelsamples"); p && !p->floats.empty()) {
        float v = p->floats[0];
        if (!(v >= 1) || v > 1024 || v != std::floor(v))
            throw std::invalid_argument(
                "Option \"accuracy\" \"pixelsamples\" must be a whole number in 1..1024");
        o->pixelSamples = int(v);
    }
    o->pixelVariance = positive(params, "pixelvariance", o->pixelVariance, 0);
    o->shadingRateScale = positive(params, "shadingratescale", o->shadingRateScale, 1e-6f);
    o->motionFactor = positive(params, "motionfactor", o->motionFactor, 0);
    o->focusFactor = positive(params, "focusfactor", o->focusFactor, 0);
    o->lightSamplesScale = positive(params, "lightsamplesscale", o->lightSamplesScale, 1e-6f);
    o->shadowMapSizeScale = positive(params, "shadowmapsizescale", o->shadowMapSizeScale, 1e-6f);
    o->shadowMapCountScale = positive(params, "shadowmapcountscale", o->shadowMapCountScale, 1e-6f);
    o->glossSamplesScale = positive(params, "glosssamplesscale", o->glossSamplesScale, 1e-6f);
    o->reflectionMapSizeScale =
        positive(params, "reflectionmapsizescale", o->reflectionMapSizeScale, 1e-6f);
    if (const Param *p = params.find("hider"); p && !p->strings.empty()) {
        if (p->strings[0] != "hidden" && p->strings[0] != "raytrace")
            throw std::invalid_argument(
                "Option \"accuracy\" \"hider\" is \"hidden\" or \"raytrace\", not \"" +
                p->strings[0] + "\"");
        o->hider = p->strings[0];
    }
}

std::string accuracyOptionRib(const AccuracyOverrides &o) {
    if (!o.any()) return "";
    std::string rib = "Option \"accuracy\"";
    auto add = [&](const char *type, const char *name, double v) {
        char buf[128];
        std::snprintf(buf, sizeof buf, " \"%s %s\" [%.9g]", type, name, v);
        rib += buf;
    };
    if (o.pixelSamples > 0) add("int", "pixelsamples", o.pixelSamples);
    if (o.pixelVariance >= 0) add("float", "pixelvariance", o.pixelVariance);
    if (o.shadingRateScale != 1) add("float", "shadingratescale", o.shadingRateScale);
    if (o.motionFactor >= 0) add("float", "motionfactor", o.motionFactor);
    if (o.focusFactor >= 0) add("float", "focusfactor", o.focusFactor);
    if (o.lightSamplesScale != 1) add("float", "lightsamplesscale", o.lightSamplesScale);
    if (o.shadowMapSizeScale != 1) add("float", "shadowmapsizescale", o.shadowMapSizeScale);
    if (o.shadowMapCountScale != 1) add("float", "shadowmapcountscale", o.shadowMapCountScale);
    if (o.glossSamplesScale != 1) add("float", "glosssamplesscale", o.glossSamplesScale);
    if (o.reflectionMapSizeScale != 1)
        add("float", "reflectionmapsizescale", o.reflectionMapSizeScale);
    if (!o.hider.empty()) rib += " \"string hider\" [\"" + o.hider + "\"]";
    return rib + "\n";
}

void applyAccuracy(Scene &scene) {
    if (scene.options.accuracy.any()) applyLayer(scene, scene.options.accuracy);
}

Scene withAccuracy(const Scene &scene, const AccuracyOverrides &more) {
    Scene out = scene;
    applyLayer(out, more);
    out.options.accuracy = compose(scene.options.accuracy, more);
    for (Procedural &p : out.procedurals) p.options.accuracy = compose(p.options.accuracy, more);
    return out;
}

void applyAccuracy(std::vector<Primitive> &primitives, const AccuracyOverrides &o) {
    if (o.any()) applyToPrimitives(primitives, o);
}

}  // namespace penumbra
