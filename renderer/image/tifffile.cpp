#include "renderer/image/tifffile.h"

#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include <unistd.h>

namespace penumbra {

namespace {

uint16_t compressionOf(const std::string *name) {
    std::string n = name ? name->substr(0, name->find(':')) : "zip";
    if (n == "none") return COMPRESSION_NONE;
    if (n == "lzw") return COMPRESSION_LZW;
    if (n == "packbits") return COMPRESSION_PACKBITS;
    return COMPRESSION_ADOBE_DEFLATE;  // "zip": OIIO's default, and an unknown name's
}

// libtiff's errors for one file go to that file's handler (not the process-wide one, which the
// image library's own TIFF reader sets too): the last one is kept in `*why`.
int keepError(TIFF *, void *why, const char *module, const char *fmt, va_list ap) {
    char message[256];
    std::vsnprintf(message, sizeof message, fmt, ap);
    *static_cast<std::string *>(why) = std::string(module ? module : "libtiff") + ": " + message;
    return 1;
}
int ignoreWarning(TIFF *, void *, const char *, const char *, va_list) { return 1; }

using TiffFile = std::unique_ptr<TIFF, void (*)(TIFF *)>;

TiffFile openTiff(const std::string &path, const char *mode, std::string *why) {
    std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions *)> opts(TIFFOpenOptionsAlloc(),
                                                                       &TIFFOpenOptionsFree);
    TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), keepError, why);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), ignoreWarning, nullptr);
    return TiffFile(TIFFOpenExt(path.c_str(), mode, opts.get()), &TIFFClose);
}

}  // namespace

TiffScanlineWriter::TiffScanlineWriter(const std::string &path, const Image &image, int fd)
    : tif_(nullptr, &TIFFClose),
      width_(image.width),
      height_(image.height),
      channels_(image.channelCount()) {
    const int w = width_, h = height_, nch = channels_;
    if (nch < 1 || w < 1 || h < 1) throw std::runtime_error("no pixels to write");
    // Half is stored as float, as OIIO's TIFF writer does.
    type_ = image.types[0] == PixelType::Half ? PixelType::Float : image.types[0];
    int bits = type_ == PixelType::UInt8 ? 8 : type_ == PixelType::Float ? 32 : 16;
    bool isFloat = type_ == PixelType::Float;
    why_ = std::make_unique<std::string>();
    if (fd >= 0) {
        // (A duplicate of `fd`, which TIFFClose closes: the caller's stays open.)
        int own = ::dup(fd);
        std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions *)> opts(TIFFOpenOptionsAlloc(),
                                                                           &TIFFOpenOptionsFree);
        TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), keepError, why_.get());
        TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), ignoreWarning, nullptr);
        if (own >= 0) tif_.reset(TIFFFdOpenExt(own, path.c_str(), "w", opts.get()));
        if (own >= 0 && !tif_) ::close(own);
    } else {
        tif_ = openTiff(path, "w", why_.get());
    }
    if (!tif_) throw std::runtime_error(why_->empty() ? "cannot open it for writing" : *why_);
    TIFF *t = tif_.get();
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
    row_.resize(size_t(w) * size_t(nch) * size_t(bits / 8));
}

TiffScanlineWriter::~TiffScanlineWriter() = default;

void TiffScanlineWriter::writeRows(const float *band, int count) {
    count = std::min(count, height_ - rows_);
    if (!tif_) throw std::runtime_error("the file is closed");
    const size_t rowValues = size_t(width_) * size_t(channels_);
    for (int y = 0; y < count; ++y) {
        const float *in = band + size_t(y) * rowValues;
        for (size_t i = 0; i < rowValues; ++i) {
            float v = in[i];
            if (type_ == PixelType::Float) {
                std::memcpy(&row_[4 * i], &v, 4);
            } else {
                auto q = uint16_t(quantizedCode(v, type_ == PixelType::UInt8 ? 255u : 65535u));
                if (type_ == PixelType::UInt8)
                    row_[i] = uint8_t(q);
                else
                    std::memcpy(&row_[2 * i], &q, 2);
            }
        }
        if (TIFFWriteScanline(tif_.get(), row_.data(), uint32_t(rows_), 0) < 0)
            throw std::runtime_error(why_->empty() ? "the write failed" : *why_);
        ++rows_;
    }
}

void TiffScanlineWriter::close() {
    if (!tif_) return;
    const bool flushed = TIFFFlush(tif_.get());
    tif_.reset();
    if (!flushed) throw std::runtime_error(why_->empty() ? "the write failed" : *why_);
}

