// The RenderMan interface state: options, attribute and transform stacks, motion blocks and
// object definitions. Requests go in; a Scene comes out at every WorldEnd.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/geometry/builders.h"
#include "renderer/ri/conditions.h"
#include "renderer/ri/framelist.h"
#include "renderer/ri/shapecache.h"
#include "renderer/rib/parser.h"
#include "renderer/scene/declarations.h"
#include "renderer/scene/scene.h"
#include "renderer/util/diagnostics.h"
#include "shading/rsl/library.h"

namespace penumbra {

// What the input asks to be done, in order: render a frame, or make a texture from an image.
// The command runs them as they come (renderer/ri/framestream.h), so a frame renders while the
// next one parses.
struct Job {
    std::shared_ptr<const Scene> scene;  // a frame to render, or
    std::function<void()> make;          // a MakeTexture-style conversion
    std::string makes;                   // the file `make` writes
};

class RiContext {
  public:
    using JobCallback = std::function<void(Job)>;
    RiContext(Diagnostics &diagnostics, JobCallback onJob);

    void parseFile(const std::string &path);
    void parseText(std::string_view text, const std::string &name);
    void handle(const Request &req);
    // --frames: frames whose FrameBegin number is not in the list are parsed only as far as
    // their blocks and state go; no geometry is built and no frame is handed on for them.
    void selectFrames(std::optional<FrameList> frames) { frames_ = std::move(frames); }
    // Large files lex ahead on a second thread (RibParser::setPipelined).
    void pipelineParse(bool on) { parser_.setPipelined(on); }
    int framesSkipped() const { return framesSkipped_; }
    // The frame numbers of the worlds read so far, rendered or left out.
    const std::vector<int> &framesFound() const { return framesFound_; }
    // Shapes kept across the contexts of a sequence's files (owned by the caller).
    void shareShapes(ShapeCache *shapes) {
        shapes_ = shapes ? shapes : &ownShapes_;
        shapesReusedBefore_ = shapes_->reused();
    }
    // Reads a procedural's RIB (its archive, or its program's answer) in the state its request
    // was met in (ricontext_procedural.cpp). RibError for a missing archive or failed program.
    static ProceduralGeometry expand(const Procedural &procedural, Diagnostics &diagnostics);
    // Checks that every block is closed; call at the end of the input.
    void finish(const SourceLocation &where);

  private:
    enum class Block { Frame, World, Attribute, Transform, Object, Motion, Solid };
    struct Prototype {
        Primitive primitive;
        TransformKeys objectFromPrototype;
        std::shared_ptr<const Attributes> base, defined;
    };
    struct Conditional {
        bool parentActive = true, active = true, taken = false, sawElse = false;
        SourceLocation where;
    };
    struct MotionState {
        std::vector<float> times;
        std::vector<Mat4> transforms;
        std::string transformKind;
        std::vector<ShapeList> shapes;
        std::string primitiveName;
        SourceLocation where;
        bool active = false;
    };

    // Handlers by topic (ricontext.cpp, ricontext_options.cpp, ricontext_geometry.cpp).
    bool handleOptions(const Request &req);
    bool handleAttributes(const Request &req);
    bool handleTransforms(const Request &req);
    // `cacheKey`: the request's key in the shape cache, when its shapes are cached.
    bool handleGeometry(const Request &req, std::optional<uint64_t> cacheKey);
    bool handleTextures(const Request &req);
    // ricontext_control.cpp: error handling, Bound, inline archives, conditionals.
    bool handleControl(const Request &req);
    bool handleProcedural(const Request &req);
    static bool skipsInFrame(const std::string &name);
    bool recordArchive(const Request &req);         // inside ArchiveBegin: keep, do not run
    bool conditionallySkipped(const Request &req);  // IfBegin ... IfEnd, and false branches
    std::optional<ConditionValue> conditionVariable(const std::string &name) const;
    void readInlineArchive(const std::vector<Request> &archive, const SourceLocation &from);

