// The compiler: a syntax tree in, a Program out. It checks types, infers uniform and varying
// storage, inlines user functions (RSL has no recursion), folds constants and removes dead code.
#pragma once

#include <memory>
#include <set>
#include <string>

#include "shading/rsl/ast.h"
#include "shading/rsl/program.h"

namespace penumbra::rsl {

struct CompileOptions {
    // Parameters that a primitive variable makes varying although the shader says uniform.
    std::set<std::string> varyingParams;
};

// Compiles the shader named `name` (empty: the unit's only shader). Throws CompileError.
std::shared_ptr<const Program> compile(const TranslationUnit &unit, const std::string &name,
                                       const CompileOptions &options = {});

// The shaders a unit defines, in order (functions are not listed).
std::vector<const FunctionDef *> shadersIn(const TranslationUnit &unit);

// A parameter's default as sloinfo prints it ("1", "[1 1 1]", "\"name\""), or "(computed)"
// when it is no constant (a point "shader" default is computed where the shader runs).
std::string defaultText(const Program &program, const Parameter &param);

}  // namespace penumbra::rsl
