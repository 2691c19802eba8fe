// The image type's own helpers: lookup of attributes regardless of case, and the bilinear
// interpolation the cube-face resampler uses, against OpenImageIO's interppixel.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>

#include "renderer/image/image.h"

using namespace penumbra;

TEST_CASE("attributes are found regardless of case, matrices by their size") {
    ImageAttributes a;
    a.text["ImageDescription"] = "words";
    a.floats["worldToCamera"] = std::vector<float>(16, 1.0f);
    a.floats["penumbra:shutter"] = {0, 1};
    REQUIRE(a.findText("imagedescription"));
    CHECK(*a.findText("imagedescription") == "words");
    CHECK(a.findFloats("worldtocamera", 16) != nullptr);
    CHECK(a.findFloats("penumbra:shutter", 16) == nullptr);
    CHECK(a.findFloats("penumbra:shutter", 2) != nullptr);
    CHECK(a.findText("Software") == nullptr);
}

TEST_CASE("interpolateClamped equals OIIO's interppixel with WrapClamp, to the bit") {
    const int w = 7, h = 5, n = 3;
    Image image;
    image.width = w, image.height = h;
    image.channels = {"R", "G", "B"};
    image.types.assign(3, PixelType::Float);
    for (int i = 0; i < w * h * n; ++i) image.pixels.push_back(float((i * 7919) % 101) / 37.0f);
    OIIO::ImageBuf buf(OIIO::ImageSpec(w, h, n, OIIO::TypeDesc::FLOAT));
    buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.pixels.data());
    int tested = 0;
    for (float y = -1.3f; y < h + 1.5f; y += 0.37f)
        for (float x = -1.1f; x < w + 1.5f; x += 0.29f) {
            float ours[n], theirs[n];
            interpolateClamped(image, x, y, ours);
            buf.interppixel(x, y, theirs, OIIO::ImageBuf::WrapClamp);
            for (int c = 0; c < n; ++c) {
                INFO(x << " " << y << " channel " << c);
                CHECK(ours[c] == theirs[c]);
            }
            ++tested;
        }
    CHECK(tested > 300);
}
