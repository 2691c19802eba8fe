// Test helpers: RIB text to scenes, scenes to films, films to numbers.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "renderer/film/film.h"
#include "renderer/render/renderer.h"
#include "renderer/ri/ricontext.h"
#include "scratch.h"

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

// Numbers as a RIB array: "[ 1 2 3 ]".
inline std::string ribArray(const std::vector<float> &values) {
    std::ostringstream o;
    o << "[";
    for (float v : values) o << " " << v;
    o << " ]";
    return o.str();
}

// The FILE:LINE of the error a RIB text raises (as "test.rib"), or "" when it parses.
inline std::string parseErrorAt(const std::string &rib) {
    try {
        parseScenes(rib);
    } catch (const RibError &e) {
        return e.where().str();
    }
    return "";
}

// Renders the first frame; `hider` overrides the RIB's, as --hider does.
inline FrameResult renderRib(const std::string &rib, int threads = 2, uint64_t seed = 0,
                             std::optional<HiderKind> hider = std::nullopt) {
    Diagnostics quiet;
    auto scenes = parseScenes(rib, &quiet);
    if (scenes.empty()) throw std::runtime_error("no frame in RIB");
    RenderSettings settings;
    settings.threads = threads;
    settings.seed = seed;
    settings.summary = false;
    settings.hider = hider;
    return renderFrame(*scenes[0], settings, quiet);
}

// Both visibility methods, for tests that must hold for each.
inline const HiderKind bothHiders[] = {HiderKind::Hidden, HiderKind::RayTrace};
inline const char *hiderName(HiderKind h) { return h == HiderKind::Hidden ? "hidden" : "raytrace"; }

// Column (axis 0) or row (axis 1) averages of one film channel.
inline std::vector<double> filmProfile(const Film &film, int channel, int axis) {
    int w = film.width(), h = film.height();
    std::vector<double> out(axis == 0 ? w : h, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            out[axis == 0 ? x : y] += film.pixel(x, y)[channel] / (axis == 0 ? h : w);
    return out;
}

// An image of one grey value, for uniform environments.
inline void writeConstantImage(const std::string &path, int w, int h, float value) {
    OIIO::ImageBuf img(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT));
    float v[3] = {value, value, value};
    OIIO::ImageBufAlgo::fill(img, v);
    if (!img.write(path)) throw std::runtime_error("cannot write " + path);
}

// Runs the input's Make* requests, then renders its first frame.
inline FrameResult renderRibWithJobs(const std::string &rib,
                                     std::optional<HiderKind> hider = std::nullopt) {
    Diagnostics quiet;
    std::vector<Job> jobs;
    RiContext ri(quiet, [&](Job job) { jobs.push_back(std::move(job)); });
    ri.parseText(rib, "test.rib");
    ri.finish({"test.rib", 0});
    RenderSettings settings;
    settings.threads = 2;
    settings.summary = false;
    settings.hider = hider;
    for (Job &job : jobs) {
        if (job.make) job.make();
        if (job.scene) return renderFrame(*job.scene, settings, quiet);
    }
    throw std::runtime_error("no frame in RIB");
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

// The penumbra command run in `dir` with `args` (a subcommand first if any): its exit status
// and what it printed.
struct CommandRun {
    int status;
    std::string out, err;
};

inline std::string readText(const std::filesystem::path &path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

inline CommandRun runPenumbra(const std::string &args, const std::filesystem::path &dir) {
    std::string cmd =
        "cd " + dir.string() + " && " + PENUMBRA_BINARY + " " + args + " > out.txt 2> err.txt";
    int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), readText(dir / "out.txt"), readText(dir / "err.txt")};
}

}  // namespace penumbra::test
