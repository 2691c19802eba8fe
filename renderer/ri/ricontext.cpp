#include "renderer/ri/ricontext.h"

#include <algorithm>
#include <optional>
#include <string_view>

#include <cmath>
#include <filesystem>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/rib/args.h"
#include "renderer/scene/camera.h"
#include "shading/surface.h"

namespace penumbra {

// Request names compare as views: inline, without a call per literal.
using namespace std::literals;

// Sets the primitive's combined motion keys from its transform keys and deformation keys.
static void placePrimitive(Primitive &prim, const TransformKeys &keys,
                           const Mat4 &cameraFromWorld) {
    // Keys that never change are one key (a copy only then: this runs for every primitive).
    std::optional<TransformKeys> still;
    if (keys.matrices.size() > 1 && !keys.isMoving())
        still = TransformKeys::fromKeys({0.0f}, {keys.matrices[0]});
    const TransformKeys &worldFromObject = still ? *still : keys;
    bool staticTransform = worldFromObject.matrices.size() == 1;
    if (staticTransform && prim.shapeTimes.size() == 1)
        prim.times = {0.0f};
    else if (staticTransform)
        prim.times = prim.shapeTimes;
    else if (prim.shapeTimes.size() == 1)
        prim.times = worldFromObject.times;
    else
        prim.times = mergeTimes(worldFromObject.times, prim.shapeTimes);
    prim.worldFromObject.clear();
    for (float t : prim.times) prim.worldFromObject.push_back(worldFromObject.at(t));
    // Normals flip when the orientation disagrees with the handedness of object space as the
    // camera sees it.
    prim.flipNormals = prim.attributes->orientationInside !=
                       (glm::determinant(cameraFromWorld * prim.worldFromObject[0]) < 0);
}

RiContext::RiContext(Diagnostics &diagnostics, JobCallback onJob)
    : diagnostics_(diagnostics),
      onJob_(std::move(onJob)),
      parser_([this](const Request &r) { handle(r); }),
      attributes_(std::make_shared<Attributes>()) {
    attributes_->surface = makeSurfaceShader("defaultsurface", ParamList{});
}

void RiContext::parseFile(const std::string &path) { parser_.parseFile(path); }
void RiContext::parseText(std::string_view text, const std::string &name) {
    parser_.parseText(text, name);
}

void RiContext::finish(const SourceLocation &where) {
    if (recording_)
        throw RibError(
            recordStart_,
            "ArchiveBegin is never closed by ArchiveEnd (end of input at " + where.str() + ")");
    if (!conditionals_.empty())
        throw RibError(conditionals_.back().where,
                       "IfBegin is never closed by IfEnd (end of input at " + where.str() + ")");
    if (!blocks_.empty())
        throw RibError(blockStarts_.back(),
                       "block opened here is never closed (end of input at " + where.str() + ")");
}

Attributes &RiContext::mutableAttributes() {
    // Copy on write: primitives keep the snapshot they were made with.
    if (attributes_.use_count() > 1) attributes_ = std::make_shared<Attributes>(*attributes_);
    return *attributes_;
}

void RiContext::pushState(bool withOptions) {
    if (withOptions) optionStack_.push_back(options_);
    attributeStack_.push_back(attributes_);
    transformStack_.push_back(transform_);
}

void RiContext::popState(bool withOptions, bool restoreAttributes) {
    if (withOptions) {
        options_ = optionStack_.back();
        optionStack_.pop_back();
    }
    if (restoreAttributes) attributes_ = attributeStack_.back();
    attributeStack_.pop_back();
    transform_ = transformStack_.back();
    transformStack_.pop_back();
}

void RiContext::pushBlock(Block b, const SourceLocation &where) {
    blocks_.push_back(b);
    blockStarts_.push_back(where);
    if (blocks_.size() > 10000) throw RibError(where, "blocks nested too deeply");
}

void RiContext::popBlock(Block b, const Request &req) {
    if (blocks_.empty() || blocks_.back() != b)
        throw RibError(req.where, req.name + " does not close the innermost open block");
    blocks_.pop_back();
    blockStarts_.pop_back();
}

std::vector<std::string> RiContext::searchPath(const std::string &kind) const {
    auto it = options_.searchPaths.find(kind);
    return it == options_.searchPaths.end() ? std::vector<std::string>{} : it->second;
}

Mat4 RiContext::currentCameraFromObject() const {
    Mat4 m = transform_.matrices[0];
    return inWorld_ ? options_.cameraFromWorld.matrices[0] * m : m;
}

void RiContext::handle(const Request &req) {
    const std::string &n = req.name;
    hashBefore_ = contentHash_;
    // A cached shape's key is the request under the declarations in force: one pass for both.
    std::optional<uint64_t> cacheKey;
    if (ShapeCache::cacheable(n)) {
        const auto [content, key] = hashRequests<2>(req, {contentHash_, declarationsHash_});
        contentHash_ = content, cacheKey = key;
    } else {
        contentHash_ = hashRequest(req, contentHash_);
    }
    if (recordArchive(req) || conditionallySkipped(req)) return;
    if (proceduralDepth_ > 0 &&
        (n == "WorldBegin"sv || n == "WorldEnd"sv || n == "FrameBegin"sv || n == "FrameEnd"sv))
        throw RibError(req.where, n + " inside a procedural's RIB");
    if (skippingFrame_ && skipsInFrame(n)) {
        // A motion block keeps its count of keys: the key is there, just empty.
        if (motion_.active) motion_.shapes.push_back({}), motion_.primitiveName = n;
        return;
    }
    if (handleOptions(req) || handleAttributes(req) || handleTransforms(req) ||
        handleGeometry(req, cacheKey) || handleTextures(req) || handleControl(req) ||
        handleProcedural(req))
        return;

    if (n == "version"sv) return;
    if (n == "Declare"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i), decl = stringArg(req, &i);
        std::string inlineName;
        auto d = parseDeclaration(decl, &inlineName);
        if (!d) throw RibError(req.where, "Declare: malformed declaration \"" + decl + "\"");
        declarations_.declare(name, *d);
        declarationsHash_ = hashRequest(req, declarationsHash_);
        return;
    }
    if (n == "FrameBegin"sv) {
        size_t i = 0;
        if (!req.args.empty())
            frame_ = wholeNumber(req, numberArgs(req, &i, 1)[0], -1e9, 1e9, "the frame number");
        skippingFrame_ = frames_ && !frames_->contains(frame_);
        hashStack_.push_back(hashBefore_);  // the frame's own requests, this one too, end with it
        pushBlock(Block::Frame, req.where);
        pushState(true);
        return;
    }
    if (n == "FrameEnd"sv) {
        popBlock(Block::Frame, req);
        // What a frame said is its own: the next frame's fingerprint does not depend on it.
        contentHash_ = hashStack_.back();
        hashStack_.pop_back();
        skippingFrame_ = false;
        cameraLights_.clear();
        lightHandles_.clear();
        popState(true, true);
        return;
    }
    if (n == "WorldBegin"sv) return worldBegin(req);
    if (n == "WorldEnd"sv) return worldEnd(req);
    if (n == "AttributeBegin"sv || n == "TransformBegin"sv) {
        bool attr = n == "AttributeBegin"sv;
        pushBlock(attr ? Block::Attribute : Block::Transform, req.where);
        pushState(false);
        return;
    }
    if (n == "AttributeEnd"sv || n == "TransformEnd"sv) {
        bool attr = n == "AttributeEnd"sv;
        popBlock(attr ? Block::Attribute : Block::Transform, req);
        popState(false, attr);
        return;
    }
    if (n == "SolidBegin"sv) {
        diagnostics_.warningOnce("SolidBegin", req.where,
                                 "SolidBegin (CSG) is not supported: its primitives render as "
                                 "ordinary surfaces");
        pushBlock(Block::Solid, req.where);
        return;
    }
    if (n == "SolidEnd"sv) return popBlock(Block::Solid, req);
    if (n == "MotionBegin"sv) {
        if (motion_.active) throw RibError(req.where, "MotionBegin inside a motion block");
        size_t i = 0;
        std::vector<float> times = arrayArg(req, &i);
        if (times.empty()) throw RibError(req.where, "MotionBegin needs at least one time");
        for (size_t k = 1; k < times.size(); ++k)
            if (!(times[k] > times[k - 1]))
                throw RibError(req.where, "MotionBegin times must increase");
        motion_ = MotionState{};
        motion_.times = times;
        motion_.active = true;
        motion_.where = req.where;
        pushBlock(Block::Motion, req.where);
        return;
    }
    if (n == "MotionEnd"sv) {
        popBlock(Block::Motion, req);
        MotionState m = std::move(motion_);
        motion_ = MotionState{};
        size_t count = m.transforms.size() + m.shapes.size();
        if (count != m.times.size())
            throw RibError(m.where, "motion block has " + std::to_string(count) + " requests for " +
                                        std::to_string(m.times.size()) + " times");
        if (!m.transforms.empty()) {
            TransformKeys keys = TransformKeys::fromKeys(m.times, m.transforms);
            transform_ = m.transformKind == "Transform" ? keys : transform_.then(keys);
        } else {
            size_t pieces = m.shapes[0].size();
            for (const ShapeList &s : m.shapes)
                if (s.size() != pieces)
                    throw RibError(m.where, "motion block: the keys of " + m.primitiveName +
                                                " differ in topology");
            for (size_t p = 0; p < pieces; ++p) {
                std::vector<std::shared_ptr<const Shape>> keys;
                for (const ShapeList &s : m.shapes) keys.push_back(s[p]);
                emitPrimitive(std::move(keys), m.times, m.where);
            }
        }
        return;
    }
    if (n == "ObjectBegin"sv) {
        size_t i = 0;
        std::string handle = handleArg(req, &i);
        if (defining_) throw RibError(req.where, "ObjectBegin inside an object definition");
        pushBlock(Block::Object, req.where);
        pushState(false);
        objects_[handle].clear();
        defining_ = &objects_[handle];
        objectBase_ = attributes_;
        objectTransform_ = transform_;
        return;
    }
    if (n == "ObjectEnd"sv) {
        popBlock(Block::Object, req);
        defining_ = nullptr;
        popState(false, true);
        return;
    }
    if (n == "ObjectInstance"sv) {
        size_t i = 0;
        std::string handle = handleArg(req, &i);
        auto it = objects_.find(handle);
        if (it == objects_.end())
            throw RibError(req.where, "ObjectInstance: no object \"" + handle + "\"");
        for (const Prototype &proto : it->second) {
            Primitive prim = proto.primitive;
            // Attributes set inside the definition win; the rest come from the instance.
            Attributes a = *attributes_;
            const Attributes &b = *proto.base, &d = *proto.defined;
            if (d.color != b.color) a.color = d.color;
            if (d.opacity != b.opacity) a.opacity = d.opacity;
            if (d.surface != b.surface) a.surface = d.surface, a.surfaceName = d.surfaceName;
            if (d.shadingRate != b.shadingRate) a.shadingRate = d.shadingRate;
            if (d.sides != b.sides) a.sides = d.sides;
            if (d.orientationInside != b.orientationInside)
                a.orientationInside = d.orientationInside;
            if (d.matte != b.matte) a.matte = d.matte;
            if (d.smoothShading != b.smoothShading) a.smoothShading = d.smoothShading;
            prim.attributes = std::make_shared<Attributes>(a);
            placePrimitive(prim, transform_.then(proto.objectFromPrototype),
                           options_.cameraFromWorld.matrices[0]);
            prim.where = req.where;
            addPrimitive(std::move(prim));
        }
        return;
    }
    if (n == "ReadArchive"sv) {
        size_t i = 0;
        std::string name = stringArg(req, &i);
        if (auto a = inlineArchives_.find(name); a != inlineArchives_.end())
            return readInlineArchive(a->second, req.where);
        parser_.readArchive(name, req.where, searchPath("archive"));
        return;
    }
    static const std::set<std::string> unsupported = {"Blobby",
                                                      "Atmosphere",
                                                      "Interior",
                                                      "Exterior",
                                                      "Imager",
                                                      "Deformation",
                                                      "MakeBump",
                                                      "ClippingPlane",
                                                      "RelativeDetail",
                                                      "Resource",
                                                      "ResourceBegin",
                                                      "ResourceEnd",
                                                      "Camera",
                                                      "System",
                                                      "EditBegin",
                                                      "EditEnd",
                                                      "VolumePixelSamples",
                                                      "Volume",
                                                      "ProcDelayedReadArchive",
                                                      "HierarchicalSubdivisionMesh",
                                                      "CoordSysTransform_"};
    if (unsupported.count(n)) {
        diagnostics_.warningOnce("request:" + n, req.where,
                                 n + " is not supported; the request is ignored");
        if (motion_.active && n == "Blobby"sv) {
            // Keep the motion block's count right: the key is there, just empty.
            motion_.shapes.push_back({});
            motion_.primitiveName = n;
        }
        return;
    }
    throw RibError(req.where, "unknown request \"" + n + "\"");
}

