#include "renderer/render/renderer.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include "renderer/dicing/dicer.h"
#include "renderer/film/film.h"
#include "renderer/film/output.h"
#include "renderer/hider/hider.h"
#include "renderer/render/automaps.h"
#include "renderer/render/reflectionmaps.h"
#include "renderer/render/shadegrid.h"
#include "renderer/scene/camera.h"
#include "shading/texture.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

// Atomic seconds accumulated over worker threads.
struct StageTimer {
    std::atomic<int64_t> nanos{0};
    void add(Clock::time_point a, Clock::time_point b) {
        nanos += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    }
    double secondsValue() const { return double(nanos.load()) * 1e-9; }
};

// A piece's grid, diced and shaded by the first bucket that needs it and freed after the last.
struct PieceSlot {
    std::mutex mutex;
    std::shared_ptr<ShadedGrid> grid;
    bool done = false;
    std::atomic<int> buckets{0};
};

ChannelLayout layoutFor(const Options &options, Diagnostics &diagnostics) {
    ChannelLayout layout;
    for (const DisplaySpec &d : options.displays) {
        if (isDepthDisplayType(d.type)) continue;
        std::string mode = d.mode;
        std::string type;
        if (size_t sp = mode.rfind(' '); sp != std::string::npos) {
            type = mode.substr(0, sp);
            mode = mode.substr(sp + 1);
        }
        if (mode.find_first_not_of("rgbaz") == std::string::npos) continue;
        if (layout.find(mode)) continue;
        int comps = standardOutputComponents(mode);
        if (comps == 0) {
            bool three = type.find("color") != std::string::npos ||
                         type.find("point") != std::string::npos ||
                         type.find("normal") != std::string::npos ||
                         type.find("vector") != std::string::npos;
            comps = three ? 3 : 1;
            if (type.empty())
                diagnostics.warningOnce(
                    "aovtype:" + mode, d.where,
                    "output variable \"" + mode + "\" has no type; taken as float");
        }
        layout.aovs.push_back({mode, comps, layout.aovFloats});
        layout.aovFloats += comps;
    }
    return layout;
}

void printSummary(const FrameStats &stats, const Options &options) {
    std::fprintf(stderr, "penumbra: frame %d: %dx%d, %llu grids, %llu micropolygons, %.2fs\n",
                 stats.frame, options.xres, options.yres, (unsigned long long)stats.grids,
                 (unsigned long long)stats.micropolygons, stats.total);
}

}  // namespace

namespace {

// A frame with reflection maps: their faces first (frames of their own, lit like this one, and
// sharing its lights' maps), then the frame, then their files are removed.
FrameResult renderWithReflectionMaps(const Scene &scene, const RenderSettings &settings,
                                     Diagnostics &diagnostics) {
    auto t0 = Clock::now();
    MapCache frameMaps;  // the faces and the frame share their lights' maps
    RenderSettings s = settings;
    s.summary = false;  // said once, below, with the maps' time
    if (!s.mapCache) s.mapCache = &frameMaps;
    // The maps' files live as long as the frame renders.
    struct ScratchDirectory {
        std::string path = (std::filesystem::temp_directory_path() / "penumbra-XXXXXX").string();
        ~ScratchDirectory() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    } dir;
    if (!mkdtemp(dir.path.data())) throw std::runtime_error("cannot make a directory for maps");
    int maps = 0;
    std::vector<LightStats> faceLights;
    Scene withMaps = prepareReflections(scene, s, diagnostics, dir.path, &maps, &faceLights);
    double mapSeconds = seconds(t0, Clock::now());
    FrameResult r = renderFrame(withMaps, s, diagnostics);
    // The lights' maps the faces rendered are this frame's too.
    for (size_t l = 0; l < faceLights.size() && l < r.stats.lights.size(); ++l) {
        r.stats.lights[l].maps += faceLights[l].maps;
        r.stats.lights[l].mapsReused += faceLights[l].mapsReused;
        r.stats.lights[l].mapSeconds += faceLights[l].mapSeconds;
        r.stats.shadowMaps += faceLights[l].maps;
    }
    r.stats.reflectionMaps = maps;
    r.stats.reflectionMapSeconds = mapSeconds;
    r.stats.total += mapSeconds;
    if (settings.summary) printSummary(r.stats, scene.options);
    return r;
}

// A frame whose lights need its geometry (automatic maps, area lights): built first.
FrameResult renderWithPreparedLights(const Scene &scene, const RenderSettings &settings,
                                     Diagnostics &diagnostics) {
    auto t0 = Clock::now();
    std::vector<LightStats> lightStats;
    Scene prepared = prepareLights(scene, settings, diagnostics, lightStats);
    double mapSeconds = seconds(t0, Clock::now());
    RenderSettings inner = settings;
    inner.summary = false;
    FrameResult r = renderFrame(prepared, inner, diagnostics);
    for (size_t i = 0; i < lightStats.size(); ++i) {
        r.stats.shadowMaps += lightStats[i].maps;
        r.stats.lights[i].maps = lightStats[i].maps;
        r.stats.lights[i].mapsReused = lightStats[i].mapsReused;
        r.stats.lights[i].mapSeconds = lightStats[i].mapSeconds;
    }
    r.stats.shadowMapSeconds = mapSeconds;
    r.stats.total += mapSeconds;
    if (settings.summary) printSummary(r.stats, scene.options);
    return r;
}

}  // namespace

