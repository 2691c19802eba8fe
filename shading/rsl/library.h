// Finding shaders by name and compiling each source once per run: NAME.sl along the shader
// search path, keyed by the hash of its preprocessed text (its includes and defines with it).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "shading/rsl/preprocess.h"
#include "shading/rsl/rslshader.h"

namespace penumbra::rsl {

class ShaderLibrary {
  public:
    struct Found {
        std::shared_ptr<const ShaderSource> source;  // null when no file was found
        std::string path;
        std::vector<std::string> tried;  // the folders looked in
        bool standard = false;           // from the default folder (Penumbra's own shaders)
    };

    // `searchPath` as Option "searchpath" "shader" gives it ("@": the default folder; empty: the
    // working directory, then the default folder); relative folders resolve against the working
    // directory, then `ribDir`. Throws CompileError for a source that does not compile.
    Found find(const std::string &name, const std::vector<std::string> &searchPath,
               const std::string &ribDir);

    // Compiles one file (penumbra shader, and find). Throws CompileError.
    std::shared_ptr<const ShaderSource> load(const std::string &path,
                                             const PreprocessOptions &options = {});

    // Penumbra's own shaders: installed, or in the source tree of this build.
    static std::string defaultFolder();

  private:
    std::mutex mutex_;
    std::map<uint64_t, std::shared_ptr<const ShaderSource>> byHash_;
};

}  // namespace penumbra::rsl
