// Image files: OpenEXR, PNG and TIFF written natively read back in OpenImageIO as OIIO's own
// writers' files do; other formats go through the plugin; nothing half-written is left behind.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "renderer/image/exrfile.h"
#include "renderer/image/imagefile.h"
#include "renderer/image/pngfile.h"
#include "renderer/image/tifffile.h"
#include "scratch.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

// One directory for the process (ctest runs each case in its own), removed at exit.
fs::path scratch() {
    static const penumbra::test::Scratch d("imagefile");
    return d.dir;
}

// A w x h image of `names` channels, each value a different multiple of 1/255 (so that 8-bit
// quantization keeps it), with alpha below colour where there is alpha.
Image testImage(int w, int h, std::vector<std::string> names, PixelType type) {
    Image image;
    image.width = w, image.height = h;
    image.channels = names;
    image.types.assign(names.size(), type);
    int nch = int(names.size()), alpha = image.channelIndex("A");
    for (int p = 0; p < w * h; ++p)
        for (int c = 0; c < nch; ++c) {
            int q = (p * 37 + c * 91) % 256;
            if (alpha >= 0 && c != alpha) q = q * ((p * 53) % 256) / 255;  // premultiplied
            if (c == alpha) q = (p * 53) % 256;
            image.pixels.push_back(float(q) / 255.0f);
        }
    image.attributes.text["Software"] = "test";
    image.attributes.text["ImageDescription"] = "a test image";
    image.attributes.text["penumbra:fingerprint"] = "0123456789abcdef";
    image.attributes.ints["penumbra:frame"] = 7;
    std::vector<float> m(16);
    for (int i = 0; i < 16; ++i) m[size_t(i)] = float(i) * 0.5f;
    image.attributes.floats["worldtocamera"] = m;
    image.attributes.floats["worldtoscreen"] = m;
    image.attributes.floats["penumbra:shutter"] = {0.25f, 0.5f};
    return image;
}

// What OIIO reads from a file: its spec and its pixels as float.
struct Read {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
};
Read oiioRead(const std::string &path) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    Read r{in->spec(), {}};
    r.pixels.resize(size_t(r.spec.image_pixels()) * size_t(r.spec.nchannels));
    REQUIRE(in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data()));
    return r;
}

// 8-bit codes of [0, 1] values: OIIO converts by multiplying with 1/255, not dividing by 255.
std::vector<long> codes(const std::vector<float> &v) {
    std::vector<long> out;
    for (float f : v) out.push_back(std::lround(f * 255.0f));
    return out;
}

}  // namespace

TEST_CASE("native OpenEXR: half and float channels, the crop window and the attributes") {
    Image image = testImage(6, 4, {"R", "G", "B", "A", "Z"}, PixelType::Float);
    image.types[1] = PixelType::Half;
    image.x = 3, image.y = 2, image.fullWidth = 20, image.fullHeight = 10;
    image.pixels[4] = 1e30f;  // a far depth keeps its float
    image.attributes.text["compression"] = "piz";
    std::string path = (scratch() / "native.exr").string();
    REQUIRE(writeImageFile(path, "openexr", image) == "");
    CHECK(!fs::exists(path + ".penumbra-tmp"));
    Read r = oiioRead(path);
    CHECK(r.spec.width == 6);
    CHECK(r.spec.height == 4);
    CHECK(r.spec.x == 3);
    CHECK(r.spec.y == 2);
    CHECK(r.spec.full_width == 20);
    CHECK(r.spec.full_height == 10);
    CHECK(r.spec.channelformat(0) == OIIO::TypeDesc::FLOAT);
    CHECK(r.spec.channelformat(1) == OIIO::TypeDesc::HALF);
    CHECK(r.spec.get_string_attribute("compression") == "piz");
    CHECK(r.spec.get_string_attribute("ImageDescription") == "a test image");
    CHECK(r.spec.get_string_attribute("penumbra:fingerprint") == "0123456789abcdef");
    CHECK(r.spec.get_int_attribute("penumbra:frame") == 7);
    const OIIO::ParamValue *wc = r.spec.find_attribute("worldtocamera", OIIO::TypeMatrix);
    REQUIRE(wc);
    CHECK(static_cast<const float *>(wc->data())[6] == 3.0f);  // row 1, column 2
    CHECK(r.spec.find_attribute("worldtoscreen", OIIO::TypeMatrix) != nullptr);
    // OIIO orders R G B A Z as written: values exact in float, to half's precision in half.
    for (size_t p = 0; p < 24; ++p)
        for (size_t c = 0; c < 5; ++c) {
            float want = image.pixels[p * 5 + c], got = r.pixels[p * 5 + c];
            if (c == 1)
                CHECK(got == Approx(want).margin(1e-3));
            else
                CHECK(got == want);
        }
    // The header alone, read natively, under OIIO's names.
    Image header;
    ReadOptions headerOnly;
    headerOnly.pixels = false;
    REQUIRE(readImageFile(path, header, headerOnly) == "");
    CHECK(header.width == 6);
    CHECK(header.x == 3);
    REQUIRE(header.attributes.findText("ImageDescription"));
    CHECK(*header.attributes.findText("ImageDescription") == "a test image");
    CHECK(header.attributes.findFloats("worldtocamera", 16) != nullptr);
    CHECK(header.attributes.findFloats("worldtoscreen", 16) != nullptr);
    CHECK(header.attributes.ints.at("penumbra:frame") == 7);
}