std::string writeTiff(const std::string &path, const Image &image) {
    return writeWhole(image, [&] { return std::make_unique<TiffScanlineWriter>(path, image); });
}

bool isTiffFile(const std::string &path) {
    unsigned char magic[4] = {0, 0, 0, 0};
    std::unique_ptr<FILE, int (*)(FILE *)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f || std::fread(magic, 1, 4, f.get()) != 4) return false;
    return (magic[0] == 'I' && magic[1] == 'I' && magic[2] == 42 && magic[3] == 0) ||
           (magic[0] == 'M' && magic[1] == 'M' && magic[2] == 0 && magic[3] == 42);
}

bool readTiff(const std::string &path, Image &image, bool pixels, std::string *error) {
    error->clear();
    std::string why;
    TiffFile tif = openTiff(path, "r", &why);
    if (!tif) {
        *error = why.empty() ? "cannot read it as a TIFF file" : why;
        return false;
    }
    TIFF *t = tif.get();
    uint32_t w = 0, h = 0;
    uint16_t spp = 1, bps = 1, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
    TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(t, TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
    if (w == 0 || h == 0 || spp == 0 || w > (1u << 20) || h > (1u << 20)) {
        *error = "it has no pixels, or implausibly many";
        return false;
    }
    image = Image{};
    image.width = image.fullWidth = int(w);
    image.height = image.fullHeight = int(h);
    bool isFloat = format == SAMPLEFORMAT_IEEEFP && bps == 32;
    PixelType type = isFloat     ? PixelType::Float
                     : bps == 8  ? PixelType::UInt8
                     : bps == 16 ? PixelType::UInt16
                                 : PixelType::Float;
    static const char *const rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < spp; ++c) {
        image.channels.push_back(spp == 1 ? "Y" : c < 4 ? rgba[c] : "channel" + std::to_string(c));
        image.types.push_back(type);
    }
    char *text = nullptr;
    if (TIFFGetField(t, TIFFTAG_IMAGEDESCRIPTION, &text) && text)
        image.attributes.text["ImageDescription"] = text;
    if (TIFFGetField(t, TIFFTAG_SOFTWARE, &text) && text) image.attributes.text["Software"] = text;
    float *m = nullptr;
    if (TIFFGetField(t, TIFFTAG_PIXAR_MATRIX_WORLDTOCAMERA, &m) && m)
        image.attributes.floats["worldtocamera"].assign(m, m + 16);
    if (TIFFGetField(t, TIFFTAG_PIXAR_MATRIX_WORLDTOSCREEN, &m) && m)
        image.attributes.floats["worldtoscreen"].assign(m, m + 16);
    if (!pixels) return true;
    if (!isFloat || planar != PLANARCONFIG_CONTIG) return false;  // the image library's
    size_t rowValues = size_t(w) * spp;
    image.pixels.assign(rowValues * h, 0.0f);
    auto fail = [&] {
        *error = why.empty() ? "cannot read its pixels" : why;
        return false;
    };
    if (TIFFIsTiled(t)) {
        uint32_t tw = 0, th = 0;
        TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw);
        TIFFGetField(t, TIFFTAG_TILELENGTH, &th);
        if (tw == 0 || th == 0 || tw > 65536 || th > 65536) return fail();
        std::vector<float> tile(size_t(tw) * th * spp);
        if (TIFFTileSize(t) != tmsize_t(tile.size() * sizeof(float))) return fail();
        for (uint32_t ty = 0; ty < h; ty += th)
            for (uint32_t tx = 0; tx < w; tx += tw) {
                if (TIFFReadTile(t, tile.data(), tx, ty, 0, 0) < 0) return fail();
                for (uint32_t y = ty; y < std::min(h, ty + th); ++y) {
                    size_t n = size_t(std::min(w, tx + tw) - tx) * spp;
                    std::memcpy(&image.pixels[size_t(y) * rowValues + size_t(tx) * spp],
                                &tile[size_t(y - ty) * tw * spp], n * sizeof(float));
                }
            }
    } else {
        if (TIFFScanlineSize(t) != tmsize_t(rowValues * sizeof(float))) return fail();
        for (uint32_t y = 0; y < h; ++y)
            if (TIFFReadScanline(t, &image.pixels[size_t(y) * rowValues], y, 0) < 0) return fail();
    }
    return true;
}

}  // namespace penumbra