    Attributes &mutableAttributes();
    void pushBlock(Block b, const SourceLocation &where);
    // Saves (and restores) the transform, the attributes and, for frames and worlds, options.
    void pushState(bool withOptions);
    void popState(bool withOptions, bool restoreAttributes);
    void popBlock(Block b, const Request &req);
    void applyTransform(const Request &req, const Mat4 &m, bool replace);
    void addShapes(const Request &req, ShapeList shapes);
    void emitPrimitive(std::vector<std::shared_ptr<const Shape>> shapes,
                       std::vector<float> shapeTimes, const SourceLocation &where);
    void addPrimitive(Primitive prim);
    void worldBegin(const Request &req);
    void worldEnd(const Request &req);
    bool detailVisible() const;
    std::vector<std::string> searchPath(const std::string &kind) const;
    Mat4 currentCameraFromObject() const;
    // A shading-language shader of `kind` by name, bound to the request's parameters
    // (renderer/ri/ricontext_shaders.cpp). No program when there is no source (`missing`), when
    // it does not compile (an error) or when the built-in twin stands in (`preferBuiltin`).
    struct FoundShader {
        std::shared_ptr<const rsl::ShaderSource> source;
        std::shared_ptr<const rsl::Program> program;
        std::vector<rsl::BoundParam> params;
        bool missing = false;
        std::string tried;  // the folders looked in
    };
    FoundShader findShader(const Request &req, const std::string &name, rsl::ShaderKind kind,
                           const ParamList &params, bool preferBuiltin);
    void setSurface(const Request &req);

    Diagnostics &diagnostics_;
    JobCallback onJob_;
    RibParser parser_;
    Declarations declarations_;

    Options options_;
    std::vector<Options> optionStack_;
    std::shared_ptr<Attributes> attributes_;
    std::vector<std::shared_ptr<Attributes>> attributeStack_;
    TransformKeys transform_;  // before WorldBegin: camera from current; after: world from object
    std::vector<TransformKeys> transformStack_;
    std::vector<Block> blocks_;
    std::vector<SourceLocation> blockStarts_;
    bool inWorld_ = false;
    int frame_ = 0;
    std::map<std::string, TransformKeys> coordinateSystems_;  // named, in world space

    Scene scene_;
    std::map<std::string, int> lightHandles_;
    std::vector<LightInstance> cameraLights_;  // declared before WorldBegin
    MotionState motion_;
    std::map<std::string, std::vector<Prototype>> objects_;
    std::vector<Prototype> *defining_ = nullptr;
    std::shared_ptr<const Attributes> objectBase_;
    TransformKeys objectTransform_;
    int nextPrimitiveId_ = 0;
    std::map<std::string, std::vector<Request>> inlineArchives_;
    std::vector<Request> *recording_ = nullptr;
    int recordDepth_ = 0, replayDepth_ = 0;
    SourceLocation recordStart_;
    std::vector<Conditional> conditionals_;
    int proceduralDepth_ = 0;  // > 0 while reading a procedural's RIB
    std::optional<FrameList> frames_;
    bool skippingFrame_ = false;  // in a frame --frames leaves out
    int framesSkipped_ = 0;
    std::chrono::steady_clock::time_point lastFrameEnd_ = std::chrono::steady_clock::now();
    // A fingerprint of the requests in force (Scene::contentHash); frames restore it at their end.
    uint64_t contentHash_ = 0, hashBefore_ = 0;  // hashBefore_: before the current request
    std::vector<uint64_t> hashStack_;
    uint64_t declarationsHash_ = 0;  // every Declare so far: parameter lists read by them
    ShapeCache ownShapes_;
    ShapeCache *shapes_ = &ownShapes_;
    uint64_t shapesReusedBefore_ = 0;
    std::vector<int> framesFound_;
    std::optional<uint64_t> shapeKey_;  // the geometry request being built, to cache its shapes
    rsl::ShaderLibrary shaderLibrary_;  // every shader source compiles once per run
};

// Every job of a RIB file at once, for commands that look at a whole file before they render
// (penumbra compare, penumbra accuracy). Throws RibError.
std::vector<Job> readJobs(const std::string &path, Diagnostics &diagnostics);

}  // namespace penumbra
