// penumbra accuracy and Option "accuracy": the knobs a scene uses, the overrides they set, the
// Pareto front and the choice, and the command end to end (JSON, plot, tuned RIB, bad input).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <OpenImageIO/imagebuf.h>

#include "renderer/accuracy/knobs.h"
#include "renderer/accuracy/sweep.h"
#include "renderer/compare/metrics.h"
#include "renderer/render/procedurals.h"
#include "renderer/scene/accuracy.h"
#include "tests/helpers.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

std::set<std::string> knobNames(const std::string &rib, HiderKind hider = HiderKind::Hidden) {
    auto scenes = test::parseScenes(rib);
    std::set<std::string> names;
    for (const Knob &k : sceneKnobs(*scenes.at(0), hider)) names.insert(k.name);
    return names;
}

const std::string camera =
    "Format 48 36 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n";

// A defocused sphere lit by a distant light: pixel samples, shading rate and focusfactor.
const std::string defocused =
    "Format 48 36 1\nPixelSamples 2 2\nDisplay \"small.exr\" \"openexr\" \"rgba\"\n"
    "Projection \"perspective\" \"fov\" 40\nDepthOfField 2.8 0.1 2\nTranslate 0 0 4\n"
    "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [0 1 -1] \"to\" [0 0 0]\n"
    "Surface \"matte\"\nSphere 1 -1 1 360\nWorldEnd\n";

using Run = test::CommandRun;

Run run(const std::string &args, const fs::path &dir) { return test::runPenumbra(args, dir); }

std::string slurp(const std::string &path) { return test::readText(path); }

AccuracyResult result(double seconds, double rmse) {
    AccuracyResult r;
    r.seconds = seconds, r.rmse = rmse, r.flip = rmse;
    return r;
}

}  // namespace

TEST_CASE("Option accuracy overrides the RIB's settings in the frame, its procedurals included") {
    auto scenes = test::parseScenes(
        "Option \"accuracy\" \"int pixelsamples\" [3] \"float shadingratescale\" [0.5] "
        "\"float lightsamplesscale\" [2] \"float glosssamplesscale\" [0.5] "
        "\"float motionfactor\" [0] \"float shadowmapsizescale\" [2]\n" +
        camera +
        "FrameBegin 1\nPixelSamples 8 8\nWorldBegin\nShadingRate 4\n"
        "Attribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [256]\n"
        "LightSource \"spotlight\" 1 \"samples\" [8]\n"
        "AttributeBegin\nAreaLightSource \"arealight\" 2\nSphere 0.1 -0.1 0.1 360\nAttributeEnd\n"
        "GeometricApproximation \"motionfactor\" 3\n"
        "Surface \"glossy\" \"samples\" [16]\nSphere 1 -1 1 360\nWorldEnd\nFrameEnd\n");
    const Scene &s = *scenes.at(0);
    CHECK(s.options.pixelSamplesX == 3);
    CHECK(s.options.pixelSamplesY == 3);
    REQUIRE(s.lights.size() == 2);
    CHECK(s.lights[0].params.getCount("samples", 0) == 16);
    CHECK(s.lights[0].mapSize == 512);
    CHECK(s.lights[1].params.getCount("samples", 0) == 32);  // the default 16, doubled
    // A scale left at 1 leaves the size as given, however small.
    auto small = test::parseScenes("Option \"accuracy\" \"int pixelsamples\" [3]\n" + camera +
                                   "WorldBegin\nAttribute \"light\" \"shadows\" [\"on\"] "
                                   "\"shadowmapsize\" [8]\nLightSource \"spotlight\" 1\n"
                                   "Sphere 1 -1 1 360\nWorldEnd\n");
    CHECK(small.at(0)->lights.at(0).mapSize == 8);
    const Attributes &a = *s.primitives.back().attributes;
    CHECK(a.shadingRate == Approx(2));
    CHECK(a.motionFactor == 0);
    CHECK(a.surfaceName == "glossy");
    CHECK(a.surfaceParams.getCount("samples", 0) == 8);
    CHECK(a.surface);
    // A procedural's primitives take the option too when they are read.
    test::Scratch dir("accuracy-procedural");
    std::ofstream(dir.path("inner.rib")) << "ShadingRate 4\nSphere 1 -1 1 360\n";
    auto withProcedural =
        test::parseScenes("Option \"accuracy\" \"float shadingratescale\" [0.25]\n" + camera +
                          "Translate 0 0 4\nWorldBegin\nProcedural \"DelayedReadArchive\" [\"" +
                          dir.path("inner.rib") + "\"] [-1 1 -1 1 -1 1]\nWorldEnd\n");
    Diagnostics quiet;
    ProceduralCounts counts;
    Scene read = withVisibleProcedurals(*withProcedural.at(0), HiderKind::Hidden, quiet, &counts);
    REQUIRE(read.primitives.size() == 1);
    CHECK(read.primitives[0].attributes->shadingRate == Approx(1));
}