void RiContext::worldBegin(const Request &req) {
    if (inWorld_) throw RibError(req.where, "WorldBegin inside a world block");
    // A world outside any FrameBegin is the frame numbered by the count so far.
    bool inFrame = std::find(blocks_.begin(), blocks_.end(), Block::Frame) != blocks_.end();
    if (!inFrame) {
        skippingFrame_ = frames_ && !frames_->contains(frame_);
        hashStack_.push_back(hashBefore_);
    }
    pushBlock(Block::World, req.where);
    options_.cameraFromWorld = transform_;
    options_.where.worldBegin = req.where;
    inWorld_ = true;
    pushState(true);
    transform_ = TransformKeys{};
    coordinateSystems_.clear();
    coordinateSystems_["world"] = TransformKeys{};
    scene_.primitives.clear();
    scene_.frame = frame_;
    // Lights declared before WorldBegin keep their handles and indices; now that the camera is
    // known, they move from camera space to world space.
    scene_.lights = cameraLights_;
    Mat4 worldFromCamera = glm::inverse(options_.cameraFromWorld.matrices[0]);
    for (LightInstance &l : scene_.lights) l.worldFromLight = worldFromCamera * l.worldFromLight;
    Attributes &a = mutableAttributes();
    a.lightsOn.resize(scene_.lights.size());
}

