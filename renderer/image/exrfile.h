// OpenEXR files through the OpenEXR library itself, without the image library plugin: the
// format of a render's own output (flat scanlines; deep images go through the plugin).
#pragma once

#include <memory>
#include <string>

#include "renderer/image/image.h"
#include "renderer/image/scanlinewriter.h"

namespace penumbra {

// Writes a flat image with OIIO's names for its attributes mapped to OpenEXR's (worldtocamera
// as worldToCamera, ImageDescription as comments), as OIIO would: "" or why not.
std::string writeExr(const std::string &path, const Image &image);

// The same file written a band of rows at a time (ScanlineWriter). Throws what OpenEXR throws.
class ExrScanlineWriter : public ScanlineWriter {
  public:
    // `threads`: OpenEXR's threads compressing chunks; 0, the calling thread compresses them.
    ExrScanlineWriter(const std::string &path, const Image &image, int threads, int fd = -1);
    ~ExrScanlineWriter() override;
    void writeRows(const float *band, int count) override;
    void close() override;

  private:
    struct File;
    std::unique_ptr<File> file_;
};

// Reads the header's attributes (under the same names) and the windows: "" or why not.
std::string readExrHeader(const std::string &path, Image &image);
// Whether the file starts as an OpenEXR file does.
bool isExrFile(const std::string &path);

}  // namespace penumbra
