// PNG files through libpng itself, without the image library plugin.
#pragma once

#include <string>

#include "renderer/image/image.h"

namespace penumbra {

// Writes 1 to 4 channels (grey, grey-alpha, RGB, RGBA) of 8 or 16 bits (by the first
// channel's type), colour divided by alpha as PNG defines it, text attributes as text chunks
// (ImageDescription as "Description"), as OIIO writes PNG: "" or why not.
std::string writePng(const std::string &path, const Image &image);
// Reads the header: size, channels and text chunks (under OIIO's names): "" or why not.
std::string readPngHeader(const std::string &path, Image &image);
// Whether the file starts with PNG's signature.
bool isPngFile(const std::string &path);

}  // namespace penumbra