// Requests a frame left out by --frames does not carry out: geometry and what reads files for it.
bool RiContext::skipsInFrame(const std::string &n) {
    static const std::set<std::string> geometry = {"Sphere",
                                                   "Cylinder",
                                                   "Cone",
                                                   "Disk",
                                                   "Paraboloid",
                                                   "Hyperboloid",
                                                   "Torus",
                                                   "Patch",
                                                   "PatchMesh",
                                                   "Polygon",
                                                   "GeneralPolygon",
                                                   "PointsPolygons",
                                                   "PointsGeneralPolygons",
                                                   "SubdivisionMesh",
                                                   "Curves",
                                                   "Points",
                                                   "NuPatch",
                                                   "Geometry",
                                                   "Procedural",
                                                   "ObjectInstance",
                                                   "ReadArchive",
                                                   "Blobby"};
    return geometry.count(n) > 0;
}

void RiContext::worldEnd(const Request &req) {
    popBlock(Block::World, req);
    scene_.options = options_;
    inWorld_ = false;
    // The frame renders with the options of WorldBegin; options set inside are ignored.
    scene_.options = optionStack_.back();
    Options &o = scene_.options;
    o.shutterOpen += o.shutterOffset, o.shutterClose += o.shutterOffset;
    o.shutterOffset = 0;
    applyAccuracy(scene_);
    auto now = std::chrono::steady_clock::now();
    scene_.parseSeconds = std::chrono::duration<double>(now - lastFrameEnd_).count();
    scene_.contentHash = contentHash_;
    scene_.shapesReused = shapes_->reused() - shapesReusedBefore_;
    shapesReusedBefore_ = shapes_->reused();
    framesFound_.push_back(frame_);
    bool skipped = skippingFrame_;
    if (skippingFrame_)
        ++framesSkipped_;
    else if (onJob_)
        onJob_(Job{std::make_shared<const Scene>(std::move(scene_)), {}, {}});
    lastFrameEnd_ = std::chrono::steady_clock::now();  // after any wait for the queue to have room
    scene_.primitives.clear();
    scene_.lights.clear();
    popState(true, true);
    ++frame_;
    bool inFrame = std::find(blocks_.begin(), blocks_.end(), Block::Frame) != blocks_.end();
    if (!inFrame) {
        skippingFrame_ = false;
        contentHash_ = hashStack_.back();
        hashStack_.pop_back();
    }
    // A frame --frames leaves out builds nothing, so it does not age the shapes either.
    if (!skipped) shapes_->nextFrame();
}

