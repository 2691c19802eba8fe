// The penumbra command: exit codes, FILE:LINE errors, no partial images, options.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct Run {
    int status;
    std::string err;
};

fs::path scratch() {
    fs::path d = fs::temp_directory_path() / ("penumbra-cli-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

Run run(const std::string &args, const std::string &rib = "") {
    fs::path dir = scratch();
    if (!rib.empty()) std::ofstream(dir / "in.rib") << rib;
    std::string cmd =
        "cd " + dir.string() + " && " + PENUMBRA_BINARY + " " + args + " 2> err.txt > /dev/null";
    int status = std::system(cmd.c_str());
    std::ifstream e(dir / "err.txt");
    std::stringstream s;
    s << e.rdbuf();
    return {WEXITSTATUS(status), s.str()};
}

const std::string good =
    "Format 32 24 1\nDisplay \"out.tif\" \"file\" \"rgba\"\nProjection \"perspective\"\n"
    "Translate 0 0 3\nWorldBegin\nSphere 1 -1 1 360\nWorldEnd\n";

}  // namespace

TEST_CASE("a good file renders with exit 0 and writes its display") {
    fs::remove(scratch() / "out.tif");
    Run r = run("--quiet in.rib", good);
    CHECK(r.status == 0);
    CHECK(fs::exists(scratch() / "out.tif"));
    Run o = run("--quiet -o other.png --stats stats.json in.rib", good);
    CHECK(o.status == 0);
    CHECK(fs::exists(scratch() / "other.png"));
    std::ifstream s(scratch() / "stats.json");
    std::string json((std::istreambuf_iterator<char>(s)), {});
    CHECK(json.find("\"sample_tests\"") != std::string::npos);
    CHECK(json.find("\"memory_peak_bytes\"") != std::string::npos);
}

TEST_CASE("bad input: exit 1, a FILE:LINE error, and no image left behind") {
    const std::pair<std::string, std::string> cases[] = {
        {"WorldBegin\n\"unterminated", "in.rib:8: error"},
        {"WorldBegin\nColor [1 0 0\nWorldEnd", "in.rib:8: error"},
        {"WorldBegin\nSphere 1 -1 1 nan\nWorldEnd", "in.rib:8: error"},
        {"WorldBegin\nPolygon \"P\" [0 0 0 1 0 0 0 1 0] \"Cs\" [1 0 0 1 0 0]\nWorldEnd",
         "in.rib:8: error"},
        {"WorldBegin\nAttributeBegin\nWorldEnd", "in.rib:9: error"},
        {"WorldBegin\nReadArchive \"missing.rib\"\nWorldEnd", "in.rib:8: error"},
        {"WorldBegin\nSurface \"plastic\" \"Kd\"\nWorldEnd", "in.rib:8: error"},
        {"WorldBegin\n\x01\x02\x03\nWorldEnd", "in.rib:8: error"},
        {"Format -4 10 1\nWorldBegin\nWorldEnd", "in.rib:7: error"},
    };
    for (const auto &[tail, expect] : cases) {
        INFO(tail);
        fs::remove(scratch() / "out.tif");
        // The broken request follows a complete frame: that frame must not be written either.
        std::string rib = good.substr(0, good.find("WorldBegin")) + "WorldBegin\nWorldEnd\n" + tail;
        Run r = run("in.rib", rib);
        CHECK(r.status == 1);
        CHECK(r.err.find(expect) != std::string::npos);
        CHECK_FALSE(fs::exists(scratch() / "out.tif"));
    }
}

TEST_CASE("bad usage exits 2") {
    CHECK(run("").status == 2);
    CHECK(run("--threads zero in.rib", good).status == 2);
    CHECK(run("--frobnicate in.rib", good).status == 2);
    CHECK(run("--help").status == 0);
}

TEST_CASE("a sequence reuses a light's automatic map and --stats says so per light") {
    std::string frame =
        "FrameBegin 1\nFormat 32 24 1\nDisplay \"seq.tif\" \"file\" \"rgba\"\n"
        "Projection \"perspective\"\nTranslate 0 0 4\nWorldBegin\n"
        "Attribute \"light\" \"shadows\" [\"on\"] \"shadowmapsize\" [64]\n"
        "LightSource \"spotlight\" 1 \"from\" [0 3 -1] \"to\" [0 0 0]\n"
        "Polygon \"P\" [-2 -1 -2  2 -1 -2  2 -1 2  -2 -1 2]\nSphere 0.5 -0.5 0.5 360\n"
        "WorldEnd\nFrameEnd\n";
    Run r = run("--quiet --stats seq.json in.rib", frame + frame);
    REQUIRE(r.status == 0);
    std::ifstream s(scratch() / "seq.json");
    std::string json((std::istreambuf_iterator<char>(s)), {});
    size_t second = json.find("{\"frame\"", json.find("{\"frame\"") + 1);
    REQUIRE(second != std::string::npos);
    CHECK(json.find("\"name\": \"spotlight\", \"maps\": 1, \"maps_reused\": 0") < second);
    CHECK(json.find("\"name\": \"spotlight\", \"maps\": 0, \"maps_reused\": 1", second) !=
          std::string::npos);
    // A count of maps out of range is a FILE:LINE error.
    Run bad =
        run("--quiet in.rib", "WorldBegin\nAttribute \"light\" \"shadowmapcount\" [0]\nWorldEnd\n");
    CHECK(bad.status == 1);
    CHECK(bad.err.find("in.rib:2: error") != std::string::npos);
}
