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

}  // namespace penumbra
