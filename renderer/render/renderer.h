// Renders one frame of a Scene: split, bin to buckets, dice and shade on demand, hide,
// filter, write the displays.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "renderer/render/stats.h"
#include "renderer/scene/scene.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

class MapCache;

struct RenderSettings {
    int threads = 0;  // 0: all cores
    uint64_t seed = 0;
    bool progress = false;       // a progress bar on stderr
    bool summary = true;         // one line per frame on stderr
    std::string outputOverride;  // -o: replaces the first display's name
    // Depth maps kept across the frames of a sequence (owned by the caller), or none.
    MapCache *mapCache = nullptr;
};

class Film;

struct FrameResult {
    FrameStats stats;
    std::shared_ptr<Film> film;  // the filtered frame, for callers that read pixels
};

FrameResult renderFrame(const Scene &scene, const RenderSettings &settings,
                        Diagnostics &diagnostics);

}  // namespace penumbra
