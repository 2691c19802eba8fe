// libFuzzer target: RIB text through the parser and the RI context, then each frame rendered
// tiny (24 x 24 at most, 2 x 2 samples, small maps, no files written). Anything but a clean
// return or a RibError / std::exception is a finding: a crash, a sanitizer report, a hang
// (libFuzzer's -timeout) or an allocation past -rss_limit_mb. Built and run by tools/fuzz.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "renderer/render/renderer.h"
#include "renderer/ri/ricontext.h"

using namespace penumbra;

namespace {

// The frame shrunk to what a fuzzing run can afford per input.
Scene tiny(const Scene &in) {
    Scene s = in;
    Options &o = s.options;
    o.xres = std::min(o.xres, 24), o.yres = std::min(o.yres, 24);
    o.pixelSamplesX = std::min(o.pixelSamplesX, 2), o.pixelSamplesY = std::min(o.pixelSamplesY, 2);
    o.displays.clear();
    // A fuzzed RunProgram would run whatever program the mutation names: never.
    std::erase_if(s.procedurals,
                  [](const Procedural &p) { return p.kind == Procedural::Kind::RunProgram; });
    o.memoryLimitMB = std::min(o.memoryLimitMB, 512.0);
    for (LightInstance &l : s.lights)
        l.mapSize = std::min(l.mapSize, 32), l.mapCount = std::min(l.mapCount, 4);
    for (Primitive &p : s.primitives) {
        if (p.attributes->shadingRate >= 0.25f && p.attributes->reflectionMapSize <= 32) continue;
        auto a = std::make_shared<Attributes>(*p.attributes);
        a->shadingRate = std::max(a->shadingRate, 0.25f);
        a->reflectionMapSize = std::min(a->reflectionMapSize, 32);
        p.attributes = a;
    }
    return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    Diagnostics quiet;
    quiet.setQuiet(true);
    std::vector<std::shared_ptr<const Scene>> frames;
    try {
        RiContext ri(quiet, [&](Job job) {
            if (job.scene && frames.size() < 2) frames.push_back(job.scene);  // no conversions
        });
        ri.parseText(std::string_view(reinterpret_cast<const char *>(data), size), "fuzz.rib");
        ri.finish({"fuzz.rib", 0});
    } catch (const std::exception &) {
        return 0;  // a FILE:LINE error: what bad input should get
    }
    RenderSettings settings;
    settings.threads = 1;
    settings.summary = settings.progress = false;
    for (const auto &frame : frames) {
        try {
            Scene s = tiny(*frame);
            renderFrame(s, settings, quiet);
        } catch (const std::exception &) {
        }
    }
    return 0;
}
