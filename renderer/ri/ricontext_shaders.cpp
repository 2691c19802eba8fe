// Shading-language shaders named by Surface and LightSource: found on the shader search path,
// compiled once, bound to the request's parameters.
#include <filesystem>

#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"
#include "shading/rsl/compiler.h"
#include "shading/rsl/lexer.h"
#include "shading/surface.h"

namespace penumbra {

std::shared_ptr<const rsl::Program> RiContext::findShader(
    const Request &req, const std::string &name, rsl::ShaderKind kind,
    std::shared_ptr<const rsl::ShaderSource> *source, bool preferBuiltin, bool *missing,
    std::string *tried) {
    *missing = false;
    const std::string ribDir = std::filesystem::path(req.where.file).parent_path().string();
    rsl::ShaderLibrary::Found found;
    try {
        found = shaderLibrary_.find(name, searchPath("shader"), ribDir);
    } catch (const rsl::CompileError &e) {
        diagnostics_.error(req.where, "shader \"" + name + "\" does not compile; using " +
                                          (kind == rsl::ShaderKind::Light ? "no light" : "defaultsurface") +
                                          "\n" + e.withSource());
        return nullptr;
    }
    for (const std::string &d : found.tried) *tried += (tried->empty() ? "" : ", ") + d;
    if (!found.source) {
        *missing = true;
        return nullptr;
    }
    // Penumbra's own twin of a built-in shader: the built-in is the same and faster.
    if (found.standard && preferBuiltin) return nullptr;
    std::shared_ptr<const rsl::Program> program;
    for (const rsl::FunctionDef *d : rsl::shadersIn(found.source->unit()))
        if (d->name == name || !program) {
            if (d->kind != kind) continue;
            program = found.source->program(d->name);
            if (d->name == name) break;
        }
    if (!program) {
        diagnostics_.error(req.where, found.path + " defines no " + rsl::shaderKindName(kind) +
                                          " shader; it is not used here");
        return nullptr;
    }
    *source = found.source;
    return program;
}

void RiContext::setSurface(const Request &req) {
    size_t i = 0;
    std::string name = stringArg(req, &i);
    ParamList p = parseParamList(req, i, declarations_);
    std::shared_ptr<const SurfaceShader> shader = makeSurfaceShader(name, p);
    std::shared_ptr<const rsl::ShaderSource> source;
    bool missing = false;
    std::string tried;
    auto program =
        findShader(req, name, rsl::ShaderKind::Surface, &source, shader != nullptr, &missing, &tried);
    if (program) {
        std::vector<std::string> problems;
        auto bound = rsl::bindParams(*program, p, &problems);
        for (const std::string &w : problems) diagnostics_.warning(req.where, w);
        shader = rsl::makeRslSurface(source, program, std::move(bound), &diagnostics_, req.where);
    } else if (!shader) {
        if (missing)
            diagnostics_.warningOnce("surface:" + name, req.where,
                                     "surface shader \"" + name + "\" not found (looked in " +
                                         tried + "); using defaultsurface");
        shader = makeSurfaceShader("defaultsurface", ParamList{});
    }
    Attributes &a = mutableAttributes();
    a.surface = shader;
    a.surfaceName = name;
    a.surfaceParams = p;
}

}  // namespace penumbra
