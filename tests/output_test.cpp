// Displays: EXR channels and names, output variables, depth files with their matrices,
// Quantize and the Display "quantize" parameter.
#include <catch2/catch.hpp>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <random>

#include "helpers.h"
#include "renderer/film/output.h"
#include "renderer/render/renderer.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

fs::path outputDir() {
    static const test::Scratch d("output");
    return d.dir;
}

void renderTo(const std::string &rib, HiderKind hider = HiderKind::Hidden) {
    Diagnostics quiet;
    auto scenes = test::parseScenes(rib, &quiet);
    RenderSettings s;
    s.summary = false;
    s.hider = hider;
    renderFrame(*scenes.at(0), s, quiet);
}

}  // namespace

TEST_CASE(
    "EXR displays carry R G B A Z and output variables named after themselves, in both hiders") {
    for (HiderKind hider : test::bothHiders) {
        INFO(test::hiderName(hider));
        fs::path dir = outputDir();
        std::string exr = (dir / "a.exr").string(), aov = (dir / "n.exr").string(),
                    png = (dir / "s.png").string(), z = (dir / "z.tif").string();
        renderTo(test::orthoHeader(16, 16, 2) + "Display \"" + exr + "\" \"openexr\" \"rgbaz\"\n" +
                     "Display \"+" + aov + "\" \"openexr\" \"N\"\n" + "Display \"+" + png +
                     "\" \"png\" \"float s\" \"quantize\" [0 255 0 255]\n" + "Display \"+" + z +
                     "\" \"zfile\" \"z\"\n" +
                     "WorldBegin\nSurface \"constant\"\nColor [0.5 0.25 1]\n"
                     "Polygon \"P\" [0 0 3  16 0 3  16 16 3  0 16 3]\nWorldEnd\n",
                 hider);
        auto in = OIIO::ImageInput::open(exr);
        REQUIRE(in);
        const OIIO::ImageSpec &spec = in->spec();
        CHECK(spec.channelnames == std::vector<std::string>{"R", "G", "B", "A", "Z"});
        CHECK(spec.format == OIIO::TypeDesc::FLOAT);
        std::vector<float> px(16 * 16 * 5);
        in->read_image(0, 0, 0, 5, OIIO::TypeDesc::FLOAT, px.data());
        CHECK(px[0] == Approx(0.5f));
        CHECK(px[1] == Approx(0.25f));
        CHECK(px[4] == Approx(3));
        in->close();

        auto n = OIIO::ImageInput::open(aov);
        REQUIRE(n);
        CHECK(n->spec().channelnames == std::vector<std::string>{"N.x", "N.y", "N.z"});
        std::vector<float> nv(16 * 16 * 3);
        n->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, nv.data());
        CHECK(std::abs(nv[2]) == Approx(1));  // unit normal along z

        auto s = OIIO::ImageInput::open(png);
        REQUIRE(s);
        CHECK(s->spec().format == OIIO::TypeDesc::UINT8);
        CHECK(s->spec().nchannels == 1);

        auto zf = OIIO::ImageInput::open(z);
        REQUIRE(zf);
        CHECK(zf->spec().nchannels == 1);
        CHECK(zf->spec().find_attribute("worldtocamera") != nullptr);
        CHECK(zf->spec().find_attribute("worldtoscreen") != nullptr);
    }
}

namespace {

const std::string square =
    "WorldBegin\nSurface \"constant\"\nColor [0.5 0.25 1]\n"
    "Polygon \"P\" [0 0 3  16 0 3  16 16 3  0 16 3]\nWorldEnd\n";

}  // namespace

TEST_CASE("EXR displays take half or float and a compression, checked at the Display") {
    std::string exr = (outputDir() / "half.exr").string();
    renderTo(test::orthoHeader(16, 16, 2) + "Display \"" + exr +
             "\" \"openexr\" \"rgba\" \"string type\" [\"half\"] \"string compression\" "
             "[\"piz\"]\n" +
             square);
    auto in = OIIO::ImageInput::open(exr);
    REQUIRE(in);
    CHECK(in->spec().format == OIIO::TypeDesc::HALF);
    CHECK(in->spec().get_string_attribute("compression") == "piz");
    std::vector<float> px(16 * 16 * 4);
    in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data());
    CHECK(px[1] == 0.25f);  // exact in half
    CHECK_NOTHROW(test::parseScenes(
        "\nDisplay \"x.exr\" \"openexr\" \"rgba\" \"string compression\" [\"zips:9\"]\n"
        "WorldBegin\nWorldEnd\n"));
    for (const char *bad :
         {"\"string type\" [\"double\"]", "\"string compression\" [\"lzma\"]",
          "\"string compression\" [\"zip:0\"]", "\"string compression\" [\"zip:12\"]",
          "\"string compression\" [\"zip:\"]", "\"string compression\" [\"piz:4\"]"}) {
        INFO(bad);
        CHECK_THROWS_AS(test::parseScenes("\nDisplay \"x.exr\" \"openexr\" \"rgba\" " +
                                          std::string(bad) + "\nWorldBegin\nWorldEnd\n"),
                        RibError);
    }
}

