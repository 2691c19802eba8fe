#include "renderer/image/scanlinewriter.h"

#include "renderer/image/exrfile.h"
#include "renderer/image/pngfile.h"
#include "renderer/image/tifffile.h"

namespace penumbra {

bool streamsFormat(const std::string &format) {
    return format == "openexr" || format == "png" || format == "tiff";
}

std::unique_ptr<ScanlineWriter> openScanlineWriter(const std::string &format,
                                                   const std::string &path, const Image &image,
                                                   int fd) {
    if (image.deep()) return nullptr;
    // (0 threads: a streamed band compresses on the thread that hands it over.)
    if (format == "openexr") return std::make_unique<ExrScanlineWriter>(path, image, 0, fd);
    if (format == "png") return std::make_unique<PngScanlineWriter>(path, image, fd);
    if (format == "tiff") return std::make_unique<TiffScanlineWriter>(path, image, fd);
    return nullptr;
}

}  // namespace penumbra
