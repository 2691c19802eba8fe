// penumbra [options] FILE.rib ... : renders every frame of the RIB input to its Displays.
#include <malloc.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "gitversion.h"
#include "renderer/cli/accuracy.h"
#include "renderer/cli/compare.h"
#include "renderer/cli/sanitizerhooks.h"
#include "renderer/cli/shadercmd.h"
#include "renderer/film/output.h"
#include "renderer/film/outputname.h"
#include "renderer/raytrace/geometrycache.h"
#include "renderer/render/mapcache.h"
#include "renderer/render/renderer.h"
#include "renderer/ri/framestream.h"

using namespace penumbra;

namespace {

const char *usage =
    "usage: penumbra [options] FILE.rib ...   (FILE may be '-' for standard input)\n"
    "       penumbra compare ...              (image metrics; penumbra compare --help)\n"
    "       penumbra accuracy FILE.rib ...    (error against time; penumbra accuracy --help)\n"
    "       penumbra shader FILE.sl ...       (compile shaders; penumbra shader --help)\n"
    "  -o FILE           write the first Display to FILE instead, in the format its\n"
    "                    extension names (.exr .png .tif); with several frames FILE must\n"
    "                    hold the frame number as a run of # (zero-padded) or %04d\n"
    "  --threads N       worker threads (default: all cores)\n"
    "  --seed N          sample seed (default 0); same seed, same image\n"
    "  --hider H         raytrace or hidden: overrides the RIB's Hider in every frame\n"
    "  --stats FILE      write per-frame statistics as JSON ('-': standard output)\n"
    "  --frames LIST     only these FrameBegin numbers: 12, 10-20, 1-100x5, or a comma list\n"
    "                    (several FILEs are one sequence)\n"
    "  --resume          leave alone every frame whose images were all finished by Penumbra\n"
    "                    from the same RIB and settings; render the others\n"
    "  --validate-first  parse all the input before rendering; bad input anywhere renders\n"
    "                    nothing (otherwise frames render while the next ones parse)\n"
    "  --quiet           no progress, summaries or warnings on stderr\n"
    "  --help            this text\n"
    "  --version         the version\n";

// Every display of the frame was written by Penumbra from the same RIB and settings.
bool frameFinished(const Scene &scene, const RenderSettings &settings) {
    if (scene.options.displays.empty()) return false;
    std::string fingerprint = frameFingerprint(scene, settings);
    for (size_t d = 0; d < scene.options.displays.size(); ++d)
        if (readFingerprint(frameDisplay(scene.options, scene.frame, d, settings).name) !=
            fingerprint)
            return false;
    return true;
}

bool writeStats(const std::string &file, const std::vector<FrameStats> &frames,
                const SequenceStats &sequence) {
    if (file == "-") {
        std::cout << statsJson(frames, &sequence) << std::flush;
    } else if (!file.empty()) {
        std::ofstream out(file);
        out << statsJson(frames, &sequence);
        if (!out) {
            std::fprintf(stderr, "penumbra: error: cannot write --stats file %s\n", file.c_str());
            return false;
        }
    }
    return true;
}

bool parseInt(const char *s, long long *out) {
    char *end = nullptr;
    long long v = std::strtoll(s, &end, 10);
    if (!end || *end || end == s) return false;
    *out = v;
    return true;
}

// What the command line asks of a sequence, beside the render settings.
struct SequenceRequest {
    std::vector<std::string> files;  // one sequence, in order
    std::string statsFile;
    std::optional<FrameList> frames;
    bool resume = false, validateFirst = false;
};

// Renders the sequence frame by frame as it is parsed (the next frame parsing meanwhile);
// returns the exit status.
int renderSequence(const SequenceRequest &request, RenderSettings settings,
                   Diagnostics &diagnostics) {
    auto started = std::chrono::steady_clock::now();
    // Frames render as they are parsed, the next one parsing meanwhile (renderer/ri).
    FrameStreamSettings input;
    input.files = request.files;
    input.frames = request.frames;
    input.validateFirst = request.validateFirst;
    // One thread asked for (or one core), one thread parses and TBB starts no worker early.
    const bool parallel = settings.threads != 1 && std::thread::hardware_concurrency() > 1;
    input.pipelineParse = parallel;
    std::vector<FrameStats> frames;
    SequenceStats sequence;
    sequence.inputs = int(request.files.size());
    MapCache maps;  // automatic shadow maps, reused by the next frame when nothing they see moved
    settings.mapCache = &maps;
    GeometryCache geometry;  // static ray-tracing geometry, reused by the next frame
    settings.geometryCache = &geometry;
    // The sequence's length for the progress bar: what --frames names, or one frame per file.
    long long count = request.frames             ? request.frames->count()
                      : request.files.size() > 1 ? (long long)request.files.size()
                                                 : -1;
    int index = 0;
    double renderSeconds = 0;
    std::set<int> found;
    bool failed = false;
    try {
        FrameStream stream(input, diagnostics);
        // TBB's workers start while the first frame parses, not at its first parallel loop.
        if (parallel) tbb::this_task_arena::enqueue([] {});
        while (std::optional<Job> job = stream.next()) {
            if (job->make) {
                // --resume: a texture already made is left as it is.
                std::error_code ec;
                if (!request.resume || job->makes.empty() ||
                    !std::filesystem::exists(job->makes, ec))
                    job->make();
                continue;
            }
            const Scene &scene = *job->scene;
            // -o names one file: several frames need a frame field, or each would overwrite
            // the last. Found before the first frame renders (the reader looks one frame ahead).
            if (index == 0 && !settings.outputOverride.empty() &&
                !hasFrameField(settings.outputOverride) && stream.moreFrames()) {
                std::fprintf(stderr,
                             "penumbra: error: -o %s names one file for several frames; put the "
                             "frame number in it as # (e.g. out.####.exr) or %%04d\n",
                             settings.outputOverride.c_str());
                return 1;
            }
            ++index;
            settings.sequence.index = index;
            settings.sequence.count = count >= index ? count : -1;
            settings.sequence.secondsPerFrame =
                frames.empty() ? 0 : renderSeconds / double(frames.size());
            // Its Displays can be written (checked before the frame, resumed or not).
            std::vector<std::string> outputs;
            for (size_t d = 0; d < scene.options.displays.size(); ++d) {
                DisplaySpec display = frameDisplay(scene.options, scene.frame, d, settings);
                checkDisplayWritable(display);
                outputs.push_back(display.name);
            }
            if (request.resume && frameFinished(scene, settings)) {
                sequence.resumed.push_back(scene.frame);
                sequence.outputs.emplace_back(scene.frame, outputs);
                if (settings.summary)
                    std::fprintf(stderr, "penumbra: frame %d: finished before; left as it is\n",
                                 scene.frame);
                continue;
            }
            if (scene.options.displays.empty())
                diagnostics.warningOnce("nodisplay", "frame " + std::to_string(scene.frame) +
                                                         " has no Display; nothing is written");
            frames.push_back(renderFrame(scene, settings, diagnostics).stats);
            sequence.outputs.emplace_back(scene.frame, outputs);
            renderSeconds += frames.back().total;
            job.reset();  // the frame's scene is freed before the next one is taken
            maps.nextFrame();
            geometry.nextFrame();
        }
        found.insert(stream.framesFound().begin(), stream.framesFound().end());
        sequence.skipped = stream.framesSkipped();
    } catch (const RibError &e) {
        std::fprintf(stderr, "%s\n", e.what());
        failed = true;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "penumbra: error: %s\n", e.what());
        failed = true;
    }
    // The statistics hold what was done, also when a frame failed (a farm reads them).
    sequence.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    sequence.memoryPeakBytes = peakResidentBytes();
    if (!writeStats(request.statsFile, frames, sequence) || failed) return 1;
    if (diagnostics.errorCount() > 0) return 1;  // errors that let the frames render
    if (request.frames) {
        std::vector<int> missing =
            request.frames->missing([&](int f) { return found.count(f) > 0; }, 11);
        if (!missing.empty()) {
            std::string list;
            for (size_t i = 0; i < std::min<size_t>(missing.size(), 10); ++i)
                list += (i ? ", " : "") + std::to_string(missing[i]);
            if (missing.size() > 10) list += ", ...";
            std::fprintf(stderr, "penumbra: --frames: no input file holds frame %s\n",
                         list.c_str());
            return 2;
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    // The image library plugin's dependencies start an OpenBLAS thread pool Penumbra never uses;
    // set before any thread exists, and a user's own value wins.
    setenv("OPENBLAS_NUM_THREADS", "1", 0);
    // Buckets allocate and free the same large buffers over and over: keep them in the heap
    // instead of mapping and unmapping (and faulting in) fresh pages each time.
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    // A thread's heap grows by mprotect, 128 KiB at a time by default: each call locks the
    // address space for writing while the other threads fault pages in. Grow it 16 MiB at a
    // time (address space only: pages are still touched, and counted, as they are used).
    mallopt(M_TOP_PAD, 16 << 20);
    if (argc > 1 && std::string(argv[1]) == "compare") return compareCommand(argc - 2, argv + 2);
    if (argc > 1 && std::string(argv[1]) == "shader") return shaderCommand(argc - 2, argv + 2);
    if (argc > 1 && std::string(argv[1]) == "accuracy")
        return accuracyCommand(argc - 2, argv + 2, argv[0]);
    RenderSettings settings;
    settings.commit = PENUMBRA_GIT_COMMIT;
    settings.residentAtStart = residentBytes();
    SequenceRequest request;
    bool quiet = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const char *what) -> const char * {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "penumbra: %s needs a value\n%s", what, usage);
                std::exit(2);
            }
            return argv[++i];
        };
        // A file option followed by an option is a slip (`--stats -o out.exr`), not a file
        // named "-o" (write ./-o for that); "-" alone is standard output.
        auto fileValue = [&](const char *what) -> const char * {
            const char *v = value(what);
            if (v[0] == '-' && v[1] != '\0') {
                std::fprintf(stderr, "penumbra: %s needs a file, not the option '%s'\n%s", what, v,
                             usage);
                std::exit(2);
            }
            return v;
        };
        long long n;
        if (a == "--help" || a == "-h") {
            std::fputs(usage, stdout);
            return 0;
        } else if (a == "--version") {
            std::printf("penumbra %s (git %s)\n", PENUMBRA_VERSION, PENUMBRA_GIT_COMMIT);
            return 0;
        } else if (a == "-o") {
            settings.outputOverride = fileValue("-o");
        } else if (a == "--threads") {
            if (!parseInt(value("--threads"), &n) || n < 1 || n > 1024) {
                std::fprintf(stderr, "penumbra: --threads takes a number from 1 to 1024\n");
                return 2;
            }
            settings.threads = int(n);
        } else if (a == "--seed") {
            if (!parseInt(value("--seed"), &n) || n < 0) {
                std::fprintf(stderr, "penumbra: --seed takes a non-negative number\n");
                return 2;
            }
            settings.seed = uint64_t(n);
        } else if (a == "--hider") {
            std::string h = value("--hider");
            if (h == "raytrace")
                settings.hider = HiderKind::RayTrace;
            else if (h == "hidden")
                settings.hider = HiderKind::Hidden;
            else {
                std::fprintf(stderr, "penumbra: --hider takes raytrace or hidden\n");
                return 2;
            }
        } else if (a == "--stats") {
            request.statsFile = fileValue("--stats");
        } else if (a == "--frames") {
            const char *list = value("--frames");
            try {
                request.frames = FrameList::parse(list);
            } catch (const std::invalid_argument &e) {
                std::fprintf(stderr, "penumbra: --frames %s\n", e.what());
                return 2;
            }
        } else if (a == "--resume") {
            request.resume = true;
        } else if (a == "--validate-first") {
            request.validateFirst = true;
        } else if (a == "--quiet" || a == "-q") {
            quiet = true;
        } else if (a.size() > 1 && a[0] == '-') {
            std::fprintf(stderr, "penumbra: unknown option %s\n%s", a.c_str(), usage);
            return 2;
        } else {
            request.files.push_back(a);
        }
    }
    if (request.files.empty()) {
        std::fputs(usage, stderr);
        return 2;
    }
    if (!settings.outputOverride.empty()) {
        const std::string &o = settings.outputOverride;
        try {
            hasFrameField(o);
        } catch (const std::invalid_argument &e) {
            std::fprintf(stderr, "penumbra: -o %s\n", e.what());
            return 2;
        }
        if (displayTypeForName(o).empty()) {
            std::fprintf(stderr,
                         "penumbra: -o %s: the name must end in .exr, .png, .tif or .tiff\n",
                         o.c_str());
            return 2;
        }
    }
    // An unwritable --stats file is found before any frame renders, not after the last.
    if (!request.statsFile.empty() && request.statsFile != "-" &&
        !std::ofstream(request.statsFile)) {
        std::fprintf(stderr, "penumbra: error: cannot write --stats file %s: %s\n",
                     request.statsFile.c_str(), std::strerror(errno));
        return 1;
    }
    bool tty = isatty(STDERR_FILENO);
    settings.progress = !quiet && tty;
    // On a terminal too: the bar clears itself when the frame is done, and its summary stays.
    settings.summary = !quiet;
    if (winsize ws{}; tty && ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0)
        settings.columns = ws.ws_col;

    Diagnostics diagnostics(&std::cerr);
    diagnostics.setQuiet(quiet);
    // TBB's workers are joined before exit, so none is still ending while exit handlers run
    // (LeakSanitizer's tracer, stopping every thread then, can crash on one that is ending).
    tbb::task_scheduler_handle workers{tbb::attach{}};
    int status = renderSequence(request, settings, diagnostics);
    tbb::finalize(workers, std::nothrow);
    return status;
}
