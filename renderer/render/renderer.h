// Renders one frame of a Scene: the lights' maps and the reflection maps it asks for, then the
// frame itself through its visibility method (REYES or the ray tracer), then its displays.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "renderer/render/stats.h"
#include "renderer/scene/scene.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

class MapCache;
class GeometryCache;

// Where a frame stands in the sequence the command renders, for the progress bar and summary.
struct SequencePosition {
    int index = 1;               // this frame is the index-th rendered
    long long count = -1;        // frames to render, when known (-1: not known while streaming)
    double secondsPerFrame = 0;  // the mean of the frames rendered before it
};

struct RenderSettings {
    int threads = 0;  // 0: all cores
    uint64_t seed = 0;
    bool progress = false;  // a progress bar on stderr
    int columns = 80;       // the terminal's width, which the bar's line fits in
    bool summary = true;    // one line per frame on stderr
    // -o: replaces the first display's name, its frame fields (# runs, %04d) by the frame number,
    // and its type by the format the name's extension names.
    std::string outputOverride;
    std::optional<HiderKind> hider;  // --hider: overrides the RIB's Hider in every frame
    std::string commit;              // the build's git commit, for image metadata
    uint64_t residentAtStart = 0;    // the command's resident bytes at its start, for --stats
    // Depth maps kept across the frames of a sequence (owned by the caller), or none.
    MapCache *mapCache = nullptr;
    // Ray-tracing geometry kept across the frames of a sequence (owned by the caller), or none.
    GeometryCache *geometryCache = nullptr;
    SequencePosition sequence;
};

class Film;

struct FrameResult {
    FrameStats stats;
    std::shared_ptr<Film> film;  // the filtered frame, for callers that read pixels
};

FrameResult renderFrame(const Scene &scene, const RenderSettings &settings,
                        Diagnostics &diagnostics);

// What the frame's pixels follow from: its RIB (Scene::contentHash), the frame number, the
// seed, the hider and the version, as hex. Written into every image; --resume compares it.
std::string frameFingerprint(const Scene &scene, const RenderSettings &settings);

// The frame's display d as it is written, after -o.
DisplaySpec frameDisplay(const Options &options, int frame, size_t d,
                         const RenderSettings &settings);

}  // namespace penumbra
