// Procedural "DelayedReadArchive" and "RunProgram": read only when a view can see their bound,
// in the state they were met in; missing, failing or hanging ones are FILE:LINE errors.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <sys/stat.h>
#include <filesystem>
#include <fstream>

#include "helpers.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

// One directory for the process (ctest runs each case in its own), removed at exit.
fs::path scratch() {
    static const penumbra::test::Scratch d("procedurals");
    return d.dir;
}

std::string write(const std::string &name, const std::string &text, bool executable = false) {
    fs::path p = scratch() / name;
    std::ofstream(p) << text;
    if (executable) chmod(p.c_str(), 0755);
    return p.string();
}

const std::string header =
    "Format 64 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 40\n"
    "Translate 0 0 8\n";

FrameResult render(const std::string &rib) { return test::renderRib(header + rib); }

}  // namespace

TEST_CASE("a delayed archive is read when the camera can see its bound, never when not") {
    std::string ball = write("ball.rib", "Sphere 1 -1 1 360\n");
    std::string missing = (scratch() / "never-there.rib").string();
    FrameResult r = render("WorldBegin\nColor [1 0 0]\nProcedural \"DelayedReadArchive\" [\"" +
                           ball + "\"] [-1 1 -1 1 -1 1]\nProcedural \"DelayedReadArchive\" [\"" +
                           missing + "\"] [100 101 -1 1 -1 1]\nWorldEnd\n");
    CHECK(r.stats.proceduralsRead == 1);
    CHECK(r.stats.proceduralsUnread == 1);
    CHECK(r.stats.grids > 0);
    // The archive's sphere takes the attributes of the Procedural's place: red.
    const float *centre = r.film->pixel(32, 24);
    CHECK(centre[3] == Approx(1));
    CHECK(centre[0] > 4 * centre[1]);
    // Behind the camera is not seen either.
    FrameResult behind = render("WorldBegin\nProcedural \"DelayedReadArchive\" [\"" + missing +
                                "\"] [-1 1 -1 1 -20 -10]\nWorldEnd\n");
    CHECK(behind.stats.proceduralsUnread == 1);
}

TEST_CASE("when shadows, reflections or rays may look anywhere, every procedural is read") {
    std::string ball = write("ball2.rib", "Sphere 1 -1 1 360\n");
    const std::string both = "Procedural \"DelayedReadArchive\" [\"" + ball +
                             "\"] [-1 1 -1 1 -1 1]\nProcedural \"DelayedReadArchive\" [\"" + ball +
                             "\"] [100 101 -1 1 -1 1]\n";
    CHECK(render("WorldBegin\n" + both + "WorldEnd\n").stats.proceduralsRead == 1);
    FrameResult shadowed = render(
        "WorldBegin\nAttribute \"light\" \"shadows\" [\"on\"]\n"
        "LightSource \"spotlight\" 1 \"from\" [0 5 0] \"to\" [0 0 0]\n" +
        both + "WorldEnd\n");
    CHECK(shadowed.stats.proceduralsRead == 2);
    FrameResult traced = render("Hider \"raytrace\"\nWorldBegin\n" + both + "WorldEnd\n");
    CHECK(traced.stats.proceduralsRead == 2);
}

TEST_CASE("procedurals nest, and their RIB must stay inside the world") {
    std::string inner = write("inner.rib", "Sphere 0.5 -0.5 0.5 360\n");
    std::string outer =
        write("outer.rib", "Translate 0.5 0 0\nProcedural \"DelayedReadArchive\" [\"" + inner +
                               "\"] [-1 1 -1 1 -1 1]\n");
    FrameResult r = render("WorldBegin\nProcedural \"DelayedReadArchive\" [\"" + outer +
                           "\"] [-2 2 -2 2 -2 2]\nWorldEnd\n");
    CHECK(r.stats.proceduralsRead == 2);
    CHECK(r.stats.grids > 0);
    std::string bad = write("bad.rib", "WorldEnd\n");
    CHECK_THROWS_WITH(render("WorldBegin\nProcedural \"DelayedReadArchive\" [\"" + bad +
                             "\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"),
                      Catch::Contains("WorldEnd inside a procedural's RIB"));
    std::string open = write("open.rib", "AttributeBegin\nSphere 1 -1 1 360\n");
    CHECK_THROWS_WITH(render("WorldBegin\nProcedural \"DelayedReadArchive\" [\"" + open +
                             "\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"),
                      Catch::Contains("leaves a block open"));
}

