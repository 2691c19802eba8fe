#include "shading/texture.h"

#include <filesystem>

#include <OpenImageIO/Imath.h>
#include <OpenImageIO/texture.h>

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
                               const std::map<std::string, MadeEnvironment> &made)
    : diagnostics_(diagnostics), searchPath_(std::move(searchPath)), made_(made) {
    for (const auto &[name, m] : made_) entries_[name].path = m.file;
    // OIIO's shared system: destroying a private one is a sized-delete mismatch inside OIIO
    // 2.4 (fuzz finding 02). Its cache lasts the frame, over every pass (startFrame).
    system_ = OIIO::TextureSystem::create(true);
    system_->attribute("automip", 1);
}

void TextureService::startFrame(double cacheMB) {
    OIIO::TextureSystem *system = OIIO::TextureSystem::create(true);
    system->invalidate_all(true);
    system->attribute("max_memory_MB", float(cacheMB));
    OIIO::TextureSystem::destroy(system);
}

uint64_t TextureService::cacheBytes() {
    OIIO::TextureSystem *system = OIIO::TextureSystem::create(true);
    long long used = 0;
    if (!system->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64, &used)) used = 0;
    OIIO::TextureSystem::destroy(system);
    return uint64_t(std::max(0ll, used));
}

TextureService::~TextureService() { OIIO::TextureSystem::destroy(system_); }

const TextureService::Entry &TextureService::entry(const std::string &name) const {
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
    if (!e.path.empty())
        e.handle.store(system_->get_texture_handle(OIIO::ustring(e.path)),
                       std::memory_order_release);
    return e;
}

std::string TextureService::resolve(const std::string &name) const { return entry(name).path; }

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
    if (e.path.empty()) {
        diagnostics_.warningOnce("texture:" + name, "cannot find texture \"" + name + "\"");
        return false;
    }
    OIIO::TextureOpt opt;
    opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
    bool ok =
        system_->texture(e.handle.load(std::memory_order_acquire), system_->get_perthread_info(),
                         opt, s, t, dsdx, dtdx, dsdy, dtdy, nchannels, out);
    if (!ok) {
        std::string err = system_->geterror();
        diagnostics_.warningOnce("texture:" + name, "cannot read texture \"" + name + "\": " + err);
    }
    return ok;
}

bool TextureService::environment(const std::string &name, const Vec3 &R, const Vec3 &dRdx,
                                 const Vec3 &dRdy, int nchannels, float *out) const {
    const Entry &e = entry(name);
    if (e.path.empty()) {
        // A map the renderer has yet to make (another reflector's, seen from these faces).
        if (made_.count(name)) return false;
        diagnostics_.warningOnce("env:" + name, "cannot find environment map \"" + name + "\"");
        return false;
    }
    OIIO::TextureOpt opt;
    // World directions as they are: maps follow OIIO's lat-long convention, y up.
    Imath::V3f r(R.x, R.y, R.z), rx(dRdx.x, dRdx.y, dRdx.z), ry(dRdy.x, dRdy.y, dRdy.z);
    bool ok = system_->environment(e.handle.load(std::memory_order_acquire),
                                   system_->get_perthread_info(), opt, r, rx, ry, nchannels, out);
    if (!ok) {
        std::string err = system_->geterror();
        diagnostics_.warningOnce("env:" + name,
                                 "cannot read environment map \"" + name + "\": " + err);
    }
    return ok;
}

}  // namespace penumbra
