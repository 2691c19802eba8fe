// Shading-language shaders named by Surface and LightSource: found on the shader search path,
// compiled once, bound to the request's parameters.
#include <filesystem>

#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"
#include "shading/rsl/compiler.h"
#include "shading/rsl/lexer.h"
#include "shading/surface.h"

namespace penumbra {

RiContext::FoundShader RiContext::findShader(const Request &req, const std::string &name,
                                             rsl::ShaderKind kind, const ParamList &params,
                                             bool preferBuiltin) {
    FoundShader out;
    const std::string ribDir = std::filesystem::path(req.where.file).parent_path().string();
    rsl::ShaderLibrary::Found found;
    try {
        found = shaderLibrary_.find(name, searchPath("shader"), ribDir);
    } catch (const rsl::CompileError &e) {
        diagnostics_.error(
            req.where, "shader \"" + name + "\" does not compile; using " +
                           (kind == rsl::ShaderKind::Light ? "no light" : "defaultsurface") + "\n" +
                           e.withSource());
        return out;
    }
    for (const std::string &d : found.tried) out.tried += (out.tried.empty() ? "" : ", ") + d;
    out.missing = !found.source;
    // Penumbra's own twin of a built-in shader: the built-in is the same and faster.
    if (!found.source || (found.standard && preferBuiltin)) return out;
    // The shader of that name, else the file's first of the kind asked for.
    const rsl::FunctionDef *chosen = nullptr;
    for (const rsl::FunctionDef *d : rsl::shadersIn(found.source->unit()))
        if (d->kind == kind && (!chosen || d->name == name)) chosen = d;
    if (!chosen) {
        diagnostics_.error(req.where, found.path + " defines no " + rsl::shaderKindName(kind) +
                                          " shader; it is not used here");
        return out;
    }
    out.source = found.source;
    out.program = found.source->program(chosen->name);
    std::vector<std::string> problems;
    out.params = rsl::bindParams(*out.program, params, &problems);
    for (const std::string &w : problems) diagnostics_.warning(req.where, w);
    return out;
}

void RiContext::setSurface(const Request &req) {
    size_t i = 0;
    std::string name = stringArg(req, &i);
    ParamList p = parseParamList(req, i, declarations_);
    std::shared_ptr<const SurfaceShader> shader = makeSurfaceShader(name, p);
    FoundShader found = findShader(req, name, rsl::ShaderKind::Surface, p, shader != nullptr);
    if (found.program) {
        shader = rsl::makeRslSurface(found.source, found.program, std::move(found.params),
                                     &diagnostics_, req.where);
    } else if (!shader) {
        if (found.missing)
            diagnostics_.warningOnce("surface:" + name, req.where,
                                     "surface shader \"" + name + "\" not found (looked in " +
                                         found.tried + "); using defaultsurface");
        shader = makeSurfaceShader("defaultsurface", ParamList{});
    }
    Attributes &a = mutableAttributes();
    a.surface = shader;
    a.surfaceName = name;
    a.surfaceParams = p;
}

}  // namespace penumbra
