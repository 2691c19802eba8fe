#include <catch2/catch.hpp>

#include "helpers.h"

using namespace penumbra;
using penumbra::test::parseErrorAt;
using penumbra::test::parseScenes;

namespace {

const char *world = "WorldBegin\n";

}  // namespace

TEST_CASE("options reach the frame") {
    auto scenes = parseScenes(
        "Format 320 200 1\nPixelSamples 3 5\nShutter 0.25 0.75\nClipping 0.5 50\n"
        "PixelFilter \"mitchell\" 3 3\nExposure 2 2.2\nProjection \"perspective\" \"fov\" 30\n"
        "DepthOfField 2.8 0.05 3\nHider \"hidden\" \"jitter\" [0] \"depthfilter\" \"midpoint\"\n"
        "Option \"limits\" \"bucketsize\" [8 8] \"gridsize\" [64]\n"
        "Display \"a.tif\" \"file\" \"rgba\"\nDisplay \"+b.exr\" \"openexr\" \"rgba\"\n"
        "WorldBegin\nWorldEnd\n");
    REQUIRE(scenes.size() == 1);
    const Options &o = scenes[0]->options;
    CHECK(o.xres == 320);
    CHECK(o.pixelSamplesX == 3);
    CHECK(o.pixelSamplesY == 5);
    CHECK(o.shutterOpen == 0.25f);
    CHECK(o.nearClip == 0.5f);
    CHECK(o.filter.name == "mitchell");
    CHECK(o.gamma == Approx(2.2f));
    CHECK(o.projection == ProjectionKind::Perspective);
    CHECK(o.fov == 30);
    CHECK(o.depthOfField());
    CHECK(!o.jitter);
    CHECK(o.depthFilter == DepthFilter::Midpoint);
    CHECK(o.bucketX == 8);
    CHECK(o.gridSize == 64);
    REQUIRE(o.displays.size() == 2);
    CHECK(o.displays[1].name == "b.exr");
    CHECK(o.specular == SpecularConvention::PRMan);  // the default
    auto literal = parseScenes(
        "Option \"shading\" \"string specular\" [\"ri3.2\"]\nWorldBegin\n"
        "WorldEnd\n");
    CHECK(literal.at(0)->options.specular == SpecularConvention::RI32);
}

TEST_CASE("transforms compose the RenderMan way: the last one applies first") {
    auto scenes = parseScenes(
        "Translate 0 0 5\nWorldBegin\nTranslate 1 0 0\nScale 2 2 2\nSphere 1 -1 1 360\nWorldEnd\n");
    const Primitive &p = scenes[0]->primitives.at(0);
    Vec3 w = transformPoint(p.worldFromObject[0], Vec3(1, 0, 0));
    CHECK(w.x == Approx(3));  // scaled to 2, moved by 1
    CHECK(w.z == Approx(0));
    Vec3 q = transformPoint(scenes[0]->options.cameraFromWorld.matrices[0], w);
    CHECK(q.z == Approx(5));  // the camera sees it 5 ahead
    CHECK_FALSE(p.isMoving());
}

TEST_CASE("motion blocks make keys, static keys collapse, wrong counts are errors") {
    auto scenes = parseScenes(
        "Shutter 0 1\nWorldBegin\nTransformBegin\nMotionBegin [0 0.5 1]\nTranslate 0 0 0\n"
        "Translate 1 0 0\nTranslate 1 1 0\nMotionEnd\nSphere 1 -1 1 360\nTransformEnd\n"
        "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0 0 0\nMotionEnd\nSphere 1 -1 1 360\n"
        "WorldEnd\n");
    const Primitive &moving = scenes[0]->primitives.at(0);
    REQUIRE(moving.times.size() == 3);
    CHECK(transformPoint(moving.worldFromObject[1], Vec3(0)).x == Approx(1));
    CHECK(transformPoint(moving.worldFromObject[2], Vec3(0)).y == Approx(1));
    const Primitive &still = scenes[0]->primitives.at(1);
    CHECK(still.times.size() == 1);
    CHECK(parseErrorAt(std::string(world) + "MotionBegin [0 1]\nTranslate 1 0 0\nMotionEnd\n") ==
          "test.rib:2");
}

