// What a frame cost: stage times, counts, the effects it used, peak memory.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace penumbra {

// One light's shadow work: the maps rendered for it (or reused from an earlier frame), the time
// they took, and the map lookups made while shading.
struct LightStats {
    std::string name;
    int maps = 0, mapsReused = 0;
    double mapSeconds = 0;
    uint64_t lookups = 0;
    double lookupSeconds = 0;
    uint64_t mapBytes = 0;  // its automatic maps' depths, held for the frame
};

// Adaptive sampling (PixelVariance): where the samples went and the error they leave.
struct AdaptiveStats {
    double targetVariance = 0;  // 0: the frame sampled uniformly
    int samplesPerBatch = 0;
    std::vector<uint64_t> pixelsByBatches;            // [b]: pixels that took b + 1 batches
    double estimatedRmse = 0, estimatedMaxError = 0;  // of the pixels' values, as estimated
};

// What the frame held, by what held it (bytes), for --stats "memory". Peaks over the frame
// where the holders come and go (bucket samples, grids); sizes at the frame's end otherwise.
struct MemoryStats {
    uint64_t atStart = 0;       // resident when the command started: libraries, their start-up
    uint64_t film = 0;          // the filtered image (and its deep samples)
    uint64_t samples = 0;       // the buckets in flight: samples and what they saw
    uint64_t hiders = 0;        // the buckets in flight: the hiders' depths, values, fragments
    uint64_t grids = 0;         // shaded grids alive at once
    uint64_t pieces = 0;        // split pieces and the buckets' lists of them
    uint64_t shadowMaps = 0;    // the lights' automatic shadow maps
    uint64_t textureCache = 0;  // OIIO's texture tiles, at the frame's end
    uint64_t displays = 0;      // the display files' pixels held at once (a band when streamed)
};

struct FrameStats {
    int frame = 0;
    double parse = 0, dice = 0, shade = 0, hide = 0, filter = 0, output = 0, total = 0;
    uint64_t primitives = 0, grids = 0, micropolygons = 0, shadedPoints = 0, samples = 0,
             sampleTests = 0, sampleHits = 0;
    uint64_t piecesCulled = 0;  // (piece, bucket) pairs skipped as hidden before dicing
    // Pieces that reached past their primitive's binned buckets (an estimated bound fell short).
    uint64_t piecesClipped = 0;
    int motionPrimitives = 0;
    int shadowMaps = 0;  // automatic shadow maps rendered before the frame
    double shadowMapSeconds = 0;
    std::vector<LightStats> lights;
    int reflectionMaps = 0;                          // environment maps rendered before the frame
    int proceduralsRead = 0, proceduralsUnread = 0;  // DelayedReadArchive, RunProgram
    double reflectionMapSeconds = 0;
    bool cameraMotion = false, depthOfField = false;
    bool raytraced = false;           // the ray tracer found what the samples see
    double raySceneSeconds = 0;       // building the ray-tracing scene
    double rayThreadSeconds = 0;      // tracing and shading rays, summed over threads
    uint64_t rays[4] = {0, 0, 0, 0};  // camera, shadow, reflection, refraction (RayKind order)
    uint64_t rayGeometries = 0, rayGeometriesReused = 0, rayTriangles = 0;
    uint64_t memoryPeakBytes = 0;
    MemoryStats memory;
    uint64_t shapesReused = 0;  // geometry requests given the previous frame's shapes
    AdaptiveStats adaptive;
    // Per shader that gave any: the points dropped for a NaN or an infinity in Ci or Oi.
    std::vector<std::pair<std::string, uint64_t>> nanPoints;
};

// A sequence as the command ran it: what it rendered, what it found done, what it cost.
struct SequenceStats {
    int inputs = 0;            // RIB files read
    std::vector<int> resumed;  // frames --resume found finished and left alone
    // Every frame rendered or found finished, with its images (display names, in order).
    std::vector<std::pair<int, std::vector<std::string>>> outputs;
    int skipped = 0;         // frames --frames left out
    double wallSeconds = 0;  // from start to the last frame written
    uint64_t memoryPeakBytes = 0;
};

std::string statsJson(const std::vector<FrameStats> &frames,
                      const SequenceStats *sequence = nullptr);
uint64_t peakResidentBytes();
uint64_t residentBytes();  // now

}  // namespace penumbra
