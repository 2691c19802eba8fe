#include "renderer/accuracy/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "renderer/compare/metrics.h"
#include "renderer/raytrace/geometrycache.h"
#include "renderer/render/renderer.h"

namespace penumbra {

namespace {

// The reference the default asks for: the ray tracer at this many samples per axis (256 per
// pixel; area-light and gloss samples follow the camera samples there).
constexpr int ReferenceSamples = 16;
// A knob's error has stopped falling when a dearer step improves it by less than this.
constexpr double Converged = 0.97;
// The knee of a series: its cheapest value within this factor of its least error.
constexpr double KneeSlack = 1.1;

const char *hiderName(HiderKind h) { return h == HiderKind::RayTrace ? "raytrace" : "hidden"; }

std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string quoted(const std::string &s) {
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        if ((unsigned char)c < 0x20) continue;
        o += c;
    }
    return o + "\"";
}

class Sweep {
  public:
    Sweep(const Scene &scene, const AccuracyRequest &request, Diagnostics &diagnostics)
        : scene_(scene), request_(request), diagnostics_(diagnostics) {
        primary_ = request.hider ? *request.hider : scene.options.hider;
        report_.hider = hiderName(primary_);
        report_.knobs = sceneKnobs(scene, primary_);
        std::filesystem::create_directories(request.workDir);
    }

    AccuracyReport run() {
        reference();
        plan();
        total_ = 1;
        for (const Series &x : series_) total_ += int(x.steps.size());
        // The scene as it stands comes first: every series passes through it.
        measure(base_);
        if (!report_.settings.back().skipped.empty()) return finish();
        // Round robin over the series, cheapest step first, so a budget buys the front's cheap
        // end of every knob before the dear end of any.
        for (size_t step = 0;; ++step) {
            bool any = false;
            for (Series &s : series_) {
                if (step >= s.steps.size()) continue;
                any = true;
                AccuracyResult r = s.steps[step];
                if (s.converged && step >= s.firstDearer) {
                    r.skipped = "converged: the dearer steps before it no longer reduced the error";
                    report_.settings.push_back(r);
                    continue;
                }
                measure(r, predicted(s, step));
                const AccuracyResult &done = report_.settings.back();
                if (done.skipped.empty()) {
                    s.lastSeconds = done.seconds;
                    double now = metricOf(done, request_.metric);
                    if (step >= s.firstDearer) {
                        // A knob's first dearer step follows the base, which sits between.
                        double before = s.knob && step == s.firstDearer ? baseError() : s.lastError;
                        if (before >= 0 && now > Converged * before) s.converged = true;
                    }
                    s.lastError = now;
                }
            }
            if (!any) break;
        }
        combined();
        return finish();
    }

  private:
    struct Series {
        std::string name;
        std::vector<AccuracyResult> steps;  // cheapest first
        size_t firstDearer = 0;             // the first step dearer than the base
        bool knob = true;  // false for the other hider's series, which has no base step
        bool converged = false;
        double lastSeconds = -1, lastError = -1;
    };

    AccuracyResult setting(const std::string &series, const AccuracyOverrides &o) const {
        AccuracyResult r;
        r.series = series;
        r.overrides = o;
        // A hider the command chose holds in every setting.
        if (o.hider.empty() && request_.hider) r.overrides.hider = hiderName(primary_);
        r.knobs = knobValues(report_.knobs, o);
        r.hider = o.hider.empty() ? hiderName(primary_) : o.hider;
        return r;
    }

    void plan() {
        base_ = setting("base", {});
        for (const Knob &k : report_.knobs) {
            Series s{k.name, {}, 0};
            for (double v : k.ladder) {
                if (v == k.base) {
                    s.firstDearer = s.steps.size();
                    continue;
                }
                AccuracyOverrides o;
                setKnob(o, k.name, v);
                s.steps.push_back(setting(k.name, o));
            }
            series_.push_back(s);
        }
        // An adaptive scene beside uniform sampling at the same samples per pixel and more.
        if (scene_.options.pixelVariance > 0) {
            Series s{"uniform", {}, 0, false};
            for (double v : {1, 2, 4, 8, 16}) {
                AccuracyOverrides o;
                o.pixelVariance = 0;
                o.pixelSamples = int(v);
                s.steps.push_back(setting("uniform", o));
            }
            series_.push_back(s);
        }
        // The other visibility method, at the sample ladder (its other knobs as the scene has
        // them), unless the hider was chosen.
        if (request_.hider) return;
        HiderKind other = primary_ == HiderKind::Hidden ? HiderKind::RayTrace : HiderKind::Hidden;
        const Knob &samples = report_.knobs.front();
        Series s{hiderName(other), {}, 0, false};
        for (double v : samples.ladder) {
            AccuracyOverrides o;
            o.hider = hiderName(other);
            setKnob(o, samples.name, v);
            s.steps.push_back(setting(s.name, o));
        }
        series_.push_back(s);
    }

