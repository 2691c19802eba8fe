#include "renderer/render/frame.h"
#include "renderer/render/progress.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <numeric>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "renderer/film/output.h"
#include "renderer/raytrace/raytracer.h"
#include "renderer/render/memory.h"
#include "renderer/reyes/reyes.h"
#include "renderer/util/perthread.h"
#include "shading/texture.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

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
        // The sampler's own outputs: the samples a pixel took, the variance it estimated.
        int comps =
            mode == "samplecount" || mode == "variance" ? 1 : standardOutputComponents(mode);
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

SampleSettings sampleSettings(const Options &options, const Camera &camera, uint64_t seed,
                              int frame, Diagnostics &diagnostics) {
    SampleSettings sampling;
    if (options.sampler == SamplerKind::Sobol) {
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
    sampling.motion = options.motionBlur();
    sampling.shutterOpen = options.shutterOpen;
    sampling.shutterClose = options.shutterClose;
    sampling.lens = camera.depthOfField;
    sampling.tiledTime = options.tiledTime;
    sampling.seed = seed;
    sampling.frame = frame;
    return sampling;
}

HiderSettings hiderSettings(const Options &options, const Camera &camera, int channels) {
    HiderSettings hs;
    hs.depthFilter = options.depthFilter;
    hs.channelCount = channels;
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
    return hs;
}

std::vector<std::string> texturePath(const Options &options) {
    auto it = options.searchPaths.find("texture");
    return it != options.searchPaths.end() ? it->second : std::vector<std::string>{};
}

}  // namespace

HiderKind frameHider(const Options &options, const RenderSettings &settings) {
    return settings.hider ? *settings.hider : options.hider;
}

namespace {

// Camera, screen, raster and NDC space, and the scene's named systems, as world from each.
ShadingSpaces shadingSpaces(const Camera &camera, const Scene &scene) {
    ShadingSpaces s;
    s.worldFromCamera = glm::inverse(camera.cameraFromWorld.matrices[0]);
    s.eye = transformPoint(s.worldFromCamera, Vec3(0.0f));
    s.worldFromScreen = s.worldFromCamera * glm::inverse(camera.screenFromCamera());
    Mat4 rasterFromScreen(1.0);
    rasterFromScreen[0][0] = camera.rasterPerScreenX();
    rasterFromScreen[3][0] = -camera.screenWindow[0] * camera.rasterPerScreenX();
    rasterFromScreen[1][1] = -camera.rasterPerScreenY();
    rasterFromScreen[3][1] = camera.screenWindow[3] * camera.rasterPerScreenY();
    s.worldFromRaster = s.worldFromScreen * glm::inverse(rasterFromScreen);
    Mat4 ndcFromRaster(1.0);
    ndcFromRaster[0][0] = 1.0 / std::max(1, camera.xres);
    ndcFromRaster[1][1] = 1.0 / std::max(1, camera.yres);
    s.worldFromNDC = s.worldFromRaster * glm::inverse(ndcFromRaster);
    s.worldFromNamed = scene.coordinateSystems;
    return s;
}

}  // namespace

