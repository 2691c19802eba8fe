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
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), depth, colorType,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (ntext > 0) png_set_text(png, info, text, ntext);
    png_write_info(png, info);
    png_write_image(png, const_cast<png_bytepp>(rows));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace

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
        for (int c = 0; c < nch; ++c) {
            float f = image.pixels[p * nch + c];
            f = f > 0 ? std::min(f, 1.0f) : 0.0f;  // NaN too
            v[size_t(c)] = unsigned(std::lround(f * float(max)));
        }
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