    // Renders the reference, or reads the one given.
    void reference() {
        const std::string &kind = request_.reference;
        AccuracyOverrides o;
        if (kind == "raytrace") {
            o.hider = "raytrace";
            o.pixelSamples = ReferenceSamples;
            if (scene_.options.pixelVariance > 0) o.pixelVariance = 0;
        } else if (kind == "reyes") {
            o.hider = "hidden";
            for (const Knob &k : report_.knobs)
                if (!k.reyesOnly || primary_ == HiderKind::Hidden)
                    setKnob(o, k.name, k.ladder.back());
            if (o.pixelSamples > 0) o.pixelSamples *= 2;
        }
        if (kind == "raytrace" || kind == "reyes") {
            report_.reference = setting("reference", o);
            report_.referenceImage = image("reference");
            if (request_.progress)
                std::fprintf(stderr, "penumbra accuracy: reference (%s)...\n", kind.c_str());
            // Another seed: a setting's samples must not be the reference's own (with the Sobol
            // sampler fewer samples are a prefix of more), or its error reads low.
            auto [seconds, samples] = render(o, report_.referenceImage, referenceSeed(request_));
            report_.reference.seconds = seconds, report_.reference.samples = samples;
            report_.referenceRendered = true;
            spent_ += seconds;
            if (request_.progress)
                std::fprintf(stderr, "penumbra accuracy: reference: %s s\n",
                             number(seconds).c_str());
        } else {
            report_.referenceImage = kind;
        }
        std::string error;
        if (!readCompareImage(report_.referenceImage, &referencePixels_, &error))
            throw std::runtime_error("reference " + report_.referenceImage + ": " + error);
    }

    std::string image(const std::string &name) const {
        return (std::filesystem::path(request_.workDir) / (name + ".exr")).string();
    }

    std::pair<double, uint64_t> render(const AccuracyOverrides &o, const std::string &file,
                                       uint64_t seed) {
        Scene s = withAccuracy(scene_, o);
        // Only the first display, into the sweep's folder: the others would write each time.
        if (s.options.displays.empty()) {
            DisplaySpec d;
            d.name = file, d.type = "file", d.mode = "rgba";
            s.options.displays.push_back(d);
        }
        s.options.displays.resize(1);
        RenderSettings settings;
        settings.threads = request_.threads;
        settings.seed = seed;
        settings.summary = false;
        settings.outputOverride = file;
        GeometryCache geometry;
        settings.geometryCache = &geometry;
        FrameResult result = renderFrame(s, settings, diagnostics_);
        return {result.stats.total, result.stats.samples};
    }

    // The time the next step of `s` will take: twice its last (ladders about double the work),
    // or the base's.
    double predicted(const Series &s, size_t step) const {
        double base = report_.settings.front().seconds;
        if (s.lastSeconds < 0) return step >= s.firstDearer ? 2 * base : base;
        return step >= s.firstDearer ? 2 * s.lastSeconds : s.lastSeconds;
    }

    double baseError() const { return metricOf(report_.settings.front(), request_.metric); }

    void measure(AccuracyResult r, double predictedSeconds = 0) {
        ++done_;
        if (request_.budgetSeconds > 0 && !report_.settings.empty() &&
            spent_ + predictedSeconds > request_.budgetSeconds) {
            r.skipped = "budget: would take about " + number(predictedSeconds) + " s with " +
                        number(std::max(0.0, request_.budgetSeconds - spent_)) + " s left";
            report_.settings.push_back(r);
            return;
        }
        std::string file = image("setting" + std::to_string(report_.settings.size()));
        auto [seconds, samples] = render(r.overrides, file, request_.seed);
        r.seconds = seconds, r.samples = samples;
        spent_ += seconds;
        CompareImage test;
        std::string error;
        if (!readCompareImage(file, &test, &error)) throw std::runtime_error(file + ": " + error);
        if (test.width != referencePixels_.width || test.height != referencePixels_.height)
            throw std::runtime_error("the reference " + report_.referenceImage + " is " +
                                     std::to_string(referencePixels_.width) + "x" +
                                     std::to_string(referencePixels_.height) +
                                     " but the frame is " + std::to_string(test.width) + "x" +
                                     std::to_string(test.height));
        CompareMetrics m = compareImages(test, referencePixels_);
        r.rmse = m.rmse, r.flip = m.flip;
        std::filesystem::remove(file);
        report_.settings.push_back(r);
        progress(describe(r));
    }