TEST_CASE("displays naming one EXR become its layers, colours named R G B") {
    std::string exr = (outputDir() / "layers.exr").string();
    renderTo(test::orthoHeader(16, 16, 2) + "Display \"" + exr + "\" \"openexr\" \"rgba\"\n" +
             "Display \"+" + exr + "\" \"openexr\" \"color Cs\" \"string type\" [\"half\"]\n" +
             "Display \"+" + exr + "\" \"openexr\" \"normal N\"\n" + square);
    auto in = OIIO::ImageInput::open(exr);
    REQUIRE(in);
    const OIIO::ImageSpec &spec = in->spec();
    CHECK(spec.channelnames == std::vector<std::string>{"R", "G", "B", "A", "Cs.R", "Cs.G", "Cs.B",
                                                        "N.x", "N.y", "N.z"});
    // Per-channel types: the Cs layer in half, the rest in float.
    REQUIRE(spec.channelformats.size() == 10);
    CHECK(spec.channelformats[0] == OIIO::TypeDesc::FLOAT);
    CHECK(spec.channelformats[4] == OIIO::TypeDesc::HALF);
    std::vector<float> px(16 * 16 * 10);
    in->read_image(0, 0, 0, 10, OIIO::TypeDesc::FLOAT, px.data());
    size_t centre = size_t(8 * 16 + 8) * 10;
    CHECK(px[centre + 4] == Approx(0.5f));   // Cs.R
    CHECK(px[centre + 5] == Approx(0.25f));  // Cs.G
    CHECK(std::abs(px[centre + 9]) == Approx(1));
}

TEST_CASE("CropWindow is an EXR's data window within the full display window") {
    std::string full = (outputDir() / "full.exr").string(),
                crop = (outputDir() / "crop.exr").string();
    const std::string scene =
        "WorldBegin\nSurface \"constant\"\n"
        "Polygon \"P\" [0 0 3  40 0 3  40 20 3] \"Cs\" [1 0 0 0 1 0 0 0 1]\n"
        "WorldEnd\n";
    renderTo(test::orthoHeader(40, 20, 2) + "Display \"" + full + "\" \"openexr\" \"rgba\"\n" +
             scene);
    renderTo(test::orthoHeader(40, 20, 2) + "CropWindow 0.25 0.75 0 0.5\nDisplay \"" + crop +
             "\" \"openexr\" \"rgba\"\n" + scene);
    auto f = OIIO::ImageInput::open(full), c = OIIO::ImageInput::open(crop);
    REQUIRE(f);
    REQUIRE(c);
    const OIIO::ImageSpec &cs = c->spec();
    CHECK(cs.x == 10);
    CHECK(cs.y == 0);
    CHECK(cs.width == 20);
    CHECK(cs.height == 10);
    CHECK(cs.full_width == 40);
    CHECK(cs.full_height == 20);
    std::vector<float> fp(40 * 20 * 4), cp(20 * 10 * 4);
    f->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, fp.data());
    c->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, cp.data());
    // The cropped pixels are the full frame's there (interior pixels: no filter edge).
    for (int y = 1; y < 9; ++y)
        for (int x = 1; x < 19; ++x)
            for (int k = 0; k < 4; ++k) {
                INFO("pixel " << x << " " << y);
                CHECK(cp[size_t(y * 20 + x) * 4 + k] ==
                      Approx(fp[size_t(y * 40 + x + 10) * 4 + k]).margin(1e-5));
            }
}

