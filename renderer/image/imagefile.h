// Image files by format: OpenEXR (flat), PNG and TIFF written natively, float TIFF read
// natively; deep OpenEXR, other formats and other reads through the image library plugin.
#pragma once

#include <string>

#include "renderer/image/imagelibrary.h"

namespace penumbra {

// Where an image is written before it is renamed to `path`.
inline std::string temporaryPath(const std::string &path) { return path + ".penumbra-tmp"; }

// Writes `image` to `path` as `format` ("openexr", "png", "tiff"; "" for the extension's):
// "" or why not. Never leaves a half-written file under `path`: it is written beside it first.
std::string writeImageFile(const std::string &path, const std::string &format, const Image &image);
// Reads an image: "" or why not. Natively a header alone of OpenEXR, PNG and TIFF files and the
// pixels of float TIFF (depth and shadow maps); the rest through the plugin.
std::string readImageFile(const std::string &path, Image &image, const ReadOptions &opt = {});
// Makes a texture file (MakeTexture and its kin) through the plugin; a shadow map from a float
// depth map with its camera is written natively (a copy: the shadow lookup filters it itself).
std::string makeTextureFile(TextureKind kind, const std::string &in, const std::string &out,
                            const std::string &wrapModes);

}  // namespace penumbra