TEST_CASE("native OpenEXR: the same bytes whatever threads compress it, and its pixels") {
    // 64 rows: four zip chunks of 16 rows, so that two threads share them.
    Image image = testImage(40, 64, {"R", "G", "B", "A"}, PixelType::Float);
    image.attributes.text["compression"] = "zip";
    std::vector<std::string> bytes;
    for (int threads : {1, 2, 3}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        std::string path = (scratch() / ("threads" + std::to_string(threads) + ".exr")).string();
        REQUIRE(writeImageFile(path, "openexr", image) == "");
        std::ifstream in(path, std::ios::binary);
        bytes.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        CHECK(oiioRead(path).pixels == image.pixels);
    }
    CHECK(bytes[0].size() > 1000);
    CHECK(bytes[1] == bytes[0]);
    CHECK(bytes[2] == bytes[0]);
}

TEST_CASE("native OpenEXR: zip takes a zlib level after a colon, level 1 when none is named") {
    // Smooth floats with noise in their low bits, as a render's are: the level changes the size.
    Image image = testImage(64, 64, {"R", "G", "B", "A"}, PixelType::Float);
    for (size_t i = 0; i < image.pixels.size(); ++i)
        image.pixels[i] = std::sin(float(i) * 0.01f) + float((i * 2654435761u) % 1000) * 1e-6f;
    auto written = [&](const std::string &compression) {
        image.attributes.text["compression"] = compression;
        std::string path = (scratch() / ("level-" + compression + ".exr")).string();
        REQUIRE(writeImageFile(path, "openexr", image) == "");
        CHECK(oiioRead(path).pixels == image.pixels);
        std::ifstream in(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    const std::string plain = written("zip"), fast = written("zip:1"), small = written("zip:9");
    CHECK(plain == fast);
    CHECK(small.size() < fast.size());
    written("zips:9");  // one row per chunk: too short here for the level to show
    // A level out of range falls back to the default (a Display naming one is refused earlier).
    CHECK(written("zip:0") == plain);
}

TEST_CASE("native PNG matches OIIO's PNG writer to the bit, alpha divided out, text kept") {
    for (int channels : {1, 2, 3, 4})
        for (PixelType type : {PixelType::UInt8, PixelType::UInt16}) {
            std::vector<std::string> names = {"R", "G", "B", "A"};
            if (channels == 1) names = {"Y"};
            if (channels == 2) names = {"Y", "A"};
            if (channels == 3) names = {"R", "G", "B"};
            INFO(channels << " channels, " << (type == PixelType::UInt8 ? 8 : 16) << " bits");
            Image image = testImage(9, 7, names, type);
            std::string native = (scratch() / "native.png").string(),
                        viaOiio = (scratch() / "oiio.png").string();
            REQUIRE(writeImageFile(native, "png", image) == "");
            REQUIRE(imageLibrary().write(viaOiio, "png", image) == "");
            Read a = oiioRead(native), b = oiioRead(viaOiio);
            CHECK(a.spec.nchannels == channels);
            CHECK(a.spec.format == b.spec.format);
            CHECK(a.pixels == b.pixels);
            CHECK(a.spec.get_string_attribute("ImageDescription") == "a test image");
            CHECK(a.spec.get_string_attribute("penumbra:fingerprint") == "0123456789abcdef");
            // The header alone, read natively (what --resume asks of a finished frame).
            REQUIRE(isPngFile(native));
            Image header;
            ReadOptions headerOnly;
            headerOnly.pixels = false;
            REQUIRE(readImageFile(native, header, headerOnly) == "");
            CHECK(header.width == 9);
            CHECK(header.height == 7);
            CHECK(header.channelCount() == channels);
            CHECK(header.types[0] == type);
            REQUIRE(header.attributes.findText("penumbra:fingerprint"));
            CHECK(*header.attributes.findText("penumbra:fingerprint") == "0123456789abcdef");
            REQUIRE(header.attributes.findText("ImageDescription"));
            CHECK(*header.attributes.findText("ImageDescription") == "a test image");
        }
}

TEST_CASE("native TIFF reads back in OIIO as OIIO's own TIFF does, with the camera") {
    for (int channels : {1, 2, 3, 4, 5})
        for (PixelType type :
             {PixelType::UInt8, PixelType::UInt16, PixelType::Half, PixelType::Float}) {
            std::vector<std::string> names = {"R", "G", "B", "A", "Z"};
            names.resize(size_t(channels));
            if (channels == 1) names = {"Z"};
            if (channels == 2) names = {"Y", "A"};
            INFO(channels << " channels, type " << int(type));
            Image image = testImage(9, 7, names, type);
            image.attributes.text["compression"] = channels == 1 ? "lzw" : "zip";
            std::string native = (scratch() / "native.tif").string(),
                        viaOiio = (scratch() / "oiio.tif").string();
            REQUIRE(writeImageFile(native, "tiff", image) == "");
            REQUIRE(imageLibrary().write(viaOiio, "tiff", image) == "");
            Read a = oiioRead(native), b = oiioRead(viaOiio);
            CHECK(a.spec.nchannels == channels);
            CHECK(a.spec.format == b.spec.format);
            CHECK(a.spec.alpha_channel == b.spec.alpha_channel);
            CHECK(a.pixels == b.pixels);
            CHECK(a.spec.get_string_attribute("ImageDescription") == "a test image");
            CHECK(a.spec.get_string_attribute("compression") ==
                  b.spec.get_string_attribute("compression"));
            const OIIO::ParamValue *wc = a.spec.find_attribute("worldtocamera", OIIO::TypeMatrix);
            REQUIRE(wc);
            CHECK(static_cast<const float *>(wc->data())[6] == 3.0f);
            CHECK(a.spec.find_attribute("worldtoscreen", OIIO::TypeMatrix) != nullptr);
        }
}

TEST_CASE("float TIFF is read natively, in strips or tiles, as OIIO reads it") {
    Image depth = testImage(37, 21, {"Z"}, PixelType::Float);
    for (float &v : depth.pixels) v = v * 100 + 0.125f;
    std::string strips = (scratch() / "strips.tif").string(),
                tiles = (scratch() / "tiles.tif").string();
    REQUIRE(writeImageFile(strips, "tiff", depth) == "");
    {  // A tiled file, as OIIO's maketx writes maps, with a ragged last row and column of tiles.
        OIIO::ImageSpec spec(37, 21, 1, OIIO::TypeDesc::FLOAT);
        spec.tile_width = spec.tile_height = 16;
        spec.attribute("ImageDescription", "tiled");
        auto out = OIIO::ImageOutput::create(tiles);
        REQUIRE(out->open(tiles, spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, depth.pixels.data()));
        out->close();
    }
    for (const std::string &path : {strips, tiles}) {
        INFO(path);
        REQUIRE(isTiffFile(path));
        Image native;
        std::string error;
        REQUIRE(readTiff(path, native, true, &error));
        CHECK(error == "");
        Read r = oiioRead(path);
        CHECK(native.width == r.spec.width);
        CHECK(native.height == r.spec.height);
        CHECK(native.pixels == r.pixels);
    }
    Image header;
    std::string error;
    REQUIRE(readTiff(strips, header, false, &error));
    CHECK(header.attributes.findFloats("worldtocamera", 16) != nullptr);
    REQUIRE(header.attributes.findText("ImageDescription"));
    CHECK(*header.attributes.findText("ImageDescription") == "a test image");
    // 8-bit pixels are the image library's: the header is read, the pixels are not.
    Image eight = testImage(4, 4, {"R", "G", "B"}, PixelType::UInt8);
    std::string eightPath = (scratch() / "eight.tif").string();
    REQUIRE(writeImageFile(eightPath, "tiff", eight) == "");
    Image none;
    CHECK(!readTiff(eightPath, none, true, &error));
    CHECK(error == "");
    CHECK(readTiff(eightPath, none, false, &error));
    // A shadow map from the depth map is the same floats and camera.
    std::string shad = (scratch() / "made.shad").string();
    REQUIRE(makeTextureFile(TextureKind::Shadow, strips, shad, "") == "");
    Image made;
    REQUIRE(readImageFile(shad, made) == "");
    CHECK(made.pixels == depth.pixels);
    REQUIRE(made.attributes.findFloats("worldtoscreen", 16));
    CHECK(*made.attributes.findFloats("worldtoscreen", 16) ==
          *depth.attributes.findFloats("worldtoscreen", 16));
}

TEST_CASE("other formats go through the plugin, and a failed write leaves no file") {
    Image image = testImage(5, 3, {"R", "G", "B"}, PixelType::UInt8);
    std::string tif = (scratch() / "plugin.tif").string();
    REQUIRE(writeImageFile(tif, "", image) == "");
    // Read back through the plugin.
    Image back;
    REQUIRE(readImageFile(tif, back) == "");
    CHECK(codes(back.pixels) == codes(image.pixels));
    CHECK(back.types[0] == PixelType::UInt8);
    // Another format: OIIO's own (a Targa).
    std::string tga = (scratch() / "plugin.tga").string();
    REQUIRE(writeImageFile(tga, "", image) == "");
    Read r = oiioRead(tga);
    CHECK(codes(r.pixels) == codes(image.pixels));
    // A deep OpenEXR goes through the plugin as well.
    Image deep;
    deep.width = 2, deep.height = 1;
    deep.channels = {"R", "G", "B", "A", "Z"};
    deep.types.assign(5, PixelType::Float);
    deep.deepCounts = {2, 0};
    deep.pixels = {0.1f, 0.2f, 0.3f, 0.5f, 1.0f, 0.4f, 0.4f, 0.4f, 0.5f, 2.0f};
    std::string deepPath = (scratch() / "deep.exr").string();
    REQUIRE(writeImageFile(deepPath, "openexr", deep) == "");
    auto in = OIIO::ImageInput::open(deepPath);
    REQUIRE(in);
    CHECK(in->spec().deep);
    // Into a folder that does not exist: why, and nothing under either name.
    for (const char *format : {"openexr", "png", "tiff"}) {
        INFO(format);
        std::string bad = (scratch() / "missing" / "x.img").string();
        CHECK(writeImageFile(bad, format, image) != "");
        CHECK(!fs::exists(bad));
        CHECK(!fs::exists(bad + ".penumbra-tmp"));
    }
    // Not an image at all.
    std::string text = (scratch() / "text.exr").string();
    std::ofstream(text) << "not an image";
    Image none;
    CHECK(readImageFile(text, none) != "");
    ReadOptions headerOnly;
    headerOnly.pixels = false;
    CHECK(readImageFile(text, none, headerOnly) != "");
    CHECK(!isExrFile(text));
}