TEST_CASE("every image records its camera and how it was rendered") {
    std::string png = (outputDir() / "meta.png").string(),
                exr = (outputDir() / "meta.exr").string(),
                tif = (outputDir() / "meta.tif").string();
    renderTo(test::orthoHeader(16, 16, 3) + "Shutter 0.25 0.5\nDisplay \"" + exr +
             "\" \"openexr\" \"rgb\"\nDisplay \"+" + png + "\" \"png\" \"rgb\"\nDisplay \"+" + tif +
             "\" \"tiff\" \"rgb\"\nFrameBegin 12\n" + square + "FrameEnd\n");
    for (const std::string &file : {exr, tif, png}) {
        INFO(file);
        auto in = OIIO::ImageInput::open(file);
        REQUIRE(in);
        const OIIO::ImageSpec &spec = in->spec();
        CHECK(spec.get_string_attribute("ImageDescription")
                  .find("frame 12, PixelSamples 3 3, Shutter 0.25 0.5, seed 0, hider hidden") !=
              std::string::npos);
        if (file == tif) {  // TIFF keeps the camera and the description, nothing of its own
            CHECK(spec.find_attribute("worldtocamera") != nullptr);
            CHECK(spec.find_attribute("worldtoscreen") != nullptr);
            continue;
        }
        CHECK(spec.get_string_attribute("penumbra:pixelsamples") == "3 3");
        CHECK(spec.get_string_attribute("penumbra:seed") == "0");
        CHECK(spec.get_string_attribute("penumbra:hider") == "hidden");
        CHECK(spec.get_string_attribute("Software").find("Penumbra") == 0);
        if (file == png) continue;  // PNG keeps text only
        // The camera even without Z, and the frame number.
        CHECK(spec.find_attribute("worldtocamera") != nullptr);
        CHECK(spec.find_attribute("worldtoscreen") != nullptr);
        CHECK(spec.get_int_attribute("penumbra:frame", -1) == 12);
    }
    auto in = OIIO::ImageInput::open(exr);
    const OIIO::ParamValue *shutter = in->spec().find_attribute("penumbra:shutter");
    REQUIRE(shutter);
    REQUIRE(shutter->type().numelements() * shutter->type().aggregate == 2);
    CHECK(static_cast<const float *>(shutter->data())[0] == 0.25f);
}

TEST_CASE("a deep EXR holds every sample's depth and flattens to the flat image, in both hiders") {
    for (HiderKind hider : test::bothHiders) {
        INFO(test::hiderName(hider));
        std::string deep = (outputDir() / "deep.exr").string(),
                    flat = (outputDir() / "flat.exr").string();
        // A moving, defocused orange sphere before a blue plane: pixels at its edge see both.
        renderTo(
            "Format 32 24 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nShutter 0 1\n"
            "DepthOfField 4 0.5 5\nProjection \"perspective\" \"fov\" 40\n"
            "Display \"" +
                deep + "\" \"deepexr\" \"rgba\"\nDisplay \"+" + flat +
                "\" \"openexr\" \"rgba\"\nWorldBegin\nTranslate 0 0 5\nSurface \"constant\"\n"
                "Color [1 0.5 0.25]\nMotionBegin [0 1]\nTranslate -0.5 0 0\nTranslate 0.5 0 "
                "0\nMotionEnd\nSphere 1 -1 1 360\nColor [0 0 1]\nTranslate 0 0 1\n"
                "Polygon \"P\" [-3 -3 0 3 -3 0 3 3 0 -3 3 0]\nWorldEnd\n",
            hider);
        auto in = OIIO::ImageInput::open(deep);
        REQUIRE(in);
        REQUIRE(in->spec().deep);
        CHECK(in->spec().channelnames == std::vector<std::string>{"R", "G", "B", "A", "Z"});
        OIIO::DeepData dd;
        REQUIRE(in->read_native_deep_image(0, 0, dd));
        auto f = OIIO::ImageInput::open(flat);
        REQUIRE(f);
        std::vector<float> px(32 * 24 * 4);
        f->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data());
        int mixed = 0;
        double worst = 0;
        for (int p = 0; p < 32 * 24; ++p) {
            // Flatten: composite the samples front to back, "over".
            float c[4] = {0, 0, 0, 0}, zmin = 1e30f, zmax = 0, last = -1;
            for (int s = 0; s < dd.samples(p); ++s) {
                float a = dd.deep_value(p, 3, s), z = dd.deep_value(p, 4, s);
                CHECK(z >= last);  // sorted by depth
                last = z;
                for (int i = 0; i < 3; ++i) c[i] += (1 - c[3]) * dd.deep_value(p, i, s);
                c[3] += (1 - c[3]) * a;
                zmin = std::min(zmin, z), zmax = std::max(zmax, z);
            }
            for (int i = 0; i < 4; ++i)
                worst = std::max(worst, double(std::abs(c[i] - px[p * 4 + i])));
            if (zmax - zmin > 0.5f) ++mixed;
        }
        CHECK(worst < 1e-4);
        CHECK(mixed > 10);  // edge pixels keep both surfaces' samples at their own depths
    }
}

