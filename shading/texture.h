// The texture service: filtered texture and environment lookups through OIIO's TextureSystem,
// behind the image library plugin (loaded on the first lookup that finds a file).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "shading/envmap.h"
#include "shading/shadowmap.h"

#include "renderer/image/imagelibrary.h"
#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"

#include <tbb/concurrent_unordered_map.h>

namespace penumbra {

class TextureService {
  public:
    // `made` binds names to files the renderer made (reflection maps), ahead of the search; an
    // entry without a file is a map still to be made: it reads as black, without a warning.
    TextureService(Diagnostics &diagnostics, std::vector<std::string> searchPath = {},
                   const std::map<std::string, MadeEnvironment> &made = {}, double cacheMB = 256);
    TextureService(const TextureService &) = delete;
    // Every view of a run shares OIIO's one TextureSystem and its cache; files may change
    // between frames (MakeTexture, a rewritten map), so each frame starts by calling this. The
    // cache then holds at most `cacheMB` of texture tiles (Option "limits" "texturememory"),
    // as it does when a lookup loads it later.
    static void startFrame(double cacheMB);
    // What OIIO's texture cache holds now, in bytes (0 when no lookup has loaded it).
    static uint64_t cacheBytes();
    TextureService &operator=(const TextureService &) = delete;

    // Filtered lookup of nchannels (1..4); false and `out` unchanged when the map is missing.
    bool texture(const std::string &name, float s, float t, float dsdx, float dtdx, float dsdy,
                 float dtdy, int nchannels, float *out) const;
    // Lat-long environment lookup of direction R (world-free: the map's own space).
    bool environment(const std::string &name, const Vec3 &R, const Vec3 &dRdx, const Vec3 &dRdy,
                     int nchannels, float *out) const;
    std::string resolve(const std::string &name) const;
    // The map the renderer made under this name, when it is a parallax map; else nullptr.
    const MadeEnvironment *parallaxMap(const std::string &name) const;
    // A shadow map by name, read once; nullptr (after one warning) when the file is missing.
    // A file that is not a shadow map is an error at `where` (the light that asked for it).
    std::shared_ptr<const ShadowMap> shadowMap(const std::string &name,
                                               const SourceLocation &where) const;

  private:
    // A name as lookups use it: the file it resolved to and OIIO's handle for that file.
    struct Entry {
        std::string path;  // written before `handle` is published, read after it is seen
        std::atomic<void *> handle{nullptr};
    };
    // Resolved once per name; later lookups read the entry without a lock or a new ustring.
    // `handle`: OIIO's handle too (which loads the plugin); a shadow map needs only the path.
    const Entry &entry(const std::string &name, bool handle = true) const;

    Diagnostics &diagnostics_;
    std::vector<std::string> searchPath_;
    double cacheMB_;
    mutable std::atomic<TextureCache *> cache_{nullptr};  // the plugin's, once a file is found
    mutable std::mutex resolveMutex_, shadowMutex_;
    mutable tbb::concurrent_unordered_map<std::string, Entry> entries_;
    mutable std::map<std::string, std::shared_ptr<const ShadowMap>> shadowMaps_;
    std::map<std::string, MadeEnvironment> made_;
};

}  // namespace penumbra
