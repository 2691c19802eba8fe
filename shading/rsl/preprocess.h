// The C preprocessor for shading-language sources, through libmcpp: #include, #define with
// arguments, #if and #ifdef, with line markers so errors name the file they come from.
#pragma once

#include <string>
#include <vector>

namespace penumbra::rsl {

struct PreprocessOptions {
    std::vector<std::string> includeDirs;
    std::vector<std::string> defines;  // NAME or NAME=VALUE
};

// The preprocessed text of `path`. Throws CompileError (at the directive) on a missing include
// or another preprocessor error.
std::string preprocess(const std::string &path, const PreprocessOptions &options);

}  // namespace penumbra::rsl
