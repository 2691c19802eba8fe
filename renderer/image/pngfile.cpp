#include "renderer/image/pngfile.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <vector>

namespace penumbra {

namespace {

// libpng reports errors by longjmp: only plain values live in the frame it jumps over.
bool writeRows(FILE *file, int width, int height, int colorType, int depth, png_bytep const *rows,
               png_text *text, int ntext, char *error, size_t errorSize) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (!png) {
        std::snprintf(error, errorSize, "libpng cannot start");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        std::snprintf(error, errorSize, "libpng failed to write it");
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_init_io(png, file);
    // zlib level 3 with adaptive filters: half the time of the default 6, 13% larger files.
    png_set_compression_level(png, 3);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), depth, colorType,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (ntext > 0) png_set_text(png, info, text, ntext);
    png_write_info(png, info);
    png_write_image(png, const_cast<png_bytepp>(rows));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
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

std::string writePng(const std::string &path, const Image &image) {
    int w = image.width, h = image.height, nch = image.channelCount();
    if (nch < 1 || nch > 4) return "PNG holds 1 to 4 channels, not " + std::to_string(nch);
    bool wide = image.types[0] == PixelType::UInt16;
    unsigned max = wide ? 65535u : 255u;
    int alpha = image.channelIndex("A");
    int colorType = nch == 1   ? PNG_COLOR_TYPE_GRAY
                    : nch == 2 ? PNG_COLOR_TYPE_GRAY_ALPHA
                    : nch == 3 ? PNG_COLOR_TYPE_RGB
                               : PNG_COLOR_TYPE_RGB_ALPHA;
    size_t rowBytes = size_t(w) * nch * (wide ? 2 : 1);
    std::vector<png_byte> bytes(rowBytes * size_t(h));
    std::vector<unsigned> v(static_cast<size_t>(nch));
    for (size_t p = 0; p < size_t(w) * h; ++p) {
        for (int c = 0; c < nch; ++c) v[size_t(c)] = quantizedCode(image.pixels[p * nch + c], max);
        // PNG colour is not multiplied by alpha: divided back in integers, as OIIO does.
        if (alpha >= 0 && v[size_t(alpha)])
            for (int c = 0; c < nch; ++c)
                if (c != alpha) v[size_t(c)] = std::min(max, v[size_t(c)] * max / v[size_t(alpha)]);
        for (int c = 0; c < nch; ++c) {
            if (wide) {  // PNG's 16-bit samples are big-endian
                bytes[(p * nch + c) * 2] = png_byte(v[size_t(c)] >> 8);
                bytes[(p * nch + c) * 2 + 1] = png_byte(v[size_t(c)] & 0xff);
            } else {
                bytes[p * nch + c] = png_byte(v[size_t(c)]);
            }
        }
    }
    std::vector<png_bytep> rows(static_cast<size_t>(h));
    for (int y = 0; y < h; ++y) rows[size_t(y)] = bytes.data() + rowBytes * size_t(y);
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
    std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
    if (!file) return "cannot open it for writing";
    char error[128] = {0};
    if (!writeRows(file.get(), w, h, colorType, wide ? 16 : 8, rows.data(), text.data(),
                   int(text.size()), error, sizeof error))
        return error;
    if (std::fflush(file.get()) != 0 || std::ferror(file.get())) return "the write failed";
    return "";
}

}  // namespace penumbra