namespace {

// Every channel's values and names of an image file, read through OIIO as floats.
struct ReadBack {
    std::vector<std::string> channels;
    std::vector<OIIO::TypeDesc> formats;
    std::vector<float> pixels;
    int x = 0, y = 0, width = 0, height = 0;
    bool operator==(const ReadBack &o) const {
        return channels == o.channels && formats == o.formats && x == o.x && y == o.y &&
               width == o.width && height == o.height && pixels.size() == o.pixels.size() &&
               (pixels.empty() ||
                std::memcmp(pixels.data(), o.pixels.data(), pixels.size() * sizeof(float)) == 0);
    }
};

ReadBack readBack(const std::string &path) {
    ReadBack r;
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec &spec = in->spec();
    r.channels = spec.channelnames, r.formats = spec.channelformats;
    r.x = spec.x, r.y = spec.y, r.width = spec.width, r.height = spec.height;
    r.pixels.resize(size_t(spec.width) * spec.height * spec.nchannels);
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data());
    return r;
}

}  // namespace

TEST_CASE("a streamed display is the file written whole, whatever order its rows finish in") {
    // Layers (one in half), a crop window, exposure, and a PNG and a TIFF beside them (the full
    // frame, the rows outside the crop window final from the start).
    const fs::path dir = outputDir();
    const std::string rendered = (dir / "stream.exr").string();
    const std::string rib = test::orthoHeader(40, 37, 2, "gaussian 2 2") + "Exposure 1.5 2.2\n" +
                            "CropWindow 0.1 0.9 0.05 1\nOption \"limits\" \"bucketsize\" [8 8]\n" +
                            "Display \"" + rendered + "\" \"openexr\" \"rgba\"\n" + "Display \"+" +
                            rendered + "\" \"openexr\" \"color Cs\" \"string type\" [\"half\"]\n" +
                            "WorldBegin\nSurface \"matte\"\nLightSource \"ambientlight\" 1\n"
                            "Color [0.5 0.25 1]\nSphere 14 -14 14 360\nWorldEnd\n";
    Diagnostics quiet;
    auto scenes = test::parseScenes(rib, &quiet);
    RenderSettings settings;
    settings.summary = false;
    FrameResult frame = renderFrame(*scenes.at(0), settings, quiet);  // streamed by its buckets
    const ReadBack streamed = readBack(rendered);
    CHECK(streamed.channels.size() == 7);
    CHECK(streamed.y == 2);  // the crop window's first row

    // The same film through the writer that writes whole files, and streamed again with its
    // rows final in a shuffled order of bands; PNG and TIFF displays stream along.
    const Options &options = scenes[0]->options;
    FrameMetadata meta;
    meta.crop = PixelRect{4, 2, 36, 37};
    auto displaysTo = [&](const std::string &stem) {
        std::vector<DisplaySpec> d = options.displays;
        d[0].name = d[1].name = (dir / (stem + ".exr")).string();
        DisplaySpec png = d[0], tiff = d[0];
        png.name = (dir / (stem + ".png")).string(), png.type = "png";
        tiff.name = (dir / (stem + ".tif")).string(), tiff.type = "file";
        d.push_back(png);
        d.push_back(tiff);
        return d;
    };
    const std::vector<DisplaySpec> whole = displaysTo("whole"), bands = displaysTo("bands");
    writeDisplays(whole, *frame.film, options, meta, quiet);
    {
        DisplayWriter writer(bands, *frame.film, options, meta, quiet, true);
        std::vector<int> starts;
        for (int y = 0; y < 37; y += 5) starts.push_back(y);
        std::mt19937 random(5);
        std::shuffle(starts.begin(), starts.end(), random);
        for (int y : starts) writer.rowsFinal(y, y + 5);
        writer.finish();
    }
    CHECK(readBack(whole[0].name) == streamed);
    CHECK(readBack(bands[0].name) == streamed);
    for (size_t f : {size_t(2), size_t(3)}) {
        INFO(bands[f].name);
        CHECK(readBack(bands[f].name).pixels.size() == 40 * 37 * 4);
        CHECK(readBack(bands[f].name) == readBack(whole[f].name));
        CHECK(!fs::exists(bands[f].name + ".penumbra-tmp"));
    }
    CHECK(!fs::exists(bands[0].name + ".penumbra-tmp"));
    // Streamed, a file holds the band it writes; written whole, its image (what --stats counts).
    const uint64_t rowBytes = (32 * 7 + 40 * 4 + 40 * 4) * sizeof(float);  // EXR crop, PNG, TIFF
    {
        DisplayWriter writer(whole, *frame.film, options, meta, quiet, false);
        CHECK(writer.peakBytes() == (32 * 35 * 7 + 2 * 40 * 37 * 4) * sizeof(float));
    }
    {
        DisplayWriter writer(displaysTo("inorder"), *frame.film, options, meta, quiet, true);
        for (int y = 0; y < 37; y += 5) writer.rowsFinal(y, y + 5);
        writer.finish();
        CHECK(writer.peakBytes() > 0);
        CHECK(writer.peakBytes() <= 5 * rowBytes);
    }
    // The ray-traced hider's tiles stream their rows the same way.
    settings.hider = HiderKind::RayTrace;
    FrameResult traced = renderFrame(*scenes[0], settings, quiet);
    const std::vector<DisplaySpec> tracedWhole = displaysTo("traced");
    writeDisplays(tracedWhole, *traced.film, options, meta, quiet);
    CHECK(readBack(tracedWhole[0].name) == readBack(rendered));
    CHECK(fs::status(bands[0].name).permissions() == fs::status(whole[0].name).permissions());

    // While the frame renders its file has no name, so a render that stops or is killed before
    // finish() leaves no file behind; a display that cannot be written is an error at its
    // Display.
    std::vector<DisplaySpec> stopped = displaysTo("stopped");
    {
        DisplayWriter writer(stopped, *frame.film, options, meta, quiet, true);
        writer.rowsFinal(0, 20);
        for (size_t f : {size_t(0), size_t(2), size_t(3)}) {
            CHECK(!fs::exists(stopped[f].name));
            CHECK(!fs::exists(stopped[f].name + ".penumbra-tmp"));
        }
    }
    for (size_t f : {size_t(0), size_t(2), size_t(3)}) {
        CHECK(!fs::exists(stopped[f].name));
        CHECK(!fs::exists(stopped[f].name + ".penumbra-tmp"));
    }
    std::vector<DisplaySpec> nowhere = displaysTo("stopped");
    nowhere[0].name = nowhere[1].name = (dir / "no-such-folder" / "x.exr").string();
    nowhere[0].where = {"shot.rib", 7};
    try {
        DisplayWriter writer(nowhere, *frame.film, options, meta, quiet, true);
        writer.finish();
        FAIL("an EXR display in a missing folder was written");
    } catch (const RibError &e) {
        CHECK(e.where().line == 7);
        CHECK(std::string(e.what()).find("x.exr") != std::string::npos);
    }
}

