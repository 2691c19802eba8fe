#include "renderer/render/renderer.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include <tbb/global_control.h>
#include <unistd.h>

#include "renderer/film/output.h"
#include "renderer/film/outputname.h"
#include "renderer/raytrace/rayscene.h"
#include "renderer/render/frame.h"
#include "renderer/render/lightsetup.h"
#include "renderer/render/memory.h"
#include "renderer/render/procedurals.h"
#include "renderer/render/reflectionmaps.h"
#include "renderer/rib/request.h"
#include "shading/texture.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

void printSummary(const FrameStats &stats, const Options &options, const SequencePosition &seq) {
    char of[48] = "";  // "(3/24) " in a sequence of known length
    if (seq.count > 1) std::snprintf(of, sizeof of, "(%d/%lld) ", seq.index, seq.count);
    std::fprintf(stderr, "penumbra: frame %d: %s%dx%d, %llu grids, %llu micropolygons, %.2fs\n",
                 stats.frame, of, options.xres, options.yres, (unsigned long long)stats.grids,
                 (unsigned long long)stats.micropolygons, stats.total);
}

// Whether anything in the frame traces rays: the ray tracer itself, a light shadowed by rays,
// or a reflector that traces.
bool tracesRays(const Scene &scene, HiderKind hider) {
    if (hider == HiderKind::RayTrace) return true;
    for (const LightInstance &l : scene.lights)
        if (l.shadows == LightShadows::Rays) return true;
    for (const Primitive &p : scene.primitives)
        if (p.attributes->traceReflections) return true;
    return false;
}

// The maps' files live as long as the frame renders.
struct ScratchDirectory {
    std::string path = (std::filesystem::temp_directory_path() / "penumbra-XXXXXX").string();
    bool made = false;
    const std::string &make() {
        if (!made && !mkdtemp(path.data()))
            throw std::runtime_error("cannot make a directory for maps");
        made = true;
        return path;
    }
    ~ScratchDirectory() {
        std::error_code ec;
        if (made) std::filesystem::remove_all(path, ec);
    }
};

}  // namespace

std::string frameFingerprint(const Scene &scene, const RenderSettings &settings) {
    uint64_t h = hashValues(scene.contentHash, uint64_t(int64_t(scene.frame)), settings.seed,
                            uint64_t(frameHider(scene.options, settings)));
    h = hashBytes(PENUMBRA_VERSION, h);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
    return hex;
}

DisplaySpec frameDisplay(const Options &options, int frame, size_t d,
                         const RenderSettings &settings) {
    DisplaySpec display = options.displays.at(d);
    if (d != 0 || settings.outputOverride.empty()) return display;
    display.name = expandFrameField(settings.outputOverride, frame);
    std::string type = displayTypeForName(display.name);
    // A depth display stays one (a float TIFF), a deep one stays deep in an .exr; an image
    // takes the format -o names.
    bool keep =
        isDepthDisplayType(display.type) || (isDeepDisplayType(display.type) && type == "openexr");
    if (!type.empty() && !keep) display.type = type;
    return display;
}

FrameResult renderFrame(const Scene &input, const RenderSettings &settings,
                        Diagnostics &diagnostics) {
    // Set before the passes, so that they keep to --threads too.
    int threads = settings.threads > 0 ? settings.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency()));
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    auto start = Clock::now();
    TextureService::startFrame(input.options.textureMemoryKB / 1024);
    HiderKind hider = frameHider(input.options, settings);
    // Procedurals the frame can see are read now; the others never are.
    ProceduralCounts procedurals;
    Scene expanded;
    if (!input.procedurals.empty())
        expanded = withVisibleProcedurals(input, hider, diagnostics, &procedurals);
    const Scene &scene = input.procedurals.empty() ? input : expanded;
    // A Display that cannot be written fails the frame before it renders, not after.
    for (size_t d = 0; d < scene.options.displays.size(); ++d)
        checkDisplayWritable(frameDisplay(scene.options, scene.frame, d, settings));
    checkFrameMemory(scene, threads);

    // The ray-tracing scene, built once for the frame when anything traces.
    std::unique_ptr<RayScene> rays;
    double raySceneSeconds = 0;
    if (tracesRays(scene, hider)) {
        auto t0 = Clock::now();
        rays = std::make_unique<RayScene>(scene, settings.geometryCache, diagnostics);
        raySceneSeconds = seconds(t0, Clock::now());
    }

    // The lights, with the maps they need rendered first; shared by every view of the frame.
    auto t0 = Clock::now();
    FrameLights lights = setupLights(scene, hider, settings, diagnostics);
    double lightSeconds = seconds(t0, Clock::now());

    // Reflection maps: six faces of the scene each, lit by the frame's lights.
    FramePass frame;
    frame.options = scene.options;
    ScratchDirectory dir;
    int reflectionMaps = 0;
    double reflectionSeconds = 0;
    if (hider == HiderKind::Hidden && needsReflectionMaps(scene)) {
        auto t1 = Clock::now();
        frame.environments = makeReflectionMaps(scene, lights, rays.get(), settings, diagnostics,
                                                dir.make(), &reflectionMaps);
        reflectionSeconds = seconds(t1, Clock::now());
    }

    FrameResult r = renderView(scene, frame, lights, rays.get(), settings, diagnostics);
    for (const LightStats &l : lights.stats) r.stats.shadowMaps += l.maps;
    r.stats.shadowMapSeconds = lightSeconds;
    r.stats.reflectionMaps = reflectionMaps;
    r.stats.reflectionMapSeconds = reflectionSeconds;
    r.stats.raySceneSeconds = raySceneSeconds;
    r.stats.proceduralsRead = procedurals.read;
    r.stats.proceduralsUnread = procedurals.unread;
    if (rays) rays->addStats(r.stats);
    r.stats.total = seconds(start, Clock::now());
    if (settings.summary) printSummary(r.stats, scene.options, settings.sequence);
    return r;
}

}  // namespace penumbra
