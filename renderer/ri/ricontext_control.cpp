// RI requests that steer the stream rather than describe the scene: ErrorHandler, ColorSamples,
// Bound, inline archives (ArchiveBegin/ArchiveEnd), conditionals (IfBegin ... IfEnd), and the
// requests of later RenderMan versions, which warn by name.
#include <set>
#include <stdexcept>
#include <string_view>

#include "renderer/ri/conditions.h"
#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"

namespace penumbra {

// Request names compare as views: inline, without a call per literal.
using namespace std::literals;

bool RiContext::recordArchive(const Request &req) {
    if (!recording_) return false;
    if (req.name == "ArchiveBegin") ++recordDepth_;
    if (req.name == "ArchiveEnd" && --recordDepth_ == 0) {
        recording_ = nullptr;
        return true;
    }
    recording_->push_back(req);
    return true;
}

bool RiContext::conditionallySkipped(const Request &req) {
    const std::string &n = req.name;
    bool active = conditionals_.empty() || conditionals_.back().active;
    auto evaluate = [&](size_t at) {
        size_t i = at;
        std::string expression = stringArg(req, &i);
        try {
            return evaluateCondition(
                expression, [&](const std::string &name) { return conditionVariable(name); });
        } catch (const std::invalid_argument &e) {
            throw RibError(req.where, n + ": " + e.what());
        }
    };
    if (n == "IfBegin"sv) {
        Conditional c;
        c.parentActive = active;
        c.active = c.taken = active && evaluate(0);
        c.where = req.where;
        conditionals_.push_back(c);
        return true;
    }
    if (n == "ElseIf"sv || n == "Else"sv || n == "IfEnd"sv) {
        if (conditionals_.empty()) throw RibError(req.where, n + " without an open IfBegin");
        if (n != "IfEnd"sv && conditionals_.back().sawElse)
            throw RibError(req.where, n + " after the Else of its IfBegin");
        Conditional &c = conditionals_.back();
        if (n == "IfEnd"sv) {
            conditionals_.pop_back();
        } else if (n == "Else"sv) {
            c.active = c.parentActive && !c.taken;
            c.taken = true;
            c.sawElse = true;
        } else {
            c.active = c.parentActive && !c.taken && evaluate(0);
            c.taken = c.taken || c.active;
        }
        return true;
    }
    return !active;
}

std::optional<ConditionValue> RiContext::conditionVariable(const std::string &name) const {
    if (name == "Frame") return ConditionValue{false, double(frame_), ""};
    const Param *p = nullptr;
    if (auto a = attributes_->user.find(name); a != attributes_->user.end())
        p = &a->second;
    else if (auto o = options_.user.find(name); o != options_.user.end())
        p = &o->second;
    if (!p) return std::nullopt;
    if (!p->strings.empty()) return ConditionValue{true, 0, p->strings[0]};
    if (!p->floats.empty()) return ConditionValue{false, p->floats[0], ""};
    return std::nullopt;
}

void RiContext::readInlineArchive(const std::vector<Request> &archive, const SourceLocation &from) {
    if (++replayDepth_ > 64)
        throw RibError(from, "ReadArchive: inline archives nested too deeply (recursive?)");
    // A copy: the archive may redefine itself while it is read.
    std::vector<Request> requests = archive;
    for (const Request &r : requests) handle(r);
    --replayDepth_;
}

bool RiContext::handleControl(const Request &req) {
    const std::string &n = req.name;
    if (n == "ErrorHandler"sv) {
        size_t i = 0;
        std::string mode = stringArg(req, &i);
        if (mode == "ignore")
            diagnostics_.setMode(WarningMode::Ignore);
        else if (mode == "print")
            diagnostics_.setMode(WarningMode::Print);
        else if (mode == "abort")
            diagnostics_.setMode(WarningMode::Abort);
        else
            throw RibError(req.where, "ErrorHandler is \"ignore\", \"print\" or \"abort\", not \"" +
                                          mode + "\"");
        return true;
    }
    if (n == "ColorSamples"sv) {
        // Two matrices (RGB to the n samples and back): 3n numbers each.
        size_t i = 0;
        std::vector<float> toSamples = arrayArg(req, &i), fromSamples = arrayArg(req, &i);
        if (toSamples.size() != 9 || fromSamples.size() != 9)
            throw RibError(req.where, "ColorSamples: only 3 colour samples are supported (got " +
                                          std::to_string(toSamples.size() / 3) + ")");
        for (float f : toSamples)
            if (!std::isfinite(f)) throw RibError(req.where, "ColorSamples: value not finite");
        return true;
    }
    if (n == "Bound"sv) {
        auto v = numberArgs(req, 6);
        if (!(v[0] <= v[1] && v[2] <= v[3] && v[4] <= v[5]))
            throw RibError(req.where, "Bound: each minimum must not exceed its maximum");
        Attributes &a = mutableAttributes();
        a.hasBound = true;
        a.bound.lo = Vec3(v[0], v[2], v[4]);
        a.bound.hi = Vec3(v[1], v[3], v[5]);
        return true;
    }
    if (n == "ArchiveBegin"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        std::vector<Request> &archive = inlineArchives_[name];
        archive.clear();
        recording_ = &archive;
        recordDepth_ = 1;
        recordStart_ = req.where;
        return true;
    }
    if (n == "ArchiveRecord"sv) return true;  // comments and structure hints
    if (n == "ArchiveEnd"sv) throw RibError(req.where, "ArchiveEnd without ArchiveBegin");
    // RenderMan 19+ requests: their scenes still render what Penumbra knows.
    static const std::set<std::string> later = {"Bxdf",
                                                "Pattern",
                                                "Integrator",
                                                "Light",
                                                "Procedural2",
                                                "MakeBrickMap",
                                                "MakeOcclusion",
                                                "DisplayFilter",
                                                "SampleFilter",
                                                "PixelSampleImager",
                                                "VPAtmosphere",
                                                "VPInterior",
                                                "VPSurface",
                                                "VPDisplacement",
                                                "ScopedCoordinateSystem",
                                                "DisplayChannel",
                                                "EditAttributeBegin",
                                                "EditAttributeEnd",
                                                "EditWorldBegin",
                                                "EditWorldEnd",
                                                "MakeGeometry",
                                                "Shader",
                                                "ShaderLayer",
                                                "ConnectShaderLayers"};
    if (later.count(n)) {
        diagnostics_.warningOnce("request:" + n, req.where,
                                 n + " (a later RenderMan request) is not supported; ignored");
        return true;
    }
    return false;
}

}  // namespace penumbra
