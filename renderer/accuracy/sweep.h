// penumbra accuracy: renders a scene at a ladder of settings of each knob it uses, measures each
// one's time and error against a reference, and finds the Pareto front of error against time
// and the cheapest setting on it that meets a target.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "renderer/accuracy/knobs.h"
#include "renderer/scene/accuracy.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

struct Scene;

// What one render cost and how far it lies from the reference.
struct AccuracyResult {
    std::string series;  // "base", the knob varied, the other hider's name, or "combined"
    AccuracyOverrides overrides;
    std::map<std::string, double> knobs;  // every knob's value in this setting
    std::string hider;                    // "hidden" or "raytrace"
    double seconds = 0, rmse = 0, flip = 0;
    uint64_t samples = 0;
    std::string skipped;  // why it was not rendered (the budget); empty when it was
};

enum class AccuracyMetric { Rmse, Flip };

struct AccuracyRequest {
    int threads = 0;
    uint64_t seed = 0;
    double budgetSeconds = 0;  // 0: no cap
    // "raytrace" (the ray tracer at 16x16 samples, the default), "reyes" (every knob at its
    // most accurate), or the name of an image used as it is.
    std::string reference = "raytrace";
    AccuracyMetric metric = AccuracyMetric::Rmse;
    // --hider: sweep this hider only (the scene's own otherwise, beside the other's samples).
    std::optional<HiderKind> hider;
    double target = -1;    // < 0: none
    std::string workDir;   // where the images of the sweep are written (and removed)
    bool progress = true;  // a line per render on stderr
};

struct AccuracyReport {
    std::vector<Knob> knobs;
    std::string hider;  // the scene's own
    AccuracyResult reference;
    std::string referenceImage;
    bool referenceRendered = false;
    std::vector<AccuracyResult> settings;  // rendered or skipped, in the order tried
    std::vector<int> pareto;               // indices into settings, cheapest first
    std::vector<int> paretoOwnHider;       // the same among the scene's own hider's settings
    int chosen = -1;   // the cheapest on the front meeting the target; -1: none asked or met
    int closest = -1;  // the most accurate, when no setting meets the target
    double budgetSpent = 0;
};

double metricOf(const AccuracyResult &r, AccuracyMetric m);

// The seed a rendered reference takes: not the sweep's, so no setting shares its samples.
uint64_t referenceSeed(const AccuracyRequest &request);

// The settings no other beats in both time and error (skipped ones left out), cheapest first.
std::vector<int> paretoFront(const std::vector<AccuracyResult> &settings, AccuracyMetric m);

// The cheapest of `front` whose error is at most `target`; -1 when none is.
int cheapestMeeting(const std::vector<AccuracyResult> &settings, const std::vector<int> &front,
                    AccuracyMetric m, double target);

// Runs the sweep over `scene` (one frame, as parsed). Throws std::runtime_error when the
// reference cannot be read or does not match the frame.
AccuracyReport sweepAccuracy(const Scene &scene, const AccuracyRequest &request,
                             Diagnostics &diagnostics);

// The report as JSON: {"settings": [...], "pareto": [...], "chosen": {...}, ...}.
std::string accuracyJson(const AccuracyReport &report, const AccuracyRequest &request,
                         const std::string &sceneFile);

}  // namespace penumbra
