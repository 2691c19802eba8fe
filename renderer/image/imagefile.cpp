#include "renderer/image/imagefile.h"

#include <filesystem>

#include "renderer/image/exrfile.h"
#include "renderer/image/pngfile.h"
#include "renderer/image/tifffile.h"

namespace penumbra {

namespace {

std::string formatOf(const std::string &path, const std::string &format) {
    if (!format.empty()) return format == "exr" ? "openexr" : format;
    std::string ext = std::filesystem::path(path).extension().string();
    for (char &c : ext) c = char(std::tolower(c));
    if (ext == ".exr") return "openexr";
    if (ext == ".png") return "png";
    if (ext == ".tif" || ext == ".tiff") return "tiff";
    return ext.empty() ? "tiff" : ext.substr(1);
}

}  // namespace

std::string writeImageFile(const std::string &path, const std::string &format, const Image &image) {
    std::string kind = formatOf(path, format);
    std::string tmp = temporaryPath(path);
    std::string error;
    if (kind == "openexr" && !image.deep())
        error = writeExr(tmp, image);
    else if (kind == "png")
        error = writePng(tmp, image);
    else if (kind == "tiff")
        error = writeTiff(tmp, image);
    else
        error = withImageLibrary([&](ImageLibrary &l) { return l.write(tmp, kind, image); });
    std::error_code ec;
    if (error.empty()) {
        std::filesystem::rename(tmp, path, ec);
        if (ec) error = ec.message();
    }
    if (!error.empty()) std::filesystem::remove(tmp, ec);
    return error;
}

std::string readImageFile(const std::string &path, Image &image, const ReadOptions &opt) {
    if (!opt.pixels && isExrFile(path)) return readExrHeader(path, image);
    if (!opt.pixels && isPngFile(path)) return readPngHeader(path, image);
    if (isTiffFile(path)) {
        std::string error;
        if (readTiff(path, image, opt.pixels, &error) || !error.empty()) return error;
    }
    return withImageLibrary([&](ImageLibrary &l) { return l.read(path, image, opt); });
}

std::string makeTextureFile(TextureKind kind, const std::string &in, const std::string &out,
                            const std::string &wrapModes) {
    // A shadow map from a depth map: the same floats and camera, written natively.
    if (kind == TextureKind::Shadow) {
        Image depth;
        if (readImageFile(in, depth).empty() && depth.channelCount() == 1 &&
            depth.types[0] == PixelType::Float &&
            depth.attributes.findFloats("worldtocamera", 16) &&
            depth.attributes.findFloats("worldtoscreen", 16)) {
            depth.attributes.text["compression"] = "zip";
            return writeImageFile(out, "tiff", depth);
        }
    }
    return withImageLibrary(
        [&](ImageLibrary &l) { return l.makeTexture(kind, in, out, wrapModes); });
}

}  // namespace penumbra
