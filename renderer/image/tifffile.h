// TIFF files through libtiff itself, without the image library plugin: what most RIB files
// ask for ("file" displays named .tif) and depth maps (zfile, shadow).
#pragma once

#include <string>

#include "renderer/image/image.h"

namespace penumbra {

// Writes the full frame in strips, every channel in the first channel's type (TIFF has one;
// half as float),
// alpha ("A") as associated alpha, the camera as Pixar's matrix tags, ImageDescription and
// Software as their tags, "compression" none, lzw, zip or packbits (zip else), as OIIO
// writes TIFF: "" or why not.
std::string writeTiff(const std::string &path, const Image &image);

// Reads the first image of a TIFF file: its header (size, channels, description, software,
// camera matrices) always; its pixels when `pixels` and it holds 32-bit float samples
// interleaved, in strips or tiles (depth and shadow maps; OIIO would return the same floats).
// False, with `*error` empty, for pixels this reader leaves to the image library.
bool readTiff(const std::string &path, Image &image, bool pixels, std::string *error);
// Whether the file starts as a TIFF file does.
bool isTiffFile(const std::string &path);

}  // namespace penumbra
