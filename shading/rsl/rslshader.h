// Compiled RSL shaders as the renderer's surfaces and lights: a source's programs, an
// instance's parameter values from the RIB, and one run over a batch (grid or ray hits).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "renderer/scene/declarations.h"
#include "shading/light.h"
#include "shading/rsl/ast.h"
#include "shading/rsl/program.h"
#include "shading/surface.h"

namespace penumbra::rsl {

// One source file's syntax tree and the programs compiled from it: one per shader it defines
// and set of parameters that primitive variables make varying, compiled on first use.
class ShaderSource {
  public:
    ShaderSource(TranslationUnit unit, std::string path, uint64_t hash);
    const std::string &path() const { return path_; }
    uint64_t hash() const { return hash_; }
    const TranslationUnit &unit() const { return unit_; }
    // Throws CompileError.
    std::shared_ptr<const Program> program(const std::string &name,
                                           const std::set<std::string> &varyingParams = {}) const;

  private:
    TranslationUnit unit_;
    std::string path_;
    uint64_t hash_;
    mutable std::mutex mutex_;
    mutable std::map<std::pair<std::string, std::set<std::string>>, std::shared_ptr<const Program>>
        programs_;
};

// An instance's parameter values, as the RIB gave them (floats already in the shader's type).
struct BoundParam {
    int param = -1;  // index into Program::params
    std::vector<float> floats;
    std::vector<std::string> strings;
};

// Binds a RIB parameter list to a program's parameters; unknown or mistyped ones are left out
// and described in `problems` (one line each).
std::vector<BoundParam> bindParams(const Program &program, const ParamList &params,
                                   std::vector<std::string> *problems);

std::shared_ptr<SurfaceShader> makeRslSurface(std::shared_ptr<const ShaderSource> source,
                                              std::shared_ptr<const Program> program,
                                              std::vector<BoundParam> params,
                                              Diagnostics *diagnostics, SourceLocation where);

// A light shader in world space (worldFromLight: its shader space).
std::shared_ptr<LightShader> makeRslLight(std::shared_ptr<const ShaderSource> source,
                                          std::shared_ptr<const Program> program,
                                          std::vector<BoundParam> params,
                                          const Mat4 &worldFromLight, Diagnostics *diagnostics,
                                          SourceLocation where);

}  // namespace penumbra::rsl