TEST_CASE("deformation motion keys the shapes") {
    auto scenes = parseScenes(
        "WorldBegin\nMotionBegin [0 1]\nSphere 1 -1 1 360\nSphere 2 -2 2 "
        "360\nMotionEnd\nWorldEnd\n");
    const Primitive &p = scenes[0]->primitives.at(0);
    CHECK(p.shapes.size() == 2);
    CHECK(p.times.size() == 2);
}

TEST_CASE("inline declarations, Declare and the primitive variable counts") {
    auto scenes = parseScenes(
        "Declare \"myval\" \"varying float\"\nWorldBegin\n"
        "Patch \"bilinear\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0] \"myval\" [1 2 3 4] "
        "\"uniform color Cs\" [1 0 0]\nWorldEnd\n");
    const auto &vars = scenes[0]->primitives.at(0).shapes[0]->primvars;
    REQUIRE(vars.size() == 2);
    CHECK(vars[0].name == "myval");
    CHECK(vars[0].data.size() == 4);
    CHECK(vars[1].decl.cls == VarClass::Uniform);
}

TEST_CASE("bad input gives an error at its line") {
    CHECK(parseErrorAt("Format 0 480 1") == "test.rib:1");
    CHECK(parseErrorAt("\nPixelSamples 0 2") == "test.rib:2");
    CHECK(parseErrorAt("WorldBegin\nSphere 1 -1 1") == "test.rib:2");  // too few values
    CHECK(parseErrorAt("WorldBegin\nPolygon \"P\" [0 0 0 1 0 0 0 1 0] \"Cs\" [1 0 0]\nWorldEnd") ==
          "test.rib:2");  // varying Cs needs 3 values, one given
    CHECK(parseErrorAt("WorldBegin\nPolygon \"P\" [0 0 0 1 0 0 0 1]\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt(
              "WorldBegin\nPointsPolygons [3] [0 1 7] \"P\" [0 0 0 1 0 0 0 1 0]\nWorldEnd") ==
          "test.rib:2");  // index out of range
    CHECK(parseErrorAt("WorldBegin\nSurface \"plastic\" \"Ks\"\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt("AttributeEnd") == "test.rib:1");
    CHECK(parseErrorAt("WorldBegin\nAttributeBegin\nWorldEnd") == "test.rib:3");
    CHECK(parseErrorAt("WorldBegin\nAttributeBegin\n") == "test.rib:2");  // never closed
    CHECK(parseErrorAt("Frobnicate 1 2") == "test.rib:1");
    CHECK(parseErrorAt("WorldBegin\nObjectInstance 9\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt("WorldBegin\nIlluminate 3 1\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt("WorldBegin\nPatchMesh \"bicubic\" 3 \"nonperiodic\" 4 \"nonperiodic\" "
                       "\"P\" [0 0 0]\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt("ShadingRate -1") == "test.rib:1");
    CHECK(parseErrorAt("Sphere 1 -1 1 360") == "test.rib:1");  // geometry outside the world
    CHECK(parseErrorAt("\nOption \"shading\" \"string specular\" [\"blinn\"]") == "test.rib:2");
}

TEST_CASE("unsupported requests warn once and the frame goes on") {
    std::ostringstream log;
    Diagnostics diag(&log);
    auto scenes = parseScenes(
        "WorldBegin\nBlobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [\"\"]\n"
        "Blobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [\"\"]\nSurface \"dented\"\n"
        "Sphere 1 -1 1 360\nWorldEnd\n",
        &diag);
    CHECK(scenes.at(0)->primitives.size() == 1);
    CHECK(diag.warningCount() == 2);
    CHECK(log.str().find("test.rib:2: warning: Blobby") != std::string::npos);
    CHECK(log.str().find("test.rib:4: warning: surface shader \"dented\"") != std::string::npos);
}

TEST_CASE("object instances take their own attributes and the instance's transform") {
    auto scenes = parseScenes(
        "WorldBegin\nObjectBegin 1\nColor [1 0 0]\nSphere 1 -1 1 360\nObjectEnd\n"
        "Color [0 1 0]\nSurface \"matte\"\nTranslate 5 0 0\nObjectInstance 1\nWorldEnd\n");
    const Primitive &p = scenes[0]->primitives.at(0);
    CHECK(p.attributes->color == Color(1, 0, 0));
    CHECK(p.attributes->surfaceName == "matte");
    CHECK(transformPoint(p.worldFromObject[0], Vec3(0)).x == Approx(5));
}

TEST_CASE("Orientation and handedness decide the normal flip") {
    auto scenes = parseScenes(
        "WorldBegin\nSphere 1 -1 1 360\nOrientation \"rh\"\nSphere 1 -1 1 360\n"
        "Scale -1 1 1\nSphere 1 -1 1 360\nWorldEnd\n");
    CHECK_FALSE(scenes[0]->primitives[0].flipNormals);
    CHECK(scenes[0]->primitives[1].flipNormals);
    CHECK_FALSE(scenes[0]->primitives[2].flipNormals);
}

TEST_CASE(
    "RI 3.2 stream requests: ErrorHandler, ColorSamples, Bound, ArchiveRecord, shutter offset") {
    std::ostringstream log;
    Diagnostics diag(&log);
    auto scenes = parseScenes(
        "ErrorHandler \"print\"\nColorSamples [1 0 0 0 1 0 0 0 1] [1 0 0 0 1 0 0 0 1]\n"
        "Shutter 0.25 0.75\nOption \"shutter\" \"offset\" [1]\nArchiveRecord \"comment\" \"x\"\n"
        "WorldBegin\nBound -1 1 -2 2 -3 3\nSphere 1 -1 1 360\nWorldEnd\n",
        &diag);
    REQUIRE(scenes.size() == 1);
    CHECK(diag.warningCount() == 0);
    CHECK(scenes[0]->options.shutterOpen == 1.25f);
    CHECK(scenes[0]->options.shutterClose == 1.75f);
    const Attributes &a = *scenes[0]->primitives.at(0).attributes;
    CHECK(a.hasBound);
    CHECK(a.bound.lo == Vec3(-1, -2, -3));
    CHECK(a.bound.hi == Vec3(1, 2, 3));
    CHECK(parseErrorAt("\nColorSamples [1 0 0 0 1 0 0 0 1 0 0 0] [1 0 0 0 1 0 0 0 1 0 0 0]") ==
          "test.rib:2");
    CHECK(parseErrorAt("WorldBegin\nBound 1 -1 0 1 0 1\nWorldEnd") == "test.rib:2");
    CHECK(parseErrorAt("ErrorHandler \"explode\"") == "test.rib:1");
    CHECK(parseErrorAt("Option \"shutter\" \"offset\" [1e30]") == "test.rib:1");
}

TEST_CASE("ErrorHandler decides what a warning does: ignore, print or abort") {
    const std::string warns = "WorldBegin\nSurface \"dented\"\nWorldEnd\n";
    std::ostringstream log;
    Diagnostics diag(&log);
    parseScenes("ErrorHandler \"ignore\"\n" + warns, &diag);
    CHECK(log.str().empty());
    CHECK(diag.warningCount() == 1);  // still counted
    std::ostringstream log2;
    Diagnostics diag2(&log2);
    parseScenes("ErrorHandler \"print\"\n" + warns, &diag2);
    CHECK(log2.str().find("test.rib:3: warning: surface shader \"dented\"") != std::string::npos);
    CHECK(parseErrorAt("ErrorHandler \"abort\"\n" + warns) == "test.rib:3");
}

TEST_CASE("inline archives: ArchiveBegin records, ReadArchive replays, bad ones are errors") {
    auto scenes = parseScenes(
        "ArchiveBegin \"ball\"\nAttributeBegin\nSphere 1 -1 1 360\nAttributeEnd\nArchiveEnd\n"
        "WorldBegin\nReadArchive \"ball\"\nTranslate 1 0 0\nReadArchive \"ball\"\nWorldEnd\n");
    REQUIRE(scenes.size() == 1);
    CHECK(scenes[0]->primitives.size() == 2);
    // Nested definitions stay inside their archive until it is read.
    auto nested = parseScenes(
        "ArchiveBegin \"outer\"\nArchiveBegin \"inner\"\nSphere 1 -1 1 360\nArchiveEnd\n"
        "ReadArchive \"inner\"\nArchiveEnd\nWorldBegin\nReadArchive \"outer\"\nWorldEnd\n");
    CHECK(nested.at(0)->primitives.size() == 1);
    CHECK(parseErrorAt("\nArchiveBegin \"a\"\nSphere 1 -1 1 360\n") ==
          "test.rib:2");  // never closed
    CHECK(parseErrorAt("ArchiveEnd") == "test.rib:1");
    // An archive that redefines itself while it is read: the old one finishes, the new one
    // is what the next read gets.
    auto redefined = parseScenes(
        "ArchiveBegin \"a\"\nArchiveBegin \"a\"\nSphere 1 -1 1 360\n"
        "Sphere 1 -1 1 360\nArchiveEnd\nSphere 1 -1 1 360\nArchiveEnd\n"
        "WorldBegin\nReadArchive \"a\"\nReadArchive \"a\"\nWorldEnd\n");
    CHECK(redefined.at(0)->primitives.size() == 3);
    CHECK(parseErrorAt("ArchiveBegin \"a\"\nReadArchive \"a\"\nArchiveEnd\nWorldBegin\n"
                       "ReadArchive \"a\"\nWorldEnd") == "test.rib:2");  // reads itself
}

TEST_CASE("conditionals choose by the frame number and user options and attributes") {
    auto count = [](const std::string &rib) { return parseScenes(rib).at(0)->primitives.size(); };
    const std::string sphere = "Sphere 1 -1 1 360\n";
    std::string passes =
        "Option \"user\" \"string pass\" [\"shadow\"]\nWorldBegin\n"
        "IfBegin \"$user:pass == 'beauty'\"\n" +
        sphere + "ElseIf \"$user:pass == 'shadow'\"\n" + sphere + sphere + "Else\n" + sphere +
        sphere + sphere + "IfEnd\nWorldEnd\n";
    CHECK(count(passes) == 2);
    CHECK(count("FrameBegin 7\nWorldBegin\nIfBegin \"$Frame >= 5 && !($Frame == 6)\"\n" + sphere +
                "IfEnd\nWorldEnd\nFrameEnd\n") == 1);
    CHECK(count("FrameBegin 6\nWorldBegin\nIfBegin \"$Frame >= 5 && !($Frame == 6)\"\n" + sphere +
                "IfEnd\nWorldEnd\nFrameEnd\n") == 0);
    // Attributes follow their block; undefined variables are empty; =~ matches a pattern.
    CHECK(count("WorldBegin\nAttributeBegin\nAttribute \"user\" \"float lod\" [2]\n"
                "IfBegin \"$user:lod > 1\"\n" +
                sphere + "IfEnd\nAttributeEnd\nIfBegin \"$user:lod > 1\"\n" + sphere +
                "IfEnd\nWorldEnd\n") == 1);
    CHECK(count("Option \"user\" \"string name\" [\"hero_left\"]\nWorldBegin\n"
                "IfBegin \"$user:name =~ 'hero.*'\"\n" +
                sphere + "IfEnd\nIfBegin \"$user:missing\"\n" + sphere + "IfEnd\nWorldEnd\n") == 1);
    // A false branch skips everything in it, nested conditionals and bad requests too.
    CHECK(count("WorldBegin\nIfBegin \"false\"\nIfBegin \"true\"\n" + sphere +
                "IfEnd\nFrobnicate\nElse\n" + sphere + "IfEnd\nWorldEnd\n") == 1);
    CHECK(parseErrorAt("\nIfBegin \"$Frame ==\"\nIfEnd") == "test.rib:2");
    CHECK(parseErrorAt("IfBegin \"(1\"\nIfEnd") == "test.rib:1");
    // Nesting is bounded, not a stack overflow.
    CHECK(parseErrorAt("IfBegin \"" + std::string(100000, '!') + "1\"\nIfEnd") == "test.rib:1");
    CHECK(parseErrorAt("IfBegin \"" + std::string(100000, '(') + "\"\nIfEnd") == "test.rib:1");
    CHECK(parseErrorAt("\nElse") == "test.rib:2");
    CHECK(parseErrorAt("IfBegin \"1\"\nElse\nElse\nIfEnd") == "test.rib:3");
    CHECK(parseErrorAt("\nIfBegin \"1\"\n") == "test.rib:2");  // never closed
}

TEST_CASE("later RenderMan requests and options inside the world warn once, the frame goes on") {
    std::ostringstream log;
    Diagnostics diag(&log);
    auto scenes = parseScenes(
        "WorldBegin\nBxdf \"PxrDisney\" \"b\"\nBxdf \"PxrDisney\" \"c\"\nPattern \"PxrTexture\" "
        "\"t\"\nIntegrator \"PxrPathTracer\" \"i\"\nLight \"PxrDomeLight\" \"d\"\n"
        "Procedural2 \"DelayedReadArchive2\" \"SimpleBound\" \"string filename\" [\"x.rib\"]\n"
        "Shutter 0 1\nPixelSamples 8 8\nProjection \"orthographic\"\n"
        "Option \"limits\" \"bucketsize\" [8 8]\nSphere 1 -1 1 360\nWorldEnd\n",
        &diag);
    REQUIRE(scenes.size() == 1);
    CHECK(scenes[0]->primitives.size() == 1);
    CHECK(diag.warningCount() == 9);
    for (const char *w :
         {"test.rib:2: warning: Bxdf", "test.rib:4: warning: Pattern",
          "test.rib:5: warning: Integrator", "test.rib:6: warning: Light",
          "test.rib:7: warning: Procedural2", "test.rib:8: warning: Shutter inside",
          "test.rib:9: warning: PixelSamples inside", "test.rib:10: warning: Projection inside",
          "test.rib:11: warning: Option \"limits\" inside"}) {
        INFO(w);
        CHECK(log.str().find(w) != std::string::npos);
    }
    // And they are ignored: the frame keeps the options of WorldBegin.
    CHECK(!scenes[0]->options.motionBlur());
    CHECK(scenes[0]->options.pixelSamplesX != 8);
}

TEST_CASE("Geometry \"teapot\" is Newell's teapot, other Geometry warns") {
    auto scenes = parseScenes("WorldBegin\nGeometry \"teapot\"\nWorldEnd\n");
    const auto &prims = scenes.at(0)->primitives;
    REQUIRE(prims.size() == 32);
    // Points over each patch: it rests on z = 0, its lid's knob is 3.15 high, and it is
    // mirror-symmetric across y = 0 (a mistyped control point would break that).
    std::vector<Vec3> pts;
    for (const Primitive &p : prims)
        for (int j = 0; j <= 4; ++j)
            for (int i = 0; i <= 4; ++i) {
                Vec2 uv(i / 4.0f, j / 4.0f);
                Vec3 q;
                p.shapes[0]->evaluate(1, &uv, &q, nullptr, nullptr);
                pts.push_back(q);
            }
    float lo = 1e9f, hi = -1e9f, worst = 0;
    for (const Vec3 &q : pts) {
        lo = std::min(lo, q.z), hi = std::max(hi, q.z);
        float nearest = 1e9f;
        for (const Vec3 &r : pts)
            nearest = std::min(nearest, glm::length(r - Vec3(q.x, -q.y, q.z)));
        worst = std::max(worst, nearest);
    }
    CHECK(lo == Approx(0).margin(1e-6));
    CHECK(hi == Approx(3.15f));
    CHECK(worst < 1e-4f);
    std::ostringstream log;
    Diagnostics diag(&log);
    parseScenes("WorldBegin\nGeometry \"cow\"\nWorldEnd\n", &diag);
    CHECK(log.str().find("test.rib:2: warning: Geometry \"cow\" is not built in") !=
          std::string::npos);
}

TEST_CASE("a frame's content hash covers its own requests and those outside frames before it") {
    auto hashes = [](const std::string &rib) {
        std::vector<uint64_t> h;
        for (auto &scene : test::parseScenes(rib)) h.push_back(scene->contentHash);
        return h;
    };
    auto frame = [](int n, const std::string &body) {
        return "FrameBegin " + std::to_string(n) + "\nWorldBegin\n" + body + "WorldEnd\nFrameEnd\n";
    };
    std::string a = frame(1, "Sphere 1 -1 1 360\n"), b = frame(2, "Sphere 2 -2 2 360\n");
    std::vector<uint64_t> base = hashes("Format 8 8 1\n" + a + b);
    REQUIRE(base.size() == 2);
    CHECK(base[0] != base[1]);
    // Frame 2 alone, after the same requests outside frames: the same hash (what frame 1 said
    // is its own), and a changed frame 1 leaves frame 2's hash alone.
    CHECK(hashes("Format 8 8 1\n" + b)[0] == base[1]);
    CHECK(hashes("Format 8 8 1\n" + frame(1, "Sphere 3 -3 3 360\n") + b)[1] == base[1]);
    // Comments and line breaks are not content; an option outside the frames is.
    CHECK(hashes("# a comment\nFormat 8 8 1\n\n" + a + b) == base);
    CHECK(hashes("Format 8 9 1\n" + a + b)[1] != base[1]);
}

TEST_CASE("content hashes keep their values: finished frames' fingerprints stay valid") {
    // --resume compares the fingerprints in images written before: a change to the hash, even
    // one that keeps every property above, would render finished sequences again.
    const std::string rib =
        "Format 8 8 1\nDeclare \"k\" \"uniform float\"\nFrameBegin 3\n"
        "WorldBegin\nSurface \"plastic\" \"Ks\" [0.5] \"k\" 2\n"
        "Patch \"bilinear\" \"P\" [0 0 0 1 0 0 0 1 0 1 1 0.25]\n"
        "Sphere 1 -1 1 360\nWorldEnd\nFrameEnd\n";
    auto scenes = test::parseScenes(rib);
    REQUIRE(scenes.size() == 1);
    CHECK(scenes[0]->contentHash == 0xa329e4574414bcfbULL);
}

TEST_CASE("PixelVariance and maxsamples are read, and bad values are FILE:LINE errors") {
    Diagnostics quiet;
    auto scenes = parseScenes(
        "PixelVariance 0.001\nHider \"hidden\" \"int maxsamples\" [64]\n"
        "WorldBegin\nWorldEnd\n",
        &quiet);
    REQUIRE(scenes.size() == 1);
    CHECK(scenes[0]->options.pixelVariance == Approx(0.001f));
    CHECK(scenes[0]->options.maxSamples == 64);
    CHECK(parseErrorAt("Format 8 8 1\nPixelVariance -1\n") == "test.rib:2");
    CHECK(parseErrorAt("Hider \"raytrace\" \"int maxsamples\" [0]\n") == "test.rib:1");
    CHECK(parseErrorAt("Hider \"hidden\" \"int maxsamples\" [2.5]\n") == "test.rib:1");
}