    std::string describe(const AccuracyResult &r) const {
        std::string s = r.series;
        for (const auto &[name, value] : r.knobs)
            if (name.rfind(r.series, 0) == 0) s += " " + number(value);
        if (r.series == "hidden" || r.series == "raytrace" || r.series == "combined" ||
            r.series == "uniform")
            for (const auto &[name, value] : r.knobs) s += " " + name + "=" + number(value);
        return s + ": " + number(r.seconds) + " s, rmse " + number(r.rmse) + ", flip " +
               number(r.flip);
    }

    void progress(const std::string &what) {
        if (!request_.progress) return;
        std::fprintf(stderr, "penumbra accuracy: [%d/%d] %s\n", done_, total_, what.c_str());
    }

    // Every knob at its knee: the cheapest value within KneeSlack of the least error its
    // series reached (the base counts in every series).
    void combined() {
        AccuracyOverrides o;
        bool changed = false;
        const AccuracyResult &base = report_.settings.front();
        for (const Knob &k : report_.knobs) {
            double least = metricOf(base, request_.metric);
            for (const AccuracyResult &r : report_.settings)
                if (r.series == k.name && r.skipped.empty())
                    least = std::min(least, metricOf(r, request_.metric));
            const AccuracyResult *knee = nullptr;
            for (const AccuracyResult &r : report_.settings) {
                bool candidate = (&r == &base || r.series == k.name) && r.skipped.empty() &&
                                 metricOf(r, request_.metric) <= KneeSlack * least;
                if (candidate && (!knee || r.seconds < knee->seconds)) knee = &r;
            }
            if (knee != &base) {
                setKnob(o, k.name, knee->knobs.at(k.name));
                changed = true;
            }
        }
        if (!changed) return;
        AccuracyResult c = setting("combined", o);
        for (const AccuracyResult &r : report_.settings)
            if (r.overrides == c.overrides) return;  // one knob alone: measured already
        ++total_;
        measure(c, report_.settings.front().seconds * 2);
    }

    AccuracyReport finish() {
        report_.pareto = paretoFront(report_.settings, request_.metric);
        // The front of the scene's own hider alone: which of its knobs pays.
        std::vector<AccuracyResult> own = report_.settings;
        for (AccuracyResult &r : own)
            if (r.hider != report_.hider) r.skipped = "other hider";
        report_.paretoOwnHider = paretoFront(own, request_.metric);
        if (request_.target >= 0) {
            report_.chosen =
                cheapestMeeting(report_.settings, report_.pareto, request_.metric, request_.target);
            if (report_.chosen < 0 && !report_.pareto.empty()) {
                report_.closest = report_.pareto.front();
                for (int i : report_.pareto)
                    if (metricOf(report_.settings[i], request_.metric) <
                        metricOf(report_.settings[report_.closest], request_.metric))
                        report_.closest = i;
            }
        }
        report_.budgetSpent = spent_;
        return report_;
    }

    const Scene &scene_;
    const AccuracyRequest &request_;
    Diagnostics &diagnostics_;
    HiderKind primary_ = HiderKind::Hidden;
    AccuracyReport report_;
    CompareImage referencePixels_;
    AccuracyResult base_;
    std::vector<Series> series_;
    int done_ = 0, total_ = 0;
    double spent_ = 0;
};

std::string resultJson(const AccuracyResult &r, int index) {
    std::string o = "{";
    if (index >= 0) o += "\"index\": " + std::to_string(index) + ", ";
    o += "\"series\": " + quoted(r.series) + ", \"knobs\": {";
    bool first = true;
    for (const auto &[name, value] : r.knobs) {
        o += (first ? "" : ", ") + quoted(name) + ": " + number(value);
        first = false;
    }
    o += std::string(first ? "" : ", ") + "\"hider\": " + quoted(r.hider) + "}";
    if (!r.skipped.empty()) return o + ", \"skipped\": " + quoted(r.skipped) + "}";
    return o + ", \"time_s\": " + number(r.seconds) + ", \"rmse\": " + number(r.rmse) +
           ", \"flip\": " + number(r.flip) + ", \"samples\": " + std::to_string(r.samples) + "}";
}

}  // namespace