TEST_CASE("Option accuracy: bad values are FILE:LINE errors, and its RIB reads back as it was") {
    CHECK(test::parseErrorAt("Option \"accuracy\" \"float shadingratescale\" [0]") == "test.rib:1");
    CHECK(test::parseErrorAt("\nOption \"accuracy\" \"int pixelsamples\" [2.5]") == "test.rib:2");
    CHECK(test::parseErrorAt("Option \"accuracy\" \"string hider\" [\"scanline\"]") ==
          "test.rib:1");
    CHECK(test::parseErrorAt("Option \"accuracy\" \"float motionfactor\" [-1]") == "test.rib:1");
    AccuracyOverrides o;
    o.pixelSamples = 5, o.pixelVariance = 0.001f, o.shadingRateScale = 0.25f;
    o.motionFactor = 2, o.focusFactor = 0, o.lightSamplesScale = 4, o.shadowMapSizeScale = 0.5f;
    o.shadowMapCountScale = 2, o.glossSamplesScale = 0.5f, o.reflectionMapSizeScale = 2;
    o.hider = "raytrace";
    std::string rib = accuracyOptionRib(o);
    auto scenes = test::parseScenes(rib + "WorldBegin\nWorldEnd\n");
    CHECK(scenes.at(0)->options.accuracy == o);
    CHECK(accuracyOptionRib(AccuracyOverrides{}).empty());
}

TEST_CASE("withAccuracy adds to a scene's own Option accuracy: scales multiply, values replace") {
    auto scenes = test::parseScenes(
        "Option \"accuracy\" \"float shadingratescale\" [0.5] "
        "\"int pixelsamples\" [3]\n" +
        camera + "WorldBegin\nSphere 1 -1 1 360\nWorldEnd\n");
    AccuracyOverrides more;
    more.shadingRateScale = 0.5f, more.pixelSamples = 6;
    Scene s = withAccuracy(*scenes.at(0), more);
    CHECK(s.primitives[0].attributes->shadingRate == Approx(0.25));
    CHECK(s.options.pixelSamplesX == 6);
    CHECK(s.options.accuracy.shadingRateScale == Approx(0.25));
    CHECK(s.options.accuracy.pixelSamples == 6);
    CHECK(scenes[0]->primitives[0].attributes->shadingRate == Approx(0.5));  // left as it was
}

TEST_CASE("a scene's knobs are those it uses, and only those") {
    const std::string still = camera +
                              "Translate 0 0 4\nWorldBegin\nLightSource \"distantlight\" "
                              "1\nSurface \"matte\"\nSphere 1 -1 1 360\nWorldEnd\n";
    CHECK(knobNames(still) == std::set<std::string>{"pixelsamples", "shadingrate_scale"});
    // The ray tracer does not dice: only the samples.
    CHECK(knobNames(still, HiderKind::RayTrace) == std::set<std::string>{"pixelsamples"});
    // An open shutter on a still scene has nothing to blur.
    CHECK(knobNames("Shutter 0 1\n" + still) ==
          std::set<std::string>{"pixelsamples", "shadingrate_scale"});
    CHECK(knobNames("PixelVariance 0.001\n" + still) ==
          std::set<std::string>{"pixelvariance", "pixelsamples", "shadingrate_scale"});
    const std::string busy =
        camera +
        "Shutter 0 1\nDepthOfField 4 0.1 3\nTranslate 0 0 4\nWorldBegin\n"
        "Attribute \"light\" \"shadows\" [\"on\"]\nLightSource \"spotlight\" 1 \"from\" [0 3 0]\n"
        "AttributeBegin\nAreaLightSource \"arealight\" 2\nTranslate 0 2 0\n"
        "Sphere 0.2 -0.2 0.2 360\nAttributeEnd\n"
        "Attribute \"reflection\" \"map\" [\"env\"]\nSurface \"glossy\" \"envname\" [\"env\"]\n"
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.5 0 0\nMotionEnd\n"
        "Sphere 1 -1 1 360\nWorldEnd\n";
    CHECK(knobNames(busy) ==
          std::set<std::string>{"pixelsamples", "shadingrate_scale", "motionfactor", "focusfactor",
                                "lightsamples_scale", "shadowmapsize_scale", "shadowmapcount_scale",
                                "glosssamples_scale", "reflectionmapsize_scale"});
    CHECK(knobNames(busy, HiderKind::RayTrace) ==
          std::set<std::string>{"pixelsamples", "lightsamples_scale", "glosssamples_scale"});
    // Every ladder holds the scene's own value, cheapest first.
    std::string three = busy;
    three.replace(three.find("PixelSamples 2 2"), 16, "PixelSamples 3 3");
    auto scenes = test::parseScenes(three);
    for (const Knob &k : sceneKnobs(*scenes.at(0), HiderKind::Hidden)) {
        INFO(k.name);
        CHECK(std::count(k.ladder.begin(), k.ladder.end(), k.base) == 1);
        if (k.name == "pixelsamples") CHECK(k.ladder == std::vector<double>{1, 2, 3, 4, 8});
        if (k.name == "motionfactor") CHECK(k.ladder.back() == 0);
        AccuracyOverrides o;
        setKnob(o, k.name, k.ladder.front());
        CHECK(knobValues({k}, o).at(k.name) == k.ladder.front());
    }
    AccuracyOverrides o;
    CHECK_THROWS(setKnob(o, "sharpness", 1));
}