FrameResult renderFrame(const Scene &scene, const RenderSettings &settings,
                        Diagnostics &diagnostics) {
    // Set before the passes, so that they keep to --threads too.
    int threads = settings.threads > 0 ? settings.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency()));
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    if (needsReflectionMaps(scene)) return renderWithReflectionMaps(scene, settings, diagnostics);
    if (needsPreparation(scene)) return renderWithPreparedLights(scene, settings, diagnostics);
    auto start = Clock::now();
    const Options &options = scene.options;
    FrameStats stats;
    stats.frame = scene.frame;
    stats.parse = scene.parseSeconds;
    stats.primitives = scene.primitives.size();

    Camera camera = Camera::fromOptions(options);
    ChannelLayout layout = layoutFor(options, diagnostics);
    auto filmPtr = std::make_shared<Film>(options.xres, options.yres, options.filter, layout);
    Film &film = *filmPtr;
    std::vector<std::string> texturePath;
    if (auto it = options.searchPaths.find("texture"); it != options.searchPaths.end())
        texturePath = it->second;
    TextureService textures(diagnostics, texturePath, scene.textureFiles);

    bool motion = options.motionBlur();
    stats.cameraMotion = motion && options.cameraFromWorld.isMoving();
    for (const Primitive &p : scene.primitives) stats.motionPrimitives += motion && p.isMoving();
    stats.depthOfField = camera.depthOfField;

    // 1. Split every primitive into diceable pieces, in parallel, in primitive order.
    DiceSettings dice;
    dice.gridSize = options.gridSize;
    dice.maxEdge = std::max(1, int(std::sqrt(double(options.gridSize))));
    dice.eyeSplits = options.eyeSplits;
    dice.marginX = options.filter.xwidth / 2 + 1;
    dice.marginY = options.filter.ywidth / 2 + 1;
    dice.motion = options.motionBlur();
    Dicer dicer(camera, dice, diagnostics);
    std::vector<std::vector<Piece>> perPrimitive(scene.primitives.size());
    StageTimer diceTime, shadeTime, hideTime, filterTime;
    tbb::parallel_for(size_t(0), scene.primitives.size(), [&](size_t i) {
        auto t0 = Clock::now();
        const Primitive &p = scene.primitives[i];
        if (scene.hiddenReflector.empty() || p.attributes->reflectionMap != scene.hiddenReflector)
            dicer.split(p, perPrimitive[i]);
        diceTime.add(t0, Clock::now());
    });
    std::vector<Piece> pieces;
    for (auto &v : perPrimitive) pieces.insert(pieces.end(), v.begin(), v.end());
    perPrimitive.clear();

    // 2. Bin pieces to the buckets whose samples they can touch.
    PixelRect crop = camera.crop;
    int bw = options.bucketX, bh = options.bucketY;
    int bx = (crop.width() + bw - 1) / bw, by = (crop.height() + bh - 1) / bh;
    std::vector<std::vector<int>> bucketPieces(size_t(bx) * by);
    std::unique_ptr<PieceSlot[]> slots(new PieceSlot[pieces.size()]);
    const PixelRect grow = film.sampleRect({0, 0, 0, 0});  // the filter margin only
    for (size_t p = 0; p < pieces.size(); ++p) {
        // Clamped first: a piece that passes behind the eye has an unbounded raster bound.
        Bounds2f r = pieces[p].rasterBound;
        r.lo = glm::clamp(r.lo, Vec2(-1e8f), Vec2(1e8f));
        r.hi = glm::clamp(r.hi, Vec2(-1e8f), Vec2(1e8f));
        int x0 = int(std::floor(r.lo.x)) + grow.x0 - crop.x0,
            x1 = int(std::floor(r.hi.x)) + grow.x1 - crop.x0;
        int y0 = int(std::floor(r.lo.y)) + grow.y0 - crop.y0,
            y1 = int(std::floor(r.hi.y)) + grow.y1 - crop.y0;
        int cx0 = std::max(0, x0 / bw - (x0 < 0)), cx1 = std::min(bx - 1, x1 / bw);
        int cy0 = std::max(0, y0 / bh - (y0 < 0)), cy1 = std::min(by - 1, y1 / bh);
        if (x1 < 0 || y1 < 0) continue;
        for (int j = std::max(cy0, 0); j <= cy1; ++j)
            for (int i = std::max(cx0, 0); i <= cx1; ++i) {
                bucketPieces[size_t(j) * bx + i].push_back(int(p));
                ++slots[p].buckets;
            }
    }

    // 3. Buckets in parallel; each pixel's samples come from its own seed.
    SampleSettings sampling;
    if (options.sampler == "sobol") {
        if (sobolSupports(options.pixelSamplesX, options.pixelSamplesY))
            sampling.sampler = SamplerKind::Sobol;
        else
            diagnostics.warningOnce("sobol",
                                    "the sobol sampler needs PixelSamples in powers of two; "
                                    "using stratified samples");
    }
    sampling.nx = options.pixelSamplesX;
    sampling.ny = options.pixelSamplesY;
    sampling.jitter = options.jitter;
    sampling.motion = motion;
    sampling.shutterOpen = options.shutterOpen;
    sampling.shutterClose = options.shutterClose;
    sampling.lens = camera.depthOfField;
    sampling.tiledTime = options.tiledTime;
    sampling.seed = settings.seed;
    sampling.frame = scene.frame;
    HiderSettings hs;
    hs.depthFilter = options.depthFilter;
    hs.channelCount = layout.aovFloats;
    hs.nearClip = camera.nearClip;
    hs.farClip = camera.farClip;
    hs.depthOfField = camera.depthOfField;
    hs.projection.perspective = camera.projection == ProjectionKind::Perspective;
    hs.projection.eyeEpsilon = std::max(camera.nearClip * 0.5f, 1e-7f);
    hs.projection.screenScale = camera.screenScale;
    hs.projection.left = camera.screenWindow[0];
    hs.projection.top = camera.screenWindow[3];
    hs.projection.rasterPerScreenX = camera.rasterPerScreenX();
    hs.projection.rasterPerScreenY = camera.rasterPerScreenY();
    if (camera.depthOfField) {
        hs.lensScaleX = camera.lensRadius * camera.screenScale * camera.rasterPerScreenX();
        hs.lensScaleY = camera.lensRadius * camera.screenScale * camera.rasterPerScreenY();
        hs.invFocalDistance = 1 / camera.focalDistance;
    }

    std::atomic<uint64_t> grids{0}, micropolygons{0}, shaded{0}, samples{0}, tests{0}, hits{0};
    std::atomic<int> bucketsDone{0};
    int bucketCount = bx * by;
    std::mutex progressMutex;
    auto frameStart = Clock::now();

    tbb::parallel_for(
        tbb::blocked_range<int>(0, bucketCount, 1),
        [&](const tbb::blocked_range<int> &range) {
            for (int b = range.begin(); b < range.end(); ++b) {
                int i = b % bx, j = b / bx;
                PixelRect pixels{crop.x0 + i * bw, crop.y0 + j * bh,
                                 std::min(crop.x1, crop.x0 + (i + 1) * bw),
                                 std::min(crop.y1, crop.y0 + (j + 1) * bh)};
                PixelRect sampleRect = film.sampleRect(pixels);
                SampleSet set;
                generateSamples(sampling, sampleRect, set);
                Hider hider(hs, set);
                for (int p : bucketPieces[b]) {
                    PieceSlot &slot = slots[p];
                    std::shared_ptr<ShadedGrid> grid;
                    {
                        std::lock_guard lock(slot.mutex);
                        if (!slot.done) {
                            auto t0 = Clock::now();
                            auto g = std::make_shared<ShadedGrid>();
                            g->grid = dicer.dice(pieces[p]);
                            auto t1 = Clock::now();
                            shadeGrid(*g, scene, camera, layout, textures);
                            shadeTime.add(t1, Clock::now());
                            diceTime.add(t0, t1);
                            ++grids;
                            micropolygons += uint64_t(g->grid.nu) * g->grid.nv;
                            shaded += uint64_t(g->grid.vertexCount());
                            slot.grid = g;
                            slot.done = true;
                        }
                        grid = slot.grid;
                    }
                    auto t0 = Clock::now();
                    if (grid) hider.insert(grid->micro());
                    hideTime.add(t0, Clock::now());
                    if (--slot.buckets == 0) {
                        std::lock_guard lock(slot.mutex);
                        slot.grid.reset();
                    }
                }
                auto t0 = Clock::now();
                hider.resolve();
                film.addBucket(hider, pixels);
                filterTime.add(t0, Clock::now());
                samples += uint64_t(pixels.width()) * pixels.height() * sampling.perPixel();
                tests += hider.counters().sampleTests;
                hits += hider.counters().sampleHits;
                int done = ++bucketsDone;
                if (settings.progress) {
                    std::lock_guard lock(progressMutex);
                    double el = seconds(frameStart, Clock::now());
                    double eta = done > 0 ? el * (bucketCount - done) / done : 0;
                    int width = 30, filled = width * done / std::max(1, bucketCount);
                    std::fprintf(stderr, "\r[%-*s] %d/%d buckets  %.1fs elapsed  %.1fs left ",
                                 width, std::string(size_t(filled), '#').c_str(), done, bucketCount,
                                 el, eta);
                    if (done == bucketCount) std::fprintf(stderr, "\n");
                }
            }
        },
        tbb::simple_partitioner());

    // 4. Displays.
    auto t0 = Clock::now();
    DisplayMatrices matrices;
    matrices.cameraFromWorld = options.cameraFromWorld.matrices[0];
    matrices.screenFromWorld = camera.screenFromCamera() * matrices.cameraFromWorld;
    for (size_t d = 0; d < options.displays.size(); ++d) {
        DisplaySpec display = options.displays[d];
        if (d == 0 && !settings.outputOverride.empty()) display.name = settings.outputOverride;
        writeDisplay(display, film, options, matrices, settings.seed, diagnostics);
    }
    auto end = Clock::now();
    stats.output = seconds(t0, end);
    stats.dice = diceTime.secondsValue();
    stats.shade = shadeTime.secondsValue();
    stats.hide = hideTime.secondsValue();
    stats.filter = filterTime.secondsValue();
    stats.total = seconds(start, end);
    stats.grids = grids;
    stats.micropolygons = micropolygons;
    stats.shadedPoints = shaded;
    stats.samples = samples;
    stats.sampleTests = tests;
    stats.sampleHits = hits;
    stats.memoryPeakBytes = peakResidentBytes();
    for (const LightInstance &light : scene.lights) {
        LightStats l;
        l.name = light.name;
        if (light.shader) {
            LightCounters c = light.shader->counters();
            l.lookups = c.lookups;
            l.lookupSeconds = c.seconds;
        }
        stats.lights.push_back(l);
    }
    if (settings.summary) printSummary(stats, options);
    return {stats, filmPtr};
}

}  // namespace penumbra