void RiContext::addPrimitive(Primitive prim) {
    prim.id = nextPrimitiveId_++;
    scene_.primitives.push_back(std::move(prim));
}

void RiContext::emitPrimitive(std::vector<std::shared_ptr<const Shape>> shapes,
                              std::vector<float> shapeTimes, const SourceLocation &where) {
    // Identical deformation keys are no deformation.
    bool same = true;
    for (size_t k = 1; k < shapes.size(); ++k) same = same && shapes[k] == shapes[0];
    if (same && shapes.size() > 1) {
        shapes.resize(1);
        shapeTimes = {0.0f};
    }
    Primitive prim;
    prim.attributes = attributes_;
    prim.shapes = std::move(shapes);
    prim.shapeTimes = std::move(shapeTimes);
    prim.where = where;
    if (defining_) {
        Prototype proto;
        proto.primitive = std::move(prim);
        // Inside the definition, relative to the transform at ObjectBegin.
        proto.objectFromPrototype = TransformKeys::fromKeys(transform_.times, {});
        for (const Mat4 &m : transform_.matrices)
            proto.objectFromPrototype.matrices.push_back(
                glm::inverse(objectTransform_.matrices[0]) * m);
        proto.base = objectBase_;
        proto.defined = attributes_;
        defining_->push_back(std::move(proto));
        return;
    }
    if (!inWorld_) throw RibError(where, "geometry outside WorldBegin/WorldEnd");
    placePrimitive(prim, transform_, options_.cameraFromWorld.matrices[0]);
    addPrimitive(std::move(prim));
}

