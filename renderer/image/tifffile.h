// TIFF files through libtiff itself, without the image library plugin: what most RIB files
// ask for ("file" displays named .tif) and depth maps (zfile, shadow).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/image/image.h"
#include "renderer/image/scanlinewriter.h"

// (libtiff's own type, declared as tiffio.h declares it.)
typedef struct tiff TIFF;

namespace penumbra {

// Writes the full frame in strips, every channel in the first channel's type (TIFF has one;
// half as float),
// alpha ("A") as associated alpha, the camera as Pixar's matrix tags, ImageDescription and
// Software as their tags, "compression" none, lzw, zip or packbits (zip else), as OIIO
// writes TIFF: "" or why not.
std::string writeTiff(const std::string &path, const Image &image);

// The same file a band of rows at a time (ScanlineWriter): libtiff compresses each strip as
// it fills.
class TiffScanlineWriter : public ScanlineWriter {
  public:
    TiffScanlineWriter(const std::string &path, const Image &image, int fd = -1);
    ~TiffScanlineWriter() override;
    void writeRows(const float *band, int count) override;
    void close() override;

  private:
    std::unique_ptr<TIFF, void (*)(TIFF *)> tif_;
    std::unique_ptr<std::string> why_;  // libtiff's last error for this file (its handler's)
    int width_, height_, channels_;
    PixelType type_ = PixelType::Float;
    int rows_ = 0;
    std::vector<unsigned char> row_;
};

// Reads the first image of a TIFF file: its header (size, channels, description, software,
// camera matrices) always; its pixels when `pixels` and it holds 32-bit float samples
// interleaved, in strips or tiles (depth and shadow maps; OIIO would return the same floats).
// False, with `*error` empty, for pixels this reader leaves to the image library.
bool readTiff(const std::string &path, Image &image, bool pixels, std::string *error);
// Whether the file starts as a TIFF file does.
bool isTiffFile(const std::string &path);

}  // namespace penumbra