TEST_CASE("a missing delayed archive is an error when first needed, naming it") {
    std::string missing = (scratch() / "gone.rib").string();
    try {
        render("WorldBegin\n\nProcedural \"DelayedReadArchive\" [\"" + missing +
               "\"] [-1 1 -1 1 -1 1]\nWorldEnd\n");
        FAIL("no error");
    } catch (const RibError &e) {
        CHECK(e.where().line == 7);
        CHECK(e.message().find("DelayedReadArchive: cannot find \"" + missing) !=
              std::string::npos);
    }
}

TEST_CASE("RunProgram answers a request with RIB ended by 0377") {
    // It reads "detail data" (refusing a detail that is not the bound's raster area, over
    // 0), puts a sphere at x = data and stays, as helper programs do, until killed.
    std::string program =
        write("gen.sh",
              "#!/bin/sh\nread detail data\n"
              "awk \"BEGIN { exit !($detail > 1 && $detail < 3072) }\" || exit 1\n"
              "echo \"Translate $data 0 0\"\n"
              "echo \"Sphere 0.5 -0.5 0.5 360\"\nprintf '\\377'\nsleep 5\n",
              true);
    FrameResult r = render("WorldBegin\nProcedural \"RunProgram\" [\"" + program +
                           "\" \"1.5\"] [1 2 -1 1 -1 1]\nWorldEnd\n");
    CHECK(r.stats.proceduralsRead == 1);
    CHECK(r.stats.grids > 0);
    // The sphere is at x = 1.5: right of the centre, none at the centre.
    CHECK(r.film->pixel(32, 24)[3] == 0);
    double right = 0;
    for (int x = 33; x < 64; ++x) right += r.film->pixel(x, 24)[3];
    CHECK(right > 3);
}

TEST_CASE("a RunProgram that fails, is missing or hangs is an error, never a hang") {
    std::string quits = write("quits.sh", "#!/bin/sh\nexit 3\n", true);
    CHECK_THROWS_WITH(render("WorldBegin\nProcedural \"RunProgram\" [\"" + quits +
                             "\" \"\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"),
                      Catch::Contains("exited"));
    CHECK_THROWS_WITH(render("WorldBegin\nProcedural \"RunProgram\" [\"/no/such/program\" \"\"] "
                             "[-1 1 -1 1 -1 1]\nWorldEnd\n"),
                      Catch::Contains("cannot start"));
    std::string hangs = write("hangs.sh", "#!/bin/sh\nsleep 100\n", true);
    CHECK_THROWS_WITH(render("Option \"limits\" \"programtimeout\" [0.5]\nWorldBegin\n"
                             "Procedural \"RunProgram\" [\"" +
                             hangs + "\" \"\"] [-1 1 -1 1 -1 1]\nWorldEnd\n"),
                      Catch::Contains("no answer within 0.5 s; killed"));
}

TEST_CASE("bad Procedural requests are FILE:LINE errors, DynamicLoad warns") {
    auto errorAt = [](const std::string &rib) {
        return test::parseErrorAt("WorldBegin\n" + rib + "\nWorldEnd\n");
    };
    CHECK(errorAt("Procedural \"Teleport\" [\"x\"] [0 1 0 1 0 1]") == "test.rib:2");
    CHECK(errorAt("Procedural \"DelayedReadArchive\" [] [0 1 0 1 0 1]") == "test.rib:2");
    CHECK(errorAt("Procedural \"DelayedReadArchive\" [\"x\"] [1 0 0 1 0 1]") == "test.rib:2");
    CHECK(errorAt("Procedural \"DelayedReadArchive\" [\"x\"] [0 1 0 1]") == "test.rib:2");
    CHECK(errorAt("Procedural \"RunProgram\" [\"x\"] [0 1 0 1 0 1]") == "test.rib:2");
    CHECK(errorAt("MotionBegin [0 1]\nProcedural \"DelayedReadArchive\" [\"x\"] [0 1 0 1 0 1]\n"
                  "MotionEnd") == "test.rib:3");
    std::ostringstream log;
    Diagnostics diag(&log);
    test::parseScenes(
        "WorldBegin\nProcedural \"DynamicLoad\" [\"x.so\" \"\"] [0 1 0 1 0 1]\n"
        "WorldEnd\n",
        &diag);
    CHECK(log.str().find("test.rib:2: warning: Procedural \"DynamicLoad\"") != std::string::npos);
}