void RiContext::addShapes(const Request &req, ShapeList shapes) {
    if (shapeKey_) shapes_->insert(*shapeKey_, shapes);
    shapeKey_.reset();
    if (motion_.active) {
        if (!motion_.transforms.empty())
            throw RibError(req.where, "motion block mixes transforms and geometry");
        if (!motion_.shapes.empty() && motion_.primitiveName != req.name)
            throw RibError(req.where,
                           "motion block mixes " + motion_.primitiveName + " and " + req.name);
        motion_.primitiveName = req.name;
        motion_.shapes.push_back(std::move(shapes));
        return;
    }
    if (!detailVisible()) return;
    for (auto &s : shapes) emitPrimitive({s}, {0.0f}, req.where);
}

bool RiContext::detailVisible() const {
    const Attributes &a = *attributes_;
    if (a.detailArea < 0 || !a.hasDetailRange) return true;
    // Without transitions blending: the representation whose range holds the detail.
    return a.detailArea >= a.detailRange[0] && a.detailArea < a.detailRange[3];
}

std::vector<Job> readJobs(const std::string &path, Diagnostics &diagnostics) {
    std::vector<Job> jobs;
    RiContext ri(diagnostics, [&](Job job) { jobs.push_back(std::move(job)); });
    ri.parseFile(path);
    ri.finish({path, 0});
    return jobs;
}

}  // namespace penumbra
