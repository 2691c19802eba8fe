// The penumbra command: exit codes, FILE:LINE errors, no partial images, options.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include "scratch.h"

namespace fs = std::filesystem;

namespace {

struct Run {
    int status;
    std::string err, out;
};

// One directory for the process (ctest runs each case in its own), removed at exit.
fs::path scratch() {
    static const penumbra::test::Scratch d("cli");
    return d.dir;
}

// `env`: NAME=value words set for the command alone.
Run run(const std::string &args, const std::string &rib = "", const std::string &env = "") {
    fs::path dir = scratch();
    if (!rib.empty()) std::ofstream(dir / "in.rib") << rib;
    std::string cmd = "cd " + dir.string() + " && env " + env + " " + PENUMBRA_BINARY + " " + args +
                      " 2> err.txt > out.txt";
    int status = std::system(cmd.c_str());
    auto read = [&](const char *name) {
        std::ifstream f(dir / name);
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
    };
    return {WEXITSTATUS(status), read("err.txt"), read("out.txt")};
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
    // What the command held before its first frame (its libraries): a real count, not 0.
    size_t at = json.find("\"at_start\": ");
    REQUIRE(at != std::string::npos);
    CHECK(std::stoull(json.substr(at + 12)) > (1u << 20));
}

TEST_CASE("the image library plugin loads only for what needs it, and its absence is reported") {
    const std::string missing = "PENUMBRA_IMAGE_PLUGIN=/nonexistent/penumbra_oiio.so";
    auto scene = [](const std::string &display, const std::string &surface) {
        return "Format 32 24 1\n" + display +
               "\nProjection \"perspective\"\nTranslate 0 0 3\nWorldBegin\n" + surface +
               "\nSphere 1 -1 1 360\nWorldEnd\n";
    };
    // OpenEXR, PNG and TIFF are written without it, and the program starts without its
    // libraries.
    for (const char *file : {"plain.exr", "plain.png", "plain.tif"}) {
        INFO(file);
        fs::remove(scratch() / file);
        Run r = run("--stats stats.json in.rib",
                    scene(std::string("Display \"") + file + "\" \"file\" \"rgba\"", ""), missing);
        CHECK(r.status == 0);
        CHECK(r.err.find("image library") == std::string::npos);
        CHECK(fs::exists(scratch() / file));
        std::ifstream s(scratch() / "stats.json");
        std::string json((std::istreambuf_iterator<char>(s)), {});
        size_t at = json.find("\"at_start\": ");
        REQUIRE(at != std::string::npos);
        // OIIO's libraries alone are 125 MB; without them a release build starts at 8 MB and
        // a sanitizer build at about 42 MB (its shadow memory and allocator).
        CHECK(std::stoull(json.substr(at + 12)) < (64u << 20));
        // --resume reads the finished frame's fingerprint without it, and leaves the frame be.
        auto written = fs::last_write_time(scratch() / file);
        Run again =
            run("--resume in.rib",
                scene(std::string("Display \"") + file + "\" \"file\" \"rgba\"", ""), missing);
        CHECK(again.status == 0);
        CHECK(fs::last_write_time(scratch() / file) == written);
    }
    // Nor do shadow maps: a depth map, MakeShadow, and a light that reads the map.
    const std::string shadowed =
        "FrameBegin 1\nFormat 64 64 1\nDisplay \"light.z\" \"zfile\" \"z\"\n"
        "Projection \"perspective\" \"fov\" 70\nRotate -53.1301 1 0 0\nTranslate 0 -4 3\n"
        "WorldBegin\nSurface \"null\"\nPolygon \"P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]\n"
        "Translate 0 1 0\nSphere 0.5 -0.5 0.5 360\nWorldEnd\nFrameEnd\n"
        "MakeShadow \"light.z\" \"light.shad\"\n"
        "FrameBegin 2\nFormat 32 32 1\nDisplay \"lit.exr\" \"openexr\" \"rgba\"\n"
        "Projection \"perspective\" \"fov\" 50\nTranslate 0 0 6\nRotate -45 1 0 0\nWorldBegin\n"
        "LightSource \"shadowspot\" 1 \"from\" [0 4 -3] \"to\" [0 0 0] \"coneangle\" 0.8 "
        "\"shadowname\" \"light.shad\"\nSurface \"matte\"\n"
        "Polygon \"P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]\nTranslate 0 1 0\nSphere 0.5 -0.5 0.5 "
        "360\nWorldEnd\nFrameEnd\n";
    fs::remove(scratch() / "light.shad");
    Run shadow = run("in.rib", shadowed, missing);
    CHECK(shadow.status == 0);
    CHECK(shadow.err.find("warning") == std::string::npos);
    CHECK(fs::exists(scratch() / "light.shad"));
    // A deep image needs it: a FILE:LINE error at the Display, and no file.
    Run deep = run("in.rib", scene("Display \"deep.exr\" \"deepexr\" \"rgba\"", ""), missing);
    CHECK(deep.status == 1);
    CHECK(deep.err.find("in.rib:2: error: cannot write display \"deep.exr\": cannot load the "
                        "image library plugin") != std::string::npos);
    CHECK(deep.err.find("/nonexistent/penumbra_oiio.so: no such file") != std::string::npos);
    CHECK(!fs::exists(scratch() / "deep.exr"));
    CHECK(!fs::exists(scratch() / "deep.exr.penumbra-tmp"));
    // A texture needs it: a warning, and the map reads as missing.
    std::string tex = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/textures/checker.tif";
    Run texture = run("in.rib",
                      scene("Display \"tex.exr\" \"openexr\" \"rgba\"",
                            "Surface \"paintedplastic\" \"texturename\" \"" + tex + "\""),
                      missing);
    CHECK(texture.status == 0);
    CHECK(texture.err.find("warning: cannot load the image library plugin") != std::string::npos);
    // Found beside the program, as built, the same scene reads its texture.
    Run found = run("in.rib", scene("Display \"tex.exr\" \"openexr\" \"rgba\"",
                                    "Surface \"paintedplastic\" \"texturename\" \"" + tex + "\""));
    CHECK(found.status == 0);
    CHECK(found.err.find("warning") == std::string::npos);
}

TEST_CASE("a run that loads the image plugin exits cleanly whatever its directory's name") {
    // The name's length moves the stack and the TLS blocks. In a sanitized build LeakSanitizer
    // took a dynamic TLS block of the plugin's libraries for an old glibc's at some layouts and
    // died in its leak check (google/sanitizers#1322: exit 1 from 8 characters up on one
    // machine); penumbra's main turns that tracking off. Here the texture loads the plugin.
    const std::string tex = std::string(PENUMBRA_SOURCE_DIR) + "/scenes/textures/checker.tif";
    const std::string rib =
        "Format 32 24 1\nDisplay \"tex.exr\" \"openexr\" \"rgba\"\n"
        "Projection \"perspective\"\nTranslate 0 0 3\nWorldBegin\n"
        "Surface \"paintedplastic\" \"texturename\" \"" +
        tex + "\"\nSphere 1 -1 1 360\nWorldEnd\n";
    for (int length : {1, 9, 17, 25, 33, 41}) {
        const fs::path dir = scratch() / std::string(size_t(length), 'd');
        fs::create_directories(dir);
        std::ofstream(dir / "in.rib") << rib;
        const std::string cmd = "cd " + dir.string() + " && " + PENUMBRA_BINARY +
                                " --quiet in.rib 2> err.txt > out.txt";
        const int status = std::system(cmd.c_str());
        std::ifstream errFile(dir / "err.txt");
        const std::string err((std::istreambuf_iterator<char>(errFile)), {});
        INFO("length " << length << ": " << err);
        CHECK(WEXITSTATUS(status) == 0);
        CHECK(err.empty());
        CHECK(fs::exists(dir / "tex.exr"));
    }
}

TEST_CASE(
    "bad input: exit 1, a FILE:LINE error, the frame before it kept, the broken one "
    "writes nothing, and --validate-first writes neither") {
    const std::pair<std::string, std::string> cases[] = {
        {"WorldBegin\n\"unterminated", "in.rib:11: error"},
        {"WorldBegin\nColor [1 0 0\nWorldEnd", "in.rib:11: error"},
        {"WorldBegin\nSphere 1 -1 1 nan\nWorldEnd", "in.rib:11: error"},
        {"WorldBegin\nPolygon \"P\" [0 0 0 1 0 0 0 1 0] \"Cs\" [1 0 0 1 0 0]\nWorldEnd",
         "in.rib:11: error"},
        {"WorldBegin\nAttributeBegin\nWorldEnd", "in.rib:12: error"},
        {"WorldBegin\nReadArchive \"missing.rib\"\nWorldEnd", "in.rib:11: error"},
        {"WorldBegin\nSurface \"plastic\" \"Kd\"\nWorldEnd", "in.rib:11: error"},
        {"WorldBegin\n\x01\x02\x03\nWorldEnd", "in.rib:11: error"},
        {"Format -4 10 1\nWorldBegin\nWorldEnd", "in.rib:10: error"},
    };
    for (const auto &[tail, expect] : cases) {
        INFO(tail);
        // A complete frame to first.tif, then the broken one to out.tif.
        std::string rib = good.substr(0, good.find("WorldBegin")) +
                          "FrameBegin 1\nDisplay \"first.tif\" \"file\" \"rgba\"\n"
                          "WorldBegin\nWorldEnd\nFrameEnd\n" +
                          tail;
        for (bool validateFirst : {false, true}) {
            fs::remove(scratch() / "out.tif");
            fs::remove(scratch() / "first.tif");
            Run r = run(validateFirst ? "--validate-first in.rib" : "in.rib", rib);
            CHECK(r.status == 1);
            CHECK(r.err.find(expect) != std::string::npos);
            CHECK_FALSE(fs::exists(scratch() / "out.tif"));
            CHECK(fs::exists(scratch() / "first.tif") == !validateFirst);
        }
    }
}

TEST_CASE("bad usage exits 2") {
    CHECK(run("").status == 2);
    CHECK(run("--threads zero in.rib", good).status == 2);
    CHECK(run("--frobnicate in.rib", good).status == 2);
    // An option where a file belongs: refused, and no file of that name is written.
    Run slip = run("--stats -o out.tif in.rib", good);
    CHECK(slip.status == 2);
    CHECK(slip.err.find("--stats needs a file, not the option '-o'") != std::string::npos);
    CHECK(!fs::exists(scratch() / "-o"));
    CHECK(run("-o --quiet in.rib", good).status == 2);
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

namespace {

// The format OIIO reads a file as ("png", "openexr", "tiff"), "" when it cannot open it.
std::string formatOf(const fs::path &file) {
    auto in = OIIO::ImageInput::open(file.string());
    return in ? in->format_name() : "";
}

const std::string twoFrames =
    "Format 16 12 1\nDisplay \"out.tif\" \"file\" \"rgba\"\n"
    "FrameBegin 7\nWorldBegin\nTranslate 0 0 5\nSphere 1 -1 1 360\n"
    "WorldEnd\nFrameEnd\nFrameBegin 8\nWorldBegin\nWorldEnd\nFrameEnd\n";

}  // namespace

TEST_CASE("the -o file takes the format its extension names, and numbers a sequence's frames") {
    fs::path dir = scratch();
    for (const char *name : {"o.png", "o.exr", "o.tif"}) fs::remove(dir / name);
    CHECK(run("--quiet -o o.png in.rib", good).status == 0);
    CHECK(formatOf(dir / "o.png") == "png");
    CHECK(run("--quiet -o o.exr in.rib", good).status == 0);
    CHECK(formatOf(dir / "o.exr") == "openexr");
    CHECK(run("--quiet -o o.tif in.rib", good).status == 0);
    CHECK(formatOf(dir / "o.tif") == "tiff");
    // Several frames: a run of # or %0Nd takes the FrameBegin number; a plain name is an error
    // before any frame renders.
    fs::remove(dir / "s.png");
    Run plain = run("--quiet -o s.png in.rib", twoFrames);
    CHECK(plain.status == 1);
    CHECK(plain.err.find("names one file for several frames") != std::string::npos);
    CHECK(!fs::exists(dir / "s.png"));
    CHECK(run("--quiet -o s.###.png in.rib", twoFrames).status == 0);
    CHECK(formatOf(dir / "s.007.png") == "png");
    CHECK(formatOf(dir / "s.008.png") == "png");
    CHECK(run("--quiet -o s.%04d.exr in.rib", twoFrames).status == 0);
    CHECK(formatOf(dir / "s.0007.exr") == "openexr");
    CHECK(formatOf(dir / "s.0008.exr") == "openexr");
    CHECK(run("--quiet -o s.%s.png in.rib", good).status == 2);
    CHECK(run("--quiet -o s.jpg in.rib", good).status == 2);
    // An -o folder that does not exist fails before the first frame.
    Run missing = run("--quiet -o nowhere/s.#.png in.rib", twoFrames);
    CHECK(missing.status == 1);
    CHECK(missing.err.find("\"nowhere\" does not exist") != std::string::npos);
}

TEST_CASE("statistics go to standard output with --stats -, and --version names the commit") {
    Run r = run("--quiet --stats - in.rib", good);
    CHECK(r.status == 0);
    CHECK(r.out.rfind("{\"frames\": [", 0) == 0);
    CHECK(r.out.find("\"sample_tests\"") != std::string::npos);
    CHECK(!fs::exists(scratch() / "-"));
    Run v = run("--version");
    CHECK(v.status == 0);
    CHECK(v.out.find("penumbra ") == 0);
    CHECK(v.out.find("(git ") != std::string::npos);
    if (fs::exists(fs::path(PENUMBRA_SOURCE_DIR) / ".git"))  // built from a git tree
        CHECK(v.out.find("(git unknown)") == std::string::npos);
}

TEST_CASE("the --frames option renders only the frames it lists") {
    fs::path dir = scratch();
    std::string five;
    for (int f = 1; f <= 5; ++f)
        five += "FrameBegin " + std::to_string(f) +
                "\nFormat 8 8 1\nDisplay \"f.#.png\" \"png\" \"rgba\"\nWorldBegin\nWorldEnd\n"
                "FrameEnd\n";
    for (int f = 1; f <= 5; ++f) fs::remove(dir / ("fr." + std::to_string(f) + ".png"));
    CHECK(run("--quiet --frames 2,4-5 -o fr.#.png in.rib", five).status == 0);
    for (int f = 1; f <= 5; ++f) {
        INFO("frame " << f);
        CHECK(fs::exists(dir / ("fr." + std::to_string(f) + ".png")) == (f == 2 || f >= 4));
    }
    CHECK(run("--frames 5-1 in.rib", five).status == 2);
    CHECK(run("--frames x in.rib", five).status == 2);
}

namespace {

// Three frames of a sphere moving right, each to its own r.N.exr; frame 3's radius is `r3`.
std::string threeFrames(const std::string &r3 = "1") {
    std::string rib = "Format 24 16 1\nPixelSamples 2 2\nProjection \"perspective\"\n";
    for (int f = 1; f <= 3; ++f) {
        std::string n = std::to_string(f);
        rib += "FrameBegin " + n + "\nDisplay \"r." + n + ".exr\" \"file\" \"rgba\"\nShutter " + n +
               " " + std::to_string(f + 1) + "\nTranslate 0 0 5\nWorldBegin\n" +
               "MotionBegin [1 4]\nTranslate -1 0 0\nTranslate 2 0 0\nMotionEnd\nSphere " +
               (f == 3 ? r3 : "1") + " -1 1 360\nWorldEnd\nFrameEnd\n";
    }
    return rib;
}

std::vector<float> pixelsOf(const fs::path &file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) return {};
    const OIIO::ImageSpec &spec = in->spec();
    std::vector<float> p(size_t(spec.width) * spec.height * spec.nchannels);
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, p.data());
    return p;
}

// An old time, set by hand: a file that keeps it was not touched.
const fs::file_time_type longAgo = fs::file_time_type::clock::now() - std::chrono::hours(24 * 365);

}  // namespace