FrameContext::FrameContext(const Scene &scene_, const FramePass &pass_, const FrameLights &lights_,
                           const RayScene *rays_, const RenderSettings &settings_,
                           Diagnostics &diagnostics_)
    : scene(scene_),
      pass(pass_),
      options(pass_.options),
      settings(settings_),
      diagnostics(diagnostics_),
      hider(frameHider(pass_.options, settings_)),
      camera(Camera::fromOptions(pass_.options)),
      layout(layoutFor(pass_.options, diagnostics_)),
      lights(lights_),
      textures(diagnostics_, texturePath(pass_.options), pass_.environments,
               pass_.options.textureMemoryKB / 1024),
      rays(rays_),
      // (The buckets cover the crop window and set each of its pixels: it starts unset.)
      film(pass_.options.xres, pass_.options.yres, pass_.options.filter, layout, camera.crop) {
    primitives.reserve(scene.primitives.size());
    for (const Primitive &p : scene.primitives) {
        const Attributes &a = *p.attributes;
        if (!pass.hiddenReflector.empty() && a.reflectionMap == pass.hiddenReflector) continue;
        if (pass.excludeAreaLight >= 0 && a.areaLight == pass.excludeAreaLight) continue;
        primitives.push_back(
            placeInView(p, camera.cameraFromWorld, options.shutterOpen, options.shutterClose));
    }
    sampling = sampleSettings(options, camera, settings.seed, scene.frame, diagnostics);
    // Samples carry times only when something in view moves (the camera moves all): a still
    // scene under an open shutter renders as with a closed one, and pays nothing for it.
    sampling.motion =
        sampling.motion && std::any_of(primitives.begin(), primitives.end(),
                                       [](const ViewPrimitive &p) { return p.isMoving(); });
    if (pass.writeDisplays)
        for (const DisplaySpec &d : options.displays)
            if (isDeepDisplayType(d.type)) film.keepDeepSamples(sampling.perPixel());
    hiding = hiderSettings(options, camera, layout.aovFloats);
    shading.lights = &lights.shaders;
    shading.textures = &textures;
    shading.layout = &layout;
    shading.cameraFromWorld = camera.cameraFromWorld.matrices[0];
    shading.depthOnly = pass.depthOnly;
    shading.traceReflections = hider == HiderKind::RayTrace;
    shading.specular = options.specular;
    spaces = shadingSpaces(camera, scene);
    shading.spaces = &spaces;
    shading.shaderLoopLimit = options.shaderLoopLimit;
    shading.counts = &shaderCounts;
    shading.options = &options;
    if (options.motionBlur())
        shading.shutterOpen = options.shutterOpen, shading.shutterClose = options.shutterClose;
}

namespace {

// The progress bar after `done` of `total` buckets, redrawn in place within the terminal's
// width; the last one clears it, for the frame's summary line.
void showProgress(const RenderSettings &settings, Clock::time_point frameStart, int done,
                  int total) {
    ProgressState s;
    const SequencePosition &seq = settings.sequence;
    s.frame = seq.index, s.frames = seq.count;
    s.done = done, s.total = total;
    s.elapsed = seconds(frameStart, Clock::now());
    s.left = done > 0 ? s.elapsed * (total - done) / done : 0;
    if (seq.count > seq.index) {
        // The frames after this one, at the pace so far (this frame's if it is the first).
        double per = seq.secondsPerFrame > 0 ? seq.secondsPerFrame : s.elapsed + s.left;
        s.sequenceLeft = s.left + per * double(seq.count - seq.index);
    }
    if (done == total)
        std::fprintf(stderr, "\r\033[K");
    else
        std::fprintf(stderr, "\r%s\033[K", progressLine(s, settings.columns).c_str());
}

}  // namespace

