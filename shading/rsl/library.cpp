#include "shading/rsl/library.h"

#include <filesystem>

#include "renderer/util/random.h"
#include "shading/rsl/lexer.h"
#include "shading/rsl/parser.h"

namespace penumbra::rsl {

namespace fs = std::filesystem;

std::string ShaderLibrary::defaultFolder() {
#ifdef PENUMBRA_SHADERS_INSTALLED
    if (fs::is_directory(PENUMBRA_SHADERS_INSTALLED)) return PENUMBRA_SHADERS_INSTALLED;
#endif
#ifdef PENUMBRA_SHADERS_SOURCE
    return PENUMBRA_SHADERS_SOURCE;
#else
    return "shaders";
#endif
}

std::shared_ptr<const ShaderSource> ShaderLibrary::load(const std::string &path,
                                                        const PreprocessOptions &options) {
    std::string text = preprocess(path, options);
    uint64_t hash = hashValues(std::hash<std::string>{}(text), text.size());
    {
        std::lock_guard lock(mutex_);
        auto it = byHash_.find(hash);
        if (it != byHash_.end()) return it->second;
    }
    auto source = std::make_shared<ShaderSource>(parse(text, path), path, hash);
    // Compile every shader the file defines now, so errors show at the request that names it.
    for (const auto &def : source->unit().definitions)
        if (def->kind != ShaderKind::Function) source->program(def->name);
    std::lock_guard lock(mutex_);
    return byHash_.emplace(hash, source).first->second;
}

ShaderLibrary::Found ShaderLibrary::find(const std::string &name,
                                         const std::vector<std::string> &searchPath,
                                         const std::string &ribDir) {
    Found out;
    std::vector<std::string> path = searchPath;
    if (path.empty()) path = {".", "@"};
    const std::string standard = defaultFolder();
    std::string file = name;
    if (fs::path(file).extension() != ".sl") file += ".sl";
    auto tryDir = [&](const std::string &dir, bool isStandard) {
        out.tried.push_back(dir);
        fs::path p = fs::path(dir) / file;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) return false;
        out.path = p.string();
        out.standard = isStandard;
        return true;
    };
    bool found = false;
    if (fs::path(file).is_absolute()) {
        found = tryDir(fs::path(file).parent_path().string(), false);
        file = fs::path(file).filename().string();
    }
    for (const std::string &entry : path) {
        if (found) break;
        if (entry == "@") {
            found = tryDir(standard, true);
            continue;
        }
        if (fs::path(entry).is_absolute() || ribDir.empty()) {
            found = tryDir(entry, false);
            continue;
        }
        found = tryDir(entry, false) || tryDir((fs::path(ribDir) / entry).string(), false);
    }
    if (!found) return out;
    out.source = load(out.path);
    return out;
}

}  // namespace penumbra::rsl