uint64_t referenceSeed(const AccuracyRequest &request) { return request.seed + 1; }

double metricOf(const AccuracyResult &r, AccuracyMetric m) {
    return m == AccuracyMetric::Flip ? r.flip : r.rmse;
}

std::vector<int> paretoFront(const std::vector<AccuracyResult> &settings, AccuracyMetric m) {
    std::vector<int> order;
    for (int i = 0; i < int(settings.size()); ++i)
        if (settings[i].skipped.empty()) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        if (settings[a].seconds != settings[b].seconds)
            return settings[a].seconds < settings[b].seconds;
        return metricOf(settings[a], m) < metricOf(settings[b], m);
    });
    // By time, each kept setting is more accurate than every cheaper one.
    std::vector<int> front;
    for (int i : order)
        if (front.empty() || metricOf(settings[i], m) < metricOf(settings[front.back()], m))
            front.push_back(i);
    return front;
}

int cheapestMeeting(const std::vector<AccuracyResult> &settings, const std::vector<int> &front,
                    AccuracyMetric m, double target) {
    for (int i : front)
        if (metricOf(settings[i], m) <= target) return i;
    return -1;
}

AccuracyReport sweepAccuracy(const Scene &scene, const AccuracyRequest &request,
                             Diagnostics &diagnostics) {
    return Sweep(scene, request, diagnostics).run();
}

std::string accuracyJson(const AccuracyReport &report, const AccuracyRequest &request,
                         const std::string &sceneFile) {
    const char *metric = request.metric == AccuracyMetric::Flip ? "flip" : "rmse";
    std::string o = "{\"scene\": " + quoted(sceneFile) + ", \"hider\": " + quoted(report.hider) +
                    ", \"metric\": \"" + metric + "\", \"knobs\": [";
    for (size_t k = 0; k < report.knobs.size(); ++k) {
        const Knob &knob = report.knobs[k];
        o += std::string(k ? ", " : "") + "{\"name\": " + quoted(knob.name) +
             ", \"base\": " + number(knob.base) + ", \"ladder\": [";
        for (size_t i = 0; i < knob.ladder.size(); ++i)
            o += (i ? ", " : "") + number(knob.ladder[i]);
        o += "]}";
    }
    o += "], \"reference\": {\"kind\": " +
         quoted(report.referenceRendered ? request.reference : "image");
    if (!report.referenceRendered) o += ", \"image\": " + quoted(report.referenceImage);
    if (report.referenceRendered)
        o += ", \"setting\": " + resultJson(report.reference, -1) +
             ", \"time_s\": " + number(report.reference.seconds);
    o += "}, \"settings\": [";
    for (size_t i = 0; i < report.settings.size(); ++i)
        o += (i ? ", " : "") + resultJson(report.settings[i], int(i));
    o += "], \"pareto\": [";
    for (size_t i = 0; i < report.pareto.size(); ++i)
        o += (i ? ", " : "") + resultJson(report.settings[report.pareto[i]], report.pareto[i]);
    o += "], \"pareto_" + report.hider + "\": [";
    for (size_t i = 0; i < report.paretoOwnHider.size(); ++i)
        o += (i ? ", " : "") + std::to_string(report.paretoOwnHider[i]);
    o += "], \"target\": ";
    if (request.target >= 0)
        o += std::string("{\"metric\": \"") + metric + "\", \"value\": " + number(request.target) +
             ", \"met\": " + (report.chosen >= 0 ? "true" : "false") + "}";
    else
        o += "null";
    o += ", \"chosen\": " +
         (report.chosen >= 0 ? resultJson(report.settings[report.chosen], report.chosen) : "null");
    if (report.closest >= 0)
        o += ", \"closest\": " + resultJson(report.settings[report.closest], report.closest);
    o += ", \"budget_s\": " + (request.budgetSeconds > 0 ? number(request.budgetSeconds) : "null") +
         ", \"spent_s\": " + number(report.budgetSpent) + "}\n";
    return o;
}

}  // namespace penumbra
