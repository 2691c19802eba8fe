// An image as Penumbra writes and reads files: float pixels and named attributes in plain types,
// so that no image library's types cross the plugin seam (imagelibrary.h).
#pragma once

#include <strings.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace penumbra {

// How a file stores a channel; pixels in memory are always float.
enum class PixelType : uint8_t { UInt8, UInt16, Half, Float };

// Metadata by name, in the image library's (OIIO's) names: "worldtocamera", "ImageDescription".
// Names are found regardless of case, as OIIO finds them (a file may say "worldToCamera").
struct ImageAttributes {
    std::map<std::string, std::string> text;
    std::map<std::string, int> ints;
    std::map<std::string, std::vector<float>> floats;  // 16 values: a 4x4 matrix, row by row

    const std::string *findText(const std::string &name) const { return find(text, name); }
    const std::vector<float> *findFloats(const std::string &name, size_t count) const {
        const std::vector<float> *v = find(floats, name);
        return v && v->size() == count ? v : nullptr;
    }

  private:
    template <typename T>
    static const T *find(const std::map<std::string, T> &in, const std::string &name) {
        if (auto it = in.find(name); it != in.end()) return &it->second;
        for (const auto &[key, value] : in)
            if (strcasecmp(key.c_str(), name.c_str()) == 0) return &value;
        return nullptr;
    }
};

struct Image {
    int width = 0, height = 0;          // the data window
    int x = 0, y = 0;                   // its origin in the full frame
    int fullWidth = 0, fullHeight = 0;  // the full frame (0: the data window)
    std::vector<std::string> channels;  // "R", "G", "B", "A", "Z", "N.x", ...
    std::vector<PixelType> types;       // one per channel
    // Interleaved, row by row; integer types hold [0, 1]. A deep image holds each pixel's
    // samples in turn, deepCounts[pixel] of them.
    std::vector<float> pixels;
    std::vector<uint32_t> deepCounts;  // empty for a flat image
    ImageAttributes attributes;

    int channelCount() const { return int(channels.size()); }
    bool deep() const { return !deepCounts.empty(); }
    int channelIndex(const std::string &name) const {
        for (size_t c = 0; c < channels.size(); ++c)
            if (channels[c] == name) return int(c);
        return -1;
    }
};

// The integer code of a [0, 1] value in a channel of `max` + 1 levels (255, 65535): rounded,
// clamped, NaN as 0.
inline unsigned quantizedCode(float v, unsigned max) {
    v = v > 0 ? std::min(v, 1.0f) : 0.0f;
    return unsigned(std::lround(v * float(max)));
}

// Bilinear between pixel centres, clamped at the edges, as OIIO's ImageBuf::interppixel with
// WrapClamp, to the bit: every channel at (x, y) in pixel units into `out`.
inline void interpolateClamped(const Image &image, float x, float y, float *out) {
    int n = image.channelCount();
    x -= 0.5f, y -= 0.5f;
    float fx = std::floor(x), fy = std::floor(y);
    float s = x - fx, t = y - fy, s1 = 1 - s, t1 = 1 - t;
    int x0 = int(fx), y0 = int(fy);
    auto at = [&](int px, int py, int c) {
        px = std::clamp(px, 0, image.width - 1), py = std::clamp(py, 0, image.height - 1);
        return image
            .pixels[(size_t(py) * size_t(image.width) + size_t(px)) * size_t(n) + size_t(c)];
    };
    for (int c = 0; c < n; ++c)
        out[c] = t1 * (at(x0, y0, c) * s1 + at(x0 + 1, y0, c) * s) +
                 t * (at(x0, y0 + 1, c) * s1 + at(x0 + 1, y0 + 1, c) * s);
}

}  // namespace penumbra