TEST_CASE("a streamed display writes each row only once it is final") {
    // An output variable the test sets by hand: a row holds -1 until its band is final.
    ChannelLayout layout;
    layout.aovs.push_back({"v", 1, 0});
    layout.aovFloats = 1;
    Film film(40, 37, PixelFilterSpec{}, layout);
    for (int y = 0; y < 37; ++y)
        for (int x = 0; x < 40; ++x) film.setAov(x, y, 0, -1);
    DisplaySpec display;
    display.name = (outputDir() / "final.exr").string(), display.type = "openexr";
    display.mode = "float v";
    Options options;
    Diagnostics quiet;
    FrameMetadata meta;
    meta.crop = PixelRect{4, 2, 36, 37};
    {
        DisplayWriter writer({display}, film, options, meta, quiet, true);
        std::vector<int> starts;
        for (int y = 0; y < 37; y += 3) starts.push_back(y);
        std::mt19937 random(9);
        std::shuffle(starts.begin(), starts.end(), random);
        for (int y0 : starts) {
            for (int y = y0; y < std::min(y0 + 3, 37); ++y)
                for (int x = 0; x < 40; ++x) film.setAov(x, y, 0, float(y * 1000 + x));
            writer.rowsFinal(y0, y0 + 3);
        }
        writer.finish();
    }
    const ReadBack v = readBack(display.name);
    REQUIRE(v.pixels.size() == 32 * 35);
    int wrong = 0;
    for (int y = 0; y < 35; ++y)
        for (int x = 0; x < 32; ++x)
            wrong += v.pixels[size_t(y) * 32 + x] != float((y + 2) * 1000 + x + 4);
    CHECK(wrong == 0);
}
