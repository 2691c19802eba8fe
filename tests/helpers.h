// Test helpers: RIB text to scenes, scenes to films, films to numbers.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/render/renderer.h"
#include "renderer/scene/ricontext.h"

namespace penumbra::test {

inline std::vector<std::shared_ptr<const Scene>> parseScenes(const std::string &rib,
                                                             Diagnostics *diag = nullptr) {
    Diagnostics quiet;
    std::vector<std::shared_ptr<const Scene>> scenes;
    RiContext ri(diag ? *diag : quiet, [&](Job job) {
        if (job.scene) scenes.push_back(job.scene);
    });
    ri.parseText(rib, "test.rib");
    ri.finish({"test.rib", 0});
    return scenes;
}

inline FrameResult renderRib(const std::string &rib, int threads = 2, uint64_t seed = 0) {
    Diagnostics quiet;
    auto scenes = parseScenes(rib, &quiet);
    if (scenes.empty()) throw std::runtime_error("no frame in RIB");
    RenderSettings settings;
    settings.threads = threads;
    settings.seed = seed;
    settings.summary = false;
    return renderFrame(*scenes[0], settings, quiet);
}

// Sum of one film channel (0 r, 1 g, 2 b, 3 a, 4 z) over all pixels.
inline double channelSum(const Film &film, int channel) {
    double sum = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) sum += film.pixel(x, y)[channel];
    return sum;
}

// A RIB header for an orthographic, unit-per-pixel view of [0, w] x [0, h] looking down +z.
inline std::string orthoHeader(int w, int h, int samples, const std::string &filter = "box 1 1") {
    std::ostringstream o;
    o << "Format " << w << " " << h << " 1\n"
      << "Projection \"orthographic\"\n"
      << "ScreenWindow 0 " << w << " 0 " << h << "\n"
      << "PixelSamples " << samples << " " << samples << "\n";
    std::istringstream f(filter);
    std::string name;
    float fx, fy;
    f >> name >> fx >> fy;
    o << "PixelFilter \"" << name << "\" " << fx << " " << fy << "\n";
    return o.str();
}

}  // namespace penumbra::test