FrameResult renderView(const Scene &scene, const FramePass &pass, const FrameLights &lights,
                       const RayScene *rays, const RenderSettings &settings,
                       Diagnostics &diagnostics) {
    auto start = Clock::now();
    FrameContext frame(scene, pass, lights, rays, settings, diagnostics);
    const Options &options = frame.options;
    // A light's named map that is not a shadow map fails the view here, before any pixel.
    if (!pass.depthOnly)
        for (const auto &light : lights.shaders)
            if (light) light->loadMaps(frame.textures);
    FrameStats stats;
    stats.frame = scene.frame;
    stats.parse = scene.parseSeconds;
    stats.shapesReused = scene.shapesReused;
    stats.primitives = frame.primitives.size();
    bool motion = options.motionBlur();
    stats.cameraMotion = motion && frame.camera.cameraFromWorld.isMoving();
    for (const ViewPrimitive &p : frame.primitives)
        stats.motionPrimitives += motion && p.primitive->isMoving();
    stats.depthOfField = frame.camera.depthOfField;

    // Rays for the shaders and lights that ask for them; the method that finds what samples see.
    std::unique_ptr<RayTracer> tracer;
    if (rays) {
        tracer = std::make_unique<RayTracer>(*rays, frame);
        frame.shading.rays = tracer.get();
    }
    bool traced = frame.hider == HiderKind::RayTrace && tracer;
    std::unique_ptr<VisibilityMethod> method = traced ? tracer->cameraRays() : makeReyes(frame);

    // Buckets in parallel; each pixel's samples come from its own seed.
    PixelRect crop = frame.camera.crop;
    int bw = options.bucketX, bh = options.bucketY;
    if (traced) {
        // Rays keep no grids in memory: larger tiles trace fewer samples of the filter's
        // margins twice. The image does not change (each pixel's samples are its own).
        bw = std::max(bw, 32), bh = std::max(bh, 32);
    }
    int bx = (crop.width() + bw - 1) / bw, by = (crop.height() + bh - 1) / bh;
    PerThread<TimedCount> filtered;  // samples taken and the time filtering them
    MemoryGauge sampleMemory;
    // Adaptive sampling's account: pixels by batches taken, squared estimated errors.
    const ChannelLayout::Aov *countAov = frame.layout.find("samplecount"),
                             *varianceAov = frame.layout.find("variance");
    AdaptiveSettings adaptive{options.pixelVariance, options.maxSamples};
    if (pass.depthOnly) adaptive = {};  // depth maps stay uniform (their samples are depths)
    if (adaptive.enabled() && frame.film.hasDeepSamples()) {
        // A deep pixel's samples each stand for an equal share of it.
        diagnostics.warningOnce("pixelvariance:deep",
                                "deep output samples every pixel alike; PixelVariance is ignored");
        adaptive = {};
    }
    adaptive.estimateUniform = varianceAov != nullptr;
    const int maxBatches = adaptive.maxBatches(frame.sampling.perPixel());
    std::vector<uint64_t> histogram(size_t(maxBatches), 0);
    double errorMax = 0;
    std::vector<double> errorSquares;  // per bucket, summed in bucket order afterwards
    std::mutex statsMutex;
    std::atomic<int> bucketsDone{0};
    int bucketCount = bx * by;
    errorSquares.assign(size_t(bucketCount), 0.0);
    std::mutex progressMutex;
    int shownDone = 0;

    // The displays, opened before the buckets: a streamed file takes each row of buckets once
    // all of them are done, while the others render.
    std::unique_ptr<DisplayWriter> writer;
    if (pass.writeDisplays) {
        FrameMetadata meta;
        meta.cameraFromWorld = options.cameraFromWorld.matrices[0];
        meta.screenFromWorld = frame.camera.screenFromCamera() * meta.cameraFromWorld;
        meta.crop = frame.camera.crop;
        meta.frame = scene.frame;
        meta.seed = settings.seed;
        meta.hider = frame.hider == HiderKind::RayTrace ? "raytrace" : "hidden";
        meta.commit = settings.commit;
        meta.fingerprint = frameFingerprint(scene, settings);
        std::vector<DisplaySpec> displays;
        for (size_t d = 0; d < options.displays.size(); ++d)
            displays.push_back(frameDisplay(options, scene.frame, d, settings));
        writer =
            std::make_unique<DisplayWriter>(displays, frame.film, options, meta, diagnostics, true);
        writer->rowsFinal(0, crop.y0);  // rows outside the crop window stay as they are
        writer->rowsFinal(crop.y1, frame.film.height());
    }
    std::vector<std::atomic<int>> rowBucketsLeft(static_cast<size_t>(by));
    for (auto &left : rowBucketsLeft) left = bx;

    // Buckets in rows, top to bottom, so that rows finish in order; within a row the threads
    // start as far apart as they can (neighbours share the pieces they dice), and each pixel's
    // samples come from its own seed, so the order changes no image.
    const int threads = std::max(1, std::min(tbb::this_task_arena::max_concurrency(),
                                             int(tbb::global_control::active_value(
                                                 tbb::global_control::max_allowed_parallelism))));
    std::vector<int> order;
    const int stride = (bx + threads - 1) / threads;
    for (int j = 0; j < by; ++j)
        for (int k = 0; k < stride * threads; ++k)
            if (int i = (k % threads) * stride + k / threads; i < bx) order.push_back(j * bx + i);
    std::atomic<int> nextBucket{0};
    std::atomic<bool> stopped{false};
    auto frameStart = Clock::now();
    tbb::parallel_for(
        0, threads,
        [&](int) {
            try {
                while (!stopped) {
                    const int k = nextBucket++;
                    if (k >= bucketCount) break;
                    const int b = order[size_t(k)];
                    int i = b % bx, j = b / bx;
                    Bucket bucket;
                    bucket.index = b;
                    bucket.pixels = PixelRect{crop.x0 + i * bw, crop.y0 + j * bh,
                                              std::min(crop.x1, crop.x0 + (i + 1) * bw),
                                              std::min(crop.y1, crop.y0 + (j + 1) * bh)};
                    PixelRect rect = frame.film.sampleRect(bucket.pixels);
                    BucketSampler sampler(frame.sampling, adaptive, rect);
                    method->renderBucket(bucket, sampler);
                    const uint64_t sampleBytes = sampler.bytes();
                    sampleMemory.add(sampleBytes);
                    auto t0 = Clock::now();
                    frame.film.addSamples(sampler.samples(), sampler.results(), bucket.pixels,
                                          sampler.weights());
                    // The bucket's own pixels: what they took, for the sampler's outputs and stats.
                    uint64_t taken = 0;
                    std::vector<uint64_t> bucketHistogram(histogram.size(), 0);
                    double squares = 0, largest = 0;
                    for (int py = bucket.pixels.y0; py < bucket.pixels.y1; ++py)
                        for (int px = bucket.pixels.x0; px < bucket.pixels.x1; ++px) {
                            size_t p = size_t(py - rect.y0) * rect.width() + size_t(px - rect.x0);
                            int count = sampler.sampleCount(p);
                            float variance = sampler.variance(p);
                            taken += uint64_t(count);
                            ++bucketHistogram[size_t(count / frame.sampling.perPixel() - 1)];
                            squares += variance;
                            largest = std::max(largest, double(variance));
                            if (countAov) frame.film.setAov(px, py, countAov->offset, float(count));
                            if (varianceAov)
                                frame.film.setAov(px, py, varianceAov->offset, variance);
                        }
                    TimedCount &c = filtered.local();
                    c.time.add(t0, Clock::now());
                    c.count += taken;
                    sampleMemory.remove(sampleBytes);
                    if (adaptive.enabled()) {
                        std::lock_guard lock(statsMutex);
                        for (size_t b = 0; b < histogram.size(); ++b)
                            histogram[b] += bucketHistogram[b];
                        errorSquares[size_t(b)] = squares;
                        errorMax = std::max(errorMax, largest);
                    }
                    int done = ++bucketsDone;
                    if (settings.progress && pass.summary) {
                        std::lock_guard lock(progressMutex);
                        // Threads reach the lock out of order: the count shown never falls.
                        done = shownDone = std::max(shownDone, done);
                        showProgress(settings, frameStart, done, bucketCount);
                    }
                    if (--rowBucketsLeft[size_t(j)] == 0 && writer)
                        writer->rowsFinal(bucket.pixels.y0, bucket.pixels.y1);
                }
            } catch (...) {
                stopped = true;  // the other threads take no more buckets
                throw;
            }
        },
        tbb::simple_partitioner());
    method->addStats(stats);
    if (tracer) tracer->addStats(stats);

    // What the displays have not taken yet.
    auto t0 = Clock::now();
    if (writer) writer->finish();
    if (writer) stats.memory.displays = writer->peakBytes();
    auto end = Clock::now();
    stats.output = seconds(t0, end);
    TimedCount counted = filtered.sum();
    stats.filter = counted.time.seconds();
    stats.total = seconds(start, end);
    stats.samples = counted.count;
    if (adaptive.enabled()) {
        stats.adaptive.targetVariance = adaptive.variance;
        stats.adaptive.samplesPerBatch = frame.sampling.perPixel();
        stats.adaptive.pixelsByBatches = histogram;
        uint64_t pixels = uint64_t(crop.width()) * uint64_t(crop.height());
        double sum = std::accumulate(errorSquares.begin(), errorSquares.end(), 0.0);
        stats.adaptive.estimatedRmse = pixels ? std::sqrt(sum / double(pixels)) : 0;
        stats.adaptive.estimatedMaxError = std::sqrt(errorMax);
    }
    stats.memoryPeakBytes = peakResidentBytes();
    stats.memory.atStart = settings.residentAtStart;
    stats.memory.film = frame.film.bytes();
    stats.memory.samples = sampleMemory.peak();
    stats.memory.textureCache = TextureService::cacheBytes();
    stats.raytraced = frame.hider == HiderKind::RayTrace;
    for (size_t l = 0; l < scene.lights.size(); ++l) {
        LightStats s = l < lights.stats.size() ? lights.stats[l] : LightStats{};
        s.name = scene.lights[l].name;
        if (l < lights.shaders.size() && lights.shaders[l]) {
            LightCounters c = lights.shaders[l]->counters();
            s.lookups = c.lookups;
            s.lookupSeconds = c.seconds;
        }
        stats.memory.shadowMaps += s.mapBytes;
        stats.lights.push_back(s);
    }
    for (const auto &[name, n] : frame.shaderCounts.sum().nanPoints)
        stats.nanPoints.push_back({name, n});
    return {stats, std::make_shared<Film>(std::move(frame.film))};
}

}  // namespace penumbra
