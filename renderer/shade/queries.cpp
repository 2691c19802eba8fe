#include "renderer/shade/queries.h"

namespace penumbra {

namespace {

bool userValue(const std::map<std::string, Param> &user, const std::string &name,
               std::vector<float> &floats, std::string &text) {
    auto it = user.find(name);
    if (it == user.end()) return false;
    floats = it->second.floats;
    text = it->second.strings.empty() ? std::string() : it->second.strings[0];
    return true;
}

}  // namespace

bool ShadingQueries::attribute(const std::string &name, std::vector<float> &floats,
                               std::string &text) const {
    const Attributes &a = attributes_;
    if (name == "identifier:name") {
        text = a.name;
        return true;
    }
    if (name == "ShadingRate")
        floats = {a.shadingRate};
    else if (name == "Sides")
        floats = {float(a.sides)};
    else if (name == "Matte")
        floats = {a.matte ? 1.0f : 0.0f};
    else if (name == "GeometricApproximation:motionfactor")
        floats = {a.motionFactor};
    else if (name == "GeometricApproximation:focusfactor")
        floats = {a.focusFactor};
    else if (name == "displacementbound:sphere")
        floats = {0.0f};
    else
        return userValue(a.user, name, floats, text);
    return true;
}

bool ShadingQueries::option(const std::string &name, std::vector<float> &floats,
                            std::string &text) const {
    if (!options_) return false;
    const Options &o = *options_;
    if (name == "Format")
        floats = {float(o.xres), float(o.yres), o.pixelAspect};
    else if (name == "FrameAspectRatio")
        floats = {o.aspect()};
    else if (name == "CropWindow")
        floats = {o.cropWindow[0], o.cropWindow[1], o.cropWindow[2], o.cropWindow[3]};
    else if (name == "Clipping")
        floats = {o.nearClip, o.farClip};
    else if (name == "Shutter")
        floats = {o.shutterOpen, o.shutterClose};
    else if (name == "DepthOfField")
        floats = {o.fstop, o.focalLength, o.focalDistance};
    else
        return userValue(o.user, name, floats, text);
    return true;
}

}  // namespace penumbra
