// Procedural "DelayedReadArchive" and "RunProgram": kept with their bound and the RI state they
// were met in, and read only when the frame needs them (renderer/render/procedurals).
#include <filesystem>

#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"
#include "renderer/rib/program.h"
#include "renderer/scene/camera.h"

namespace penumbra {

bool RiContext::handleProcedural(const Request &req) {
    if (req.name != "Procedural") return false;
    size_t i = 0;
    std::string kind = stringArg(req, &i);
    if (i >= req.args.size() || req.args[i].kind != RibValue::StringArray)
        throw RibError(req.where, "Procedural: expected an array of strings after its name");
    std::vector<std::string> args = req.args[i++].strings;
    std::vector<float> b = numberArgs(req, &i, 6);
    if (!(b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5]))
        throw RibError(req.where, "Procedural: each bound minimum must not exceed its maximum");
    if (kind == "DynamicLoad") {
        diagnostics_.warningOnce("procedural:DynamicLoad", req.where,
                                 "Procedural \"DynamicLoad\" is not supported (no plug-ins); "
                                 "its geometry is missing");
        return true;
    }
    Procedural p;
    p.reader = &RiContext::expand;
    if (kind == "DelayedReadArchive") {
        if (args.empty()) throw RibError(req.where, "DelayedReadArchive needs a file name");
        p.kind = Procedural::Kind::DelayedReadArchive;
    } else if (kind == "RunProgram") {
        if (args.size() < 2)
            throw RibError(req.where, "RunProgram needs a program and a data block");
        p.kind = Procedural::Kind::RunProgram;
        p.data = args[1];
    } else {
        throw RibError(req.where, "Procedural: unknown kind \"" + kind +
                                      "\" (DelayedReadArchive, RunProgram or DynamicLoad)");
    }
    if (motion_.active) throw RibError(req.where, "Procedural inside a motion block");
    if (defining_) throw RibError(req.where, "Procedural inside an object definition");
    if (!inWorld_) throw RibError(req.where, "geometry outside WorldBegin/WorldEnd");
    p.file = args[0];
    p.bound.lo = Vec3(b[0], b[2], b[4]);
    p.bound.hi = Vec3(b[1], b[3], b[5]);
    p.worldFromObject = transform_;
    p.attributes = attributes_;
    p.declarations = declarations_;
    p.options = options_;
    p.lightHandles = lightHandles_;
    p.frame = frame_;
    p.depth = proceduralDepth_;
    p.where = req.where;
    // Relative to the file that names it, then the archive search path, as ReadArchive is.
    std::filesystem::path from(req.where.file);
    if (from.has_parent_path()) p.archivePath.push_back(from.parent_path().string());
    for (const std::string &dir : searchPath("archive")) p.archivePath.push_back(dir);
    if (!detailVisible()) return true;
    scene_.procedurals.push_back(std::move(p));
    return true;
}

ProceduralGeometry RiContext::expand(const Procedural &p, Diagnostics &diagnostics) {
    if (p.depth >= 32) throw RibError(p.where, "procedurals nested more than 32 deep (recursive?)");
    RiContext ri(diagnostics, nullptr);
    ri.options_ = p.options;
    ri.declarations_ = p.declarations;
    ri.attributes_ = std::make_shared<Attributes>(*p.attributes);
    ri.transform_ = p.worldFromObject;
    ri.lightHandles_ = p.lightHandles;
    ri.frame_ = p.frame;
    ri.inWorld_ = true;
    ri.proceduralDepth_ = p.depth + 1;
    ri.pushBlock(Block::World, p.where);
    if (p.kind == Procedural::Kind::DelayedReadArchive) {
        try {
            ri.parser_.readArchive(p.file, p.where, p.archivePath);
        } catch (const RibError &e) {
            if (e.where().file != p.where.file || e.where().line != p.where.line) throw;
            throw RibError(p.where, "DelayedReadArchive: cannot find \"" + p.file +
                                        "\", which the frame needs");
        }
    } else {
        // The detail: the raster area of the bound, as Detail measures it (huge behind the eye).
        Camera cam = Camera::fromOptions(p.options);
        Mat4 m = cam.cameraFromWorld.matrices[0] * p.worldFromObject.matrices[0];
        Bounds2f r;
        bool behind = false;
        for (int c = 0; c < 8; ++c) {
            Vec3 q = transformPoint(m, Vec3((c & 1) ? p.bound.hi.x : p.bound.lo.x,
                                            (c & 2) ? p.bound.hi.y : p.bound.lo.y,
                                            (c & 4) ? p.bound.hi.z : p.bound.lo.z));
            behind = behind || q.z <= 0;
            Vec3 raster = cam.rasterFromCamera(q);
            r.extend(Vec2(raster.x, raster.y));
        }
        double detail = behind ? 1e38 : double(r.hi.x - r.lo.x) * double(r.hi.y - r.lo.y);
        std::string rib = runProgram(p.file, detail, p.data, p.options.programTimeout, p.where);
        ri.parseText(rib, p.file + " (RunProgram)");
    }
    if (ri.blocks_.size() != 1 || ri.recording_ || !ri.conditionals_.empty() || ri.motion_.active)
        throw RibError(p.where, "the RIB of procedural \"" + p.file + "\" leaves a block open");
    return {std::move(ri.scene_.primitives), std::move(ri.scene_.procedurals)};
}

}  // namespace penumbra
