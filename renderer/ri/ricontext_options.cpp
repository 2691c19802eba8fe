// Options, attributes and transforms of the RI context.
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string_view>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "renderer/film/filter.h"
#include "renderer/film/output.h"
#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"
#include "renderer/scene/camera.h"
#include "shading/light.h"
#include "shading/surface.h"

namespace penumbra {

// Request names compare as views: inline, without a call per literal.
using namespace std::literals;

namespace {

// A search path "a:b:&": '&' is the previous path; '@' (the default folder) is kept for the
// shader path, whose finder expands it, and dropped elsewhere.
std::vector<std::string> splitPath(const std::string &path, const std::vector<std::string> &old,
                                   bool keepDefault = false) {
    std::vector<std::string> out;
    std::stringstream in(path);
    for (std::string item; std::getline(in, item, ':');) {
        if (item == "&")
            out.insert(out.end(), old.begin(), old.end());
        else if (!item.empty() && (item != "@" || keepDefault))
            out.push_back(item);
    }
    return out;
}

}  // namespace

bool RiContext::handleOptions(const Request &req) {
    const std::string &n = req.name;
    Options &o = options_;
    // RI 3.2 freezes options at WorldBegin: one given inside the world is ignored, with a word.
    static const std::set<std::string> frameOptions = {
        "Format",   "FrameAspectRatio", "ScreenWindow", "CropWindow",   "Projection",
        "Clipping", "Shutter",          "PixelSamples", "PixelFilter",  "Exposure",
        "Quantize", "Display",          "Hider",        "DepthOfField", "PixelVariance"};
    if (inWorld_ && frameOptions.count(n))
        diagnostics_.warningOnce("worldoption:" + n, req.where,
                                 n + " inside WorldBegin/WorldEnd has no effect on this frame");
    if (n == "Format"sv) {
        auto v = numberArgs(req, 3);
        if (v[0] < 1 || v[1] < 1 || v[0] > 32768 || v[1] > 32768 || v[0] != std::floor(v[0]) ||
            v[1] != std::floor(v[1]))
            throw RibError(req.where, "Format: resolution must be whole numbers in 1..32768");
        o.xres = int(v[0]), o.yres = int(v[1]);
        o.where.format = req.where;
        o.pixelAspect = v[2] > 0 ? v[2] : 1;
        return true;
    }
    if (n == "FrameAspectRatio"sv) {
        auto v = numberArgs(req, 1);
        if (!(v[0] > 0)) throw RibError(req.where, "FrameAspectRatio must be positive");
        o.frameAspect = v[0];
        return true;
    }
    if (n == "ScreenWindow"sv) {
        auto v = numberArgs(req, 4);
        if (v[0] == v[1] || v[2] == v[3]) throw RibError(req.where, "ScreenWindow is empty");
        // Raster positions are floats: a window narrower than this (or than a millionth of
        // its offset) magnifies unit-sized geometry past what they hold.
        for (int a = 0; a < 4; a += 2) {
            float w = std::abs(v[a + 1] - v[a]);
            if (w < 1e-9f || w < 1e-6f * std::max(std::abs(v[a]), std::abs(v[a + 1])))
                throw RibError(req.where,
                               "ScreenWindow is too narrow to render in single "
                               "precision (" +
                                   formatNumber(w) + " wide); scale the scene up instead");
        }
        for (int i = 0; i < 4; ++i) o.screenWindow[i] = v[i];
        o.screenWindowSet = true;
        return true;
    }
    if (n == "CropWindow"sv) {
        auto v = numberArgs(req, 4);
        for (float f : v)
            if (f < 0 || f > 1) throw RibError(req.where, "CropWindow values must lie in [0, 1]");
        if (v[0] >= v[1] || v[2] >= v[3]) throw RibError(req.where, "CropWindow is empty");
        for (int i = 0; i < 4; ++i) o.cropWindow[i] = v[i];
        return true;
    }
    if (n == "Projection"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        if (type == "perspective") {
            o.projection = ProjectionKind::Perspective;
            o.fov = p.getFloat("fov", 90);
            if (!(o.fov > 0 && o.fov < 180))
                throw RibError(req.where, "Projection: fov must lie in (0, 180)");
        } else if (type == "orthographic") {
            o.projection = ProjectionKind::Orthographic;
        } else {
            throw RibError(req.where, "Projection: unsupported type \"" + type + "\"");
        }
        // The projection starts camera space: what came before is discarded, as RI says.
        transform_ = TransformKeys{};
        return true;
    }
    if (n == "Clipping"sv) {
        auto v = numberArgs(req, 2);
        if (!(v[0] > 0) || !(v[1] > v[0]))
            throw RibError(req.where, "Clipping: need 0 < near < far");
        o.nearClip = v[0], o.farClip = v[1];
        return true;
    }
    if (n == "Shutter"sv) {
        auto v = numberArgs(req, 2);
        if (v[1] < v[0]) throw RibError(req.where, "Shutter: close before open");
        o.shutterOpen = v[0], o.shutterClose = v[1];
        return true;
    }
    if (n == "PixelSamples"sv) {
        auto v = numberArgs(req, 2);
        if (v[0] < 1 || v[1] < 1 || v[0] > 64 || v[1] > 64)
            throw RibError(req.where, "PixelSamples must lie in 1..64");
        o.pixelSamplesX = int(v[0]), o.pixelSamplesY = int(v[1]);
        o.where.pixelSamples = req.where;
        return true;
    }
    if (n == "PixelFilter"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        auto w = numberArgs(req, &i, 2);
        if (!(w[0] > 0) || !(w[1] > 0) || w[0] > 32 || w[1] > 32)
            throw RibError(req.where, "PixelFilter widths must lie in (0, 32]");
        if (!isKnownFilter(name)) {
            diagnostics_.warningOnce("filter:" + name, req.where,
                                     "unknown pixel filter \"" + name + "\"; using gaussian");
            name = "gaussian";
        }
        o.filter = {name, w[0], w[1]};
        return true;
    }
    if (n == "Exposure"sv) {
        auto v = numberArgs(req, 2);
        if (!(v[1] > 0)) throw RibError(req.where, "Exposure: gamma must be positive");
        o.gain = v[0], o.gamma = v[1];
        return true;
    }
    if (n == "Quantize"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        auto v = numberArgs(req, &i, 4);
        Quantize q{v[0], v[1], v[2], v[3]};
        if (q.one < 0 || q.min > q.max) throw RibError(req.where, "Quantize: bad range");
        if (type == "rgba")
            o.colorQuantize = q;
        else if (type == "z")
            o.depthQuantize = q;
        else
            o.aovQuantize[type] = q;
        return true;
    }
    if (n == "Display"sv) {
        size_t i = 0;
        DisplaySpec d;
        d.name = stringArg(req, &i);
        d.type = stringArg(req, &i);
        d.mode = stringArg(req, &i);
        d.where = req.where;
        ParamList p = parseParamList(req, i, declarations_);
        if (const Param *q = p.find("quantize"); q && q->floats.size() >= 4) {
            d.quantizeSet = true;
            d.quantize.zero = q->floats[0];
            d.quantize.one = q->floats[1];
            d.quantize.min = q->floats[2];
            d.quantize.max = q->floats[3];
            if (const Param *dd = p.find("dither"); dd && !dd->floats.empty())
                d.quantize.dither = dd->floats[0];
        }
        if (const Param *t = p.find("type"); t && !t->strings.empty()) {
            if (t->strings[0] != "half" && t->strings[0] != "float")
                throw RibError(req.where, "Display \"type\" is \"half\" or \"float\", not \"" +
                                              t->strings[0] + "\"");
            d.half = t->strings[0] == "half";
        }
        if (const Param *c = p.find("compression"); c && !c->strings.empty()) {
            // Each format has its own; PNG's is not chosen by name.
            static const std::set<std::string> exr = {"none",  "rle", "zip",  "zips", "piz",
                                                      "pxr24", "b44", "b44a", "dwaa", "dwab"},
                                               tiff = {"none", "lzw", "zip", "packbits"};
            std::string format = displayFormat(d);
            const std::set<std::string> *known = format == "openexr" ? &exr
                                                 : format == "tiff"  ? &tiff
                                                                     : nullptr;
            // OpenEXR's zip and zips take a zlib level as OIIO names it: "zip:4".
            const std::string &name = c->strings[0];
            const size_t colon = name.find(':');
            const std::string method = name.substr(0, colon);
            const std::string level = colon == std::string::npos ? "" : name.substr(colon + 1);
            const bool leveled = colon == std::string::npos ||
                                 (format == "openexr" && (method == "zip" || method == "zips") &&
                                  level.size() == 1 && level[0] >= '1' && level[0] <= '9');
            if (known && (!known->count(method) || !leveled))
                throw RibError(req.where, "Display \"compression\" \"" + name + "\" is not one " +
                                              format + " has");
            if (known) d.compression = c->strings[0];
        }
        bool add = !d.name.empty() && d.name[0] == '+';
        if (add) d.name = d.name.substr(1);
        if (!add) o.displays.clear();
        if (!isFileDisplayType(d.type)) {
            diagnostics_.warningOnce("display:" + d.type, req.where,
                                     "display type \"" + d.type + "\" is not supported; skipped");
            return true;
        }
        o.displays.push_back(d);
        return true;
    }
    if (n == "Hider"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        if (type == "hidden") {
            o.hider = HiderKind::Hidden;
        } else if (type == "raytrace") {
            o.hider = HiderKind::RayTrace;
        } else {
            diagnostics_.warningOnce("hider:" + type, req.where,
                                     "hider \"" + type + "\" is not supported; using \"hidden\"");
            o.hider = HiderKind::Hidden;
        }
        for (const Param &q : p.params)
            if (q.name != "jitter" && q.name != "depthfilter" && q.name != "sampler" &&
                q.name != "maxsamples")
                diagnostics_.warningOnce(
                    "hideroption:" + type + ":" + q.name, req.where,
                    "Hider \"" + type + "\" has no option \"" + q.name + "\"; ignored");
        o.jitter = p.getFloat("jitter", o.jitter ? 1 : 0) != 0;
        std::string df = p.getString("depthfilter", "");
        if (df == "min")
            o.depthFilter = DepthFilter::Min;
        else if (df == "midpoint")
            o.depthFilter = DepthFilter::Midpoint;
        else if (df == "max")
            o.depthFilter = DepthFilter::Max;
        else if (df == "average")
            o.depthFilter = DepthFilter::Average;
        else if (!df.empty())
            throw RibError(req.where, "Hider: unknown depthfilter \"" + df + "\"");
        if (p.find("maxsamples")) {
            float most = p.getFloat("maxsamples", 0);
            if (!(most >= 1) || most > 1e6f || most != std::floor(most))
                throw RibError(req.where,
                               "Hider \"maxsamples\" must be a whole number in "
                               "1..1000000");
            o.maxSamples = int(most);
        }
        std::string sampler = p.getString("sampler", "");
        if (sampler == "sobol")
            o.sampler = SamplerKind::Sobol;
        else if (sampler == "stratified")
            o.sampler = SamplerKind::Stratified;
        else if (!sampler.empty())
            throw RibError(req.where,
                           "Hider: unknown sampler \"" + sampler + "\" (stratified or sobol)");
        return true;
    }
    if (n == "PixelVariance"sv) {
        auto v = numberArgs(req, 1);
        if (!(v[0] >= 0) || !std::isfinite(v[0]))
            throw RibError(req.where, "PixelVariance must be a finite number, 0 or more");
        o.pixelVariance = float(v[0]);
        return true;
    }
    if (n == "DepthOfField"sv) {
        if (req.args.empty()) {
            o.fstop = 1e30f;
            return true;
        }
        auto v = numberArgs(req, 3);
        if (!(v[0] > 0) || !(v[1] > 0) || !(v[2] > 0))
            throw RibError(req.where,
                           "DepthOfField: fstop, focallength and focaldistance must be positive");
        o.fstop = v[0], o.focalLength = v[1], o.focalDistance = v[2];
        return true;
    }
    if (n == "Option"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        // Search paths and user options still steer the rest of the parse.
        if (inWorld_ && name != "searchpath" && name != "user")
            diagnostics_.warningOnce(
                "worldoption:Option:" + name, req.where,
                "Option \"" + name + "\" inside WorldBegin/WorldEnd has no effect on this frame");
        if (name == "limits") {
            if (const Param *b = p.find("bucketsize"); b && b->floats.size() >= 2) {
                if (b->floats[0] < 1 || b->floats[1] < 1 || b->floats[0] > 1024 ||
                    b->floats[1] > 1024)
                    throw RibError(req.where,
                                   "Option \"limits\" \"bucketsize\" must lie in 1..1024");
                o.bucketX = int(b->floats[0]), o.bucketY = int(b->floats[1]);
            }
            if (const Param *g = p.find("gridsize"); g && !g->floats.empty())
                o.gridSize = wholeNumber(req, g->floats[0], 1, 1 << 20, "\"gridsize\"");
            if (const Param *e = p.find("eyesplits"); e && !e->floats.empty())
                o.eyeSplits = wholeNumber(req, e->floats[0], 0, 1000, "\"eyesplits\"");
            if (const Param *l = p.find("shaderloop"); l && !l->floats.empty())
                o.shaderLoopLimit = wholeNumber(req, l->floats[0], 1, 1 << 30, "\"shaderloop\"");
            if (const Param *m = p.find("memory"); m && !m->floats.empty()) {
                if (!(m->floats[0] >= 16))
                    throw RibError(req.where, "Option \"limits\" \"memory\" is in MB, at least 16");
                o.memoryLimitMB = m->floats[0];
            }
            if (const Param *t = p.find("texturememory"); t && !t->floats.empty()) {
                if (!(t->floats[0] >= 1024) || t->floats[0] > 1024.0 * 1024 * 1024)
                    throw RibError(req.where,
                                   "Option \"limits\" \"texturememory\" is in KB, "
                                   "from 1024 (1 MB) to 1 TB");
                o.textureMemoryKB = t->floats[0];
            }
            if (const Param *t = p.find("programtimeout"); t && !t->floats.empty()) {
                if (!(t->floats[0] > 0) || t->floats[0] > 86400)
                    throw RibError(req.where,
                                   "Option \"limits\" \"programtimeout\" is in seconds, 0..86400");
                o.programTimeout = t->floats[0];
            }
            o.where.limits = req.where;
        } else if (name == "trace") {
            if (const Param *d = p.find("maxdepth"); d && !d->floats.empty()) {
                float v = d->floats[0];
                if (!(v >= 0) || v > 1000 || v != std::floor(v))
                    throw RibError(
                        req.where,
                        "Option \"trace\" \"maxdepth\" must be a whole number in 0..1000");
                o.traceMaxDepth = int(v);
            }
            if (const Param *b = p.find("bias"); b && !b->floats.empty()) {
                if (!(b->floats[0] >= 0) || !std::isfinite(b->floats[0]))
                    throw RibError(req.where, "Option \"trace\" \"bias\" must be at least 0");
                o.traceBias = b->floats[0];
            }
        } else if (name == "shading") {
            if (const Param *s = p.find("specular"); s && !s->strings.empty()) {
                const std::string &v = s->strings[0];
                if (v != "prman" && v != "ri3.2")
                    throw RibError(req.where,
                                   "Option \"shading\" \"specular\" is \"prman\" "
                                   "or \"ri3.2\", not \"" +
                                       v + "\"");
                o.specular = v == "prman" ? SpecularConvention::PRMan : SpecularConvention::RI32;
            }
        } else if (name == "accuracy") {
            try {
                parseAccuracyOption(p, &o.accuracy);
            } catch (const std::invalid_argument &e) {
                throw RibError(req.where, e.what());
            }
        } else if (name == "user") {
            for (const Param &q : p.params) o.user["user:" + q.name] = q;
        } else if (name == "shutter") {
            if (const Param *off = p.find("offset"); off && !off->floats.empty()) {
                if (!std::isfinite(off->floats[0]) || std::abs(off->floats[0]) > 1e9f)
                    throw RibError(req.where, "Option \"shutter\" \"offset\" must be finite");
                o.shutterOffset = off->floats[0];
            }
        } else if (name == "searchpath") {
            for (const Param &sp : p.params) {
                if (sp.strings.empty()) continue;
                bool shader = sp.name == "shader";
                std::vector<std::string> old = o.searchPaths[sp.name];
                if (shader && old.empty()) old = {".", "@"};  // the shader path's default
                o.searchPaths[sp.name] = splitPath(sp.strings[0], old, shader);
            }
        } else {
            diagnostics_.warningOnce("option:" + name, req.where,
                                     "Option \"" + name + "\" is not supported; ignored");
        }
        return true;
    }
    return false;
}

bool RiContext::handleAttributes(const Request &req) {
    const std::string &n = req.name;
    if (n == "Color"sv || n == "Opacity"sv) {
        auto v = numberArgs(req, 3);
        (n == "Color"sv ? mutableAttributes().color : mutableAttributes().opacity) =
            Color(v[0], v[1], v[2]);
        return true;
    }
    if (n == "ShadingRate"sv) {
        auto v = numberArgs(req, 1);
        if (!(v[0] > 0)) throw RibError(req.where, "ShadingRate must be positive");
        mutableAttributes().shadingRate = v[0];
        return true;
    }
    if (n == "ShadingInterpolation"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        if (type != "constant" && type != "smooth")
            throw RibError(req.where, "ShadingInterpolation: \"constant\" or \"smooth\"");
        mutableAttributes().smoothShading = type == "smooth";
        return true;
    }
    if (n == "Matte"sv) {
        mutableAttributes().matte = numberArgs(req, 1)[0] != 0;
        return true;
    }
    if (n == "Sides"sv) {
        auto v = numberArgs(req, 1);
        if (v[0] != 1 && v[0] != 2) throw RibError(req.where, "Sides must be 1 or 2");
        mutableAttributes().sides = int(v[0]);
        return true;
    }
    if (n == "Orientation"sv) {
        size_t i = 0;
        std::string o = stringArg(req, &i);
        if (o == "outside" || o == "lh")
            mutableAttributes().orientationInside = false;
        else if (o == "inside" || o == "rh")
            mutableAttributes().orientationInside = true;
        else
            throw RibError(req.where, "Orientation: unknown \"" + o + "\"");
        return true;
    }
    if (n == "ReverseOrientation"sv) {
        mutableAttributes().orientationInside = !attributes_->orientationInside;
        return true;
    }
    if (n == "Surface"sv) {
        setSurface(req);
        return true;
    }
    if (n == "Displacement"sv) {
        diagnostics_.warningOnce("Displacement", req.where,
                                 "Displacement shaders are not supported yet; ignored");
        return true;
    }
    if (n == "LightSource"sv || n == "AreaLightSource"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        std::string handle = handleArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        bool area = n == "AreaLightSource"sv && inWorld_;
        if (area && name != "arealight")
            diagnostics_.warningOnce(
                "arealight:" + name, req.where,
                "area light \"" + name + "\" is not built in; using arealight's parameters");
        if (n == "AreaLightSource"sv && !inWorld_)
            diagnostics_.warningOnce("arealight-camera", req.where,
                                     "AreaLightSource before WorldBegin has no geometry; it "
                                     "gives no light");
        bool builtin = area || isBuiltinLight(name);
        // A shading-language light by that name, unless a built-in one is the same.
        std::function<std::shared_ptr<LightShader>(const Mat4 &)> makeShader;
        if (!area) {
            FoundShader found = findShader(req, name, rsl::ShaderKind::Light, p, builtin);
            if (found.program) {
                Diagnostics *diag = &diagnostics_;
                SourceLocation where = req.where;
                makeShader = [found, diag, where](const Mat4 &worldFromLight) {
                    return rsl::makeRslLight(found.source, found.program, found.params,
                                             worldFromLight, diag, where);
                };
                builtin = true;
            } else if (!builtin && found.missing) {
                diagnostics_.warningOnce("light:" + name, req.where,
                                         "light shader \"" + name + "\" not found (looked in " +
                                             found.tried + "); it gives no light");
            }
        }
        std::vector<LightInstance> &lights = inWorld_ ? scene_.lights : cameraLights_;
        int index = int(lights.size());
        LightInstance light;
        light.name = name;
        light.area = area;
        light.builtin = builtin;
        light.makeShader = makeShader;
        light.params = p;
        // Before WorldBegin this is camera from light; WorldBegin turns it into world space.
        light.worldFromLight = transform_.matrices[0];
        light.mapSize = attributes_->shadowMapSize;
        light.mapCount = attributes_->shadowMapCount;
        light.where = req.where;
        // Attribute "light" "shadows": maps or rays the renderer makes for the light.
        static const char *shadowable[] = {"spotlight",     "shadowspot", "distantlight",
                                           "shadowdistant", "pointlight", "shadowpoint"};
        bool canShadow =
            !makeShader && (area || std::find(std::begin(shadowable), std::end(shadowable), name) !=
                                        std::end(shadowable));
        if (attributes_->lightShadows != LightShadows::None) {
            if (canShadow)
                light.shadows = attributes_->lightShadows;
            else if (name != "ambientlight")  // no direction to cast shadows from: nothing to say
                diagnostics_.warningOnce("autoshadow:" + name, req.where,
                                         "automatic shadows are made for spot, distant, point "
                                         "and area lights only; \"" +
                                             name + "\" stays unshadowed");
        }
        lights.push_back(light);
        lightHandles_[handle] = index;
        Attributes &a = mutableAttributes();
        if (int(a.lightsOn.size()) <= index) a.lightsOn.resize(index + 1, false);
        a.lightsOn[index] = true;
        // What follows in this attribute block is the light's emitter.
        if (area) a.areaLight = index;
        return true;
    }
    if (n == "Illuminate"sv) {
        size_t i = 0;
        std::string handle = handleArg(req, &i);
        auto v = numberArgs(req, &i, 1);
        auto it = lightHandles_.find(handle);
        if (it == lightHandles_.end())
            throw RibError(req.where, "Illuminate: no light \"" + handle + "\"");
        Attributes &a = mutableAttributes();
        if (int(a.lightsOn.size()) <= it->second) a.lightsOn.resize(it->second + 1, false);
        a.lightsOn[it->second] = v[0] != 0;
        return true;
    }
    if (n == "TextureCoordinates"sv) {
        auto v = numberArgs(req, 8);
        std::copy(v.begin(), v.end(), mutableAttributes().textureCoordinates);
        return true;
    }
    if (n == "Basis"sv) {
        size_t i = 0;
        Basis b[2];
        for (int k = 0; k < 2; ++k) {
            if (i < req.args.size() && req.args[i].isString()) {
                std::string name = stringArg(req, &i);
                if (name == "bezier")
                    b[k] = Basis::bezier();
                else if (name == "b-spline" || name == "bspline")
                    b[k] = Basis::bspline();
                else if (name == "catmull-rom")
                    b[k] = Basis::catmullRom();
                else if (name == "hermite")
                    b[k] = Basis::hermite();
                else if (name == "power")
                    b[k] = Basis::power();
                else
                    throw RibError(req.where, "Basis: unknown basis \"" + name + "\"");
            } else {
                auto m = numberArgs(req, &i, 16);
                std::copy(m.begin(), m.end(), b[k].m);
            }
            auto step = numberArgs(req, &i, 1);
            b[k].step = wholeNumber(req, step[0], 1, 16, "step");
        }
        Attributes &a = mutableAttributes();
        a.uBasis = b[0];
        a.vBasis = b[1];
        return true;
    }
    if (n == "GeometricApproximation"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        auto v = numberArgs(req, &i, 1);
        if (type == "motionfactor")
            mutableAttributes().motionFactor = v[0];
        else if (type == "focusfactor")
            mutableAttributes().focusFactor = v[0];
        else
            diagnostics_.warningOnce("geomapprox:" + type, req.where,
                                     "GeometricApproximation \"" + type + "\" is not supported");
        return true;
    }
    if (n == "Detail"sv) {
        auto v = numberArgs(req, 6);
        Camera cam = Camera::fromOptions(options_);
        Mat4 m = currentCameraFromObject();
        Bounds2f r;
        bool behind = false;
        for (int c = 0; c < 8; ++c) {
            Vec3 p =
                transformPoint(m, Vec3(v[(c & 1)], v[2 + ((c >> 1) & 1)], v[4 + ((c >> 2) & 1)]));
            if (p.z <= 0) behind = true;
            Vec3 q = cam.rasterFromCamera(p);
            r.extend(Vec2(q.x, q.y));
        }
        mutableAttributes().detailArea = behind ? 1e38f : (r.hi.x - r.lo.x) * (r.hi.y - r.lo.y);
        return true;
    }
    if (n == "DetailRange"sv) {
        auto v = numberArgs(req, 4);
        Attributes &a = mutableAttributes();
        a.hasDetailRange = true;
        std::copy(v.begin(), v.end(), a.detailRange);
        return true;
    }
    if (n == "Attribute"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        if (name == "identifier") {
            mutableAttributes().name = p.getString("name", attributes_->name);
        } else if (name == "light") {
            std::string s = p.getString("shadows", "");
            if (s == "on")
                mutableAttributes().lightShadows = LightShadows::Automatic;
            else if (s == "raytrace")
                mutableAttributes().lightShadows = LightShadows::Rays;
            else if (s == "off")
                mutableAttributes().lightShadows = LightShadows::None;
            else if (!s.empty())
                throw RibError(req.where,
                               "Attribute \"light\" \"shadows\" is \"on\", "
                               "\"off\" or \"raytrace\", not \"" +
                                   s + "\"");
            if (const Param *size = p.find("shadowmapsize"); size && !size->floats.empty()) {
                if (size->floats[0] < 8 || size->floats[0] > 8192)
                    throw RibError(req.where,
                                   "Attribute \"light\" \"shadowmapsize\" must lie in 8..8192");
                mutableAttributes().shadowMapSize = int(size->floats[0]);
            }
            if (const Param *count = p.find("shadowmapcount"); count && !count->floats.empty()) {
                if (count->floats[0] < 1 || count->floats[0] > 256)
                    throw RibError(req.where,
                                   "Attribute \"light\" \"shadowmapcount\" must lie in 1..256");
                mutableAttributes().shadowMapCount = int(count->floats[0]);
            }
        } else if (name == "reflection") {
            Attributes &a = mutableAttributes();
            a.reflectionMap = p.getString("map", a.reflectionMap);
            // "raytrace": the reflector traces rays instead of reading a map made for it.
            a.traceReflections = a.reflectionMap == "raytrace";
            if (a.traceReflections) a.reflectionMap.clear();
            if (const Param *size = p.find("mapsize"); size && !size->floats.empty()) {
                if (size->floats[0] < 8 || size->floats[0] > 4096)
                    throw RibError(req.where,
                                   "Attribute \"reflection\" \"mapsize\" must lie in 8..4096");
                a.reflectionMapSize = int(size->floats[0]);
            }
            if (const Param *from = p.find("from"); from && from->floats.size() >= 3) {
                Vec3 f(from->floats[0], from->floats[1], from->floats[2]);
                a.reflectionFrom = inWorld_ ? transformPoint(transform_.matrices[0], f) : f;
                a.hasReflectionFrom = true;
            }
        } else if (name == "trimcurve") {
            std::string sense = p.getString("sense", "inside");
            if (sense != "inside" && sense != "outside")
                throw RibError(req.where,
                               "Attribute \"trimcurve\" \"sense\" is \"inside\" or "
                               "\"outside\", not \"" +
                                   sense + "\"");
            mutableAttributes().trimOutside = sense == "outside";
        } else if (name == "user") {
            // User attributes: what IfBegin conditions test ($user:name).
            for (const Param &q : p.params) mutableAttributes().user["user:" + q.name] = q;
        } else if (name != "displacementbound" && name != "render" && name != "visibility" &&
                   name != "trace" && name != "cull" && name != "dice" && name != "shade") {
            diagnostics_.warningOnce("attribute:" + name, req.where,
                                     "Attribute \"" + name + "\" is not supported; ignored");
        }
        return true;
    }
    return false;
}

void RiContext::applyTransform(const Request &req, const Mat4 &m, bool replace) {
    if (motion_.active) {
        if (!motion_.shapes.empty())
            throw RibError(req.where, "motion block mixes geometry and transforms");
        if (!motion_.transforms.empty() && motion_.transformKind != req.name)
            throw RibError(req.where,
                           "motion block mixes " + motion_.transformKind + " and " + req.name);
        motion_.transformKind = req.name;
        motion_.transforms.push_back(m);
        return;
    }
    transform_ = replace ? TransformKeys::fromKeys({0.0f}, {m}) : transform_.then(m);
}

bool RiContext::handleTransforms(const Request &req) {
    const std::string &n = req.name;
    if (n == "Identity"sv) {
        applyTransform(req, Mat4(1.0), true);
        return true;
    }
    if (n == "Transform"sv || n == "ConcatTransform"sv) {
        auto v = numberArgs(req, 16);
        Mat4 m;
        for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = v[i];
        applyTransform(req, m, n == "Transform"sv);
        return true;
    }
    if (n == "Translate"sv) {
        auto v = numberArgs(req, 3);
        applyTransform(req, glm::translate(Mat4(1.0), glm::dvec3(v[0], v[1], v[2])), false);
        return true;
    }
    if (n == "Scale"sv) {
        auto v = numberArgs(req, 3);
        applyTransform(req, glm::scale(Mat4(1.0), glm::dvec3(v[0], v[1], v[2])), false);
        return true;
    }
    if (n == "Rotate"sv) {
        auto v = numberArgs(req, 4);
        glm::dvec3 axis(v[1], v[2], v[3]);
        if (glm::length(axis) == 0) throw RibError(req.where, "Rotate: zero axis");
        applyTransform(
            req, glm::rotate(Mat4(1.0), glm::radians(double(v[0])), glm::normalize(axis)), false);
        return true;
    }
    if (n == "Skew"sv) {
        auto v = numberArgs(req, 7);
        // RI Skew: shear parallel to a2 so that a1 turns by the angle toward a2. With
        // alpha = angle(a1, a2) the shear factor is cot(alpha - angle) - cot(alpha).
        glm::dvec3 a1(v[1], v[2], v[3]), a2(v[4], v[5], v[6]);
        if (glm::length(a1) == 0 || glm::length(a2) == 0)
            throw RibError(req.where, "Skew: zero axis");
        a1 = glm::normalize(a1);
        a2 = glm::normalize(a2);
        double cosA = std::clamp(glm::dot(a1, a2), -1.0, 1.0), alpha = std::acos(cosA);
        double theta = glm::radians(double(v[0]));
        glm::dvec3 nrm = a1 - cosA * a2;
        if (glm::length(nrm) < 1e-12 || alpha - theta <= 1e-9 || alpha - theta >= 3.14159265)
            throw RibError(req.where, "Skew: degenerate axes or angle");
        nrm = glm::normalize(nrm);
        double r = 1 / std::tan(alpha - theta) - cosA / std::sin(alpha);
        Mat4 m(1.0);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) m[j][i] += r * a2[i] * nrm[j];
        applyTransform(req, m, false);
        return true;
    }
    if (n == "Perspective"sv) {
        auto v = numberArgs(req, 1);
        if (!(v[0] > 0 && v[0] < 180)) throw RibError(req.where, "Perspective: fov in (0, 180)");
        double f = 1 / std::tan(glm::radians(double(v[0])) / 2);
        Mat4 m(0.0);
        m[0][0] = f, m[1][1] = f, m[2][2] = 1, m[2][3] = 1, m[3][2] = -1;
        applyTransform(req, m, false);
        return true;
    }
    if (n == "CoordinateSystem"sv || n == "ScopedCoordinateSystem"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        coordinateSystems_[name] = transform_;
        if (inWorld_) scene_.coordinateSystems[name] = transform_.matrices[0];
        return true;
    }
    if (n == "CoordSysTransform"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        if (name == "camera") {
            Mat4 worldFromCamera = glm::inverse(options_.cameraFromWorld.matrices[0]);
            applyTransform(req, inWorld_ ? worldFromCamera : Mat4(1.0), true);
            return true;
        }
        auto it = coordinateSystems_.find(name);
        if (it == coordinateSystems_.end())
            throw RibError(req.where, "CoordSysTransform: no coordinate system \"" + name + "\"");
        if (motion_.active)
            applyTransform(req, it->second.matrices[0], true);
        else
            transform_ = it->second;
        return true;
    }
    return false;
}

}  // namespace penumbra