TEST_CASE(
    "resuming (--resume) leaves finished frames alone and renders the missing and the changed, "
    "and a resumed sequence equals an uninterrupted one") {
    fs::path dir = scratch();
    auto path = [&](int f) { return dir / ("r." + std::to_string(f) + ".exr"); };
    for (int f = 1; f <= 3; ++f) fs::remove(path(f));
    REQUIRE(run("--quiet in.rib", threeFrames()).status == 0);
    std::vector<float> whole[4];
    for (int f = 1; f <= 3; ++f) whole[f] = pixelsOf(path(f));
    REQUIRE(!whole[2].empty());

    // Frame 2 lost (a killed render leaves no file under the final name); 1 and 3 finished.
    fs::remove(path(2));
    fs::last_write_time(path(1), longAgo);
    fs::last_write_time(path(3), longAgo);
    Run r = run("--resume --stats st.json in.rib", threeFrames());
    CHECK(r.status == 0);
    CHECK(fs::last_write_time(path(1)) == longAgo);
    CHECK(fs::last_write_time(path(3)) == longAgo);
    CHECK(pixelsOf(path(2)) == whole[2]);
    CHECK(r.err.find("frame 1: finished before") != std::string::npos);
    std::ifstream st(dir / "st.json");
    std::string json((std::istreambuf_iterator<char>(st)), {});
    CHECK(json.find("\"frames_resumed\": [1, 3]") != std::string::npos);
    CHECK(json.find("\"frames_rendered\": 1") != std::string::npos);

    // Frame 3's RIB changes: only it renders again.
    fs::last_write_time(path(2), longAgo);
    CHECK(run("--quiet --resume in.rib", threeFrames("0.5")).status == 0);
    CHECK(fs::last_write_time(path(1)) == longAgo);
    CHECK(fs::last_write_time(path(2)) == longAgo);
    CHECK(fs::last_write_time(path(3)) != longAgo);
    CHECK(pixelsOf(path(3)) != whole[3]);

    // A setting that changes pixels (the seed) renders everything again.
    for (int f = 1; f <= 3; ++f) fs::last_write_time(path(f), longAgo);
    CHECK(run("--quiet --resume --seed 5 in.rib", threeFrames("0.5")).status == 0);
    for (int f = 1; f <= 3; ++f) CHECK(fs::last_write_time(path(f)) != longAgo);

    // An image someone else wrote under the name is not a finished frame.
    OIIO::ImageBuf other(OIIO::ImageSpec(24, 16, 4, OIIO::TypeDesc::FLOAT));
    REQUIRE(other.write(path(1).string()));
    CHECK(run("--quiet --resume --seed 5 in.rib", threeFrames("0.5")).status == 0);
    CHECK(!pixelsOf(path(1)).empty());
    CHECK(pixelsOf(path(1)) != std::vector<float>(24 * 16 * 4, 0.0f));
}

