// The image library (OpenImageIO) behind a plugin, loaded on first use: a frame that writes
// OpenEXR or PNG and reads no texture starts without OIIO's 260 shared libraries, which cost
// 0.45 s and 125 MB before the first pixel. Textures, TIFF, maps to make and images to
// compare load it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "renderer/image/image.h"

namespace penumbra {

// The plugin could not be loaded (what was tried, and why not).
struct ImageLibraryError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// OIIO's one shared texture system: filtered, mipmapped lookups through per-file handles.
class TextureCache {
  public:
    virtual ~TextureCache() = default;
    // A file's handle, resolved once; lookups through it take no lock.
    virtual void *handle(const std::string &path) = 0;
    virtual bool texture(void *handle, float s, float t, float dsdx, float dtdx, float dsdy,
                         float dtdy, int nchannels, float *out, std::string *error) = 0;
    // Lat-long lookup of direction R (OIIO's convention, y up).
    virtual bool environment(void *handle, const float R[3], const float dRdx[3],
                             const float dRdy[3], int nchannels, float *out,
                             std::string *error) = 0;
    // Drops what is cached (files may have changed) and holds at most `cacheMB` from now on.
    virtual void reset(double cacheMB) = 0;
    virtual void limit(double cacheMB) = 0;
    virtual uint64_t bytes() = 0;  // texture tiles held now
};

enum class TextureKind { Texture, LatLong, Shadow };

struct ReadOptions {
    bool pixels = true;        // false: the header alone
    bool unassociated = true;  // the values as stored, not multiplied by alpha
};

class ImageLibrary {
  public:
    virtual ~ImageLibrary() = default;
    // Writes `image` as `format` ("openexr", "png", "tiff", ...; "compression" and the other
    // attributes as OIIO names them): "" on success, else why not.
    virtual std::string write(const std::string &path, const std::string &format,
                              const Image &image) = 0;
    virtual std::string read(const std::string &path, Image &image, const ReadOptions &opt) = 0;
    // A tiled, mipmapped TIFF texture from `in` (wrapModes "swrap,twrap", or "").
    virtual std::string makeTexture(TextureKind kind, const std::string &in, const std::string &out,
                                    const std::string &wrapModes) = 0;
    // A one-channel image colour-mapped to RGB by OIIO's named map ("magma").
    virtual std::string colorMap(const Image &scalar, const std::string &map, Image &rgb) = 0;
    virtual TextureCache &textures() = 0;
};

// The plugin, loaded on the first call (PENUMBRA_IMAGE_PLUGIN names it, else it lies beside
// the program or in its lib/penumbra); throws ImageLibraryError when it cannot be loaded.
ImageLibrary &imageLibrary();
// The plugin when a call above has loaded it, else nullptr: never loads it.
ImageLibrary *loadedImageLibrary();
// f(library), an error string ("" on success); a plugin that cannot be loaded is the error.
template <typename F>
std::string withImageLibrary(F &&f) {
    try {
        return f(imageLibrary());
    } catch (const ImageLibraryError &e) {
        return e.what();
    }
}

// What the plugin exports, by this name, for this version of the interface.
#define PENUMBRA_IMAGE_PLUGIN_ENTRY "penumbraImageLibrary"
constexpr int imagePluginVersion = 1;
using ImagePluginEntry = ImageLibrary *(*)(int version);

}  // namespace penumbra
