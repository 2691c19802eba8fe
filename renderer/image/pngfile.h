// PNG files through libpng itself, without the image library plugin.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "renderer/image/image.h"
#include "renderer/image/scanlinewriter.h"

// (libpng's own types, declared as png.h declares them.)
struct png_struct_def;
struct png_info_def;

namespace penumbra {

// Writes 1 to 4 channels (grey, grey-alpha, RGB, RGBA) of 8 or 16 bits (by the first
// channel's type), colour divided by alpha as PNG defines it, text attributes as text chunks
// (ImageDescription as "Description"), as OIIO writes PNG: "" or why not.
std::string writePng(const std::string &path, const Image &image);

// The same file a band of rows at a time (ScanlineWriter): libpng compresses each row as it
// comes.
class PngScanlineWriter : public ScanlineWriter {
  public:
    PngScanlineWriter(const std::string &path, const Image &image, int fd = -1);
    ~PngScanlineWriter() override;
    void writeRows(const float *band, int count) override;
    void close() override;

  private:
    [[noreturn]] void fail(const std::string &why);
    void release();
    int width_, height_, channels_, alpha_ = -1;
    bool wide_ = false;
    int rows_ = 0;
    std::FILE *file_ = nullptr;
    ::png_struct_def *png_ = nullptr;
    ::png_info_def *info_ = nullptr;
    std::vector<unsigned char> bytes_;  // a band of rows, quantized
};
// Reads the header: size, channels and text chunks (under OIIO's names): "" or why not.
std::string readPngHeader(const std::string &path, Image &image);
// Whether the file starts with PNG's signature.
bool isPngFile(const std::string &path);

}  // namespace penumbra