TEST_CASE("resuming with a display that cannot be written: exit 1 naming it") {
    Run r =
        run("--quiet --resume in.rib",
            "Format 8 8 1\nDisplay \"nowhere/x.exr\" \"file\" \"rgba\"\nWorldBegin\nWorldEnd\n");
    CHECK(r.status == 1);
    CHECK(r.err.find("in.rib:2: error") != std::string::npos);
    CHECK(r.err.find("nowhere") != std::string::npos);
}

TEST_CASE("frames that no input file holds exit 2 naming them, after the others render") {
    fs::path dir = scratch();
    fs::remove(dir / "r.2.exr");
    Run r = run("--quiet --frames 2,5-9x2 in.rib", threeFrames());
    CHECK(r.status == 2);
    CHECK(r.err.find("no input file holds frame 5, 7, 9") != std::string::npos);
    CHECK(fs::exists(dir / "r.2.exr"));
    CHECK(run("--quiet --frames 2-x in.rib", threeFrames()).status == 2);
}

TEST_CASE("several files are one sequence to --frames and the summary") {
    fs::path dir = scratch();
    std::string rib = threeFrames();
    // Split the frames into one file each, as exporters write them.
    std::string header = rib.substr(0, rib.find("FrameBegin"));
    for (int f = 1; f <= 3; ++f) {
        size_t a = rib.find("FrameBegin " + std::to_string(f));
        size_t b = rib.find("FrameEnd", a) + 9;
        std::ofstream(dir / ("shot." + std::to_string(f) + ".rib"))
            << header << rib.substr(a, b - a);
        fs::remove(dir / ("r." + std::to_string(f) + ".exr"));
    }
    Run r = run("--frames 2-3 shot.1.rib shot.2.rib shot.3.rib");
    CHECK(r.status == 0);
    CHECK(!fs::exists(dir / "r.1.exr"));
    CHECK(fs::exists(dir / "r.2.exr"));
    CHECK(fs::exists(dir / "r.3.exr"));
    // Frame i of the sequence's N, counted over the files.
    CHECK(r.err.find("frame 2: (1/2)") != std::string::npos);
    CHECK(r.err.find("frame 3: (2/2)") != std::string::npos);
}
