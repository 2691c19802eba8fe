// penumbra accuracy FILE.rib [--json REPORT] [--plot PLOT.png] [--target-rmse X | --target-flip X]
//                   [--write-tuned OUT.rib] [--budget S] [--reference raytrace|reyes|IMAGE]
#include "renderer/cli/accuracy.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/accuracy/sweep.h"
#include "renderer/raytrace/geometrycache.h"
#include "renderer/render/renderer.h"
#include "renderer/ri/ricontext.h"
#include "renderer/rib/lexer.h"

namespace penumbra {

namespace {

namespace fs = std::filesystem;

const char *usage =
    "usage: penumbra accuracy FILE.rib [options]\n"
    "  renders the scene at a ladder of settings of each knob it uses (PixelSamples or\n"
    "  PixelVariance, ShadingRate, motionfactor, focusfactor, light samples, shadow-map size\n"
    "  and count, gloss samples, reflection-map size) and with the other hider; measures each\n"
    "  one's time and error against a reference; prints the Pareto front of error and time\n"
    "  --json REPORT        the settings, the front and the choice as JSON ('-': standard output)\n"
    "  --plot PLOT.png      error against time, log axes, one series per knob, front marked\n"
    "                       (python3 with matplotlib; PENUMBRA_PYTHON names the python)\n"
    "  --target-rmse X      choose the cheapest setting on the front with rmse at most X\n"
    "  --target-flip X      the same for FLIP\n"
    "  --write-tuned OUT    the scene with the chosen setting (Option \"accuracy\"), as RIB\n"
    "  --budget SECONDS     stop rendering settings when the sweep has spent this much\n"
    "  --reference R        raytrace (default: the ray tracer at 16x16 samples), reyes (every\n"
    "                       knob at its most accurate), or an image file used as it is\n"
    "  --hider H            sweep only this hider, hidden or raytrace (default: the scene's,\n"
    "                       beside the other one's sample ladder)\n"
    "  --frame N            the FrameBegin number to sweep (default: the last frame; the\n"
    "                       frames before it, shadow passes say, render once as they are)\n"
    "  --threads N --seed N as for penumbra\n"
    "  --quiet              no progress lines\n"
    "  exit status: 0; 1 when the target is not met, or on an error; 2 on a usage error\n";

bool parseNumber(const std::string &s, double *out) {
    char *end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (!end || *end || end == s.c_str() || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

// The plotter: installed beside the command's share folder, or in the source tree's tools.
std::string plotScript(const char *self) {
    std::error_code ec;
    fs::path exe = fs::canonical("/proc/self/exe", ec);
    if (ec) exe = fs::path(self);
    for (fs::path p : {exe.parent_path() / "accuracy_plot.py",
                       exe.parent_path().parent_path() / "share/penumbra/accuracy_plot.py",
                       fs::path(PENUMBRA_SOURCE_DIR) / "tools/accuracy_plot.py"})
        if (fs::exists(p, ec)) return p.string();
    return "";
}

std::string readRib(const std::string &path) {
    std::unique_ptr<RibStream> in = openRibStream(path, {path, 0});
    std::string text;
    char buf[1 << 16];
    while (size_t n = in->read(buf, sizeof buf)) text.append(buf, n);
    return text;
}

// The RIB with Option "accuracy" just before the swept frame's WorldBegin (so shadow passes
// before it stay as they were), or first when that WorldBegin lies in another file.
std::string tunedRib(const std::string &rib, const Scene &scene, const std::string &option,
                     const std::string &comment, const fs::path &out) {
    std::string text = readRib(rib);
    std::string head = "# " + comment + "\n";
    // Relative archives resolve against the original's folder as before.
    fs::path from = fs::absolute(rib).parent_path();
    if (fs::absolute(out).parent_path() != from)
        head += "Option \"searchpath\" \"string archive\" [\"" + from.string() + ":&\"]\n";
    const SourceLocation &wb = scene.options.where.worldBegin;
    if (wb.file != rib || wb.line < 1) return head + option + text;
    size_t at = 0;
    for (int line = 1; line < wb.line && at != std::string::npos; ++line) {
        at = text.find('\n', at);
        if (at != std::string::npos) ++at;
    }
    if (at == std::string::npos) return head + option + text;
    return head + text.substr(0, at) + option + text.substr(at);
}

std::string knobsText(const AccuracyResult &r) {
    std::ostringstream o;
    for (const auto &[name, value] : r.knobs) o << name << "=" << value << " ";
    o << "hider=" << r.hider;
    return o.str();
}

}  // namespace

int accuracyCommand(int argc, char **argv, const char *self) {
    std::string rib, jsonFile, plotFile, tunedFile;
    AccuracyRequest request;
    int frame = -1;
    bool targetSet = false;
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "penumbra accuracy: %s needs a value\n%s", a.c_str(), usage);
                std::exit(2);
            }
            return argv[++i];
        };
        double v;
        auto bad = [&](const char *what) {
            std::fprintf(stderr, "penumbra accuracy: %s takes %s\n", a.c_str(), what);
            return 2;
        };
        if (a == "--json") {
            jsonFile = value();
        } else if (a == "--plot") {
            plotFile = value();
        } else if (a == "--write-tuned") {
            tunedFile = value();
        } else if (a == "--target-rmse" || a == "--target-flip") {
            if (targetSet) return bad("one target: --target-rmse or --target-flip, not both");
            if (!parseNumber(value(), &v) || v < 0) return bad("a number of at least 0");
            request.target = v;
            request.metric = a == "--target-flip" ? AccuracyMetric::Flip : AccuracyMetric::Rmse;
            targetSet = true;
        } else if (a == "--budget") {
            if (!parseNumber(value(), &v) || v <= 0) return bad("a number of seconds above 0");
            request.budgetSeconds = v;
        } else if (a == "--reference") {
            request.reference = value();
        } else if (a == "--hider") {
            std::string h = value();
            if (h != "hidden" && h != "raytrace") return bad("hidden or raytrace");
            request.hider = h == "raytrace" ? HiderKind::RayTrace : HiderKind::Hidden;
        } else if (a == "--frame") {
            if (!parseNumber(value(), &v) || v != std::floor(v)) return bad("a frame number");
            frame = int(v);
        } else if (a == "--threads") {
            if (!parseNumber(value(), &v) || v < 1 || v > 1024 || v != std::floor(v))
                return bad("a number from 1 to 1024");
            request.threads = int(v);
        } else if (a == "--seed") {
            if (!parseNumber(value(), &v) || v < 0 || v != std::floor(v))
                return bad("a non-negative number");
            request.seed = uint64_t(v);
        } else if (a == "--quiet" || a == "-q") {
            request.progress = false;
        } else if (a == "--help" || a == "-h") {
            std::fputs(usage, stdout);
            return 0;
        } else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "penumbra accuracy: unknown option %s\n%s", a.c_str(), usage);
            return 2;
        } else if (rib.empty()) {
            rib = a;
        } else {
            std::fprintf(stderr, "penumbra accuracy: one scene at a time (%s and %s)\n",
                         rib.c_str(), a.c_str());
            return 2;
        }
    }
    if (rib.empty()) {
        std::fputs(usage, stderr);
        return 2;
    }
    if (!tunedFile.empty() && !targetSet) {
        std::fprintf(stderr,
                     "penumbra accuracy: --write-tuned needs --target-rmse or "
                     "--target-flip to choose the setting\n");
        return 2;
    }
    std::string plotter;
    if (!plotFile.empty()) {
        plotter = plotScript(self);
        if (plotter.empty()) {
            std::fprintf(stderr, "penumbra accuracy: cannot find accuracy_plot.py for --plot\n");
            return 1;
        }
    }
    std::error_code ec;
    if (request.reference != "raytrace" && request.reference != "reyes" &&
        !fs::exists(request.reference, ec)) {
        std::fprintf(stderr,
                     "penumbra accuracy: --reference takes raytrace, reyes or an image; %s does "
                     "not exist\n",
                     request.reference.c_str());
        return 2;
    }

    Diagnostics diagnostics(&std::cerr);
    diagnostics.setQuiet(true);
    std::vector<Job> jobs;
    try {
        jobs = readJobs(rib, diagnostics);
    } catch (const RibError &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    // The swept frame: the one named, or the last; what comes before it runs as it would.
    int target = -1;
    for (int j = 0; j < int(jobs.size()); ++j)
        if (jobs[j].scene && (frame < 0 || jobs[j].scene->frame == frame)) target = j;
    if (target < 0) {
        if (frame >= 0)
            std::fprintf(stderr, "penumbra accuracy: %s has no frame %d\n", rib.c_str(), frame);
        else
            std::fprintf(stderr, "penumbra accuracy: %s has no frame\n", rib.c_str());
        return 1;
    }
    const Scene &scene = *jobs[target].scene;
    if (scene.primitives.empty() && scene.procedurals.empty()) {
        std::fprintf(stderr,
                     "penumbra accuracy: frame %d of %s has no geometry: no knob changes its "
                     "image\n",
                     scene.frame, rib.c_str());
        return 1;
    }
    char dir[] = "/tmp/penumbra-accuracy-XXXXXX";
    if (!mkdtemp(dir)) {
        std::fprintf(stderr, "penumbra accuracy: cannot make a work folder in /tmp\n");
        return 1;
    }
    request.workDir = dir;
    struct Cleanup {
        std::string dir;
        ~Cleanup() {
            std::error_code e;
            fs::remove_all(dir, e);
        }
    } cleanup{dir};

    AccuracyReport report;
    try {
        for (int j = 0; j < target; ++j) {
            if (jobs[j].make) jobs[j].make();
            if (jobs[j].scene) {
                RenderSettings settings;
                settings.threads = request.threads;
                settings.seed = request.seed;
                settings.summary = false;
                GeometryCache geometry;
                settings.geometryCache = &geometry;
                renderFrame(*jobs[j].scene, settings, diagnostics);
            }
        }
        report = sweepAccuracy(scene, request, diagnostics);
    } catch (const RibError &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "penumbra accuracy: %s\n", e.what());
        return 1;
    }

    std::string json = accuracyJson(report, request, rib);
    if (jsonFile == "-") {
        std::fputs(json.c_str(), stdout);
    } else {
        // The table: every setting rendered, the front marked.
        const char *metric = request.metric == AccuracyMetric::Flip ? "flip" : "rmse";
        std::printf("%-4s %-22s %9s %10s %10s  %s\n", "", "series", "time (s)", "rmse", "flip",
                    "knobs");
        // Grouped by series in the order they were first tried, cheapest first within each.
        std::vector<size_t> order(report.settings.size());
        std::vector<std::string> seriesOrder;
        for (size_t i = 0; i < order.size(); ++i) {
            order[i] = i;
            const std::string &n = report.settings[i].series;
            if (std::find(seriesOrder.begin(), seriesOrder.end(), n) == seriesOrder.end())
                seriesOrder.push_back(n);
        }
        auto rank = [&](size_t i) {
            return std::find(seriesOrder.begin(), seriesOrder.end(), report.settings[i].series) -
                   seriesOrder.begin();
        };
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
            if (rank(a) != rank(b)) return rank(a) < rank(b);
            return report.settings[a].seconds < report.settings[b].seconds;
        });
        for (size_t i : order) {
            const AccuracyResult &r = report.settings[i];
            if (!r.skipped.empty()) {
                std::printf("%-4s %-22s %9s %10s %10s  %s (skipped: %s)\n", "", r.series.c_str(),
                            "-", "-", "-", knobsText(r).c_str(), r.skipped.c_str());
                continue;
            }
            bool front = false;
            for (int p : report.pareto) front |= p == int(i);
            std::printf("%-4s %-22s %9.3f %10.5f %10.5f  %s\n",
                        int(i) == report.chosen ? "**"
                        : front                 ? "*"
                                                : "",
                        r.series.c_str(), r.seconds, r.rmse, r.flip, knobsText(r).c_str());
        }
        std::printf("(* on the Pareto front of %s against time; ** chosen)\n", metric);
        if (!jsonFile.empty()) {
            std::ofstream out(jsonFile);
            out << json;
            if (!out) {
                std::fprintf(stderr, "penumbra accuracy: cannot write %s\n", jsonFile.c_str());
                return 1;
            }
        }
    }
    if (!plotFile.empty()) {
        std::string data = (fs::path(dir) / "report.json").string();
        std::ofstream(data) << json;
        // Debian's python3 has python3-matplotlib; PENUMBRA_PYTHON names another.
        std::string python = std::getenv("PENUMBRA_PYTHON")       ? std::getenv("PENUMBRA_PYTHON")
                             : fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3"
                                                                  : "python3";
        std::string command =
            "'" + python + "' '" + plotter + "' '" + data + "' '" + plotFile + "'";
        if (std::system(command.c_str()) != 0) {
            std::fprintf(stderr, "penumbra accuracy: the plot was not written (%s failed)\n",
                         command.c_str());
            return 1;
        }
    }
    if (request.target >= 0) {
        const char *metric = request.metric == AccuracyMetric::Flip ? "flip" : "rmse";
        if (report.chosen < 0) {
            if (report.closest >= 0) {
                const AccuracyResult &c = report.settings[report.closest];
                std::fprintf(stderr,
                             "penumbra accuracy: no setting meets %s %g; the closest has %s %g "
                             "(%s, %.3f s)\n",
                             metric, request.target, metric, metricOf(c, request.metric),
                             knobsText(c).c_str(), c.seconds);
            } else {
                std::fprintf(stderr, "penumbra accuracy: no setting meets %s %g\n", metric,
                             request.target);
            }
            if (!tunedFile.empty())
                std::fprintf(stderr, "penumbra accuracy: %s not written\n", tunedFile.c_str());
            return 1;
        }
        const AccuracyResult &c = report.settings[report.chosen];
        std::fprintf(stderr, "penumbra accuracy: chosen for %s %g: %s, %s %g in %.3f s\n", metric,
                     request.target, knobsText(c).c_str(), metric, metricOf(c, request.metric),
                     c.seconds);
        if (!tunedFile.empty()) {
            char comment[256];
            std::snprintf(comment, sizeof comment,
                          "penumbra accuracy: tuned for %s <= %g (measured %g in %.3f s)", metric,
                          request.target, metricOf(c, request.metric), c.seconds);
            std::string option = accuracyOptionRib(c.overrides);
            try {
                std::ofstream out(tunedFile);
                out << tunedRib(rib, scene, option, comment, tunedFile);
                if (!out) throw std::runtime_error("cannot write " + tunedFile);
            } catch (const std::exception &e) {
                std::fprintf(stderr, "penumbra accuracy: %s\n", e.what());
                return 1;
            }
        }
    }
    return 0;
}

}  // namespace penumbra
