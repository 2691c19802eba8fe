#include "renderer/image/pngfile.h"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace penumbra {

namespace {

// libpng reports errors by longjmp: only plain values live in the frames it jumps over, one
// per step of a file (its header, a band of rows, its end).
bool startPng(png_structp png, png_infop info, FILE *file, int width, int height, int colorType,
              int depth, png_text *text, int ntext) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_init_io(png, file);
    // zlib level 3 with adaptive filters: half the time of the default 6, 13% larger files.
    png_set_compression_level(png, 3);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), depth, colorType,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (ntext > 0) png_set_text(png, info, text, ntext);
    png_write_info(png, info);
    return true;
}

bool writePngRows(png_structp png, png_bytep first, size_t rowBytes, int count) {
    if (setjmp(png_jmpbuf(png))) return false;
    for (int y = 0; y < count; ++y) png_write_row(png, first + rowBytes * size_t(y));
    return true;
}

bool endPng(png_structp png) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_write_end(png, nullptr);
    return true;
}

// The header and text chunks, with the same care about longjmp as writeRows.
bool readInfo(FILE *file, png_uint_32 *width, png_uint_32 *height, int *channels, int *depth,
              std::vector<std::pair<std::string, std::string>> *text) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    png_init_io(png, file);
    png_read_info(png, info);
    *width = png_get_image_width(png, info);
    *height = png_get_image_height(png, info);
    *channels = png_get_channels(png, info);
    *depth = png_get_bit_depth(png, info);
    png_textp chunks = nullptr;
    int n = png_get_text(png, info, &chunks, nullptr);
    for (int i = 0; i < n; ++i)
        if (chunks[i].key && chunks[i].text)
            text->emplace_back(chunks[i].key, std::string(chunks[i].text, chunks[i].text_length));
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

}  // namespace

bool isPngFile(const std::string &path) {
    png_byte signature[8] = {0};
    std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
    return file && std::fread(signature, 1, 8, file.get()) == 8 &&
           png_sig_cmp(signature, 0, 8) == 0;
}

std::string readPngHeader(const std::string &path, Image &image) {
    std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!file) return "cannot open it";
    png_uint_32 w = 0, h = 0;
    int channels = 0, depth = 0;
    std::vector<std::pair<std::string, std::string>> text;
    if (!readInfo(file.get(), &w, &h, &channels, &depth, &text)) return "not a readable PNG file";
    image = Image{};
    image.width = image.fullWidth = int(w);
    image.height = image.fullHeight = int(h);
    static const char *const names[4][4] = {
        {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    for (int c = 0; c < std::clamp(channels, 1, 4); ++c) {
        image.channels.push_back(names[std::clamp(channels, 1, 4) - 1][c]);
        image.types.push_back(depth == 16 ? PixelType::UInt16 : PixelType::UInt8);
    }
    for (const auto &[key, value] : text)
        image.attributes.text[key == "Description" ? "ImageDescription" : key] = value;
    return "";
}

PngScanlineWriter::PngScanlineWriter(const std::string &path, const Image &image, int fd)
    : width_(image.width), height_(image.height), channels_(image.channelCount()) {
    if (channels_ < 1 || channels_ > 4)
        throw std::runtime_error("PNG holds 1 to 4 channels, not " + std::to_string(channels_));
    wide_ = image.types[0] == PixelType::UInt16;
    alpha_ = image.channelIndex("A");
    int colorType = channels_ == 1   ? PNG_COLOR_TYPE_GRAY
                    : channels_ == 2 ? PNG_COLOR_TYPE_GRAY_ALPHA
                    : channels_ == 3 ? PNG_COLOR_TYPE_RGB
                                     : PNG_COLOR_TYPE_RGB_ALPHA;
    // Text attributes as text chunks; OIIO reads "Description" back as ImageDescription.
    std::vector<std::string> keys, values;
    for (const auto &[name, value] : image.attributes.text) {
        if (name == "compression") continue;
        keys.push_back(name == "ImageDescription" ? "Description" : name.substr(0, 79));
        values.push_back(value);
    }
    std::vector<png_text> text(keys.size());
    for (size_t i = 0; i < keys.size(); ++i) {
        text[i].compression = PNG_TEXT_COMPRESSION_NONE;
        text[i].key = keys[i].data();
        text[i].text = values[i].data();
        text[i].text_length = values[i].size();
    }
    // (A duplicate of `fd`: closing the FILE leaves the caller's descriptor open.)
    int own = fd >= 0 ? ::dup(fd) : -1;
    file_ = fd >= 0 ? (own >= 0 ? ::fdopen(own, "wb") : nullptr) : std::fopen(path.c_str(), "wb");
    if (!file_) {
        if (own >= 0) ::close(own);
        throw std::runtime_error("cannot open it for writing");
    }
    png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (png_) info_ = png_create_info_struct(png_);
    if (!png_ || !info_) fail("libpng cannot start");
    if (!startPng(png_, info_, file_, width_, height_, colorType, wide_ ? 16 : 8, text.data(),
                  int(text.size())))
        fail("libpng failed to write it");
}

PngScanlineWriter::~PngScanlineWriter() { release(); }

void PngScanlineWriter::release() {
    if (png_) png_destroy_write_struct(&png_, &info_);
    png_ = nullptr, info_ = nullptr;
    if (file_) std::fclose(file_);
    file_ = nullptr;
}

void PngScanlineWriter::fail(const std::string &why) {
    release();
    throw std::runtime_error(why);
}

void PngScanlineWriter::writeRows(const float *band, int count) {
    count = std::min(count, height_ - rows_);
    if (count <= 0) return;
    if (!png_) throw std::runtime_error("the file is closed");
    const int nch = channels_;
    const unsigned max = wide_ ? 65535u : 255u;
    const size_t rowBytes = size_t(width_) * size_t(nch) * (wide_ ? 2 : 1);
    bytes_.resize(rowBytes * size_t(count));
    unsigned v[4];
    for (size_t p = 0; p < size_t(width_) * size_t(count); ++p) {
        for (int c = 0; c < nch; ++c) v[c] = quantizedCode(band[p * nch + c], max);
        // PNG colour is not multiplied by alpha: divided back in integers, as OIIO does.
        if (alpha_ >= 0 && v[alpha_])
            for (int c = 0; c < nch; ++c)
                if (c != alpha_) v[c] = std::min(max, v[c] * max / v[alpha_]);
        for (int c = 0; c < nch; ++c) {
            if (wide_) {  // PNG's 16-bit samples are big-endian
                bytes_[(p * nch + c) * 2] = png_byte(v[c] >> 8);
                bytes_[(p * nch + c) * 2 + 1] = png_byte(v[c] & 0xff);
            } else {
                bytes_[p * nch + c] = png_byte(v[c]);
            }
        }
    }
    if (!writePngRows(png_, bytes_.data(), rowBytes, count)) fail("libpng failed to write it");
    rows_ += count;
}

void PngScanlineWriter::close() {
    if (!png_) return;
    if (!endPng(png_)) fail("libpng failed to write it");
    png_destroy_write_struct(&png_, &info_);
    png_ = nullptr, info_ = nullptr;
    const bool failed = std::fflush(file_) != 0 || std::ferror(file_);
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed || !closed) throw std::runtime_error("the write failed");
}

std::string writePng(const std::string &path, const Image &image) {
    return writeWhole(image, [&] { return std::make_unique<PngScanlineWriter>(path, image); });
}

}  // namespace penumbra