TEST_CASE("the Pareto front keeps what no other setting beats in time and error") {
    std::vector<AccuracyResult> s = {result(1, 0.1),   result(2, 0.05), result(3, 0.08),
                                     result(0.5, 0.2), result(4, 0.01), result(4, 0.02)};
    s.push_back(result(0.1, 0.0001));
    s.back().skipped = "budget";  // never rendered: not on the front
    std::vector<int> front = paretoFront(s, AccuracyMetric::Rmse);
    CHECK(front == std::vector<int>{3, 0, 1, 4});
    CHECK(cheapestMeeting(s, front, AccuracyMetric::Rmse, 0.06) == 1);
    CHECK(cheapestMeeting(s, front, AccuracyMetric::Rmse, 0.1) == 0);
    CHECK(cheapestMeeting(s, front, AccuracyMetric::Rmse, 0.001) == -1);
}

TEST_CASE(
    "penumbra accuracy: the scene's knobs in the JSON, the plot, and a tuned RIB that "
    "meets the target") {
    test::Scratch dir("accuracy-cli");
    std::ofstream(dir.path("small.rib")) << defocused;
    Run r =
        run("accuracy small.rib --json report.json --plot plot.png --target-rmse 0.01 "
            "--write-tuned tuned.rib --threads 2",
            dir.dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
    std::string json = slurp(dir.path("report.json"));
    for (const char *used : {"\"pixelsamples\"", "\"shadingrate_scale\"", "\"focusfactor\"",
                             "\"hider\": \"raytrace\"", "\"pareto\"", "\"chosen\": {"})
        CHECK(json.find(used) != std::string::npos);
    for (const char *unused : {"motionfactor", "lightsamples", "shadowmap", "glosssamples",
                               "reflectionmap", "pixelvariance"})
        CHECK(json.find(unused) == std::string::npos);
    // The progress names every render.
    CHECK(r.err.find("[1/") != std::string::npos);
    OIIO::ImageBuf plot(dir.path("plot.png"));
    REQUIRE(plot.init_spec(dir.path("plot.png"), 0, 0));
    CHECK(plot.spec().width > 200);
    // The tuned RIB, rendered, meets the target against the same reference the sweep used (its
    // seed is the sweep's plus one).
    std::ofstream(dir.path("reference.rib"))
        << "Option \"accuracy\" \"int pixelsamples\" [16] \"string hider\" [\"raytrace\"]\n"
        << defocused;
    REQUIRE(run("--quiet --seed 1 -o reference.exr reference.rib", dir.dir).status == 0);
    std::string tuned = slurp(dir.path("tuned.rib"));
    CHECK(tuned.find("Option \"accuracy\"") < tuned.find("WorldBegin"));
    REQUIRE(run("--quiet -o tuned.exr tuned.rib", dir.dir).status == 0);
    CompareImage a, b;
    std::string error;
    REQUIRE(readCompareImage(dir.path("tuned.exr"), &a, &error));
    REQUIRE(readCompareImage(dir.path("reference.exr"), &b, &error));
    CHECK(compareImages(a, b).rmse <= 0.01);
    // The same reference given as an image gives the same choice.
    Run given =
        run("accuracy small.rib --reference reference.exr --target-rmse 0.01 --quiet "
            "--json given.json",
            dir.dir);
    CHECK(given.status == 0);
    CHECK(slurp(dir.path("given.json")).find("\"kind\": \"image\"") != std::string::npos);
}

TEST_CASE("penumbra accuracy: an unmet target, a budget, one hider, and bad input") {
    test::Scratch dir("accuracy-bad");
    std::ofstream(dir.path("small.rib")) << defocused;
    Run unmet = run("accuracy small.rib --target-rmse 0 --quiet", dir.dir);
    CHECK(unmet.status == 1);
    CHECK(unmet.err.find("the closest has rmse") != std::string::npos);
    // A budget smaller than one render: the scene as it is, every other setting skipped.
    Run budget = run("accuracy small.rib --budget 0.000001 --json b.json --quiet", dir.dir);
    CHECK(budget.status == 0);
    std::string json = slurp(dir.path("b.json"));
    CHECK(json.find("\"series\": \"base\", \"knobs\"") != std::string::npos);
    CHECK(json.find("\"skipped\": \"budget") != std::string::npos);
    CHECK(json.find("\"time_s\"", json.find("\"settings\"")) != std::string::npos);
    // --hider sweeps one hider only.
    Run one = run("accuracy small.rib --hider hidden --json h.json --quiet", dir.dir);
    CHECK(one.status == 0);
    std::string hidden = slurp(dir.path("h.json"));
    CHECK(hidden.find("\"hider\": \"hidden\"") != std::string::npos);
    CHECK(hidden.find("\"hider\": \"raytrace\"", hidden.find("\"settings\"")) == std::string::npos);
    CHECK(run("accuracy small.rib --hider scanline", dir.dir).status == 2);
    std::ofstream(dir.path("empty.rib")) << camera << "WorldBegin\nWorldEnd\n";
    Run empty = run("accuracy empty.rib", dir.dir);
    CHECK(empty.status == 1);
    CHECK(empty.err.find("no knob") != std::string::npos);
    std::ofstream(dir.path("broken.rib")) << camera << "WorldBegin\nSphere 1 -1\nWorldEnd\n";
    Run broken = run("accuracy broken.rib", dir.dir);
    CHECK(broken.status == 1);
    CHECK(broken.err.find("broken.rib:5") != std::string::npos);
    test::writeConstantImage(dir.path("tiny.exr"), 4, 4, 0.5f);
    Run size = run("accuracy small.rib --reference tiny.exr --quiet", dir.dir);
    CHECK(size.status == 1);
    CHECK(size.err.find("4x4") != std::string::npos);
    CHECK(run("accuracy small.rib --reference missing.exr", dir.dir).status == 2);
    CHECK(run("accuracy small.rib --write-tuned t.rib", dir.dir).status == 2);
    CHECK(run("accuracy small.rib --target-rmse 0.1 --target-flip 0.1", dir.dir).status == 2);
    CHECK(run("accuracy small.rib --budget -1", dir.dir).status == 2);
    CHECK(run("accuracy", dir.dir).status == 2);
    CHECK(run("accuracy small.rib --frame 7", dir.dir).status == 1);
}

TEST_CASE("the reference takes another seed: the sweep's own 16x16 ray-traced render is not it") {
    test::Scratch dir("accuracy-seed");
    std::string rib = defocused;
    rib.replace(rib.find("PixelSamples 2 2"), 16,
                "PixelSamples 2 2\nPixelVariance 0.001\nHider \"raytrace\" \"string sampler\" "
                "\"sobol\"");
    std::ofstream(dir.path("adaptive.rib")) << rib;
    Run r = run("accuracy adaptive.rib --hider raytrace --json a.json --quiet", dir.dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
    std::string json = slurp(dir.path("a.json"));
    // The uniform series climbs to the reference's own 16x16 samples.
    size_t at = json.find("\"pixelsamples\": 16, \"pixelvariance\": 0, \"hider\": \"raytrace\"",
                          json.find("\"settings\""));
    REQUIRE(at != std::string::npos);
    size_t rmse = json.find("\"rmse\": ", at);
    REQUIRE(rmse != std::string::npos);
    double value = std::stod(json.substr(rmse + 8));
    CHECK(value > 1e-4);
}
