// penumbra compare A B [--json] [--diff OUT] [--fail-above METRIC=VALUE]
// penumbra compare FILE.rib [--json] [--threads N] [--seed N]
#include "renderer/cli/compare.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "renderer/compare/metrics.h"
#include "renderer/raytrace/geometrycache.h"
#include "renderer/render/renderer.h"
#include "renderer/ri/ricontext.h"

namespace penumbra {

namespace {

const char *usage =
    "usage: penumbra compare TEST REFERENCE [--json] [--diff OUT] [--fail-above METRIC=VALUE]\n"
    "       penumbra compare FILE.rib [--json] [--threads N] [--seed N]\n"
    "  metrics: rmse psnr relmse mae max_abs ssim flip (over R, G, B)\n"
    "  --json            one JSON object with the metrics\n"
    "  --diff OUT        the FLIP error map, colour-mapped, to OUT\n"
    "  --fail-above M=V  exit 1 when metric M exceeds V (may be given more than once)\n"
    "  FILE.rib          renders the scene with the REYES hider, with the ray tracer, and a\n"
    "                    ray-traced reference at 16 times the samples; prints time and error\n";

std::string number(double v) {
    if (std::isinf(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string metricsJson(const CompareMetrics &m) {
    std::string o = "{";
    bool first = true;
    for (const std::string &name : compareMetricNames()) {
        o += (first ? "\"" : ", \"") + name + "\": " + number(metricValue(m, name));
        first = false;
    }
    return o + "}";
}

bool loadPair(const std::string &a, const std::string &b, CompareImage *ta, CompareImage *tb) {
    std::string error;
    for (auto [path, image] : {std::pair{a, ta}, std::pair{b, tb}})
        if (!readCompareImage(path, image, &error)) {
            std::fprintf(stderr, "penumbra compare: %s: %s\n", path.c_str(), error.c_str());
            return false;
        }
    if (ta->width != tb->width || ta->height != tb->height) {
        std::fprintf(stderr, "penumbra compare: %s is %dx%d but %s is %dx%d\n", a.c_str(),
                     ta->width, ta->height, b.c_str(), tb->width, tb->height);
        return false;
    }
    if (ta->channels != tb->channels) {
        std::fprintf(stderr, "penumbra compare: %s has %d channels but %s has %d\n", a.c_str(),
                     ta->channels, b.c_str(), tb->channels);
        return false;
    }
    return true;
}

bool isKnownMetric(const std::string &name) {
    for (const std::string &m : compareMetricNames())
        if (m == name) return true;
    return false;
}

// The scene mode: REYES, the ray tracer, and the ray-traced reference at 16x the samples.
int compareScene(const std::string &rib, bool json, int threads, uint64_t seed) {
    Diagnostics diagnostics(&std::cerr);
    diagnostics.setQuiet(true);
    std::vector<Job> jobs;
    try {
        jobs = readJobs(rib, diagnostics);
    } catch (const RibError &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    std::shared_ptr<const Scene> scene;
    try {
        for (Job &job : jobs) {
            if (job.make) job.make();
            if (job.scene) {
                scene = job.scene;
                break;
            }
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "penumbra compare: %s\n", e.what());
        return 1;
    }
    if (!scene) {
        std::fprintf(stderr, "penumbra compare: %s has no frame\n", rib.c_str());
        return 1;
    }
    // Each method's image beside the others, named after the first display (or the file).
    std::filesystem::path stem = std::filesystem::path(rib).stem();
    std::string ext = ".exr";
    if (!scene->options.displays.empty()) {
        std::filesystem::path d(scene->options.displays[0].name);
        stem = d.stem();
        if (d.has_extension()) ext = d.extension().string();
    }
    struct Run {
        std::string name;
        HiderKind hider = HiderKind::Hidden;
        int samplesFactor = 1;
        std::string file;
        double seconds = 0;
        CompareMetrics metrics;
    };
    std::vector<Run> runs(3);
    runs[0].name = "reyes", runs[0].hider = HiderKind::Hidden, runs[0].samplesFactor = 1;
    runs[1].name = "raytrace", runs[1].hider = HiderKind::RayTrace, runs[1].samplesFactor = 1;
    runs[2].name = "reference", runs[2].hider = HiderKind::RayTrace, runs[2].samplesFactor = 4;
    for (Run &r : runs) {
        r.file = stem.string() + "." + r.name + ext;
        Scene s = *scene;
        s.options.pixelSamplesX *= r.samplesFactor;
        s.options.pixelSamplesY *= r.samplesFactor;
        if (s.options.displays.empty()) {
            DisplaySpec d;
            d.name = r.file, d.type = "file", d.mode = "rgba";
            s.options.displays.push_back(d);
        }
        RenderSettings settings;
        settings.threads = threads;
        settings.seed = seed;
        settings.summary = false;
        settings.hider = r.hider;
        settings.outputOverride = r.file;
        GeometryCache geometry;
        settings.geometryCache = &geometry;
        auto t0 = std::chrono::steady_clock::now();
        try {
            renderFrame(s, settings, diagnostics);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "penumbra compare: %s\n", e.what());
            return 1;
        }
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!json)
            std::fprintf(stderr, "penumbra compare: %s rendered in %.2fs\n", r.name.c_str(),
                         r.seconds);
    }
    CompareImage reference, test;
    std::string error;
    if (!readCompareImage(runs[2].file, &reference, &error)) {
        std::fprintf(stderr, "penumbra compare: %s: %s\n", runs[2].file.c_str(), error.c_str());
        return 1;
    }
    for (int k = 0; k < 2; ++k) {
        if (!readCompareImage(runs[k].file, &test, &error)) {
            std::fprintf(stderr, "penumbra compare: %s: %s\n", runs[k].file.c_str(), error.c_str());
            return 1;
        }
        runs[k].metrics = compareImages(test, reference);
        std::string diff = stem.string() + "." + runs[k].name + ".diff.png";
        if (!writeErrorImage(diff, runs[k].metrics, test.width, test.height, &error))
            std::fprintf(stderr, "penumbra compare: cannot write %s: %s\n", diff.c_str(),
                         error.c_str());
    }
    if (json) {
        std::printf(
            "{\"scene\": \"%s\", \"reference\": {\"image\": \"%s\", \"time_s\": %s}, "
            "\"methods\": [",
            rib.c_str(), runs[2].file.c_str(), number(runs[2].seconds).c_str());
        for (int k = 0; k < 2; ++k)
            std::printf(
                "%s{\"method\": \"%s\", \"image\": \"%s\", \"time_s\": %s, \"metrics\": %s}",
                k ? ", " : "", runs[k].name.c_str(), runs[k].file.c_str(),
                number(runs[k].seconds).c_str(), metricsJson(runs[k].metrics).c_str());
        std::printf("]}\n");
        return 0;
    }
    std::printf("%-10s %10s %10s %10s  %s\n", "method", "time (s)", "rmse", "flip", "image");
    for (int k = 0; k < 2; ++k)
        std::printf("%-10s %10.2f %10.5f %10.5f  %s\n", runs[k].name.c_str(), runs[k].seconds,
                    runs[k].metrics.rmse, runs[k].metrics.flip, runs[k].file.c_str());
    std::printf("%-10s %10.2f %10s %10s  %s\n", "reference", runs[2].seconds, "-", "-",
                runs[2].file.c_str());
    return 0;
}

}  // namespace

int compareCommand(int argc, char **argv) {
    std::vector<std::string> files;
    bool json = false;
    std::string diff;
    std::vector<std::pair<std::string, double>> limits;
    int threads = 0;
    long long seed = 0;
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "penumbra compare: %s needs a value\n%s", a.c_str(), usage);
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--json") {
            json = true;
        } else if (a == "--diff") {
            diff = value();
        } else if (a == "--fail-above") {
            std::string v = value();
            size_t eq = v.find('=');
            char *end = nullptr;
            double limit = eq == std::string::npos ? 0 : std::strtod(v.c_str() + eq + 1, &end);
            if (eq == std::string::npos || !end || *end || end == v.c_str() + eq + 1) {
                std::fprintf(stderr, "penumbra compare: --fail-above takes METRIC=VALUE, not %s\n",
                             v.c_str());
                return 2;
            }
            std::string metric = v.substr(0, eq);
            if (!isKnownMetric(metric)) {
                std::fprintf(stderr, "penumbra compare: unknown metric \"%s\"\n%s", metric.c_str(),
                             usage);
                return 2;
            }
            limits.push_back({metric, limit});
        } else if (a == "--threads") {
            threads = std::atoi(value().c_str());
            if (threads < 1 || threads > 1024) {
                std::fprintf(stderr, "penumbra compare: --threads takes a number from 1 to 1024\n");
                return 2;
            }
        } else if (a == "--seed") {
            seed = std::atoll(value().c_str());
        } else if (a == "--help" || a == "-h") {
            std::fputs(usage, stdout);
            return 0;
        } else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "penumbra compare: unknown option %s\n%s", a.c_str(), usage);
            return 2;
        } else {
            files.push_back(a);
        }
    }
    if (files.size() == 1) {
        std::string ext = std::filesystem::path(files[0]).extension().string();
        if (ext == ".rib" || ext == ".gz")
            return compareScene(files[0], json, threads, uint64_t(seed));
    }
    if (files.size() != 2) {
        std::fputs(usage, stderr);
        return 2;
    }
    CompareImage test, reference;
    if (!loadPair(files[0], files[1], &test, &reference)) return 1;
    CompareMetrics m = compareImages(test, reference);
    if (!diff.empty()) {
        std::string error;
        if (!writeErrorImage(diff, m, test.width, test.height, &error)) {
            std::fprintf(stderr, "penumbra compare: cannot write %s: %s\n", diff.c_str(),
                         error.c_str());
            return 1;
        }
    }
    if (json) {
        std::printf("%s\n", metricsJson(m).c_str());
    } else {
        for (const std::string &name : compareMetricNames())
            std::printf("%-8s %s\n", name.c_str(), number(metricValue(m, name)).c_str());
    }
    for (const auto &[metric, limit] : limits)
        if (metricValue(m, metric) > limit) {
            std::fprintf(stderr, "penumbra compare: %s %s exceeds %s\n", metric.c_str(),
                         number(metricValue(m, metric)).c_str(), number(limit).c_str());
            return 1;
        }
    return 0;
}

}  // namespace penumbra
