// A flat image file written a band of rows at a time, top to bottom: what lets a frame's
// displays take its rows as its buckets finish them (DisplayWriter). One per format that
// writes in scanline order (OpenEXR, PNG, TIFF); writing a whole image is one band.
#pragma once

#include <exception>
#include <memory>
#include <string>

#include "renderer/image/image.h"

namespace penumbra {

class ScanlineWriter {
  public:
    virtual ~ScanlineWriter() = default;
    // Writes the next `count` rows (from the image's top) from `band`: those rows' pixels,
    // interleaved as in Image::pixels. Throws std::exception (what the format's library says).
    virtual void writeRows(const float *band, int count) = 0;
    // Writes what the format holds back and closes the file; throws as writeRows.
    virtual void close() = 0;
};

// Whether flat images of `format` can be written a band at a time.
bool streamsFormat(const std::string &format);

// A writer of `format` ("openexr", "png" or "tiff", flat images), or null for a format that is
// only written whole. `image` gives the size, channels and attributes; its pixels are not read,
// so a streamed frame needs no image of its whole. With `fd` (an open file the caller keeps,
// such as an UnnamedFile's) the file goes there and `path` only names it in errors. Throws as
// writeRows when the file cannot be started.
std::unique_ptr<ScanlineWriter> openScanlineWriter(const std::string &format,
                                                   const std::string &path, const Image &image,
                                                   int fd = -1);

// Writes `image` whole, as one band, through the writer `open` makes: "" or what failed.
template <typename Open>
std::string writeWhole(const Image &image, Open open) {
    try {
        std::unique_ptr<ScanlineWriter> out = open();
        out->writeRows(image.pixels.data(), image.height);
        out->close();
        return "";
    } catch (const std::exception &e) {
        return e.what();
    }
}

}  // namespace penumbra
