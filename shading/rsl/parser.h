// The shading-language parser: preprocessed source in, a syntax tree out, CompileError on the
// first syntax error.
#pragma once

#include <string>

#include "shading/rsl/ast.h"

namespace penumbra::rsl {

TranslationUnit parse(const std::string &source, const std::string &file);

}  // namespace penumbra::rsl
