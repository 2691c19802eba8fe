#include "renderer/scene/declarations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace penumbra {

int VarDecl::components() const {
    int per = 1;
    switch (type) {
        case VarType::Point:
        case VarType::Vector:
        case VarType::Normal:
        case VarType::Color:
            per = 3;
            break;
        case VarType::HPoint:
            per = 4;
            break;
        case VarType::Matrix:
            per = 16;
            break;
        default:
            per = 1;
            break;
    }
    return per * arraySize;
}

std::optional<VarDecl> parseDeclaration(const std::string &text, std::string *nameOut) {
    std::istringstream in(text);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.empty()) return std::nullopt;
    VarDecl decl;
    size_t i = 0;
    static const std::map<std::string, VarClass> classes = {
        {"constant", VarClass::Constant},       {"uniform", VarClass::Uniform},
        {"varying", VarClass::Varying},         {"vertex", VarClass::Vertex},
        {"facevarying", VarClass::FaceVarying}, {"facevertex", VarClass::FaceVertex}};
    if (auto it = classes.find(words[0]); it != classes.end()) {
        decl.cls = it->second;
        ++i;
    }
    if (i >= words.size()) return std::nullopt;
    std::string type = words[i++];
    if (size_t b = type.find('['); b != std::string::npos) {
        size_t e = type.find(']', b);
        if (e == std::string::npos) return std::nullopt;
        decl.arraySize = std::atoi(type.substr(b + 1, e - b - 1).c_str());
        if (decl.arraySize < 1) return std::nullopt;
        type = type.substr(0, b);
    }
    static const std::map<std::string, VarType> types = {
        {"float", VarType::Float},   {"integer", VarType::Integer}, {"int", VarType::Integer},
        {"string", VarType::String}, {"point", VarType::Point},     {"vector", VarType::Vector},
        {"normal", VarType::Normal}, {"color", VarType::Color},     {"hpoint", VarType::HPoint},
        {"matrix", VarType::Matrix}};
    auto it = types.find(type);
    if (it == types.end()) return std::nullopt;
    decl.type = it->second;
    if (i < words.size()) {
        if (nameOut) *nameOut = words[i];
        ++i;
    } else if (nameOut) {
        nameOut->clear();
    }
    if (i != words.size()) return std::nullopt;
    return decl;
}

Declarations::Declarations() {
    auto d = [&](const char *name, const char *decl) {
        std::string unused;
        table_[name] = *parseDeclaration(decl, &unused);
    };
    d("P", "vertex point");
    d("Pw", "vertex hpoint");
    d("Pz", "vertex float");
    d("Pref", "vertex point");
    d("N", "varying normal");
    d("Np", "uniform normal");
    d("Cs", "varying color");
    d("Os", "varying color");
    d("s", "varying float");
    d("t", "varying float");
    d("st", "varying float[2]");
    d("width", "varying float");
    d("constantwidth", "constant float");
    for (const char *f : {"Ka",
                          "Kd",
                          "Ks",
                          "Kr",
                          "Kt",
                          "roughness",
                          "intensity",
                          "coneangle",
                          "conedeltaangle",
                          "beamdistribution",
                          "fov",
                          "blur",
                          "bias",
                          "samples",
                          "width",
                          "swidth",
                          "twidth",
                          "ior",
                          "eta",
                          "maxdist",
                          "mindist",
                          "maxdepth",
                          "sblur",
                          "tblur"})
        if (!table_.count(f)) d(f, "uniform float");
    for (const char *c : {"specularcolor", "lightcolor", "color"}) d(c, "uniform color");
    for (const char *p : {"from", "to", "origin"}) d(p, "uniform point");
    for (const char *s : {"texturename", "shadowname", "envname", "mapname", "filter",
                          "coordinatesystem", "name", "shadows", "sphere", "bucketsize", "map"})
        d(s, "uniform string");
    d("bucketsize", "uniform integer[2]");
    d("gridsize", "uniform integer");
    d("eyesplits", "uniform integer");
    d("memory", "uniform float");
    d("sphere", "uniform float");
}

const VarDecl *Declarations::find(const std::string &name) const {
    auto it = table_.find(name);
    return it == table_.end() ? nullptr : &it->second;
}

const Param *ParamList::find(const std::string &name) const {
    for (const Param &p : params)
        if (p.name == name) return &p;
    return nullptr;
}

float ParamList::getFloat(const std::string &name, float fallback) const {
    const Param *p = find(name);
    return p && !p->floats.empty() ? p->floats[0] : fallback;
}

int ParamList::getCount(const std::string &name, int fallback, int limit) const {
    float v = getFloat(name, float(fallback));
    return v >= 1 ? int(std::min(std::round(v), float(limit))) : 1;
}

std::string ParamList::getString(const std::string &name, const std::string &fallback) const {
    const Param *p = find(name);
    return p && !p->strings.empty() ? p->strings[0] : fallback;
}

std::vector<float> ParamList::getFloats(const std::string &name) const {
    const Param *p = find(name);
    return p ? p->floats : std::vector<float>{};
}

ParamList parseParamList(const Request &req, size_t first, const Declarations &decls) {
    ParamList list;
    for (size_t i = first; i < req.args.size(); i += 2) {
        const RibValue &key = req.args[i];
        if (key.kind != RibValue::String)
            throw RibError(req.where, req.name + ": expected a parameter name, got a value");
        if (i + 1 >= req.args.size())
            throw RibError(req.where,
                           req.name + ": parameter \"" + key.strings[0] + "\" has no value");
        const RibValue &value = req.args[i + 1];
        Param p;
        p.where = req.where;
        std::string inlineName;
        // An inline declaration ("uniform float Kd") has a space; a plain name needs no parse.
        const bool mayBeInline = key.strings[0].find_first_of(" \t\n\r\f\v") != std::string::npos;
        if (auto inl = mayBeInline ? parseDeclaration(key.strings[0], &inlineName) : std::nullopt;
            inl && !inlineName.empty()) {
            p.name = inlineName;
            p.decl = *inl;
        } else if (const VarDecl *d = decls.find(key.strings[0])) {
            p.name = key.strings[0];
            p.decl = *d;
        } else {
            p.name = key.strings[0];
            p.declared = false;
            p.decl.type = value.isString() ? VarType::String : VarType::Float;
        }
        bool wantString = p.decl.type == VarType::String;
        if (wantString != value.isString())
            throw RibError(req.where, req.name + ": parameter \"" + p.name + "\" expects " +
                                          (wantString ? "strings" : "numbers"));
        if (wantString) {
            p.strings = value.strings;
        } else {
            // Converted and checked in loops without a branch per value (they vectorise).
            p.floats.resize(value.numbers.size());
            bool finite = true;
            for (size_t k = 0; k < p.floats.size(); ++k) {
                p.floats[k] = float(value.numbers[k]);
                finite &= std::abs(p.floats[k]) <= std::numeric_limits<float>::max();
            }
            if (!finite)
                throw RibError(req.where, req.name + ": parameter \"" + p.name +
                                              "\" has a value out of float range");
        }
        if (p.declared && !wantString && value.size() % size_t(p.decl.components()) != 0)
            throw RibError(req.where, req.name + ": parameter \"" + p.name + "\" has " +
                                          std::to_string(value.size()) +
                                          " values, not a multiple of " +
                                          std::to_string(p.decl.components()));
        list.params.push_back(std::move(p));
    }
    return list;
}

}  // namespace penumbra
