#include "renderer/image/tifffile.h"

#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace penumbra {

namespace {

uint16_t compressionOf(const std::string *name) {
    std::string n = name ? name->substr(0, name->find(':')) : "zip";
    if (n == "none") return COMPRESSION_NONE;
    if (n == "lzw") return COMPRESSION_LZW;
    if (n == "packbits") return COMPRESSION_PACKBITS;
    return COMPRESSION_ADOBE_DEFLATE;  // "zip": OIIO's default, and an unknown name's
}

// libtiff reports through handlers; the last error is kept for the caller (per thread: frames
// may be written while others render).
thread_local char lastError[256];
void onError(const char *module, const char *fmt, va_list ap) {
    int n = std::snprintf(lastError, sizeof lastError, "%s: ", module ? module : "libtiff");
    if (n > 0 && size_t(n) < sizeof lastError)
        std::vsnprintf(lastError + n, sizeof lastError - size_t(n), fmt, ap);
}

}  // namespace

std::string writeTiff(const std::string &path, const Image &image) {
    int w = image.width, h = image.height, nch = image.channelCount();
    if (nch < 1 || w < 1 || h < 1) return "no pixels to write";
    // Half is stored as float, as OIIO's TIFF writer does.
    PixelType type = image.types[0] == PixelType::Half ? PixelType::Float : image.types[0];
    int bits = type == PixelType::UInt8 ? 8 : type == PixelType::Float ? 32 : 16;
    bool isFloat = type == PixelType::Float;
    TIFFSetErrorHandler(onError);
    TIFFSetWarningHandler(nullptr);
    lastError[0] = 0;
    std::unique_ptr<TIFF, void (*)(TIFF *)> tif(TIFFOpen(path.c_str(), "w"), &TIFFClose);
    if (!tif) return lastError[0] ? lastError : "cannot open it for writing";
    TIFF *t = tif.get();
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, uint32_t(w));
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, uint32_t(h));
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, uint16_t(nch));
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, uint16_t(bits));
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, isFloat ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT);
    bool rgb = nch >= 3;
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, rgb ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
    int colour = rgb ? 3 : 1;
    if (nch > colour) {
        std::vector<uint16_t> extra;
        for (int c = colour; c < nch; ++c)
            extra.push_back(image.channels[size_t(c)] == "A" ? EXTRASAMPLE_ASSOCALPHA
                                                             : EXTRASAMPLE_UNSPECIFIED);
        TIFFSetField(t, TIFFTAG_EXTRASAMPLES, uint16_t(extra.size()), extra.data());
    }
    uint16_t compression = compressionOf(image.attributes.findText("compression"));
    TIFFSetField(t, TIFFTAG_COMPRESSION, compression);
    if ((compression == COMPRESSION_LZW || compression == COMPRESSION_ADOBE_DEFLATE) && !isFloat)
        TIFFSetField(t, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t, 0));
    if (const std::string *d = image.attributes.findText("ImageDescription"))
        TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, d->c_str());
    if (const std::string *s = image.attributes.findText("Software"))
        TIFFSetField(t, TIFFTAG_SOFTWARE, s->c_str());
    if (const std::vector<float> *m = image.attributes.findFloats("worldtocamera", 16))
        TIFFSetField(t, TIFFTAG_PIXAR_MATRIX_WORLDTOCAMERA, m->data());
    if (const std::vector<float> *m = image.attributes.findFloats("worldtoscreen", 16))
        TIFFSetField(t, TIFFTAG_PIXAR_MATRIX_WORLDTOSCREEN, m->data());

    size_t rowValues = size_t(w) * size_t(nch);
    std::vector<unsigned char> row(rowValues * size_t(bits / 8));
    for (int y = 0; y < h; ++y) {
        const float *in = image.pixels.data() + size_t(y) * rowValues;
        for (size_t i = 0; i < rowValues; ++i) {
            float v = in[i];
            if (type == PixelType::Float) {
                std::memcpy(&row[4 * i], &v, 4);
            } else {
                float max = type == PixelType::UInt8 ? 255.0f : 65535.0f;
                v = v > 0 ? std::min(v, 1.0f) : 0.0f;  // NaN too
                auto q = uint16_t(std::lround(v * max));
                if (type == PixelType::UInt8)
                    row[i] = uint8_t(q);
                else
                    std::memcpy(&row[2 * i], &q, 2);
            }
        }
        if (TIFFWriteScanline(t, row.data(), uint32_t(y), 0) < 0)
            return lastError[0] ? lastError : "the write failed";
    }
    if (!TIFFFlush(t)) return lastError[0] ? lastError : "the write failed";
    return "";
}

}  // namespace penumbra
