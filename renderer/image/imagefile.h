// Image files by format: OpenEXR (flat), PNG and TIFF written natively; deep OpenEXR, other
// formats and every read of pixels through the image library plugin.
#pragma once

#include <string>

#include "renderer/image/imagelibrary.h"

namespace penumbra {

// Writes `image` to `path` as `format` ("openexr", "png", "tiff"; "" for the extension's):
// "" or why not. Never leaves a half-written file under `path`: it is written beside it first.
std::string writeImageFile(const std::string &path, const std::string &format, const Image &image);
// Reads an image through the plugin: "" or why not. A header alone of an OpenEXR file is read
// natively.
std::string readImageFile(const std::string &path, Image &image, const ReadOptions &opt = {});

}  // namespace penumbra
