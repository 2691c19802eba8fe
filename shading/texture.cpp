#include "shading/texture.h"

#include <filesystem>

namespace penumbra {

namespace {

// (Not "\"" + s + "\"": GCC 12 warns falsely of overlapping copies there, -Wrestrict.)
std::string quoted(const std::string &s) {
    std::string q;
    q.reserve(s.size() + 2);
    q.append(1, '"').append(s).append(1, '"');
    return q;
}

}  // namespace

TextureService::TextureService(Diagnostics &diagnostics, std::vector<std::string> searchPath,
                               const std::map<std::string, MadeEnvironment> &made, double cacheMB)
    : diagnostics_(diagnostics),
      searchPath_(std::move(searchPath)),
      cacheMB_(cacheMB),
      made_(made) {
    for (const auto &[name, m] : made_) entries_[name].path = m.file;
}

void TextureService::startFrame(double cacheMB) {
    // Not loaded: nothing is cached yet, and the first lookup sets the limit.
    if (ImageLibrary *library = loadedImageLibrary()) library->textures().reset(cacheMB);
}

uint64_t TextureService::cacheBytes() {
    ImageLibrary *library = loadedImageLibrary();
    return library ? library->textures().bytes() : 0;
}

const TextureService::Entry &TextureService::entry(const std::string &name, bool handle) const {
    namespace fs = std::filesystem;
    // Lookups run per shading point: after the first, a name costs one lock-free find.
    if (auto it = entries_.find(name);
        it != entries_.end() && it->second.handle.load(std::memory_order_acquire))
        return it->second;
    std::lock_guard lock(resolveMutex_);
    Entry &e = entries_[name];  // elements stay where they are while others are added
    if (e.handle.load(std::memory_order_relaxed)) return e;
    if (e.path.empty()) {
        // Only regular files: a device such as /dev/zero would be read forever (fuzz 06).
        std::error_code ec;
        auto consider = [&](const fs::path &p) {
            if (fs::is_regular_file(p, ec))
                e.path = p.string();
            else if (fs::exists(p, ec))
                diagnostics_.warningOnce("notregular:" + p.string(),
                                         quoted(p.string()) + " is not a regular file; ignored");
        };
        consider(name);
        for (size_t i = 0; e.path.empty() && i < searchPath_.size(); ++i)
            consider(fs::path(searchPath_[i]) / name);
    }
    if (handle && !e.path.empty()) {
        TextureCache *cache = cache_.load(std::memory_order_relaxed);
        if (!cache) {
            try {
                cache = &imageLibrary().textures();
            } catch (const ImageLibraryError &error) {
                diagnostics_.warningOnce("imagelibrary", error.what());
                return e;  // no handle: each lookup reports the map missing
            }
            cache->limit(cacheMB_);
            cache_.store(cache, std::memory_order_release);
        }
        e.handle.store(cache->handle(e.path), std::memory_order_release);
    }
    return e;
}

std::string TextureService::resolve(const std::string &name) const {
    return entry(name, false).path;
}

const MadeEnvironment *TextureService::parallaxMap(const std::string &name) const {
    auto it = made_.find(name);
    return it != made_.end() && it->second.distance ? &it->second : nullptr;
}

std::shared_ptr<const ShadowMap> TextureService::shadowMap(const std::string &name,
                                                           const SourceLocation &where) const {
    std::lock_guard lock(shadowMutex_);
    if (auto it = shadowMaps_.find(name); it != shadowMaps_.end()) return it->second;
    std::shared_ptr<const ShadowMap> map;
    std::string path = resolve(name);
    if (path.empty()) {
        diagnostics_.warningOnce(
            "shadow:" + name, where,
            "cannot find shadow map \"" + name + "\"; the light is unshadowed");
    } else {
        std::string error;
        map = ShadowMap::load(path, &error);
        if (!map) throw RibError(where, "\"" + name + "\" is not a shadow map: " + error);
    }
    shadowMaps_[name] = map;
    return map;
}

bool TextureService::texture(const std::string &name, float s, float t, float dsdx, float dtdx,
                             float dsdy, float dtdy, int nchannels, float *out) const {
    const Entry &e = entry(name);
    void *handle = e.handle.load(std::memory_order_acquire);
    if (!handle) {
        diagnostics_.warningOnce("texture:" + name, "cannot find texture \"" + name + "\"");
        return false;
    }
    std::string err;
    bool ok = cache_.load(std::memory_order_acquire)
                  ->texture(handle, s, t, dsdx, dtdx, dsdy, dtdy, nchannels, out, &err);
    if (!ok)
        diagnostics_.warningOnce("texture:" + name, "cannot read texture \"" + name + "\": " + err);
    return ok;
}

bool TextureService::environment(const std::string &name, const Vec3 &R, const Vec3 &dRdx,
                                 const Vec3 &dRdy, int nchannels, float *out) const {
    const Entry &e = entry(name);
    void *handle = e.handle.load(std::memory_order_acquire);
    if (!handle) {
        // A map the renderer has yet to make (another reflector's, seen from these faces).
        if (e.path.empty() && made_.count(name)) return false;
        diagnostics_.warningOnce("env:" + name, "cannot find environment map \"" + name + "\"");
        return false;
    }
    // World directions as they are: maps follow OIIO's lat-long convention, y up.
    float r[3] = {R.x, R.y, R.z}, rx[3] = {dRdx.x, dRdx.y, dRdx.z},
          ry[3] = {dRdy.x, dRdy.y, dRdy.z};
    std::string err;
    bool ok = cache_.load(std::memory_order_acquire)
                  ->environment(handle, r, rx, ry, nchannels, out, &err);
    if (!ok)
        diagnostics_.warningOnce("env:" + name,
                                 "cannot read environment map \"" + name + "\": " + err);
    return ok;
}

}  // namespace penumbra
