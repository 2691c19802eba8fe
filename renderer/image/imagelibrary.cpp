#include "renderer/image/imagelibrary.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

namespace penumbra {

namespace {

// Where the plugin may lie: named, beside the program (the build tree), or installed.
std::vector<std::string> pluginCandidates() {
    namespace fs = std::filesystem;
    if (const char *named = std::getenv("PENUMBRA_IMAGE_PLUGIN"); named && *named) return {named};
    std::vector<std::string> out;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        out.push_back((exe.parent_path() / PENUMBRA_IMAGE_PLUGIN_FILE).string());
        out.push_back(
            (exe.parent_path().parent_path() / "lib" / "penumbra" / PENUMBRA_IMAGE_PLUGIN_FILE)
                .string());
    }
    out.push_back(PENUMBRA_IMAGE_PLUGIN_INSTALLED);
    out.push_back(PENUMBRA_IMAGE_PLUGIN_BUILT);
    return out;
}

// The dynamic loader's state is the process's anyway: one load, kept (never unloaded: OIIO
// does not survive dlclose), published once.
struct Loaded {
    std::once_flag once;
    std::atomic<ImageLibrary *> library{nullptr};
    std::string error;
};

Loaded &loaded() {
    static Loaded l;
    return l;
}

}  // namespace

ImageLibrary &imageLibrary() {
    Loaded &l = loaded();
    std::call_once(l.once, [&] {
        std::string tried;
        for (const std::string &path : pluginCandidates()) {
            std::error_code ec;
            if (!std::filesystem::exists(path, ec)) {
                tried += "\n  " + path + ": no such file";
                continue;
            }
            void *so = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
            if (!so) {
                tried += "\n  " + path + ": " + dlerror();
                continue;
            }
            auto entry = reinterpret_cast<ImagePluginEntry>(dlsym(so, PENUMBRA_IMAGE_PLUGIN_ENTRY));
            ImageLibrary *library = entry ? entry(imagePluginVersion) : nullptr;
            if (!library) {
                tried += "\n  " + path + ": not a Penumbra image plugin of this version";
                continue;
            }
            l.library.store(library, std::memory_order_release);
            return;
        }
        l.error = "cannot load the image library plugin (" PENUMBRA_IMAGE_PLUGIN_FILE
                  "; set PENUMBRA_IMAGE_PLUGIN to its path):" +
                  tried;
    });
    if (ImageLibrary *library = l.library.load(std::memory_order_acquire)) return *library;
    throw ImageLibraryError(l.error);
}

ImageLibrary *loadedImageLibrary() { return loaded().library.load(std::memory_order_acquire); }

}  // namespace penumbra
